"""The command profile and the command filter (beyond the paper): what DSC tracks.

The paper steps gamma_d and sets gamma_d_dot = 0. A vehicle that manoeuvres flies a
profile (steps, ramps, holds, bank reversals; the angle of attack scheduled on Mach or
velocity), and the attitude loop needs a smooth gamma_d with its rate.

| symbol  | eq. | meaning                                                           | unit  |
|---------|-----|-------------------------------------------------------------------|-------|
| r_i     | C1  | the axis' target: the base (``[reference]``, or for the angle of   | rad   |
|         |     | attack the schedule at this Mach or velocity) until the first      |       |
|         |     | segment; then segment j's, r = r0_j + s min(rate_j (t - t_j),      |       |
|         |     | abs(target_j - r0_j)), s = sign(target_j - r0_j), r0_j the target   |       |
|         |     | in force at t_j; a ground station's REF_* set at t_o replaces it    |       |
|         |     | (a step) until the next segment begins                             |       |
| sched   | C2  | alpha_sched(x) = linear in x (Mach or m/s), held at the ends       | rad   |
| v_c     | C3  | v_c = clip(k_p (r - x), -v_max, v_max), k_p = omega / (2 zeta)      | rad/s |
| a       | C4  | a = clip(k_v (v_c - x_dot), -a_max, a_max), k_v = 2 zeta omega      | rad/s2|
| x       | C5  | x_dot+ = clip(x_dot + a dt, -v_max, v_max),                        | rad   |
|         |     | x+ = x + (x_dot + x_dot+) dt / 2                                   |       |
| gamma_d | C6  | gamma_d = x, gamma_d_dot = x_dot ('prefilter'); r and the segment's | rad   |
|         |     | ramp rate ('none': the paper's step)                               |       |

Unlimited, C3-C5 are the second-order prefilter x_ddot = omega^2 (r - x) - 2 zeta omega
x_dot. The limits keep gamma_d within what the surfaces can follow; C3 decelerates on the
way in, so with k_p v_max <= a_max a limited manoeuvre does not overshoot. The filter starts
at the attitude of the first frame with zero rate.
"""

from __future__ import annotations

from typing import Final, NamedTuple

from x33ftc_ctrl.law.vec import Vec3

SCHEDULE_NONE: Final = 0
SCHEDULE_MACH: Final = 1
SCHEDULE_VELOCITY: Final = 2


class Segment(NamedTuple):
    """One entry of the profile: from ``t_s`` the axis moves to ``target_rad`` at
    ``rate_rad_s`` (infinite: a step)."""

    t_s: float
    axis: int
    target_rad: float
    rate_rad_s: float


class ProfileParams(NamedTuple):
    segments: tuple[Segment, ...]
    """Sorted by time (stable); per axis strictly increasing."""
    schedule: int
    sched_x: tuple[float, ...]
    sched_rad: tuple[float, ...]
    prefilter: bool
    k_p: float
    k_v: float
    v_max: Vec3
    a_max: Vec3


class CommandState(NamedTuple):
    x: Vec3
    x_dot: Vec3
    next_seg: int
    """Index of the first segment not yet begun."""
    active: tuple[int, int, int]
    """Per axis, the segment in force (-1: none, -2: a ground station's override)."""
    r0: Vec3
    """Per axis, the target in force when the active segment began (C1's r0_j)."""
    override: Vec3


class CommandTerms(NamedTuple):
    target: Vec3
    gamma_d: Vec3
    gamma_d_dot: Vec3


