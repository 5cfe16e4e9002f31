"""The flight models and what is done to them.

- :mod:`~bridge.plants.jsbsim`: the JSBSim X-33 at a fixed physics rate;
- :mod:`~bridge.plants.rigid`: the paper's rigid-body model;
- :mod:`~bridge.plants.adapters`: both behind the one interface the closed loop drives;
- :mod:`~bridge.plants.faults`: the fault table and its injection into the flight model.
"""
