"""N4: the wind's share of the navigation solution's angle error (x33ftc_ctrl.law.wind), and
N3's bound with it (x33ftc_ctrl.law.fdo.navigation_bound)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from x33ftc_ctrl.law.fdo import navigation_bound
from x33ftc_ctrl.law.wind import ned_in_body, wind_angles


def _quat(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """Body-to-NED quaternion of the Euler angles (3-2-1)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def _rotation(q: tuple[float, float, float, float]) -> tuple[tuple[float, ...], ...]:
    """The body-to-NED rotation matrix of q."""
    w, x, y, z = q
    return ((w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z))


def _ned_to_body(q: tuple[float, float, float, float], v: tuple[float, float, float]
                 ) -> tuple[float, float, float]:
    """Rotate an NED vector into body axes (the conjugate rotation of q)."""
    R = _rotation(q)
    return tuple(R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2] for i in range(3))  # type: ignore[return-value]


def _angles(v: tuple[float, float, float]) -> tuple[float, float, float]:
    u, s, w = v
    return (math.atan2(w, u), math.atan2(s, math.hypot(u, w)), math.sqrt(u * u + s * s + w * w))


def test_ned_in_body_is_the_rotation_of_north_east_and_down() -> None:
    q = _quat(0.3, -0.2, 1.1)
    ned = ned_in_body(*q)
    for k, axis in enumerate(((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))):
        ref = _ned_to_body(q, axis)
        assert all(math.isclose(a, b, abs_tol=1e-12)
                   for a, b in zip(ned[3 * k:3 * k + 3], ref, strict=True))
    level = ned_in_body(*_quat(0.0, 0.0, 0.7))[6:]
    assert all(math.isclose(a, b, abs_tol=1e-12)
               for a, b in zip(level, (0.0, 0.0, 1.0), strict=True))


@settings(max_examples=300, deadline=None)
@given(st.floats(-1.2, 1.2), st.floats(-0.6, 0.6), st.floats(-math.pi, math.pi),
       st.floats(-0.2, 0.6), st.floats(-0.1, 0.1), st.floats(300.0, 3500.0),
       st.floats(0.0, 100.0), st.floats(0.0, 1.0), st.floats(-math.pi, math.pi))
def test_the_wind_share_bounds_the_angles_a_horizontal_wind_moves(
        phi: float, theta: float, psi: float, aoa: float, beta: float, va: float,
        w_max: float, frac: float, chi: float) -> None:
    """Any horizontal wind of up to W puts the inertial velocity's alpha and beta (what an
    INS gives; the bound is evaluated there, as the controller does) off the air-relative
    ones by no more than (w_a, w_b), over attitudes, angles and speeds well past the
    reentry's (W/V up to a third)."""
    q = _quat(phi, theta, psi)
    air = (va * math.cos(aoa) * math.cos(beta), va * math.sin(beta),
           va * math.sin(aoa) * math.cos(beta))
    wb = _ned_to_body(q, (frac * w_max * math.cos(chi), frac * w_max * math.sin(chi), 0.0))
    inertial = (air[0] + wb[0], air[1] + wb[1], air[2] + wb[2])
    a_i, b_i, v_i = _angles(inertial)
    w_a, w_b = wind_angles(w_max, a_i, b_i, v_i, ned_in_body(*q))
    tol = 1e-12
    assert abs(math.remainder(a_i - aoa, 2 * math.pi)) <= w_a + tol
    assert abs(b_i - beta) <= w_b + tol


def test_wings_level_a_horizontal_wind_turns_beta_and_barely_alpha() -> None:
    """Level, wings level, at alpha = 5 deg and the flight-path angle -2 deg: w_b is W/V
    to first order and w_a is W |sin gamma| / V."""
    aoa, gamma, V, W = math.radians(5.0), math.radians(-2.0), 2500.0, 42.4
    w_a, w_b = wind_angles(W, aoa, 0.0, V, ned_in_body(*_quat(0.0, aoa + gamma, 0.3)))
    assert math.isclose(w_b, W / V, rel_tol=0.03)
    assert math.isclose(w_a, W * abs(math.sin(gamma)) / V, rel_tol=0.03)
    assert w_a < 0.05 * w_b
    assert wind_angles(0.0, aoa, 0.0, V, ned_in_body(1.0, 0.0, 0.0, 0.0)) == (0.0, 0.0)


