"""Controller side of x33ftc: the flight software (kinematics, FDO, DSC, FTC, allocation).

Imports neither ``jsbsim`` nor ``bridge``; vehicle data comes from ``aircraft/x33`` through
:mod:`x33ftc_ctrl.vehicle`.
"""
