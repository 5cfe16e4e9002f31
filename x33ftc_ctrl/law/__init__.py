"""The control law: pure functions of NamedTuples, each module with its equation table.

Kinematics (Eq. 3), the fault detection observer (Eq. 6-8), dynamic surface control
(Eq. 12-21, 33), the compensation (Eq. 29-34), isolation, allocation and reallocation, the
actuator and flight-path terms, the vehicle's per-frame tables, the per-frame log record,
one frame as a pure function of the run's parameters and the frame's state (``step``), and
the controller shell that holds them between frames. Every module here is compiled
by the native build (tools/build_native.py); nothing here opens a socket or reads a clock.
"""