def test_a_wind_as_fast_as_the_vehicle_bounds_nothing_less_than_a_right_angle() -> None:
    level = ned_in_body(1.0, 0.0, 0.0, 0.0)  # down is the body z axis
    assert wind_angles(50.0, 0.1, 0.0, 40.0, level) == (0.5 * math.pi, 0.5 * math.pi)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.3, 5.0), st.floats(-3.0, 3.0), st.floats(4.0, 10.0), st.floats(0.0, 6.3),
       st.floats(0.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0),
       st.floats(0.0, 0.02), st.floats(0.0, 0.02))
def test_the_navigation_share_with_a_wind_bounds_the_moment_the_angles_move(
        aoa_deg: float, beta_deg: float, mach: float, theta: float, frac: float,
        fa: float, fb: float, w_a: float, w_b: float) -> None:
    """N3's dM with N4 bounds |M(alpha + da, beta + db) - M(alpha, beta)| for every error
    that is the navigation's (a length up to d_ang) plus the wind's (up to w_a in alpha and
    w_b in beta), across the reentry's states; and without a wind it is the form before."""
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.law.moments import BasicMomentModel

    M = BasicMomentModel(load_vehicle())
    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    a, b, w, qbar, vt = math.radians(aoa_deg), math.radians(beta_deg), \
        (0.01, -0.02, 0.005), 200.0, mach * 1000.0
    d = math.radians(0.05)  # about the navigation profile's d_ang
    at = lambda x, y: M.at(qbar, mach, x, y, w, vt)  # noqa: E731
    m0 = at(a, b)
    sa, sb = d + w_a, d + w_b
    bound, share = navigation_bound(m0, at(a + sa, b), at(a - sa, b), at(a, b + sb), at(a, b - sb),
                             (0.0, 0.0, 0.0), 0.0, eye, d, w_a, w_b)
    da = frac * d * math.cos(theta) + fa * w_a
    db = frac * d * math.sin(theta) + fb * w_b
    moved = at(a + da, b + db)
    for i in range(3):
        assert abs(moved[i] - m0[i]) <= bound[i] * (1.0 + 1e-9) + 1e-9, (i, moved, m0, bound)
    calm, none = navigation_bound(m0, at(a + d, b), at(a - d, b), at(a, b + d), at(a, b - d),
                            (0.0, 0.0, 0.0), 0.0, eye, d, 0.0, 0.0)
    assert all(bound[i] >= calm[i] * (1.0 - 1e-9) for i in range(3))
    assert none == (0.0, 0.0, 0.0)
    assert all(0.0 <= share[i] <= bound[i] for i in range(3))
    if w_a == 0.0 and w_b == 0.0:
        assert share == (0.0, 0.0, 0.0)


# the two runs of the shipped dispersed-navigation campaign (variant `documented`, fault runs)
# that alarmed in their first 50 ms under the form before (fdo.wind = "none"): the vehicle
# starts in the documented wind with its INS angles off the air-relative ones by W/V
WINDY_RUNS = (63, 84)


def test_the_wind_bound_holds_where_the_wind_alarmed_on_an_ins() -> None:
    """On the navigation INS in the documented wind the form before alarms in the first
    frames of these two dispersed plants; with N4 neither does, and both stay well inside
    the threshold; flown calm, the form before is quiet too (the wind was the cause)."""
    from bridge.campaign.plan import load_campaign
    from bridge.campaign.runner import fly_run

    runs = [r for r in load_campaign("dispersed-navigation").runs
            if r.base_variant == "documented"]

    def flown(i: int, wind: str, calm: bool = False) -> tuple[float | None, float]:
        r = runs[i]
        ctl = {k: dict(v) for k, v in r.flight.controller.items()}
        ctl.setdefault("fdo", {})["wind"] = wind
        d = r.flight.dispersion
        if calm:
            d = dataclasses.replace(d, wind_north_m_s=0.0, wind_east_m_s=0.0)
        fl = dataclasses.replace(r.flight, duration_s=0.12, controller=ctl, dispersion=d)
        row, _, _ = fly_run(dataclasses.replace(r, flight=fl))
        return row["td_s"], row["peak_ratio_before"]

    for i in WINDY_RUNS:
        td, peak = flown(i, "none")
        assert td is not None and peak > 1.0, ("the campaign's plan changed: run", i, td, peak)
        td, peak = flown(i, "documented")
        assert td is None and peak < 0.7, (i, td, peak)
        td, peak = flown(i, "none", calm=True)
        assert td is None and peak < 0.7, (i, td, peak)


