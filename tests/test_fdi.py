"""Fault isolation and estimation (x33ftc_ctrl.law.fdi) on synthetic torque residuals, and on
JSBSim through the controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

from x33ftc_ctrl.law.fdi import (
    CLASS_BIAS,
    CLASS_HARDOVER,
    CLASS_LOE,
    CLASS_STUCK,
    ISOLATED_AMBIGUOUS,
    ISOLATED_NONE,
    FdiParams,
    classify,
    command_correlation,
    fdi_baseline,
    fdi_idle,
    fdi_init,
    fdi_step,
)

P = FdiParams(1.0, 1.0, 0.2, 0.5, 2.0, 0.5, 1e-3, 0.99, 0.1, 0.5, 0.2, 0.0, 1.0)
W = (1e-5, 1e-5, 1e-5)
DT = 0.004
# four surfaces: 0 and 1 a left/right pair (roll opposite), 2 almost parallel to 0, 3 yaw
B = ((-800.0, 800.0, -790.0, 30.0), (3000.0, 3000.0, 2990.0, 0.0), (200.0, -200.0, 205.0, 900.0))
LO, HI = (-30.0,) * 4, (30.0,) * 4


def _varied(t: float, j: int) -> float:
    """Commands that vary, each its own way (as a controller's do)."""
    return 5.0 * math.sin(2.0 * t + j) + 2.0


def _in_step(t: float, j: int) -> float:
    """Surface 2 commanded as surface 0, as one allocation does with like columns."""
    return _varied(t, 0 if j == 2 else j)


def _probed(t: float, j: int) -> float:
    """In step for a second, then 0 and 2 held there, each with its own square wave (the
    reconfiguring controller's probe of an ambiguous set)."""
    if t < 1.0 or j not in (0, 2):
        return _in_step(t, j)
    f = 2.0 if j == 0 else 4.0
    return _in_step(1.0, j) + (1.0 if math.sin(2.0 * math.pi * f * (t - 1.0)) >= 0.0 else -1.0)


def _fly(surface: int, kind: str, value: float, seconds: float = 2.0, noise: float = 0.0,
         cmd=_varied, b=None):
    """The torque residual a fault of ``surface`` gives, from detection on, under the
    commands ``cmd(t, j)``."""
    B_ = b or B
    rng = np.random.default_rng(3)
    st = fdi_init(4)
    tau0 = (0.0, 0.0, 0.0)
    out = None
    for k in range(int(seconds / DT)):
        t = k * DT
        delta = tuple(cmd(t, j) for j in range(4))
        actual = list(delta)
        if kind == "loe":
            actual[surface] *= value
        elif kind == "stuck":
            actual[surface] = value
        elif kind == "bias":
            actual[surface] += value
        err = [actual[j] - delta[j] for j in range(4)]
        tau = tuple(sum(B_[a][j] * err[j] for j in range(4)) + noise * rng.standard_normal()
                    for a in range(3))
        if kind == "none":  # never detected: only the baseline of I2
            tau0 = fdi_baseline(tau0, tau, DT, P)
            out = fdi_idle(4)
        else:
            st, out = fdi_step(st, tau0, tau, W, B_, delta, t, 0.0, DT, LO, HI, P)
    return out, st


@pytest.mark.parametrize(("surface", "kind", "value", "cls"), [
    (1, "loe", 0.5, CLASS_LOE), (3, "loe", 0.0, CLASS_LOE), (1, "stuck", 6.6, CLASS_STUCK),
    (3, "stuck", 29.5, CLASS_HARDOVER), (1, "bias", 2.0, CLASS_BIAS)])
def test_each_kind_is_isolated_and_estimated(surface: int, kind: str, value: float,
                                             cls: int) -> None:
    out = _fly(surface, kind, value)[0]
    assert out.isolated == surface and out.candidates == (surface,)
    assert out.fault_class == cls
    if kind == "loe":
        assert abs(out.k_hat[surface] - value) <= 0.02
        assert all(out.k_hat[j] == 1.0 for j in range(4) if j != surface)
    else:
        assert abs(out.offset_deg - value) <= 0.05
    assert out.confidence > 0.9 and out.fit > 0.99 and 0.2 <= out.t_iso_s <= 1.0
    # the moment error where the surface is commanded now, whatever the class
    delta_now = 5.0 * math.sin(2.0 * (int(2.0 / DT) - 1) * DT + surface) + 2.0
    truth = {"loe": (value - 1.0) * delta_now, "stuck": value - delta_now, "bias": value}
    assert out.shift_deg == pytest.approx(truth[kind], abs=0.1)


def test_the_left_right_pair_is_told_apart() -> None:
    assert _fly(0, "loe", 0.5)[0].isolated != _fly(1, "loe", 0.5)[0].isolated


def test_two_parallel_columns_commanded_in_step_are_ambiguous_not_guessed() -> None:
    for surface in (0, 2):
        out, st = _fly(surface, "loe", 0.5, cmd=_in_step)
        assert out.isolated == ISOLATED_AMBIGUOUS and set(out.candidates) == {0, 2}
        assert out.alike and out.k_hat == (1.0,) * 4
        assert command_correlation(st, 0, 2) == pytest.approx(1.0)


TWIN = tuple((row[0], row[1], row[0], row[3]) for row in B)
"""Surfaces 0 and 2 identical (as the X-33's rudders are)."""


@pytest.mark.parametrize(("surface", "kind", "value", "twin"), [
    (0, "loe", 0.5, False), (2, "loe", 0.5, False), (2, "loe", 0.0, False),
    (0, "stuck", 6.6, False), (2, "stuck", -4.0, False), (0, "loe", 0.0, True),
    (2, "stuck", 5.0, True)])
def test_parallel_columns_commanded_apart_are_told_by_their_thetas(
        surface: int, kind: str, value: float, twin: bool) -> None:
    """I9-I10: once the commands of the pair moved independently (the probe), the
    surface whose moment follows its own command is the failed one; for identical
    columns with a noisy residual too, where I7's errors stay within ``ambiguity`` of each
    other and only I10 tells them (these two fail without it)."""
    out, st = _fly(surface, kind, value, seconds=2.5, cmd=_probed,
                   b=TWIN if twin else None, noise=2000.0 if twin else 0.0)
    assert command_correlation(st, 0, 2) < P.apart
    assert out.isolated == surface and out.candidates == (surface,)
    assert out.confidence > 0.5


def test_a_bias_on_one_of_two_identical_columns_stays_ambiguous() -> None:
    """No command tells a bias on one identical column from one on the other: the same
    moment either way."""
    for surface in (0, 2):
        out, st = _fly(surface, "bias", 2.0, seconds=2.5, cmd=_probed, b=TWIN)
        assert command_correlation(st, 0, 2) < P.apart
        assert out.isolated == ISOLATED_AMBIGUOUS and set(out.candidates) == {0, 2}


def test_the_command_correlation() -> None:
    """|rho| of I9: 1 in step, 1 when a command holds still, small when independent."""
    _, st = _fly(0, "loe", 0.5, cmd=_in_step)
    assert command_correlation(st, 0, 2) == pytest.approx(1.0)
    assert command_correlation(st, 2, 0) == command_correlation(st, 0, 2)
    _, st = _fly(0, "loe", 0.5, cmd=lambda t, j: 3.0 if j == 1 else _varied(t, j))
    assert command_correlation(st, 0, 1) == 1.0 and command_correlation(st, 1, 3) == 1.0
    _, st = _fly(0, "loe", 0.5, seconds=2.5, cmd=_probed)
    assert command_correlation(st, 0, 2) < 0.5 and command_correlation(st, 0, 0) == 1.0


def test_nothing_before_detection_and_noise_alone_is_not_isolated() -> None:
    assert _fly(1, "none", 0.0)[0].isolated == ISOLATED_NONE
    out = _fly(1, "loe", 1.0, noise=50.0)[0]  # detected, but no fault in the residual
    assert out.isolated == ISOLATED_NONE and out.fit < P.fit_min


def _sums(theta: float, c: float, deltas: list[float]) -> tuple:
    """The sums of I5 for exact data d = g (theta delta + c), g = (1, 0, 0)."""
    R11 = sum(x * x for x in deltas)
    R12 = sum(deltas)
    R22 = float(len(deltas))
    r1 = sum(x * (theta * x + c) for x in deltas)
    r2 = sum(theta * x + c for x in deltas)
    S = sum((theta * x + c) ** 2 for x in deltas)
    return (R11, R12, R22), (r1, r2), S


@pytest.mark.parametrize(("theta", "c", "cls", "k", "off"), [
    (-1.0, 29.0, CLASS_HARDOVER, 0.0, 29.0), (-1.0, -10.0, CLASS_STUCK, 0.0, -10.0),
    (-1.0, 0.1, CLASS_LOE, 0.0, 0.0),  # floating: no moment
    (-0.4, 0.0, CLASS_LOE, 0.6, 0.0), (0.0, 2.0, CLASS_BIAS, 1.0, 2.0),
    (-1.0, -15.0, CLASS_STUCK, 0.0, -15.0)])  # not a loss with k < 0: theta is kept in [-1, 0]
def test_classify_with_excitation(theta: float, c: float, cls: int, k: float,
                                  off: float) -> None:
    R, r, S = _sums(theta, c, [2.0 + 5.0 * math.sin(0.1 * j) for j in range(200)])
    if c == -15.0:  # commanded well away from the stuck position, moving a little
        R, r, S = _sums(theta, c, [10.0 + math.copysign(1.0, math.sin(0.5 * j))
                                   for j in range(200)])
    got = classify(R, r, S, -30.0, 30.0, 0.5, 0.1)
    assert got[0] == cls and got[1] == pytest.approx(k, abs=0.05)
    assert got[2] == pytest.approx(off)


def test_without_excitation_a_loss_is_preferred() -> None:
    R, r, S = _sums(-1.0, 5.0, [7.0] * 200)  # stuck at 5 while the command holds 7
    got = classify(R, r, S, -30.0, 30.0, 0.5, 0.1)
    assert got[0] == CLASS_LOE and got[1] == pytest.approx(5.0 / 7.0)
