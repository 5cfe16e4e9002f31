"""The observer learns the model error (x33ftc_ctrl.law.learning, L1-L5): its threshold
bounds what a model error that moves by at most dx a frame leaves in the learned residual,
U1's terms give U1 and their changes, a bad ``fdo.learn_s`` is refused, and on a plant
dispersed at the documented 1x the paper's fault, which the documented bound alone hides,
is detected while the healthy flight stays quiet."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridge.experiments.loop import History, build_case, fly
from bridge.flight.dispersion import draw
from bridge.flight.record import Flight
from bridge.plants.faults import Fault
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.law.learning import (
    LearnState,
    learn_check,
    learn_frame,
    learn_propagate,
    model_change,
    white_low_pass,
    white_share,
)
from x33ftc_ctrl.law.navlearn import no_gain
from x33ftc_ctrl.law.wind import no_wind

LAM, DT = 5.0, 0.004


def _learned(x: list[float], y: list[float], dx: list[float], z: list[float], u0: float,
             a: float, white: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """One axis of Eq. 7's residual H[x] + y (Euler, as the observer), and L5's residual
    and threshold for it, with Z given per frame (as N1's noise term) and no other input."""
    res, thr = [], []
    w = 0.0  # H[x]
    ls: LearnState | None = None
    zero = (0.0, 0.0, 0.0)
    for k in range(len(x)):
        if ls is not None:
            ls = learn_propagate(ls, zero, (LAM, LAM, LAM), DT)
            w += DT * (-LAM * w + x[k - 1])
            ls, r, t, _ = learn_check(ls, (w + y[k], 0.0, 0.0), zero, (z[k], 0.0, 0.0),
                                      (white, 0.0, 0.0), a, True)
            res.append(r[0])
            thr.append(t[0])
        ls = learn_frame(ls, a, (u0, 0.0, 0.0), zero, (dx[k], 0.0, 0.0), (), 0.0, (),
                        ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), no_wind(), no_gain(),
                        False)
    return np.array(res), np.array(thr)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 0.5), st.floats(0.0, 2.0),
       st.floats(0.0, 1.0), st.booleans())
def test_the_learned_threshold_bounds_any_error_within_its_moves(
        seed: int, a: float, z_size: float, x0_share: float, monotone: bool) -> None:
    """Any model error with |x_0| <= u_0 and |x_k - x_k-1| <= dx_k, and any rest |y_k| <= Z_k,
    leave |omega_tilde - bias| <= L5's threshold on every frame (L1-L5's proof, run)."""
    rng = np.random.default_rng(seed)
    n, u0 = 400, 3.0
    dx = list(rng.random(n) * rng.choice([0.0, 0.05, 0.5], n))
    x = [x0_share * u0 * rng.choice([-1.0, 1.0])]
    for k in range(1, n):  # moves at its bound or below, of either sign
        x.append(x[-1] + dx[k] * (1.0 if monotone else rng.choice([-1.0, 1.0,
                                                                    rng.uniform(-1, 1)])))
    z = list(z_size * (0.5 + rng.random(n)))
    y = [zk * rng.choice([-1.0, 1.0]) for zk in z]
    r, thr = _learned(x, y, dx, z, u0, a)
    assert np.all(np.abs(r) <= thr * (1 + 1e-12) + 1e-15)


def test_the_learned_threshold_is_reached_and_needs_each_term() -> None:
    """The bound is not loose where it counts: a rest that flips sign at its bound reaches
    2 Z (so L4's low-pass is needed), and an error that keeps moving at dx reaches what
    L3's filter of b gives (so L2 is needed)."""
    n, a = 2000, 0.02
    z = [1.0] * n
    y = [1.0] * 1000 + [-1.0] * 1000
    r, thr = _learned([0.0] * n, y, [0.0] * n, z, 0.0, a)
    peak = np.max(np.abs(r) / thr)
    assert 0.99 < peak <= 1.0 and np.max(np.abs(r)) > 1.9  # beyond Z alone
    dx = [0.01] * n
    x = list(np.cumsum(dx))
    r, thr = _learned(x, [0.0] * n, dx, [0.0] * n, dx[0], a)
    peak = np.max(np.abs(r) / np.maximum(thr, 1e-30))
    assert 0.95 < peak <= 1.0 + 1e-12


