"""Software in the loop: the flight model and the controller as two processes over MAVLink.

- :mod:`~bridge.sitl.bridge_process`: ``x33-bridge``, the flight-model process;
- :mod:`~bridge.sitl.orchestrator`: ``x33-sitl run``, which starts both and collects a run;
- :mod:`~bridge.sitl.histogram`: the loop's timing histograms.
"""