def command_init(x1: Vec3) -> CommandState:
    return CommandState(x1, (0.0, 0.0, 0.0), 0, (-1, -1, -1), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def schedule_value(xs: tuple[float, ...], ys: tuple[float, ...], x: float) -> float:
    """C2: linear interpolation, held at the ends."""
    n = len(xs)
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = 0
    while xs[i + 1] < x:
        i += 1
    f = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + f * (ys[i + 1] - ys[i])


_INF: Final = float("inf")


def _clip(v: float, lim: float) -> float:
    return lim if v > lim else (-lim if v < -lim else v)


def _target(seg: int, r0: float, override: float, base: float, segs: tuple[Segment, ...],
            t: float) -> tuple[float, float]:
    """C1 for one axis: its target and the target's rate at ``t``; ``seg`` the segment in
    force (-1: none, the base; -2: a ground station's override)."""
    if seg == -2:
        return override, 0.0
    if seg < 0:
        return base, 0.0
    g = segs[seg]
    d = g.target_rad - r0
    if g.rate_rad_s == _INF:
        return g.target_rad, 0.0
    moved = g.rate_rad_s * (t - g.t_s)
    if moved >= abs(d):
        return g.target_rad, 0.0
    return (r0 + moved, g.rate_rad_s) if d >= 0.0 else (r0 - moved, -g.rate_rad_s)


def _filter(x: float, xd: float, r: float, p: ProfileParams, v_max: float, a_max: float,
            dt: float) -> tuple[float, float]:
    """C3-C5 for one axis: the next (x, x_dot)."""
    vc = _clip(p.k_p * (r - x), v_max)
    acc = _clip(p.k_v * (vc - xd), a_max)
    xdn = _clip(xd + acc * dt, v_max)
    return x + 0.5 * (xd + xdn) * dt, xdn


def command_override(s: CommandState, axis: int, value_rad: float) -> CommandState:
    """A ground station's REF_* set: a step on ``axis`` until the next segment begins."""
    act = [s.active[0], s.active[1], s.active[2]]
    ov = [s.override[0], s.override[1], s.override[2]]
    act[axis], ov[axis] = -2, value_rad
    return s._replace(active=(act[0], act[1], act[2]), override=(ov[0], ov[1], ov[2]))


def command_step(s: CommandState, t: float, base: Vec3, mach: float, vt_m_s: float,
                 p: ProfileParams, dt: float) -> tuple[CommandState, CommandTerms]:
    """C1-C6 for one frame at time ``t``: this frame's gamma_d and gamma_d_dot, and the state
    advanced by ``dt`` for the next."""
    b0, b1, b2 = base
    if p.schedule != SCHEDULE_NONE:
        b1 = schedule_value(p.sched_x, p.sched_rad, mach if p.schedule == SCHEDULE_MACH
                            else vt_m_s)
    segs = p.segments
    nxt = s.next_seg
    g0, g1, g2 = s.active
    r00, r01, r02 = s.r0
    ov = s.override
    # each segment that begins by now starts from the target in force at its time
    while nxt < len(segs) and segs[nxt].t_s <= t:
        g = segs[nxt]
        if g.axis == 0:
            r00, g0 = _target(g0, r00, ov[0], b0, segs, g.t_s)[0], nxt
        elif g.axis == 1:
            r01, g1 = _target(g1, r01, ov[1], b1, segs, g.t_s)[0], nxt
        else:
            r02, g2 = _target(g2, r02, ov[2], b2, segs, g.t_s)[0], nxt
        nxt += 1
    r0, rd0 = _target(g0, r00, ov[0], b0, segs, t)
    r1, rd1 = _target(g1, r01, ov[1], b1, segs, t)
    r2, rd2 = _target(g2, r02, ov[2], b2, segs, t)
    target = (r0, r1, r2)
    if not p.prefilter:
        return (tuple.__new__(CommandState, (s.x, s.x_dot, nxt, (g0, g1, g2), (r00, r01, r02), ov)),
                tuple.__new__(CommandTerms, (target, target, (rd0, rd1, rd2))))
    x, xd = s.x, s.x_dot
    vm, am = p.v_max, p.a_max
    x0, v0 = _filter(x[0], xd[0], r0, p, vm[0], am[0], dt)
    x1, v1 = _filter(x[1], xd[1], r1, p, vm[1], am[1], dt)
    x2, v2 = _filter(x[2], xd[2], r2, p, vm[2], am[2], dt)
    return (tuple.__new__(CommandState, ((x0, x1, x2), (v0, v1, v2), nxt, (g0, g1, g2),
                                         (r00, r01, r02), ov)),
            tuple.__new__(CommandTerms, (target, x, xd)))
