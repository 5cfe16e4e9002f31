"""The JSBSim plant against the vehicle data API: inertia, B, effectiveness, actuators."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bridge.plants.jsbsim import JSBSimPlant, PlantError
from tests.conftest import J0_PAPER
from x33ftc_ctrl.law.vehicle import Vehicle

MOMENTS = ("moments/l-total-lbsft", "moments/m-total-lbsft", "moments/n-total-lbsft")
AERO_MOMENTS = ("moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft")
PQR_IDOT = (
    "accelerations/pidot-rad_sec2",
    "accelerations/qidot-rad_sec2",
    "accelerations/ridot-rad_sec2",
)


def _at_ic(cmds: list[float], eff: dict[str, float] | None = None) -> JSBSimPlant:
    """A plant initialised with the surfaces already at ``cmds`` (JSBSim starts actuators at
    their commands), so the moments read are those of the reentry condition itself."""
    p = JSBSimPlant(initial_commands_deg=cmds)
    if eff:
        for k, v in eff.items():
            p.set_effectiveness(k, v)
        p._fdm.run_ic()
    return p


def _moment(p: JSBSimPlant, names: tuple[str, str, str] = AERO_MOMENTS) -> np.ndarray:
    return np.array([p.property(n) for n in names])


def test_integrated_inertia_is_J0_with_the_sign_of_ixz() -> None:
    """J from simulated angular accelerations and total moments (J w_dot = M at w ~ 0)."""
    configs = [
        [0, 0, 0, 0, 0, 0, 0, 0],
        [10, -10, 0, 0, 0, 0, 10, -10],  # roll
        [5, 5, 8, 8, 0, 0, 5, 5],  # pitch
        [0, 0, 0, 0, 20, 20, 0, 0],  # yaw (+ roll from the rudders)
        [-8, 3, 10, -2, -15, 6, 4, -9],
    ]
    M, W = [], []
    for c in configs:
        p = _at_ic([float(x) for x in c])
        M.append(_moment(p, MOMENTS))
        W.append(_moment(p, PQR_IDOT))
        # the gyroscopic term w x Jw needs |w| ~ earth rate: < 1e-2 ft*lbf, negligible
        wi = np.array([p.property(f"velocities/{a}i-rad_sec") for a in "pqr"])
        assert np.linalg.norm(np.cross(wi, J0_PAPER @ wi)) < 1e-2
    Mm, Wm = np.array(M).T, np.array(W).T
    J = Mm @ np.linalg.pinv(Wm)
    np.testing.assert_allclose(J, J0_PAPER, rtol=1e-6, atol=1e-3 * J0_PAPER[0, 0] * 1e-3)
    assert J[0, 2] < -20000 and J[2, 0] < -20000  # the sign of the product of inertia


@pytest.mark.parametrize("k", range(8))
def test_surface_moment_matches_B_column(vehicle: Vehicle, k: int) -> None:
    d = 1.0
    base = _at_ic([0.0] * 8)
    cmd = [0.0] * 8
    cmd[k] = d
    dev = _at_ic(cmd)
    fd = (_moment(dev) - _moment(base)) / d
    s = base.state()
    B = vehicle.control_effectiveness(
        base.property("aero/qbar-psf"), s.mach, math.degrees(s.aoa_rad)
    )
    col = B[:, k]
    scale = np.max(np.abs(col))
    assert np.max(np.abs(fd - col)) <= 0.01 * scale, (fd, col)


def test_B_sign_pattern_follows_the_papers_conventions(vehicle: Vehicle) -> None:
    p = _at_ic([0.0] * 8)
    s = p.state()
    B = vehicle.control_effectiveness(p.property("aero/qbar-psf"), s.mach, 0.0)
    idx = {n: i for i, n in enumerate(vehicle.surface_names)}
    for n in ("rei", "lei", "rft", "lft", "reo", "leo"):
        assert B[1, idx[n]] < 0, f"{n} down must pitch nose down"
    for n in ("rei", "rft", "reo"):
        assert B[0, idx[n]] < 0, f"{n} (right) down must roll left"
    for n in ("lei", "lft", "leo"):
        assert B[0, idx[n]] > 0, f"{n} (left) down must roll right"
    for n in ("rvr", "lvr"):
        assert B[2, idx[n]] < 0, f"{n} trailing edge left must yaw nose left"


@pytest.mark.parametrize("name", ["rft", "reo", "lvr"])
def test_effectiveness_scales_the_surface_moment(vehicle: Vehicle, name: str) -> None:
    k = vehicle.surface_index(name)
    cmd = [0.0] * 8
    cmd[k] = 5.0
    base = _moment(_at_ic([0.0] * 8))
    full = _moment(_at_ic(cmd)) - base
    half = _moment(_at_ic(cmd, {name: 0.5})) - base
    none = _moment(_at_ic(cmd, {name: 0.0})) - base
    np.testing.assert_allclose(half, 0.5 * full, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(none, 0.0, atol=1e-6)
    assert np.max(np.abs(full)) > 1000.0


def test_effectiveness_also_scales_surface_lift() -> None:
    cmd = [0, 0, 10, 0, 0, 0, 0, 0]
    lift = [
        _at_ic([float(x) for x in cmd], {"rft": e}).property("aero/force/lift_rft")
        for e in (1.0, 0.5, 0.0)
    ]
    assert lift[0] > 0 and lift[1] == pytest.approx(0.5 * lift[0]) and lift[2] == 0.0


def test_bad_inputs_are_clear_errors(tmp_path) -> None:
    p = JSBSimPlant()
    with pytest.raises(PlantError, match=r"effectiveness of 'rft' must be in \[0, 1\].*1.5"):
        p.set_effectiveness("rft", 1.5)
    with pytest.raises(PlantError, match=r"must be in \[0, 1\]"):
        p.set_effectiveness("rft", -0.1)
    with pytest.raises(PlantError, match=r"must be in \[0, 1\]"):
        p.set_effectiveness("rft", float("nan"))
    with pytest.raises(PlantError, match=r"unknown surface 'xyz'; surfaces are rei, lei"):
        p.set_effectiveness("xyz", 0.5)
    with pytest.raises(PlantError, match=r"command for surface 'lft' is not finite: nan"):
        p.set_commands([0, 0, 0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(PlantError, match=r"not finite: inf"):
        p.set_commands([float("inf")] + [0.0] * 7)
    with pytest.raises(PlantError, match="expected 8 surface commands"):
        p.set_commands([0.0] * 7)
    with pytest.raises(PlantError, match="aircraft definition not found"):
        JSBSimPlant(root=tmp_path)
    with pytest.raises(PlantError, match="initial-condition file not found"):
        JSBSimPlant(initfile="nope")
    with pytest.raises(PlantError, match="physics_hz"):
        JSBSimPlant(physics_hz=0.0)
    # nothing bad reached the model
    assert p.effectiveness("rft") == 1.0
    assert p.property("fcs/lft-cmd-deg") == 0.0


def test_missing_property_is_named_at_load(tmp_path) -> None:
    import shutil

    from x33ftc_ctrl.data.aircraft import default_root

    shutil.copytree(default_root() / "aircraft", tmp_path / "aircraft")
    xml = tmp_path / "aircraft" / "x33" / "x33.xml"
    text = xml.read_text().replace("fcs/leo-effectiveness<", "fcs/leo-effectivenes<")
    xml.write_text(text)
    with pytest.raises(PlantError, match="fcs/leo-effectiveness"):
        JSBSimPlant(root=tmp_path)


def _history(p: JSBSimPlant, k: int, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    n = round(seconds * p.physics_hz)
    t, x = np.empty(n), np.empty(n)
    for i in range(n):
        p.step()
        t[i] = p.t_s
        x[i] = p.surface_positions_deg()[k]
    return t, x


@pytest.mark.parametrize(("name", "target", "rate", "clip"), [
    ("rft", 40.0, 30.0, 25.0),
    ("lft", -40.0, 30.0, -15.0),
    ("rei", 45.0, 60.0, 30.0),
    ("lvr", -45.0, 60.0, -30.0),
])
def test_actuator_rate_and_position_limits(
    vehicle: Vehicle, name: str, target: float, rate: float, clip: float
) -> None:
    k = vehicle.surface_index(name)
    p = JSBSimPlant(physics_hz=1000.0)
    cmd = [0.0] * 8
    cmd[k] = target
    p.set_commands(cmd)
    t, x = _history(p, k, 2.0)
    # slope measured over the middle of the ramp
    lo, hi = 0.2 * clip, 0.8 * clip
    sel = (np.abs(x) > abs(lo)) & (np.abs(x) < abs(hi))
    slope = np.polyfit(t[sel], x[sel], 1)[0]
    assert abs(slope) == pytest.approx(rate, rel=0.02)
    assert x[-1] == pytest.approx(clip, abs=1e-9)
    assert np.max(np.abs(x)) <= abs(clip) + 1e-9


@pytest.mark.parametrize("physics_hz", [250.0, 1000.0])
def test_actuator_lag_below_the_rate_limit(vehicle: Vehicle, physics_hz: float) -> None:
    """A 0.2 deg step is too small to rate-limit: first-order lag at 30 rad/s.

    Regression: with the time step set after load_model, JSBSim kept its default 1/120 s in
    the actuator coefficients and the surfaces moved 8x too fast at 1 kHz.
    """
    k = vehicle.surface_index("rei")
    p = JSBSimPlant(physics_hz=physics_hz)
    cmd = [0.0] * 8
    cmd[k] = 0.2
    p.set_commands(cmd)
    t, x = _history(p, k, 0.2)
    i = int(np.argmin(np.abs(t - 1.0 / 30.0)))
    assert x[i] / 0.2 == pytest.approx(1 - math.exp(-30.0 * t[i]), abs=0.03)
    assert x[-1] / 0.2 == pytest.approx(1 - math.exp(-30.0 * t[-1]), abs=0.01)


def test_disturbance_in_jsbsim_is_the_papers_eta() -> None:
    """The XML disturbance function and bridge.plants.rigid.paper_eta are the same formula."""
    from bridge.plants.rigid import paper_eta

    p = JSBSimPlant(initial_commands_deg=[3.0, -2.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0])
    p.set_disturbance(1000.0, 0.7, (10.0, -20.0, 30.0))
    p.step(700)  # the vehicle is rotating: omega != 0
    w = p.body_rates()
    assert max(map(abs, w)) > 1e-3
    ext = _moment(p, ("moments/l-external-lbsft", "moments/m-external-lbsft",
                      "moments/n-external-lbsft"))
    # JSBSim evaluates the function with the rates and time of the last step's start
    expected = np.add(paper_eta(w, p.t_s, 1000.0, 0.7), (10.0, -20.0, 30.0))
    np.testing.assert_allclose(ext, expected, rtol=2e-3, atol=0.5)
    with pytest.raises(PlantError, match="disturbance parameters must be finite"):
        p.set_disturbance(float("nan"))


@pytest.mark.parametrize(("att", "pqr"), [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((3.0, 6.0, 1.5), (0.02, -0.03, 0.01)),
    ((-10.0, 18.0, -2.0), (-0.05, 0.04, -0.02)),
])
def test_controller_model_of_the_clean_moment_equals_jsbsims(
    vehicle: Vehicle, att: tuple[float, float, float], pqr: tuple[float, float, float]
) -> None:
    """The controller's nominal aerodynamic moment (read from the same aircraft functions)
    against the moment JSBSim flies, surfaces at zero, at several attitudes and rates."""
    from x33ftc_ctrl.law.moments import BasicMomentModel

    p = JSBSimPlant(initial_attitude_deg=att)
    for a, w in zip("pqr", pqr, strict=True):
        p._fdm[f"ic/{a}-rad_sec"] = w
    p._fdm.run_ic()
    s = p.state()
    args = (p.property("aero/qbar-psf"), s.mach, p.property("aero/alpha-rad"),
            p.property("aero/beta-rad"),
            tuple(p.property(f"velocities/{a}-aero-rad_sec") for a in "pqr"),
            p.property("velocities/vt-fps"))
    ref = _moment(p)
    np.testing.assert_allclose(vehicle.basic_moment(*args), ref, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(BasicMomentModel(vehicle).at(*args), ref, rtol=1e-9, atol=1e-6)


def test_fast_B_lookup_equals_the_reference(vehicle: Vehicle) -> None:
    from x33ftc_ctrl.law.moments import EffectivenessLookup

    fast = EffectivenessLookup(vehicle)
    for qbar, mach, aoa in ((260.8, 7.88, 4.0), (100.0, 3.0, -5.0), (500.0, 13.0, 45.0),
                            (300.0, 6.1, 25.5)):
        np.testing.assert_allclose(np.array(fast.at(qbar, mach, aoa)),
                                   vehicle.control_effectiveness(qbar, mach, aoa), rtol=1e-12)
