"""N5 (x33ftc_ctrl.law.navlearn): the navigation and air-data errors learned. Its gain H is
the moment error the INS's errors put into the observer's model, to first order, and dN
bounds how far that error moves over a frame; the Gauss-Markov errors' frame change is what
the profile's process allows; and on the navigation INS the learned test runs quiet."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.test_wind_bound import _angles, _ned_to_body, _quat, _rotation
from x33ftc_ctrl.law.navlearn import frame_change, nav_change, nav_gain
from x33ftc_ctrl.law.wind import ned_in_body

EYE = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _body_to_ned(q: tuple[float, float, float, float], v: tuple[float, float, float]
                 ) -> tuple[float, float, float]:
    R = _rotation(q)
    return (R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2],
            R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
            R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2])


def _case(M: Any, euler: tuple[float, float, float], aoa: float, beta: float, va: float,
          eps: tuple[float, ...]
          ) -> tuple[tuple[float, ...], Any, tuple[float, ...]]:
    """The moment error the INS's errors ``eps`` put into the model (the plant at the true
    angles and q-bar less the model at the measured ones), H at the measured state, as the
    controller takes it (N3's central secants over a 0.05-deg span), and the size of the
    second order first order leaves out, per axis."""
    q_true = _quat(*euler)
    v_b = (va * math.cos(aoa) * math.cos(beta), va * math.sin(beta),
           va * math.sin(aoa) * math.cos(beta))
    v_n = _body_to_ned(q_true, v_b)
    q_ins = _quat(euler[0] + eps[0], euler[1] + eps[1], euler[2] + eps[2])
    v_ins = _ned_to_body(q_ins, (v_n[0] + eps[3], v_n[1] + eps[4], v_n[2] + eps[5]))
    a_i, b_i, v_i = _angles(v_ins)
    zero = (0.0, 0.0, 0.0)
    qbar, qbar_m = 200.0, 200.0 * (1.0 + eps[6])
    plant = M.at(qbar, 8.0, aoa, beta, zero, va * 3.28084)
    at = lambda x, y: M.at(qbar_m, 8.0, x, y, zero, v_i * 3.28084)  # noqa: E731
    model = at(a_i, b_i)
    x = tuple(p - m for p, m in zip(plant, model, strict=True))
    s = math.radians(0.05)
    ah, al, bh, bl = at(a_i + s, b_i), at(a_i - s, b_i), at(a_i, b_i + s), at(a_i, b_i - s)
    d_a = ((ah[0] - al[0]) / (2 * s), (ah[1] - al[1]) / (2 * s), (ah[2] - al[2]) / (2 * s))
    d_b = ((bh[0] - bl[0]) / (2 * s), (bh[1] - bl[1]) / (2 * s), (bh[2] - bl[2]) / (2 * s))
    h, on = nav_gain(d_a, d_b, model, a_i, b_i, v_ins, ned_in_body(*q_ins))
    assert on
    sq = eps[0] ** 2 + eps[1] ** 2 + eps[2] ** 2
    # the size of what first order leaves out: the attitude errors' products on the slopes
    second = tuple(2.0 * (abs(d_a[i]) + abs(d_b[i])) * sq for i in range(3))
    return x, h, second


_EULER = st.tuples(st.floats(-0.8, 0.8), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi))
_EPS = st.tuples(*[st.floats(-0.02, 0.02)] * 3, *[st.floats(-1.0, 1.0)] * 3,
                 st.floats(-0.03, 0.03))


@settings(max_examples=80, deadline=None)
@given(_EULER, st.floats(0.02, 0.12), st.floats(-0.03, 0.03), st.floats(1500.0, 3000.0),
       _EPS, st.tuples(*[st.floats(-1.0, 1.0)] * 5), st.tuples(*[st.floats(-1.0, 1.0)] * 7))
def test_the_navigation_gain_is_the_model_error_and_bounds_its_change_over_a_frame(
        euler: tuple[float, float, float], aoa: float, beta: float, va: float,
        eps: tuple[float, ...], move: tuple[float, ...], drift: tuple[float, ...]) -> None:
    """Attitude errors up to 1.1 deg a Euler angle (mems's heading bias is 1 deg), velocity
    errors up to 1 m/s an axis and a q-bar error up to 3 %: -H eps is the moment error they
    put into the model to first order (within 5 % of the sum of its terms' sizes and the
    size of the attitude errors' products on the slopes, 2 |D| |d_att|^2, which is what is
    left where the terms cancel); and between
    two frames whose attitude and angles differ by one frame's motion at up to 0.5 rad/s,
    each error moved by up to delta_j, the error moves by no more than dN per axis, to first
    order: within 2 % of that sum and a tenth of the products' size."""
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.law.moments import BasicMomentModel

    M = BasicMomentModel(load_vehicle())
    x0, h0, sec0 = _case(M, euler, aoa, beta, va, eps)
    scale = [sum(abs(h0[i][j] * eps[j]) for j in range(7)) for i in range(3)]
    for i in range(3):  # first order: the errors' products are left out
        lin = -sum(h0[i][j] * eps[j] for j in range(7))
        assert abs(x0[i] - lin) <= 0.05 * scale[i] + sec0[i] + 2.0, (i, x0, lin, scale)
    delta = (2e-5, 2e-5, 2e-5, 1e-3, 1e-3, 1e-3, 1e-4)
    eps1 = tuple(e + d * f for e, d, f in zip(eps, delta, drift, strict=True))
    m = [0.002 * s for s in move]
    x1, h1, sec1 = _case(M, (euler[0] + m[0], euler[1] + m[1], euler[2] + m[2]), aoa + m[3],
                   beta + m[4], va, eps1)
    e_bar = tuple(max(abs(a), abs(b)) for a, b in zip(eps, eps1, strict=True))
    dn = nav_change(h1, h0, e_bar, delta, EYE)
    for i in range(3):
        assert abs(x1[i] - x0[i]) <= dn[i] + 0.02 * scale[i] + 0.1 * (sec0[i] + sec1[i]) \
            + 1e-6, (i, x0, x1, dn, scale)
    assert nav_change(h1, h1, e_bar, (0.0,) * 7, EYE) == (0.0, 0.0, 0.0)


@given(st.floats(1e-6, 1.0), st.floats(1.0, 1e6), st.floats(1e-3, 0.05), st.integers(2, 200),
       st.tuples(*[st.floats(-1e4, 1e4)] * 7), st.tuples(*[st.floats(-1e4, 1e4)] * 7))
def test_over_a_gap_dn_takes_the_errors_moves_over_its_frames(
        sigma: float, tau: float, dt: float, n: int, row: tuple[float, ...],
        prev: tuple[float, ...]) -> None:
    """Over a gap of n frames an error moves by at most n times one frame's delta (delta is
    concave in dt), and dN takes that: its delta part n times, its H part once; one frame
    gives the frame's dN bit for bit."""
    k = 3.0
    assert frame_change(sigma, tau, k, n * dt) <= n * frame_change(sigma, tau, k, dt) * (
        1.0 + 1e-12)
    h, hp = (row, row, row), (prev, prev, prev)
    e_bar, delta = (1e-3,) * 7, tuple(frame_change(sigma, tau, k, dt) for _ in range(7))
    one = nav_change(h, hp, e_bar, delta, EYE)
    assert nav_change(h, hp, e_bar, delta, EYE, 1.0) == one
    moved = sum(abs(a - b) * 1e-3 for a, b in zip(row, prev, strict=True))
    held = sum(abs(b) * d for b, d in zip(prev, delta, strict=True))
    got = nav_change(h, hp, e_bar, delta, EYE, float(n))
    assert got[1] == pytest.approx(moved + n * held, rel=1e-9, abs=1e-12)
    assert one[1] == pytest.approx(moved + held, rel=1e-9, abs=1e-12)


@given(st.floats(1e-6, 1.0), st.floats(1.0, 1e6), st.floats(1e-3, 0.05))
def test_a_gauss_markov_error_moves_no_further_than_its_frame_change(
        sigma: float, tau: float, dt: float) -> None:
    """delta_j = k sigma (2 dt / tau + sqrt(2 dt / tau)) holds the process's own increment:
    mean reversion of an error at k sigma plus a driving draw of k times its sigma, and a
    constant (tau infinite) or no error does not move."""
    k = 3.0
    phi = math.exp(-dt / tau)
    worst = (1.0 - phi) * k * sigma + k * sigma * math.sqrt(1.0 - phi * phi)
    assert worst <= frame_change(sigma, tau, k, dt) * (1.0 + 1e-12)
    assert frame_change(sigma, math.inf, k, dt) == 0.0
    assert frame_change(0.0, tau, k, dt) == 0.0
