"""Kinematics R1/R2, quaternions and the reentry attitude."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridge.plants.jsbsim import JSBSimPlant
from x33ftc_ctrl.law.kinematics import (
    R1,
    R2,
    KinematicsSingularError,
    R1_inv,
    R2_inv,
    attitude_from_reentry,
    euler_to_quat,
    quat_to_euler,
    reentry_attitude,
)

angles = st.floats(-1.2, 1.2)


@given(angles, angles, angles)
def test_R1_and_R2_inverses(a: float, b: float, c: float) -> None:
    g = (a, b, c)
    np.testing.assert_allclose(np.array(R1(g)) @ np.array(R1_inv(g)), np.eye(3), atol=1e-9)
    np.testing.assert_allclose(np.array(R2(g)) @ np.array(R2_inv(g)), np.eye(3), atol=1e-12)


def test_R2_is_indefinite() -> None:
    """det R2 = -1: the reason the literal Eq. 16 diverges (see test_closed_loop)."""
    assert np.linalg.det(np.array(R2((0.0, 0.07, 0.0)))) == pytest.approx(-1.0)


@pytest.mark.parametrize("theta", [math.pi / 2, -math.pi / 2, math.pi / 2 + 1e-9])
def test_R1_singular_is_a_clear_error(theta: float) -> None:
    with pytest.raises(KinematicsSingularError, match="R1 is singular at pitch"):
        R1((0.1, theta, 0.0))
    with pytest.raises(KinematicsSingularError, match="R1 is singular"):
        R1_inv((0.1, theta, 0.0))


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_quaternion_euler_round_trip(r: float, p: float, y: float) -> None:
    e = quat_to_euler(euler_to_quat(r, p, y))
    np.testing.assert_allclose(e, (r, p, y), atol=1e-9)


@settings(max_examples=200)
@given(st.floats(-1.5, 1.5), st.floats(-0.6, 0.6), st.floats(-0.5, 0.5))
def test_reentry_attitude_inverts_attitude_from_reentry(mu: float, a: float, b: float) -> None:
    q, v = attitude_from_reentry((mu, a, b), 2500.0)
    np.testing.assert_allclose(reentry_attitude(q, v), (mu, a, b), atol=1e-9)


def test_bank_is_roll_about_the_velocity_vector() -> None:
    """Zero alpha and sideslip: the velocity bank angle equals the body roll angle."""
    q = euler_to_quat(0.3, 0.0, 0.7)
    assert reentry_attitude(q, (2500.0, 0.0, 0.0)) == pytest.approx((0.3, 0.0, 0.0), abs=1e-12)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # jsbsim returns np.matrix
@pytest.mark.parametrize("att", [(0.0, 0.0, 0.0), (5.0, 3.0, -1.0), (-20.0, 8.0, 2.0)])
def test_reentry_attitude_agrees_with_jsbsim(att: tuple[float, float, float]) -> None:
    p = JSBSimPlant(initial_attitude_deg=att)
    p.step(200)
    s = p.state()
    assert s.aoa_rad == pytest.approx(p.property("aero/alpha-rad"), abs=1e-12)
    assert s.beta_rad == pytest.approx(p.property("aero/beta-rad"), abs=1e-12)
    # JSBSim's own wind-axis transform: body<-wind, so wind<-body is its transpose
    Tw2b = np.array(p._fdm.get_auxiliary().get_Tw2b())
    Tl2b = np.array(p._fdm.get_propagate().get_Tl2b())
    M = Tw2b.T @ Tl2b  # wind <- local NED
    # JSBSim's Tl2b is relative to the local frame, same as our quaternion (NED)
    assert s.bank_rad == pytest.approx(math.atan2(M[1, 2], M[2, 2]), abs=1e-9)