def _observed_noise(n: np.ndarray, lam: float = LAM, dt: float = DT) -> list[float]:
    """The residual's part from a gyro noise n alone: Eq. 6's Euler step, s/(s + lam) n."""
    out, w_hat = [], 0.0
    for nk in n:
        out.append(float(nk - w_hat))
        w_hat += dt * lam * (nk - w_hat)
    return out


@pytest.mark.parametrize(("lam", "dt", "t_l"), [(5.0, 0.004, 2.0), (2.0, 0.004, 1.0),
                                                (10.0, 0.002, 4.0), (5.0, 0.01, 0.5),
                                                (0.5, 0.004, 2.0), (0.5, 0.004, 2.01)])
def test_the_noise_low_pass_sigma_is_its_impulse_response(lam: float, dt: float,
                                                          t_l: float) -> None:
    """L4's c is the root sum of squares of the impulse response from a gyro's noise to L1's
    low-pass of the residual, stepped as the observer and L1 step (the last two: at and
    beside a double pole, lam = 1 / T_L)."""
    a = dt / t_l
    n = np.zeros(int(40 / a))
    n[0] = 1.0
    y, b, h = _observed_noise(n, lam, dt), 0.0, []
    for yk in y:
        h.append(b)
        b += a * (yk - b)
    assert white_low_pass(lam, dt, a) == pytest.approx(math.sqrt(sum(v * v for v in h)),
                                                       rel=1e-6)


def test_the_learned_threshold_holds_the_gyro_noise_at_its_own_size() -> None:
    """A gyro's white noise, through the observer, stays inside L5's threshold with L4's w
    (lz keeping only the k-sigma of the noise's low-pass), over 60,000 frames at k = 3;
    the low-pass's measured sigma is c sigma; and the threshold it leaves is 2 k sigma
    and a hundredth, where lz taking all of N1 made it about 4 k sigma."""
    rng = np.random.default_rng(11)
    sigma, k, a, n = 1.0e-4, 3.0, DT / 2.0, 60_000
    y = _observed_noise(rng.normal(0.0, sigma, n))
    z = [2.0 * k * sigma] * n
    w = white_share((sigma, sigma, sigma), k, (LAM, LAM, LAM), DT, a)
    c = white_low_pass(LAM, DT, a)
    assert w[0] == pytest.approx(k * sigma * (2.0 - c)) and 0.009 < c < 0.010
    r, thr = _learned([0.0] * n, y, [0.0] * n, z, 0.0, a, w[0])
    assert np.all(np.abs(r) <= thr)
    low = np.array(y[1:]) - r  # L1's bias: the residual (y, from the second frame) less r
    assert np.std(low[5_000:]) == pytest.approx(c * sigma, rel=0.15)
    assert thr[-1] == pytest.approx(2.0 * k * sigma + k * c * sigma, rel=0.01)
    _, old = _learned([0.0] * n, y, [0.0] * n, z, 0.0, a)
    assert old[-1] == pytest.approx(4.0 * k * sigma, rel=0.01)


