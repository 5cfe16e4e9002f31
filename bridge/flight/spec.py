"""What an in-process flight is set up with (:class:`ExperimentSpec`), and the paper's
Section 4 cases and fault."""

from __future__ import annotations

import math
from dataclasses import dataclass

from bridge.flight.link import LinkSpec
from bridge.plants.faults import Fault

CASES: tuple[tuple[str, bool, bool], ...] = (
    ("healthy_normal", False, False),
    ("fault_normal", True, False),
    ("fault_ftc", True, True),
)
"""(name, fault injected, FTC enabled)."""


PAPER_FAULT = Fault(surface="rft", kind="loe", onset_s=10.0, magnitude=0.5)
"""The paper's fault: the right body flap loses 50 % of its effectiveness at 10 s."""


@dataclass(frozen=True)
class ExperimentSpec:
    duration_s: float = 30.0
    physics_ratio: int = 4
    """Physics steps per control frame (250 Hz control -> 1 kHz physics)."""
    fault: Fault = PAPER_FAULT
    """The fault of the fault cases (the fault table of scenarios and campaigns)."""
    eta_amplitude: float = 1.0e3
    """Amplitude of the paper's disturbance, injected into both plants; 0 switches it off."""
    eta_phase_rad: float = 0.0
    gamma0_deg: tuple[float, float, float] | None = None
    """Initial [bank, aoa, beta]; None: the attitude of reentry.xml (0, 0, 0). On JSBSim
    the first entry sets the roll angle (equal to the bank angle at zero alpha, beta and
    flight-path angle)."""
    actuator_limits: bool = True
    """Rigid plant: position and rate limits of aircraft/x33 in plant and controller (False:
    the paper's unlimited model)."""
    initial_condition: str = "reentry"
    """JSBSim's initial-condition file ``aircraft/x33/<name>.xml``: ``reentry`` (the paper's
    40 km, 2,500 m/s) or ``entry`` (the entry segment's 50 km, 3,300 m/s, alpha 30 deg)."""
    alt0_m: float | None = None
    """JSBSim: the initial altitude [m] instead of the file's (a campaign's [condition])."""
    vt0_m_s: float | None = None
    """JSBSim: the initial airspeed [m/s] instead of the file's."""
    sensors: str = "ideal"
    """JSBSim: the sensor profile (aircraft/x33/sensors/; ``ideal`` is the truth)."""
    sensor_seed: int = 0
    """JSBSim: the sensors' noise seed (and that of any sensor-fault noise burst)."""
    link: LinkSpec | None = None
    """The link's delay, jitter and loss each way (bridge.flight.link); None: none."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"`duration_s` must be > 0, got {self.duration_s!r}")
        if not (isinstance(self.physics_ratio, int) and self.physics_ratio >= 1):
            raise ValueError(f"`physics_ratio` must be an integer >= 1, got {self.physics_ratio!r}")


