"""The rig's ground floor beside the plants: what a flight is set up with (``spec``), the
link model between the two processes (``link``) and the run's figures accumulated frame by
frame (``run_metrics``). Everything above (experiments, scenarios, SITL, campaigns) builds on
these; they import only the plants, the fault table and the flight software."""
