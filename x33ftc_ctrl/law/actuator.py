"""A model of the surface actuators, for the observer and the isolation fits: the deflection
the surfaces reach, from the commands (beyond the paper, whose observer uses the command).

| symbol | eq. | meaning                                                        | unit  | shape |
|--------|-----|----------------------------------------------------------------|-------|-------|
| u      | A1  | the command of the frame, held over it (zero-order hold)       | deg   | (m,)  |
| u_prev | A1  | the lag's previous input: the previous frame's command         | deg   | (m,)  |
| x_lag  | A1  | the lag's output                                               | deg   | (m,)  |
| x      | A2  | the rate-limited output (the actuator's state)                 | deg   | (m,)  |
| delta  | A3  | the deflection, x clipped to the position limits               | deg   | (m,)  |
| d_eff  | A4  | the frame's effective deflection: the mean of delta over it    | deg   | (m,)  |
| a      | A1  | the lag [rad/s] of aircraft/x33's <lag>                        | 1/s   | (m,)  |
| h      | -   | the substep: the frame over ``substeps``                       | s     | -     |
| e_pos  | A5  | measured position minus the model's, delta_meas - clip(x)      | deg   | (m,)  |

Per substep, each surface, exactly as JSBSim's FGActuator runs (``src/models/
flight_control/FGActuator.cpp``: Lag, then RateLimit, then Clip, each on the previous
component's output):

A1  x_lag <- c_a (u + u_prev) + c_b x_lag, c_a = h a / (2 + h a), c_b = (2 - h a) / (2 + h a)
    (the lag 1/(s/a + 1) by the bilinear transform)
A2  x <- x + clip(x_lag - x, -r h, r h), r the <rate_limit> [deg/s]
A3  delta = clip(x, min, max)
A4  d_eff = mean of delta over the substeps: JSBSim runs the flight controls before the
    aerodynamics in each step, so the moment of each step is that of the position just
    reached.

A5  e_pos = delta_meas - clip(x, min, max) at the frame's start, where the vehicle measures
    its surface positions (``fdo.position_monitor``): a stuck, floating or hard-over surface,
    or a bias, moves it away from what its command makes the model reach.

Every actuator starts at 0 deg with a 0 deg command, as the flight model initialises its
surfaces (JSBSim's initialisation runs each actuator once on the initial command, which
passes through). With ``substeps`` = the physics steps per control frame (4 at
250 Hz control and 1 kHz physics) the model repeats JSBSim's arithmetic; any other
number approximates the same continuous lag and rate limit. What the model leaves out --
a fault (the model follows the command; the residual shows the difference, which is the
point), the float32 rounding of the commands on the MAVLink link -- is either the fault
itself or below the threshold's bound (docs/controller.md, "The actuator model"). A
command the plant applied late, or an older one it held, is no longer left out: the step
redoes the frame with it (x33ftc_ctrl.law.step R1).
"""

from __future__ import annotations

from typing import NamedTuple

from x33ftc_ctrl.law.vehicle import Surface


class ActuatorParams(NamedTuple):
    ca: tuple[float, ...]
    cb: tuple[float, ...]
    step_deg: tuple[float, ...]
    """r h: the largest move in one substep."""
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    substeps: int


class ActuatorState(NamedTuple):
    """(The lag's previous input is the previous command, which the caller passes.)"""

    x_lag: tuple[float, ...]
    x: tuple[float, ...]


def actuator_params(surfaces: tuple[Surface, ...], period_s: float,
                    substeps: int) -> ActuatorParams:
    """The model of ``surfaces`` (aircraft/x33) at ``substeps`` per control period."""
    if substeps < 1:
        raise ValueError(f"`substeps` must be an integer >= 1, got {substeps!r}")
    h = period_s / substeps
    ca = tuple([h * s.lag_rad_s / (2.0 + h * s.lag_rad_s) for s in surfaces])
    cb = tuple([(2.0 - h * s.lag_rad_s) / (2.0 + h * s.lag_rad_s) for s in surfaces])
    return ActuatorParams(ca, cb, tuple([s.rate_limit_deg_s * h for s in surfaces]),
                          tuple([s.min_deg for s in surfaces]),
                          tuple([s.max_deg for s in surfaces]), substeps)


def actuator_init(m: int) -> ActuatorState:
    z = (0.0,) * m
    return ActuatorState(z, z)


def actuator_step(state: ActuatorState, u_prev: tuple[float, ...], u: tuple[float, ...],
                  p: ActuatorParams) -> tuple[ActuatorState, tuple[float, ...]]:
    """A1-A4 over one frame with the command ``u`` held (``u_prev`` the previous frame's,
    0 before the first): the new state and d_eff."""
    m = len(u)
    n = p.substeps
    ca_, cb_, st_, lo_, hi_ = p.ca, p.cb, p.step_deg, p.lo, p.hi
    xl: list[float] = []
    xs: list[float] = []
    eff: list[float] = []
    for j in range(m):
        uj, up, lag, x = u[j], u_prev[j], state.x_lag[j], state.x[j]
        ca, cb, st, lo, hi = ca_[j], cb_[j], st_[j], lo_[j], hi_[j]
        acc = 0.0
        for _ in range(n):
            lag = ca * (uj + up) + cb * lag
            up = uj
            dx = lag - x
            if dx > st:
                x = x + st
            elif dx < -st:
                x = x - st
            else:
                x = lag
            acc += hi if x > hi else lo if x < lo else x
        xl.append(lag)
        xs.append(x)
        eff.append(acc / n)
    return tuple.__new__(ActuatorState, (tuple(xl), tuple(xs))), tuple(eff)


def position_error(state: ActuatorState, measured: tuple[float, ...],
                   p: ActuatorParams) -> tuple[float, int]:
    """A5: the largest |e_pos| over the surfaces and its surface (-1 when there are none)."""
    worst, at = 0.0, -1
    x, lo, hi = state.x, p.lo, p.hi
    for j in range(len(measured)):
        xj = x[j]
        e = abs(measured[j] - (hi[j] if xj > hi[j] else lo[j] if xj < lo[j] else xj))
        if e > worst or at < 0:
            worst, at = e, j
    return worst, at