def _wind_case(M: Any, phi: float, theta: float, psi: float, aoa: float, beta: float,
               va: float, wn: tuple[float, float], w_max: float
               ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The moment error a wind wn (north, east) puts into the model at the INS's angles
    (the plant's moment at the air-relative angles less the model's at the inertial ones),
    and N4's gain G at the inertial state, as the controller takes it (N3's central
    secants over its spans)."""
    from x33ftc_ctrl.law.wind import wind_gain

    q = _quat(phi, theta, psi)
    air = (va * math.cos(aoa) * math.cos(beta), va * math.sin(beta),
           va * math.sin(aoa) * math.cos(beta))
    wb = _ned_to_body(q, (wn[0], wn[1], 0.0))
    a_i, b_i, v_i = _angles((air[0] + wb[0], air[1] + wb[1], air[2] + wb[2]))
    zero = (0.0, 0.0, 0.0)
    at = lambda x, y: M.at(200.0, 8.0, x, y, zero, v_i * 3.28084)  # noqa: E731
    x = tuple(p - m for p, m in zip(at(aoa, beta), at(a_i, b_i), strict=True))
    w_a, w_b = wind_angles(w_max, a_i, b_i, v_i, ned_in_body(*q))
    sa, sb = math.radians(0.05) + w_a, math.radians(0.05) + w_b
    ah, al, bh, bl = at(a_i + sa, b_i), at(a_i - sa, b_i), at(a_i, b_i + sb), at(a_i, b_i - sb)
    g = wind_gain(tuple((ah[i] - al[i]) / (2 * sa) for i in range(3)),  # type: ignore[arg-type]
                  tuple((bh[i] - bl[i]) / (2 * sb) for i in range(3)),  # type: ignore[arg-type]
                  a_i, b_i, v_i, ned_in_body(*q))
    return x, g


@settings(max_examples=80, deadline=None)
@given(st.floats(-0.8, 0.8), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi),
       st.floats(0.02, 0.12), st.floats(-0.03, 0.03), st.floats(1500.0, 3000.0),
       st.floats(-30.0, 30.0), st.floats(-30.0, 30.0),
       st.tuples(*[st.floats(-1.0, 1.0)] * 5))
def test_the_wind_gain_is_the_moment_error_and_bounds_its_change_over_a_frame(
        phi: float, theta: float, psi: float, aoa: float, beta: float, va: float,
        wn: float, we: float, step: tuple[float, ...]) -> None:
    """For a wind (north, east) within the documented box, -G w is the moment error the wind
    puts into the model at the INS's angles (within 5 % of the error, or of 1 ft*lbf); and
    between two frames whose attitude and air-relative angles differ by one frame's motion
    at up to 0.5 rad/s (2 mrad), the error moves by no more than W |G_k - G_k-1| per axis,
    to first order: within 1 % of the whole error (the curvature left out)."""
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.law.moments import BasicMomentModel

    M = BasicMomentModel(load_vehicle())
    W = math.hypot(30.0, 30.0)
    x0, g0 = _wind_case(M, phi, theta, psi, aoa, beta, va, (wn, we), W)
    lin = [-(g0[2 * i] * wn + g0[2 * i + 1] * we) for i in range(3)]
    for i in range(3):
        assert abs(x0[i] - lin[i]) <= 0.05 * abs(x0[i]) + 1.0, (i, x0, lin)
    d = [0.002 * s for s in step]
    x1, g1 = _wind_case(M, phi + d[0], theta + d[1], psi + d[2], aoa + d[3], beta + d[4],
                        va, (wn, we), W)
    from x33ftc_ctrl.law.wind import wind_change

    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    dw = wind_change(g1, g0, W, eye)
    for i in range(3):
        assert abs(x1[i] - x0[i]) <= dw[i] + 0.01 * max(abs(x0[i]), abs(x1[i])) + 1e-6, \
            (i, x0, x1, dw)
    assert wind_change(g1, g1, W, eye) == (0.0, 0.0, 0.0)