def test_a_model_change_is_its_formula() -> None:
    """L2's dx = |J^-1| (dU1 + dU2 + dU3 + dU6) + |J^-1| dJ |f - f_prev|, against numpy."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        ds, inc, f, fp = rng.random(3), rng.random(3), rng.normal(size=3), rng.normal(size=3)
        B, Bp = rng.normal(size=(3, 8)), rng.normal(size=(3, 8))
        d, dp, eps = rng.normal(size=8), rng.normal(size=8), rng.random(8)
        aj, jdj = np.abs(rng.normal(size=(3, 3))), np.abs(rng.normal(size=(3, 3)))
        dq, dcg = float(rng.random() * 10), rng.random(3)
        got = model_change(tuple(ds), dq, tuple(inc), tuple(tuple(r) for r in B), tuple(d),
                           tuple(tuple(r) for r in Bp), tuple(dp), tuple(eps),
                           tuple(map(tuple, aj)), tuple(map(tuple, jdj)), tuple(f), tuple(fp),
                           tuple(dcg))
        u = ds + dq * inc + np.abs(B * d - Bp * dp) @ eps + dcg
        assert np.allclose(got, aj @ u + jdj @ np.abs(f - fp), rtol=1e-12)


_STATE = st.tuples(st.floats(50.0, 800.0), st.floats(3.0, 12.0), st.floats(-0.1, 0.5),
                   st.floats(-0.1, 0.1), st.tuples(*[st.floats(-0.3, 0.3)] * 3),
                   st.floats(3000.0, 12000.0))


@settings(max_examples=50, deadline=None)
@given(_STATE, st.lists(st.floats(-30.0, 30.0), min_size=8, max_size=8),
       st.lists(st.floats(-30.0, 30.0), min_size=8, max_size=8))
def test_one_evaluation_gives_each_part_bit_for_bit(s: tuple, d1: list, d2: list) -> None:
    """What a frame takes from one evaluation is the general loop's number, bit for bit:
    the moment with U1 (``moment_and_spread``) or with U1 and its terms too (``evaluate``,
    the learned frame's: U1 is then the terms' sizes).
    The force at two deflections from one clean evaluation and one set of lift slopes (the
    path's, without the drag, and U6's) is the vehicle's tables' (each surface's lift
    looked up on its own), and the side force and lift are the same with the drag or
    without."""
    from x33ftc_ctrl.data.uncertainty import spreads
    from x33ftc_ctrl.law.forces import ForceModel
    from x33ftc_ctrl.law.moments import BasicMomentModel

    v = load_vehicle()
    m = BasicMomentModel(v, weights=spreads(v.root))
    nominal = BasicMomentModel(v)
    # against the general loop (any number of variables per term, read from one tuple)
    general, u1 = nominal._general(*s), m._general(*s, True)
    assert nominal.at(*s) == general and m._general(*s) == general
    assert m.moment_and_spread(*s) == (general, u1)
    terms = tuple(w * v for v, w in zip(m._general_values(*s), m._weights, strict=True))
    assert m.evaluate(*s, True) == (general, u1, terms) and m.evaluate(*s, False) == (
        general, u1, ())
    assert m.spread_of(terms) == u1
    fm = ForceModel(v)
    qbar, mach, aoa, beta, _, vt = s
    slopes = fm.slopes(qbar, mach, aoa)
    clean = BasicMomentModel(v, forces=True).at(qbar, mach, aoa, beta, (0.0, 0.0, 0.0), vt)
    qs, aoa_deg = qbar * v.wing_area_ft2, math.degrees(aoa)
    for d in (tuple(d1), tuple(d2)):
        lift = clean[2] + sum(qs * tb.at(mach, aoa_deg) * d[k]
                              for k, tb in enumerate(v.lift_tables) if tb is not None)
        got = fm.lift(fm.clean(qbar, mach, aoa, beta, vt, True)[2], slopes, d)
        assert got == pytest.approx(lift, rel=1e-12, abs=1e-6)
    with_drag, without = fm.clean(qbar, mach, aoa, beta, vt, True), fm.clean(
        qbar, mach, aoa, beta, vt, False)
    assert with_drag[1:] == without[1:] and without[0] == 0.0


@settings(max_examples=50, deadline=None)
@given(_STATE, _STATE)
def test_u1s_terms_give_u1_and_bound_its_change(s1: tuple, s2: tuple) -> None:
    """spread_of the weighted terms is U1 (BasicMomentModel.evaluate) bit for bit, and
    spread_change bounds how far the moment error of any weights within them moves."""
    from x33ftc_ctrl.data.uncertainty import spreads
    from x33ftc_ctrl.law.moments import BasicMomentModel

    v = load_vehicle()
    m = BasicMomentModel(v, weights=spreads(v.root))
    (_, u1, t1), (_, u2, t2) = m.evaluate(*s1, True), m.evaluate(*s2, True)
    assert m.spread_of(t1) == u1 and m.spread_of(t2) == u2
    ch = m.spread_change(t1, t2)
    assert m.spread_change(t1, t1) == (0.0, 0.0, 0.0)
    # any relative errors within the weights: sum_k c_k (t1_k - t2_k) per axis
    assert len(t1) == len(m._fast)
    rng = np.random.default_rng(0)
    axes = np.array([t.axis for t in m._fast])
    for _ in range(20):
        c = rng.uniform(-1.0, 1.0, len(t1))
        moved = np.bincount(axes, c * (np.array(t1) - np.array(t2)), minlength=3)
        assert np.all(np.abs(moved) <= np.array(ch) * (1 + 1e-12) + 1e-9)


@pytest.mark.parametrize(("fdo", "message"), [
    ({"learn_s": 2.0}, "fdo.learn_s"),
    ({"learn_s": 2.0, "uncertainty": "none"}, "documented"),
    ({"learn_s": 0.001, "uncertainty": "documented"}, "control period"),
    ({"learn_s": -1.0, "uncertainty": "documented"}, "fdo.learn_s"),
    ({"learn_s": math.nan, "uncertainty": "documented"}, "fdo.learn_s"),
])
def test_a_bad_learning_time_is_refused_naming_it(fdo: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        Config().with_overrides(fdo=fdo)


def _fly(learn_s: float, faults: tuple[Fault, ...], seed: int = 2) -> tuple[float | None, float]:
    """Td and the learned test's peak ratio before 10 s, on a plant dispersed at 1x."""
    v = load_vehicle()
    cfg = Config().with_overrides(ftc={"enabled": False},
                                  fdo={"uncertainty": "documented", "learn_s": learn_s})
    flight = Flight(duration_s=12.0, dispersion=draw(1.0, seed), faults=faults)
    _, ctrl, plant, inj = build_case(cfg, flight, v)
    h = History("rft")
    fly(ctrl, plant, inj, 3000, 4, [h])
    peak = max((abs(r) / t for lg in h.logs if lg.t_s < 10.0
                for r, t in zip(lg.learned_residual, lg.learned_threshold, strict=True)
                if t > 0), default=0.0)
    return ctrl.detection_time_s, peak


