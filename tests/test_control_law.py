"""Hand-derived single steps of the control law (unit gains, simple inputs)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from x33ftc_ctrl.law.allocation import allocate, pseudo_inverse_apply, torque
from x33ftc_ctrl.law.dsc import DscParams, DscState, dsc_step
from x33ftc_ctrl.law.fdo import FdoState, fdo_check, fdo_init, fdo_propagate, threshold_bound
from x33ftc_ctrl.law.ftc import compensation_torque
from x33ftc_ctrl.law.kinematics import Kinematics
from x33ftc_ctrl.law.vec import finite, inv3

J = ((1.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 3.0))
Z = (0.0, 0.0, 0.0)


def _params(literal: bool = False, sign: bool = False) -> DscParams:
    return DscParams(Kinematics.R2, literal, sign, k1=1.0, k2=1.0, eps2=1.0, c1=1.0, rho1=1.0,
                     integral=False, ki_k1=0.0, lp=0.0, band=0.0, span=0.0, settle=0.0,
                     cap=0.0)


def test_dsc_step_by_hand_boundary_layer() -> None:
    # x1 = 0 so R2(x1) = diag(1, 1, -1); gamma_d = (0.1, 0.2, 0.3); alpha2 = 0
    st = DscState(Z, (1.0, 1.0, 1.0), Z, Z, Z)
    x2 = (0.3, 0.0, -0.4)
    nxt, d = dsc_step(st, (0.0, 0.0, 0.0), x2, (0.1, 0.2, 0.3), (0.0, 0.0, 0.0), J,
                      (0.0, 0.0, 0.0), _params(), 0.1)
    assert d.z1 == pytest.approx((-0.1, -0.2, -0.3))
    # convergent: x2d = R2^-1 (-k1 z1) = diag(1, 1, -1) (0.1, 0.2, 0.3)
    assert d.x2d == pytest.approx((0.1, 0.2, -0.3))
    assert d.alpha2_dot == pytest.approx((0.1, 0.2, -0.3))  # (x2d - alpha2) / eps2
    assert d.z2 == pytest.approx((0.3, 0.0, -0.4))
    # ||z2|| = 0.5: s = z2 / 1.5 = (0.2, 0, -0.26667); x2 x J x2 = (0, 0.24, 0);
    # J alpha2_dot = (0.1, 0.4, -0.9); u_N = -z2 + gyro - s * eta_hat + J alpha2_dot
    assert d.u_N == pytest.approx((-0.4, 0.64, 0.4 + 0.4 / 1.5 - 0.9))
    assert nxt.alpha2 == pytest.approx(tuple(x * (1 - math.exp(-0.1)) for x in d.x2d))
    assert nxt.eta_hat == pytest.approx((1.03, 1.0, 0.96))  # eta_hat + c1 z2 dt


def test_dsc_step_by_hand_sign_and_literal() -> None:
    st = DscState(Z, (1.0, 1.0, 1.0), Z, Z, Z)
    _, d = dsc_step(st, (0.0, 0.0, 0.0), (0.3, 0.0, -0.4), (0.1, 0.2, 0.3), (0.0, 0.0, 0.0),
                    J, (0.0, 0.0, 0.0), _params(literal=True, sign=True), 0.1)
    assert d.x2d == pytest.approx((0.1, 0.2, 0.3))  # Eq. 16: -k1 z1 + R^-1 * 0
    # sign(z2) = (1, 0, -1); J alpha2_dot = (0.1, 0.4, 0.9)
    assert d.u_N == pytest.approx((-0.3 - 1.0 + 0.1, 0.24 + 0.4, 0.4 + 1.0 + 0.9))


def test_dsc_subtracts_the_nominal_aero_moment() -> None:
    st = DscState(Z, Z, Z, Z, Z)
    args = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), J)
    _, d0 = dsc_step(st, *args, (0.0, 0.0, 0.0), _params(), 0.1)
    _, d1 = dsc_step(st, *args, (5.0, -6.0, 7.0), _params(), 0.1)
    assert np.subtract(d1.u_N, d0.u_N) == pytest.approx((-5.0, 6.0, -7.0))


def _integral(ki: float = 0.5, band: float = 0.1, span: float = 1.0,
              cap: float = 10.0) -> DscParams:
    return _params()._replace(integral=True, ki_k1=ki, lp=0.25, band=band, span=span,
                              settle=0.5, cap=cap)


def test_dsc_integral_by_hand() -> None:
    """I1: x2d takes -ki zeta beside -k1 z1 (k1 = 1 here); zeta integrates z1 once z1 has
    been steady (within the band of its low-pass z1_bar, |z1| < span) for T_s = 0.5 s;
    z1_bar moves by lp; |zeta| <= cap."""
    x1, x2, gd, z = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.1, 0.2, 0.3), (0.0, 0.0, 0.0)
    zb = (-0.1, -0.25, -0.3)  # z1 = (-0.1, -0.2, -0.3): axis 1 is 0.05 off z1_bar
    st = DscState(z, z, (0.4, -0.2, 1.0), zb, (1.0, 1.0, 1.0))
    nxt, d = dsc_step(st, x1, x2, gd, z, J, z, _integral(), 0.1)
    assert nxt.calm == pytest.approx((1.1, 1.1, 1.1))
    # convergent, R2(0) = diag(1, 1, -1): x2d = R2^-1 (-(z1 + ki zeta))
    assert d.x2d == pytest.approx((0.1 - 0.2, 0.2 + 0.1, -(0.3 - 0.5)))
    assert nxt.zeta == pytest.approx((0.4 - 0.01, -0.2 - 0.02, 1.0 - 0.03))
    assert nxt.z1_bar == pytest.approx((-0.1, -0.25 + 0.25 * 0.05, -0.3))
    # axis 1 0.05 off its low-pass: outside a band of 0.04, held there
    held, _ = dsc_step(st, x1, x2, gd, z, J, z, _integral(band=0.04), 0.1)
    assert held.zeta == pytest.approx((0.4 - 0.01, -0.2, 1.0 - 0.03))
    assert held.calm == pytest.approx((1.1, 0.0, 1.1))
    # steady for less than T_s: held on every axis
    early, _ = dsc_step(st._replace(calm=(0.3, 0.3, 0.3)), x1, x2, gd, z, J, z, _integral(),
                        0.1)
    assert early.zeta == st.zeta and early.calm == pytest.approx((0.4, 0.4, 0.4))
    # |z1| = 0.3 on axis 2 is outside a span of 0.25
    held, _ = dsc_step(st, x1, x2, gd, z, J, z, _integral(span=0.25), 0.1)
    assert held.zeta == pytest.approx((0.4 - 0.01, -0.2 - 0.02, 1.0))
    # the cap: an integrating axis is held at |zeta| <= 0.375
    capped, _ = dsc_step(st, x1, x2, gd, z, J, z, _integral(cap=0.375), 0.1)
    assert capped.zeta == pytest.approx((0.375, -0.2 - 0.02, 0.375))
    # literal Eq. 16: the integral beside -k1 z1, outside R^-1
    _, lit = dsc_step(st, x1, x2, gd, z, J, z, _integral()._replace(
        literal_virtual_control=True), 0.1)
    assert lit.x2d == pytest.approx((0.1 - 0.2, 0.2 + 0.1, 0.3 - 0.5))
    # off: the paper's law, whatever zeta holds
    _, off = dsc_step(st, x1, x2, gd, z, J, z, _params(), 0.1)
    assert off.x2d == pytest.approx((0.1, 0.2, -0.3))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.tuples(st.floats(-0.03, 0.03), st.floats(-0.03, 0.03),
                                    st.floats(-0.03, 0.03)), st.integers(1, 12)),
                min_size=1, max_size=12),
       st.floats(1e-3, 0.02))
def test_dsc_integral_stays_capped_and_moves_only_when_steady(
        cmds: list[tuple[tuple[float, float, float], int]], band: float) -> None:
    """For any sequence of commanded attitudes, each held for some frames: |zeta| never
    passes its cap; zeta moves on an axis only on a frame whose calm has reached T_s, and
    then by z1 dt clamped to the cap (x1 = 0, so z1 = -gamma_d)."""
    p = _integral(band=band, span=0.02, cap=0.004)
    s = DscState(Z, Z, Z, Z, Z)
    for gd, k in cmds:
        for _ in range(k):
            nxt, _ = dsc_step(s, Z, Z, gd, Z, J, Z, p, 0.1)
            for i in range(3):
                assert abs(nxt.zeta[i]) <= p.cap
                if nxt.calm[i] < p.settle:
                    assert nxt.zeta[i] == s.zeta[i]
                else:
                    want = min(max(s.zeta[i] - gd[i] * 0.1, -p.cap), p.cap)
                    assert nxt.zeta[i] == pytest.approx(want, abs=1e-15)
            s = nxt


def test_the_integral_parameters_follow_the_configuration() -> None:
    """controller_params turns the [controller] keys into I1's: ki / k1, the low-pass step,
    the band and span in radians, the cap limit / ki; off on ideal and with ki = 0."""
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.data.config import Config
    from x33ftc_ctrl.law.params import controller_models, controller_params

    v = load_vehicle()
    models = controller_models(v)
    ctl = {"k1": 2.0, "integral_ki": 0.5, "integral_band_deg": 0.1,
           "integral_settle_s": 2.0, "integral_span_deg": 3.0, "integral_limit_deg_s": 1.0}
    d = controller_params(Config().with_overrides(controller=ctl, fdo={"sensors": "tactical"}),
                          v, models).dsc
    assert d.integral
    assert d.ki_k1 == pytest.approx(0.25)
    assert d.lp == pytest.approx(1.0 - math.exp(-0.004 / 2.0))
    assert d.settle == 2.0
    assert d.band == pytest.approx(math.radians(0.1))
    assert d.span == pytest.approx(math.radians(3.0))
    assert d.cap == pytest.approx(math.radians(1.0) / 0.5)
    assert not controller_params(Config().with_overrides(controller=ctl), v, models).dsc.integral
    off = {**ctl, "integral_ki": 0.0}
    assert not controller_params(Config().with_overrides(
        controller=off, fdo={"sensors": "tactical"}), v, models).dsc.integral


def test_fdo_one_step_by_hand() -> None:
    lam = (2.0, 2.0, 2.0)
    s = fdo_init((0.0, 0.0, 0.0), 0.0)
    s = fdo_propagate(s, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), lam, (0.5, 0.5, 0.5), 0.1)
    # omega_hat += dt (-lam (omega_hat - omega) + f); filt += dt (-lam filt + bound)
    assert s.omega_hat == pytest.approx((0.1, 0.0, 0.0))
    assert s.filt == pytest.approx((0.05, 0.05, 0.05))
    s2, t = fdo_check(s, (0.2, 0.0, 0.0), 0.1, lam, arm_time_s=0.05)
    assert t.residual == pytest.approx((0.1, 0.0, 0.0))
    assert t.threshold == pytest.approx((0.05, 0.05, 0.05))
    assert t.exceeded and t.alarm and s2.td_s == 0.1
    s3 = fdo_propagate(s2, (0.2, 0.0, 0.0), (0.0, 0.0, 0.0), lam, (0.5, 0.5, 0.5), 0.1)
    assert s3.omega_hat == pytest.approx((0.1 + 0.1 * (-2.0 * (0.1 - 0.2)), 0.0, 0.0))
    assert s3.filt == pytest.approx((0.05 + 0.1 * (-0.1 + 0.5),) * 3)


def test_fdo_does_not_alarm_before_T0_and_latches_after() -> None:
    lam = (2.0, 2.0, 2.0)
    s = FdoState((0.0, 0.0, 0.0), (0.01, 0.01, 0.01), (0.0, 0.0, 0.0), 0.0, None)
    s, t = fdo_check(s, (1.0, 0.0, 0.0), 0.5, lam, arm_time_s=1.0)
    assert not t.exceeded and not t.alarm and s.td_s is None
    s, t = fdo_check(s, (1.0, 0.0, 0.0), 1.5, lam, arm_time_s=1.0)
    assert t.alarm and s.td_s == 1.5
    s, t = fdo_check(s, (0.0, 0.0, 0.0), 2.0, lam, arm_time_s=1.0)
    assert not t.exceeded and t.alarm and s.td_s == 1.5


def test_threshold_first_term_decays_the_initial_residual() -> None:
    s = FdoState((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.4, 0.0, 0.0), 1.0, None)
    _, t = fdo_check(s, (0.0, 0.0, 0.0), 1.5, (2.0, 2.0, 2.0), 0.0)
    assert t.threshold[0] == pytest.approx(0.4 * math.exp(-1.0))


def test_threshold_abs_bound_versus_the_papers_expression() -> None:
    Jinv = ((1.0, -0.5, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    eta_bar = (2.0, 2.0, 2.0)
    assert threshold_bound(Jinv, eta_bar, use_abs=True) == pytest.approx((3.0, 2.0, 2.0))
    assert threshold_bound(Jinv, eta_bar, use_abs=False) == pytest.approx((1.0, 2.0, 2.0))


def test_compensation_by_hand() -> None:
    z2, u_N = (0.3, 0.0, -0.4), (3.0, 0.0, 4.0)  # ||u_N|| = 5, ||z2|| = 0.5
    # lam = 1, sigma_bar = 0.5: magnitude 5 (1 + 2) = 15
    assert compensation_torque(z2, u_N, 1.0, 0.5, 1.0, False) == pytest.approx((-3.0, 0.0, 4.0))
    assert compensation_torque(z2, u_N, 1.0, 0.5, 1.0, True) == pytest.approx((-15.0, 0.0, 15.0))


def test_allocation_is_the_minimum_norm_pseudo_inverse() -> None:
    rng = np.random.default_rng(1)
    B = rng.normal(size=(3, 8)) * 1000.0
    Bt = (tuple(B[0]), tuple(B[1]), tuple(B[2]))
    u = (1200.0, -3400.0, 560.0)
    d = pseudo_inverse_apply(Bt, u)
    np.testing.assert_allclose(d, np.linalg.pinv(B) @ np.array(u), rtol=1e-10)
    np.testing.assert_allclose(torque(Bt, d), u, rtol=1e-10)


def test_limits_and_rate_window_report_saturation() -> None:
    B = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    lim = ((-5.0, -5.0, -5.0), (5.0, 5.0, 5.0))
    a = allocate(B, (10.0, -10.0, 0.0), *lim)
    assert a.delta_deg == (5.0, -5.0, 0.0) and a.saturated
    assert a.delta_unlimited_deg == pytest.approx((10.0, -10.0, 0.0))
    assert a.torque == pytest.approx((5.0, -5.0, 0.0))
    assert allocate(B, (1.0, 1.0, 2.0), *lim).saturated is False
    # rate window: from prev = (4.5, 0, -4) with steps of 1: [3.5, 5] x [-1, 1] x [-5, -3]
    r = allocate(B, (0.0, 3.0, -4.5), *lim, prev=(4.5, 0.0, -4.0), max_step=(1.0, 1.0, 1.0))
    assert r.delta_deg == (3.5, 1.0, -4.5) and r.saturated
    assert r.torque == pytest.approx((3.5, 1.0, -4.5))


def test_inv3() -> None:
    M = ((4.0, 1.0, -2.0), (1.0, 3.0, 0.5), (-2.0, 0.5, 5.0))
    np.testing.assert_allclose(np.array(inv3(M)) @ np.array(M), np.eye(3), atol=1e-12)
    with pytest.raises(ValueError, match="singular"):
        inv3(((1.0, 2.0, 3.0), (2.0, 4.0, 6.0), (0.0, 0.0, 1.0)))


@pytest.mark.parametrize("x", [0.0, -0.0, 1.0, -2.5, 5e-324, 1.7976931348623157e308,
                               -1.7976931348623157e308, math.inf, -math.inf, math.nan])
def test_finite_is_math_isfinite(x: float) -> None:
    """The hot path's finiteness check (arithmetic, so that it compiles to C) answers as
    math.isfinite does, the extremes included."""
    assert finite(x) is math.isfinite(x)
