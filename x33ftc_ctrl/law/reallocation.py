"""The reconfiguring controller's allocation (beyond the paper): after isolation the failed
surface held with its fault torque known and the others by WLS within their limits, an
ambiguous set of like columns probed, and isolation from the measured surface positions.
A base of :class:`x33ftc_ctrl.law.controller.Controller`, which holds the state these read and
write (declared here); the equations are those of x33ftc_ctrl.law.wls, fdi and actuator (A5).
"""

from __future__ import annotations

import math
from typing import Final

from x33ftc_ctrl.law.actuator import ActuatorParams, ActuatorState
from x33ftc_ctrl.law.allocation import Allocation, BMatrix, pseudo_inverse_apply, torque
from x33ftc_ctrl.law.fdi import CLASS_BIAS, CLASS_HARDOVER, CLASS_LOE, CLASS_STUCK, FdiTerms
from x33ftc_ctrl.law.vec import Vec3, finite
from x33ftc_ctrl.law.wls import wls_allocate

MAX_PROBED: Final = 3
"""The largest ambiguous set the reconfiguring controller probes (square waves at 1, 2 and
4 times ``fdi.probe_hz``; faster ones the rate limits would flatten)."""


class Reallocation:
    _held: int
    """The surface held since its isolation (-1: none), where, since when, off by."""
    _held_deg: float
    _held_t: float
    _held_shift: float
    estimates_refused: int
    _amb: tuple[int, ...]
    """The ambiguous set being probed (empty: none), from where and when."""
    _amb_deg: tuple[float, ...]
    _amb_t: float
    _amb_done: bool
    _pos_iso: int
    """The surface the position monitor found off its model (-1: none), and when."""
    _pos_t: float
    _pos_model_prev: float
    _pos_cls: int
    _pos_prev: tuple[float, ...]
    _act: ActuatorParams
    _act_state: ActuatorState
    _delta_prev: tuple[float, ...]
    _lo: tuple[float, ...]
    _hi: tuple[float, ...]
    _limit_rates: bool
    _max_step: tuple[float, ...]
    _probe_deg: float
    _probe_s: float
    _probe_hz: float
    _wls_active: tuple[int, ...]
    _wls_gamma: float
    _wls_lo: tuple[float, ...]
    _wls_hi: tuple[float, ...]
    _wls_wu: Vec3

    def _position_isolation(self, pos: tuple[float, ...]) -> FdiTerms:
        """Isolation from the measured positions (A5, with ``fdo.position_monitor``): the
        surface the monitor found away from the actuator model's position is the failed one;
        what its moment is off by where it is commanded, B_i shift, is known exactly,
        shift = measured - model. Its class: hard-over at a position limit; a surface that
        holds still while the model moves is stuck (at 0 deg: floating, a loss with k = 0,
        as the moment residual would name it); one that moves with its command, a bias."""
        i = self._pos_iso
        a = self._act
        xi = self._act_state.x[i]
        model = a.hi[i] if xi > a.hi[i] else a.lo[i] if xi < a.lo[i] else xi
        meas = pos[i]
        shift = meas - model
        moved = abs(meas - self._pos_prev[i]) if len(self._pos_prev) == len(pos) else 0.0
        moved_model = abs(model - self._pos_model_prev)
        self._pos_model_prev = model
        cls = self._pos_cls
        if meas >= a.hi[i] - 0.1 or meas <= a.lo[i] + 0.1:
            cls = CLASS_HARDOVER
        elif moved_model > 1e-3:  # the model moved: did the surface follow?
            cls = CLASS_STUCK if moved < 0.1 * moved_model else CLASS_BIAS
        elif cls < 0:
            cls = CLASS_BIAS if moved > 1e-3 else CLASS_STUCK
        self._pos_cls = cls
        k = [1.0] * len(pos)
        off = meas
        if cls == CLASS_STUCK and abs(meas) < 0.1:  # floating: no moment, a loss with k = 0
            cls, off = CLASS_LOE, 0.0
            k[i] = 0.0
        elif cls == CLASS_BIAS:
            off = shift
        return tuple.__new__(FdiTerms, (i, (i,), cls, tuple(k), off, 0.0, shift, 1.0, 1.0,
                                        self._pos_t, False))

    def _wls_bounds(self) -> tuple[list[float], list[float]]:
        """The WLS bounds of this frame: the position limits, and what the rate limits reach
        in one frame from the previous command."""
        prev = self._delta_prev
        lo, hi = list(self._wls_lo), list(self._wls_hi)
        if self._limit_rates:
            st = self._max_step
            for j in range(len(prev)):
                lo[j] = max(lo[j], prev[j] - st[j])
                hi[j] = min(hi[j], prev[j] + st[j])
        return lo, hi

    def _allocate_wls(self, B: BMatrix, u: Vec3) -> Allocation:
        """The WLS optimum within :meth:`_wls_bounds`, nothing pinned."""
        return self._allocate_pinned(B, u, u, (), ())

    def _allocate_reconfigured(self, B: BMatrix, u: Vec3, isolated: int,
                               shift_deg: float, t_s: float) -> Allocation:
        """After isolation: the isolated surface held at its command of that moment (the
        first isolation is kept; for ``fdi.probe_s`` a square wave of ``fdi.probe_deg``
        around it), the torque it is off by there, b_i * shift, taken out of u, and the WLS
        optimum of the others. An estimate that is not finite or beyond the
        surface's travel is refused, and so is every frame that does not name the held
        surface alone: the last accepted estimate is used (zero before the first)."""
        if self._held < 0:
            self._held = isolated
            # a surface probed as one of an ambiguous set is held where the probe began
            self._held_deg = self._delta_prev[isolated]
            for j in range(len(self._amb)):
                if self._amb[j] == isolated:
                    self._held_deg = self._amb_deg[j]
            self._held_t = t_s
            self._amb, self._amb_done = (), True
        i = self._held
        span = self._hi[i] - self._lo[i] if self._limit_rates else 180.0
        if isolated == i and finite(shift_deg) and abs(shift_deg) <= span:
            self._held_shift = shift_deg
        elif isolated == i:
            self.estimates_refused += 1
        # a frame that does not name the held surface alone (ambiguous), or a refused
        # estimate, keeps the last accepted one: zeroing it made the commands chatter
        shift_deg = self._held_shift
        u_eff = (u[0] - B[0][i] * shift_deg, u[1] - B[1][i] * shift_deg,
                 u[2] - B[2][i] * shift_deg)
        # the probe: a square wave on the held surface for probe_s after the isolation, so
        # that a loss (moment proportional to the command), a stuck surface and a bias can
        # be told apart; the other surfaces take up its nominal torque
        el = t_s - self._held_t
        dither = 0.0
        if el < self._probe_s:
            a = self._probe_deg
            dither = a if math.sin(2.0 * math.pi * self._probe_hz * el) >= 0.0 else -a
        return self._allocate_pinned(B, u_eff, u, (i,), (self._held_deg + dither,))

    def _allocate_pinned(self, B: BMatrix, u_alloc: Vec3, u: Vec3, pins: tuple[int, ...],
                         at_deg: tuple[float, ...]) -> Allocation:
        """The WLS optimum of ``u_alloc`` with the surfaces ``pins`` pinned at ``at_deg``
        (within their position limits), the others within :meth:`_wls_bounds`,
        warm-started from the previous frame; saturated when another surface is at a bound
        (the pinned ones are by construction). ``u``: the commanded torque, whose
        unlimited pseudo-inverse is logged."""
        lo, hi = self._wls_bounds()
        for n in range(len(pins)):
            j = pins[n]
            lo[j] = hi[j] = min(self._hi[j], max(self._lo[j], at_deg[n]))
        res = wls_allocate(B, u_alloc, tuple(lo), tuple(hi), self._wls_gamma,
                           w_u=self._wls_wu, start=self._delta_prev, active=self._wls_active)
        self._wls_active = res.active
        saturated = False
        for j in range(len(res.active)):
            if res.active[j] != 0 and j not in pins:
                saturated = True
        return tuple.__new__(Allocation, (res.delta_deg, pseudo_inverse_apply(B, u), saturated,
                          torque(B, res.delta_deg)))

    def _allocate_probing(self, B: BMatrix, u: Vec3, candidates: tuple[int, ...],
                          t_s: float) -> Allocation | None:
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
        if not self._amb:
            if (self._amb_done or not 2 <= len(candidates) <= MAX_PROBED
                    or self._probe_deg <= 0.0 or self._probe_s <= 0.0):
                return None
            self._amb = candidates
            self._amb_deg = tuple([self._delta_prev[j] for j in candidates])
            self._amb_t = t_s
        el = t_s - self._amb_t
        if el >= self._probe_s:
            self._amb, self._amb_done = (), True
            return None
        a, f = self._probe_deg, self._probe_hz
        at: list[float] = []
        for n in range(len(self._amb)):
            dither = a if math.sin(2.0 * math.pi * f * float(1 << n) * el) >= 0.0 else -a
            at.append(self._amb_deg[n] + dither)
        return self._allocate_pinned(B, u, u, self._amb, tuple(at))