def test_learning_finds_the_papers_fault_the_documented_bound_hides() -> None:
    """The right body flap losing half its effectiveness at 10 s, on a plant dispersed at
    the documented 1x: the documented bound alone does not see it; with the error learned
    over 2 s it is detected within 0.5 s; the same plant healthy raises nothing."""
    paper = (Fault("rft", "loe", 10.0, magnitude=0.5),)
    assert _fly(0.0, paper)[0] is None
    td, _ = _fly(2.0, paper)
    assert td is not None and 10.0 < td < 10.5, td
    td, peak = _fly(2.0, ())
    assert td is None and 0.0 < peak < 1.0, peak


def test_the_dispersed_scenario_flies_over_mavlink_and_detects(tmp_path: Path) -> None:
    """``x33-sitl run --scenario dispersed-fault`` (two processes, lockstep): the plant is
    dispersed at 1x and says so, and the learned test detects the paper's fault."""
    from bridge.sitl.orchestrator import run

    rc, summary = run("dispersed-fault", "lockstep", tmp_path / "s", figures=False,
                      quiet=True, timeout_s=600, extra_bridge=["--duration", "12"])
    assert rc == 0
    assert 10.0 < summary["detection_time_s"] < 10.5
    assert summary["false_alarms_before_fault"] == 0
    assert summary["loop"]["plant"].startswith("a dispersed plant (scale 1, seed 1")


def test_learning_over_a_lossy_link_stays_quiet() -> None:
    """States lost on the link (30 %, so that gaps of several frames are common) on a plant
    dispersed at 1x: the observer and L3 step each frame of a gap (R1), no alarm follows,
    and the learned threshold stays positive throughout."""
    from bridge.flight.link import LinkSpec

    v = load_vehicle()
    cfg = Config().with_overrides(ftc={"enabled": False},
                                  fdo={"uncertainty": "documented", "learn_s": 2.0})
    link = LinkSpec(loss_down=0.3, jitter_frames=1, seed=3)
    flight = Flight(duration_s=12.0, dispersion=draw(1.0, 2), link=link)
    _, ctrl, plant, inj = build_case(cfg, flight, v)
    h = History("rft")
    fly(ctrl, plant, inj, 3000, 4, [h], link=link)
    gaps = np.diff([lg.t_s for lg in h.logs])
    assert gaps.max() > 4 * 0.004  # the gap path was flown
    assert ctrl.detection_time_s is None
    assert all(min(lg.learned_threshold) > 0.0 for lg in h.logs if lg.t_s > 0.05)
