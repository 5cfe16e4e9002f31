"""Flight-model side of x33ftc: JSBSim X-33, plants, experiments and the SITL rig."""
