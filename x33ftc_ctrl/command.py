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

from typing import NamedTuple

from x33ftc_ctrl.vec import Vec3

SCHEDULE_NONE, SCHEDULE_MACH, SCHEDULE_VELOCITY = 0, 1, 2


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


def _clip(v: float, lim: float) -> float:
    return lim if v > lim else (-lim if v < -lim else v)


def _segment_value(seg: Segment, r0: float, t: float) -> tuple[float, float]:
    """C1 within a segment: the target and its rate."""
    d = seg.target_rad - r0
    if seg.rate_rad_s == float("inf"):
        return seg.target_rad, 0.0
    moved = seg.rate_rad_s * (t - seg.t_s)
    if moved >= abs(d):
        return seg.target_rad, 0.0
    return (r0 + moved, seg.rate_rad_s) if d >= 0.0 else (r0 - moved, -seg.rate_rad_s)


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
    act = [s.active[0], s.active[1], s.active[2]]
    r0 = [s.r0[0], s.r0[1], s.r0[2]]
    base_l = [base[0], base[1], base[2]]
    if p.schedule != SCHEDULE_NONE:
        xv = mach if p.schedule == SCHEDULE_MACH else vt_m_s
        base_l[1] = schedule_value(p.sched_x, p.sched_rad, xv)
    segs = p.segments
    nxt = s.next_seg
    # each segment that begins by now starts from the target in force at its time
    while nxt < len(segs) and segs[nxt].t_s <= t:
        a = segs[nxt].axis
        r0[a] = _target(a, act, r0, s.override, base_l, segs, segs[nxt].t_s)[0]
        act[a] = nxt
        nxt += 1
    r = [0.0, 0.0, 0.0]
    r_dot = [0.0, 0.0, 0.0]
    for a in range(3):
        r[a], r_dot[a] = _target(a, act, r0, s.override, base_l, segs, t)
    target = (r[0], r[1], r[2])
    state = s._replace(next_seg=nxt, active=(act[0], act[1], act[2]), r0=(r0[0], r0[1], r0[2]))
    if not p.prefilter:
        return state, CommandTerms(target, target, (r_dot[0], r_dot[1], r_dot[2]))
    x, xd = s.x, s.x_dot
    xn = [0.0, 0.0, 0.0]
    xdn = [0.0, 0.0, 0.0]
    for a in range(3):
        vc = _clip(p.k_p * (r[a] - x[a]), p.v_max[a])
        acc = _clip(p.k_v * (vc - xd[a]), p.a_max[a])
        xdn[a] = _clip(xd[a] + acc * dt, p.v_max[a])
        xn[a] = x[a] + 0.5 * (xd[a] + xdn[a]) * dt
    state = state._replace(x=(xn[0], xn[1], xn[2]), x_dot=(xdn[0], xdn[1], xdn[2]))
    return state, CommandTerms(target, x, xd)


def _target(a: int, act: list[int], r0: list[float], override: Vec3, base: list[float],
            segs: tuple[Segment, ...], t: float) -> tuple[float, float]:
    j = act[a]
    if j == -2:
        return override[a], 0.0
    if j < 0:
        return base[a], 0.0
    return _segment_value(segs[j], r0[a], t)
