"""The controller's records: what it receives each frame (:class:`Measurement`), what one
frame hands the next (:class:`ControllerState`, built by :func:`controller_init` before the
first), and the errors of bad input. The step itself: x33ftc_ctrl.law.step.

| record           | holds                                                    | written by      |
|------------------|----------------------------------------------------------|-----------------|
| Measurement      | attitude, air-relative velocity, rates, air data, the    | the vehicle's   |
|                  | measured positions, R1's applied command and its frames  | MAVLink side,   |
|                  |                                                          | the in-process  |
|                  |                                                          | loop            |
| ControllerState  | every term's state (step.py's table, "reads"/"writes")   | controller_step |

The parameters are frozen dataclasses and the state records (the controller's, the
reallocation's and the learning's) final classes never changed once built, where the law's
smaller records are NamedTuples: compiled, a NamedTuple's fields are Python objects, so
each frame boxed and unboxed every vector of the state, and the step took 10.2 us where
the shell that kept its state in attributes had taken 8.5 (bench/controller_step.py's
frames, the same run). As compiled classes their fields stay native: 8.8 us against
8.6-8.7, and 15.3 against 14.9 for the reconfiguring controller, what building one record
a frame costs.
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple, final

from x33ftc_ctrl.law.actuator import ActuatorState, actuator_init
from x33ftc_ctrl.law.allocation import BMatrix
from x33ftc_ctrl.law.command import CommandState
from x33ftc_ctrl.law.dsc import DscState
from x33ftc_ctrl.law.fdi import FdiState, fdi_init
from x33ftc_ctrl.law.fdo import FdoState
from x33ftc_ctrl.law.kinematics import Quat
from x33ftc_ctrl.law.learning import LearnState
from x33ftc_ctrl.law.reallocation import ReallocState, realloc_init
from x33ftc_ctrl.law.shaping import ShapingState
from x33ftc_ctrl.law.vec import Vec3

_ZERO: Final[Vec3] = (0.0, 0.0, 0.0)


class Measurement(NamedTuple):
    """What the controller receives each frame (SI units)."""

    q_nb: Quat
    """Attitude quaternion [w, x, y, z], body w.r.t. local NED."""
    v_body_m_s: Vec3
    """Air-relative velocity in body axes."""
    omega_rad_s: Vec3
    qbar_pa: float
    mach: float
    alt_m: float
    """Altitude above sea level (the flight-path terms' gravity and Earth radius)."""
    surface_pos_deg: tuple[float, ...] = ()
    """The measured surface positions, where the vehicle has position sensors (the bridge's
    ``--surface-positions``); ``fdo.position_monitor`` needs them."""
    applied_deg: tuple[float, ...] = ()
    """R1: the command the plant held over the last frame, as the flight model reports it
    (before a fault overrides a surface); empty: no report, and the controller's own last
    command is taken as applied."""
    applied_t_s: float = math.nan
    """R1: the time of the state that command answered; NaN when it answered none (the
    initial hold, the link-loss failsafe's neutral)."""
    applied_frames: int = 1
    """R1: the frames that command has been in force (1: since the last frame)."""


class ControllerError(ValueError):
    """Bad input to the controller (time not increasing, non-finite measurement)."""


class NonFiniteMeasurementError(ControllerError):
    """A measurement with a NaN or infinite value (a diverged or broken plant)."""


STATE_FIELDS: Final = ("t_prev", "cmd", "dsc", "fdo", "omega_prev", "f_prev", "lag_in",
                       "tau_f", "delta_f", "lp_started", "delta_prev", "act", "reached_prev",
                       "fdi", "tau0", "B_prev", "tau_prev", "M_prev", "alloc",
                       "wls_active", "pos_prev", "u_prev", "act_prev", "lag_u",
                       "shaping", "learn")
"""The fields of :class:`ControllerState`, in order."""


@final
class ControllerState:
    """Everything one frame hands the next (:func:`controller_init` before the first).

    A record never changed once built: each frame builds the next (see the module's note on
    why the records are classes)."""

    t_prev: float | None
    cmd: CommandState | None
    dsc: DscState | None
    fdo: FdoState | None
    omega_prev: Vec3
    f_prev: Vec3
    """J^-1 (B delta - omega x J omega + M_aero) of the previous frame: the observer's model."""
    lag_in: Vec3
    tau_f: Vec3
    """The low-passed torque residual and deflections of the fits (I1, I5)."""
    delta_f: tuple[float, ...]
    lp_started: bool
    delta_prev: tuple[float, ...]
    """The previous frame's commands."""
    act: ActuatorState
    reached_prev: tuple[float, ...]
    """The deflection the model of the observer and the fits had in the previous frame:
    the actuator model's (fdo.actuators = 'model') or the command."""
    fdi: FdiState
    tau0: Vec3
    """The healthy residual's baseline (I2), kept before Td."""
    B_prev: BMatrix | None
    tau_prev: Vec3
    M_prev: Vec3
    alloc: ReallocState
    wls_active: tuple[int, ...]
    """The WLS active set of the previous frame (its warm start)."""
    pos_prev: tuple[float, ...]
    """The previous frame's measured positions (empty before the first)."""
    u_prev: Vec3
    """U5 of the previous frame: the documented uncertainty's share of the threshold
    filter's input (zero with ``fdo.uncertainty = "none"``)."""
    act_prev: ActuatorState
    """R1: the actuator model's state before the previous frame's step."""
    lag_u: tuple[float, ...]
    """R1: the lag's previous input in that step (the command taken as applied before it)."""
    shaping: ShapingState | None
    """S3: the shaping filter's state (None before the first frame, or unshaped)."""
    learn: LearnState | None
    """L1-L5's state (None before the first frame, or without learning)."""

    def __init__(self, t_prev: float | None, cmd: CommandState | None, dsc: DscState | None,
                 fdo: FdoState | None, omega_prev: Vec3, f_prev: Vec3, lag_in: Vec3,
                 tau_f: Vec3, delta_f: tuple[float, ...], lp_started: bool,
                 delta_prev: tuple[float, ...], act: ActuatorState,
                 reached_prev: tuple[float, ...], fdi: FdiState, tau0: Vec3,
                 B_prev: BMatrix | None, tau_prev: Vec3, M_prev: Vec3, alloc: ReallocState,
                 wls_active: tuple[int, ...], pos_prev: tuple[float, ...],
                 u_prev: Vec3, act_prev: ActuatorState, lag_u: tuple[float, ...],
                 shaping: ShapingState | None, learn: LearnState | None) -> None:
        self.t_prev = t_prev
        self.cmd = cmd
        self.dsc = dsc
        self.fdo = fdo
        self.omega_prev = omega_prev
        self.f_prev = f_prev
        self.lag_in = lag_in
        self.tau_f = tau_f
        self.delta_f = delta_f
        self.lp_started = lp_started
        self.delta_prev = delta_prev
        self.act = act
        self.reached_prev = reached_prev
        self.fdi = fdi
        self.tau0 = tau0
        self.B_prev = B_prev
        self.tau_prev = tau_prev
        self.M_prev = M_prev
        self.alloc = alloc
        self.wls_active = wls_active
        self.pos_prev = pos_prev
        self.u_prev = u_prev
        self.act_prev = act_prev
        self.lag_u = lag_u
        self.shaping = shaping
        self.learn = learn

    def __repr__(self) -> str:
        items = [f"{n}={getattr(self, n)!r}" for n in STATE_FIELDS]
        return "ControllerState(" + ", ".join(items) + ")"


def with_command(s: ControllerState, cmd: CommandState | None, wls_active: tuple[int, ...]
                 ) -> ControllerState:
    """``s`` with the command filter's state ``cmd`` and the WLS warm start ``wls_active``."""
    return ControllerState(s.t_prev, cmd, s.dsc, s.fdo, s.omega_prev, s.f_prev, s.lag_in,
                           s.tau_f, s.delta_f, s.lp_started, s.delta_prev, s.act,
                           s.reached_prev, s.fdi, s.tau0, s.B_prev, s.tau_prev, s.M_prev,
                           s.alloc, wls_active, s.pos_prev, s.u_prev, s.act_prev, s.lag_u,
                           s.shaping, s.learn)


def controller_init(m: int) -> ControllerState:
    """The state before the first frame, for ``m`` surfaces."""
    zero = (0.0,) * m
    return ControllerState(
        t_prev=None, cmd=None, dsc=None, fdo=None, omega_prev=_ZERO, f_prev=_ZERO,
        lag_in=_ZERO, tau_f=_ZERO, delta_f=(), lp_started=False, delta_prev=zero,
        act=actuator_init(m), reached_prev=zero, fdi=fdi_init(m), tau0=_ZERO, B_prev=None,
        tau_prev=_ZERO, M_prev=_ZERO, alloc=realloc_init(), wls_active=(0,) * m, pos_prev=(),
        u_prev=_ZERO, act_prev=actuator_init(m), lag_u=zero, shaping=None, learn=None,
    )
