"""In-process experiments and what they report.

- :mod:`~bridge.flight.spec`: what a flight is set up with, the paper's cases;
- :mod:`~bridge.experiments.loop`: the closed loop (shared with the campaign runs);
- :mod:`~bridge.experiments.paper`: the paper's Section 4 experiment;
- :mod:`~bridge.experiments.fault_sweep`: isolation and reconfiguration, fault by fault;
- :mod:`~bridge.experiments.metrics`: a case's figures;
- :mod:`~bridge.experiments.figures`, :mod:`~bridge.experiments.fault_figures`: its plots.
"""
