"""The reconfiguring controller's allocation (beyond the paper): after isolation the failed
surface held with its fault torque known and the others by WLS within their limits, an
ambiguous set of like columns probed, and isolation from the measured surface positions.

A component of the controller's step (x33ftc_ctrl.law.step): pure functions of
:class:`ReallocParams` and :class:`ReallocState`, each returning the next state with its
result. The equations are those of x33ftc_ctrl.law.wls, fdi and actuator (A5).

| symbol     | meaning                                                  | unit       | shape  |
|------------|----------------------------------------------------------|------------|--------|
| B          | control effectiveness, torque per degree (vehicle)       | ft*lbf/deg | (3, m) |
| u          | commanded torque u_N + u_C                               | ft*lbf     | (3,)   |
| delta_prev | the previous frame's commands                            | deg        | (m,)   |
| lo, hi     | WLS bounds: position limits, delta_prev -+ rate * period | deg        | (m,)   |
|            | * n, n the frames since the previous command (1 unless a |            |        |
|            | gap: jitter, loss, a missed deadline)                    |            |        |
| i, shift   | the held surface; its moment error where held, B_i shift | -, deg     | -      |
| u_eff      | u - B_i shift: what the other surfaces must give         | ft*lbf     | (3,)   |
| d(t)       | probe: +-probe_deg square wave, probe_hz (2^n for n-th)  | deg        | -      |

held surface: delta_i = delta_i(t_iso) + d(t - t_iso) for probe_s, then delta_i(t_iso);
the others: min ||W_u (B delta - u_eff)||^2 + gamma ||delta - delta_prev||^2 within lo, hi
(x33ftc_ctrl.law.wls, warm-started from the previous frame's active set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

from x33ftc_ctrl.law.actuator import ActuatorParams, ActuatorState
from x33ftc_ctrl.law.allocation import Allocation, BMatrix, pseudo_inverse_apply, torque
from x33ftc_ctrl.law.fdi import CLASS_BIAS, CLASS_HARDOVER, CLASS_LOE, CLASS_STUCK, FdiTerms
from x33ftc_ctrl.law.vec import Vec3, finite
from x33ftc_ctrl.law.wls import wls_allocate

MAX_PROBED: Final = 3
"""The largest ambiguous set the reconfiguring controller probes (square waves at 1, 2 and
4 times ``fdi.probe_hz``; faster ones the rate limits would flatten)."""


@final
@dataclass(frozen=True)
class ReallocParams:
    lo: tuple[float, ...]
    """Position limits [deg] (infinite with ``controller.limit_deflections = false``)."""
    hi: tuple[float, ...]
    limit_rates: bool
    max_step: tuple[float, ...]
    """What the rate limits reach in one frame [deg]."""
    wls_lo: tuple[float, ...]
    """The WLS bounds [deg] (bounds no allocation reaches for the paper's unlimited model)."""
    wls_hi: tuple[float, ...]
    wls_gamma: float
    wls_wu: Vec3
    """Torque weights 1 / J_ii: the allocation error is weighed as angular acceleration."""
    probe_deg: float
    probe_s: float
    probe_hz: float


REALLOC_FIELDS: Final = ("held", "held_deg", "held_t", "held_shift", "refused", "amb",
                         "amb_deg", "amb_t", "amb_done", "pos_iso", "pos_t", "pos_model_prev",
                         "pos_cls")
"""The fields of :class:`ReallocState`, in order."""


@final
class ReallocState:
    """The reallocation's state, one frame to the next: a record never changed once built
    (a compiled class, as :class:`x33ftc_ctrl.law.state.ControllerState`)."""

    held: int
    """The surface held since its isolation (-1: none), where, since when, off by."""
    held_deg: float
    held_t: float
    held_shift: float
    refused: int
    """Isolation estimates that were not finite or not within the surface's travel and so
    never reached the allocation (which kept the last accepted one)."""
    amb: tuple[int, ...]
    """The ambiguous set being probed (empty: none), from where and when; done once."""
    amb_deg: tuple[float, ...]
    amb_t: float
    amb_done: bool
    pos_iso: int
    """The surface the position monitor found off its model (-1: none), and when."""
    pos_t: float
    pos_model_prev: float
    pos_cls: int

    def __init__(self, held: int, held_deg: float, held_t: float, held_shift: float,
                 refused: int, amb: tuple[int, ...], amb_deg: tuple[float, ...], amb_t: float,
                 amb_done: bool, pos_iso: int, pos_t: float, pos_model_prev: float,
                 pos_cls: int) -> None:
        self.held = held
        self.held_deg = held_deg
        self.held_t = held_t
        self.held_shift = held_shift
        self.refused = refused
        self.amb = amb
        self.amb_deg = amb_deg
        self.amb_t = amb_t
        self.amb_done = amb_done
        self.pos_iso = pos_iso
        self.pos_t = pos_t
        self.pos_model_prev = pos_model_prev
        self.pos_cls = pos_cls

    def __repr__(self) -> str:
        items = [f"{n}={getattr(self, n)!r}" for n in REALLOC_FIELDS]
        return "ReallocState(" + ", ".join(items) + ")"


def realloc_init() -> ReallocState:
    return ReallocState(-1, 0.0, 0.0, 0.0, 0, (), (), 0.0, False, -1, 0.0, math.nan, -1)


def position_isolation(s: ReallocState, act: ActuatorParams, act_state: ActuatorState,
                       pos: tuple[float, ...], pos_prev: tuple[float, ...]
                       ) -> tuple[ReallocState, FdiTerms]:
    """Isolation from the measured positions (A5, with ``fdo.position_monitor``): the
    surface the monitor found away from the actuator model's position is the failed one;
    what its moment is off by where it is commanded, B_i shift, is known exactly,
    shift = measured - model. Its class: hard-over at a position limit; a surface that
    holds still while the model moves is stuck (at 0 deg: floating, a loss with k = 0,
    as the moment residual would name it); one that moves with its command, a bias."""
    i = s.pos_iso
    xi = act_state.x[i]
    model = act.hi[i] if xi > act.hi[i] else act.lo[i] if xi < act.lo[i] else xi
    meas = pos[i]
    shift = meas - model
    moved = abs(meas - pos_prev[i]) if len(pos_prev) == len(pos) else 0.0
    moved_model = abs(model - s.pos_model_prev)
    cls = s.pos_cls
    if meas >= act.hi[i] - 0.1 or meas <= act.lo[i] + 0.1:
        cls = CLASS_HARDOVER
    elif moved_model > 1e-3:  # the model moved: did the surface follow?
        cls = CLASS_STUCK if moved < 0.1 * moved_model else CLASS_BIAS
    elif cls < 0:
        cls = CLASS_BIAS if moved > 1e-3 else CLASS_STUCK
    s = ReallocState(
        s.held, s.held_deg, s.held_t, s.held_shift, s.refused, s.amb, s.amb_deg, s.amb_t,
        s.amb_done, s.pos_iso, s.pos_t, model, cls)
    k = [1.0] * len(pos)
    off = meas
    if cls == CLASS_STUCK and abs(meas) < 0.1:  # floating: no moment, a loss with k = 0
        cls, off = CLASS_LOE, 0.0
        k[i] = 0.0
    elif cls == CLASS_BIAS:
        off = shift
    return s, tuple.__new__(FdiTerms, (i, (i,), cls, tuple(k), off, 0.0, shift, 1.0, 1.0,
                                       s.pos_t, False))


def wls_bounds(p: ReallocParams, delta_prev: tuple[float, ...], frames: int = 1
               ) -> tuple[list[float], list[float]]:
    """The WLS bounds of this frame: the position limits, and what the rate limits reach
    from the previous command in the ``frames`` since it (more than one after a gap: a
    link's jitter or loss, a missed deadline)."""
    lo, hi = list(p.wls_lo), list(p.wls_hi)
    if p.limit_rates:
        st = p.max_step
        for j in range(len(delta_prev)):
            reach = st[j] * frames
            lo[j] = max(lo[j], delta_prev[j] - reach)
            hi[j] = min(hi[j], delta_prev[j] + reach)
    return lo, hi


def allocate_wls(p: ReallocParams, active: tuple[int, ...], B: BMatrix, u: Vec3,
                 delta_prev: tuple[float, ...], frames: int = 1
                 ) -> tuple[tuple[int, ...], Allocation]:
    """The WLS optimum within :func:`wls_bounds`, nothing pinned (:func:`allocate_pinned`)."""
    return allocate_pinned(p, active, B, u, u, (), (), delta_prev, frames)


def allocate_reconfigured(p: ReallocParams, s: ReallocState, active: tuple[int, ...],
                          B: BMatrix, u: Vec3, isolated: int, shift_deg: float, t_s: float,
                          delta_prev: tuple[float, ...], frames: int = 1
                          ) -> tuple[ReallocState, tuple[int, ...], Allocation]:
    """After isolation: the isolated surface held at its command of that moment (the
    first isolation is kept; for ``fdi.probe_s`` a square wave of ``fdi.probe_deg``
    around it), the torque it is off by there, b_i * shift, taken out of u, and the WLS
    optimum of the others. An estimate that is not finite or beyond the
    surface's travel is refused, and so is every frame that does not name the held
    surface alone: the last accepted estimate is used (zero before the first)."""
    held, held_deg, held_t, held_shift, refused = s.held, s.held_deg, s.held_t, s.held_shift, \
        s.refused
    amb, amb_done = s.amb, s.amb_done
    if held < 0:
        held, held_t = isolated, t_s
        # a surface probed as one of an ambiguous set is held where the probe began
        held_deg = delta_prev[isolated]
        for j in range(len(amb)):
            if amb[j] == isolated:
                held_deg = s.amb_deg[j]
        amb, amb_done = (), True
    i = held
    span = p.hi[i] - p.lo[i] if p.limit_rates else 180.0
    if isolated == i and finite(shift_deg) and abs(shift_deg) <= span:
        held_shift = shift_deg
    elif isolated == i:
        refused += 1
    # a frame that does not name the held surface alone (ambiguous), or a refused
    # estimate, keeps the last accepted one: zeroing it made the commands chatter
    shift_deg = held_shift
    u_eff = (u[0] - B[0][i] * shift_deg, u[1] - B[1][i] * shift_deg,
             u[2] - B[2][i] * shift_deg)
    # the probe: a square wave on the held surface for probe_s after the isolation, so
    # that a loss (moment proportional to the command), a stuck surface and a bias can
    # be told apart; the other surfaces take up its nominal torque
    el = t_s - held_t
    dither = 0.0
    if el < p.probe_s:
        a = p.probe_deg
        dither = a if math.sin(2.0 * math.pi * p.probe_hz * el) >= 0.0 else -a
    active, alloc = allocate_pinned(p, active, B, u_eff, u, (i,), (held_deg + dither,),
                                    delta_prev, frames)
    return ReallocState(
        held, held_deg, held_t, held_shift, refused, amb, s.amb_deg, s.amb_t, amb_done,
        s.pos_iso, s.pos_t, s.pos_model_prev, s.pos_cls), active, alloc


def allocate_pinned(p: ReallocParams, active: tuple[int, ...], B: BMatrix, u_alloc: Vec3,
                    u: Vec3, pins: tuple[int, ...], at_deg: tuple[float, ...],
                    delta_prev: tuple[float, ...], frames: int = 1
                    ) -> tuple[tuple[int, ...], Allocation]:
    """The WLS optimum of ``u_alloc`` with the surfaces ``pins`` pinned at ``at_deg``
    (within their position limits), the others within :func:`wls_bounds`,
    warm-started from the previous frame's ``active`` set (returned with the next one);
    saturated when another surface is at a bound
    (the pinned ones are by construction). ``u``: the commanded torque, whose
    unlimited pseudo-inverse is logged."""
    lo, hi = wls_bounds(p, delta_prev, frames)
    for n in range(len(pins)):
        j = pins[n]
        lo[j] = hi[j] = min(p.hi[j], max(p.lo[j], at_deg[n]))
    res = wls_allocate(B, u_alloc, tuple(lo), tuple(hi), p.wls_gamma,
                       w_u=p.wls_wu, start=delta_prev, active=active)
    saturated = False
    for j in range(len(res.active)):
        if res.active[j] != 0 and j not in pins:
            saturated = True
    return res.active, tuple.__new__(Allocation, (
        res.delta_deg, pseudo_inverse_apply(B, u), saturated, torque(B, res.delta_deg)))


def allocate_probing(p: ReallocParams, s: ReallocState, active: tuple[int, ...],
                     B: BMatrix, u: Vec3, candidates: tuple[int, ...], t_s: float,
                     delta_prev: tuple[float, ...], frames: int = 1
                     ) -> tuple[ReallocState, tuple[int, ...], Allocation | None]:
    """While isolation names an ambiguous set of like columns (``alike``, up to
    ``MAX_PROBED`` surfaces) and nothing is held yet: for ``fdi.probe_s`` the set held
    at its commands of that moment, each with its own square wave of ``fdi.probe_deg``
    (``fdi.probe_hz`` times 1, 2, 4: orthogonal over a period), the others by WLS.
    Like columns are commanded in step by any allocation, and no fit tells them apart
    then (fdi I9, I10); commanded independently, the faulty one's moment follows its
    own command. Once, for the first such set; None when it is over or not started
    (the plain WLS then). Sets of differing columns (the elevons of one side) are not
    probed: on JSBSim that told none more apart and, holding a hard-over elevon with
    its healthy twin for the probe, doubled the worst error (0.31 to 0.68 deg)."""
    amb, amb_deg, amb_t = s.amb, s.amb_deg, s.amb_t
    if not amb:
        if (s.amb_done or not 2 <= len(candidates) <= MAX_PROBED
                or p.probe_deg <= 0.0 or p.probe_s <= 0.0):
            return s, active, None
        amb, amb_deg, amb_t = candidates, tuple([delta_prev[j] for j in candidates]), t_s
    el = t_s - amb_t
    if el >= p.probe_s:
        return _with_probe(s, (), amb_deg, amb_t, True), active, None
    a, f = p.probe_deg, p.probe_hz
    at: list[float] = []
    for n in range(len(amb)):
        dither = a if math.sin(2.0 * math.pi * f * float(1 << n) * el) >= 0.0 else -a
        at.append(amb_deg[n] + dither)
    active, alloc = allocate_pinned(p, active, B, u, u, amb, tuple(at), delta_prev, frames)
    return _with_probe(s, amb, amb_deg, amb_t, s.amb_done), active, alloc


def with_position_fault(s: ReallocState, pos_iso: int, pos_t: float) -> ReallocState:
    """``s`` with the surface the position monitor found off its model, and when."""
    return ReallocState(
        s.held, s.held_deg, s.held_t, s.held_shift, s.refused, s.amb, s.amb_deg, s.amb_t,
        s.amb_done, pos_iso, pos_t, s.pos_model_prev, s.pos_cls)


def _with_probe(s: ReallocState, amb: tuple[int, ...], amb_deg: tuple[float, ...],
                amb_t: float, amb_done: bool) -> ReallocState:
    return ReallocState(
        s.held, s.held_deg, s.held_t, s.held_shift, s.refused, amb, amb_deg, amb_t,
        amb_done, s.pos_iso, s.pos_t, s.pos_model_prev, s.pos_cls)
