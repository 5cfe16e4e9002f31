"""The controller shell: input checks, limits, and what the observer is fed."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.actuator import actuator_init, actuator_params, actuator_step
from x33ftc_ctrl.law.allocation import torque
from x33ftc_ctrl.law.controller import Controller, ControllerError, Measurement
from x33ftc_ctrl.law.kinematics import attitude_from_reentry
from x33ftc_ctrl.law.moments import EffectivenessLookup
from x33ftc_ctrl.law.state import STATE_FIELDS, ControllerState, controller_init
from x33ftc_ctrl.law.step import controller_step
from x33ftc_ctrl.law.vec import add, as_mat3, cross, matvec, sub
from x33ftc_ctrl.law.vehicle import Vehicle, qbar_psf_from_pa


def _meas(gamma: tuple[float, float, float] = (0.0, 0.0, 0.0),
          omega: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Measurement:
    q, v = attitude_from_reentry(gamma, 2500.0)
    return Measurement(q, v, omega, 12486.0, 7.88, 40000.0)


def test_non_finite_measurement_is_refused() -> None:
    c = Controller()
    m = _meas()._replace(omega_rad_s=(0.0, math.nan, 0.0))
    with pytest.raises(ControllerError, match="non-finite measurement"):
        c.step(m, 0.0)


def _fields(s: ControllerState) -> str:
    return repr([getattr(s, n) for n in STATE_FIELDS])


def test_a_frame_is_a_function_of_its_parameters_state_and_measurement_alone() -> None:
    """The step reads and writes nothing but its arguments: the same (params, state,
    measurement, t) give the same next state and log, the state it was given is left as it
    was, and the shell's step is the function with the state held between frames. Run with
    the reconfiguring controller and the position monitor, a fault taking the left inboard
    elevon's measured position away from its model at 0.2 s."""
    cfg = Config().with_overrides(controller={"allocation": "wls", "reconfigure": True},
                                  fdo={"position_monitor": True}, ftc={"enabled": False})
    c = Controller(cfg)
    p, s = c.params, controller_init(8)
    logs = []
    for k in range(100):
        t = k / 250.0
        pos = tuple(c.state.act.x) if k else (0.0,) * 8
        if t >= 0.2:
            pos = (*pos[:2], 7.0, *pos[3:])  # lie stuck at 7 deg
        m = _meas(omega=(0.01 * math.sin(t), -0.02, 0.005))._replace(surface_pos_deg=pos)
        before = _fields(s)
        s_a, log_a = controller_step(p, s, m, t)
        s_b, log_b = controller_step(p, s, m, t)
        assert _fields(s) == before  # the state given is not changed
        assert repr(log_a) == repr(log_b)
        assert repr(s_a) == repr(s_b) and repr(s_a) != repr(s)
        assert repr(c.step(m, t)) == repr(log_a)
        s = s_a
        logs.append(log_a)
    assert any(log.reconfigured for log in logs)  # the reallocation's state was exercised
    assert s.alloc.pos_iso == 2 and c.state.alloc.pos_iso == 2


def test_a_refused_frame_moves_no_state() -> None:
    """A frame the controller refuses (here, the position monitor's frame without the
    positions, which the controller process counts as rejected and flies on) leaves the
    state as it was: the command filter, the lag term and the rest are not advanced."""
    cfg = Config().with_overrides(fdo={"position_monitor": True})
    c = Controller(cfg)
    m = _meas()._replace(surface_pos_deg=(0.0,) * 8)
    for k in range(3):
        c.step(m, k / 250.0)
    before = _fields(c.state)
    with pytest.raises(ControllerError, match="needs the 8 surface positions"):
        c.step(m._replace(surface_pos_deg=()), 3 / 250.0)
    assert _fields(c.state) == before
    c.step(m, 3 / 250.0)  # the next frame flies from where the refused one found it
    assert _fields(c.state) != before


def test_time_must_increase() -> None:
    c = Controller()
    c.step(_meas(), 1.0)
    with pytest.raises(ControllerError, match="time must increase"):
        c.step(_meas(), 1.0)


def test_limits_are_respected_and_saturation_reported(vehicle: Vehicle) -> None:
    c = Controller()
    lo, hi = vehicle.min_deg, vehicle.max_deg
    prev = np.zeros(8)
    rates = np.array([s.rate_limit_deg_s for s in vehicle.surfaces]) / 250.0
    sat = []
    for k in range(200):
        log = c.step(_meas(omega=(0.05, -0.05, 0.02)), k / 250.0)
        d = np.array(log.delta_deg)
        assert np.all(d >= lo) and np.all(d <= hi)
        assert np.all(np.abs(d - prev) <= rates + 1e-12)
        prev = d
        sat.append(log.saturated)
        if log.saturated:
            assert not np.allclose(log.delta_deg, log.delta_unlimited_deg)
    assert any(sat)


def test_observer_is_fed_the_limited_deflection(vehicle: Vehicle) -> None:
    """Regression guard: with the paper's observer (fdo.actuators = 'command') the FDO model
    uses the deflection after limiting; with the actuator model, what the actuators reach
    from it over the frame (x33ftc_ctrl.law.actuator), never the unlimited one."""
    c = Controller(Config().with_overrides(fdo={"actuators": "command"}))
    m = _meas(omega=(0.05, -0.05, 0.02))
    log = c.step(m, 0.0)
    assert log.saturated
    B = EffectivenessLookup(vehicle).at(qbar_psf_from_pa(m.qbar_pa), m.mach, 0.0)
    J = as_mat3(vehicle.inertia_slugft2.tolist())
    w = m.omega_rad_s
    f_lim = np.linalg.solve(np.array(J), np.array(
        add(sub(torque(B, log.delta_deg), cross(w, matvec(J, w))), log.M_aero)))
    np.testing.assert_allclose(c.state.f_prev, f_lim, rtol=1e-12)
    cm = Controller()
    log_m = cm.step(m, 0.0)
    assert log_m.delta_deg == log.delta_deg
    _, reached = actuator_step(actuator_init(8), (0.0,) * 8, log.delta_deg, actuator_params(
        vehicle.surfaces, 1.0 / 250.0, 4))
    f_model = np.linalg.solve(np.array(J), np.array(
        add(sub(torque(B, reached), cross(w, matvec(J, w))), log.M_aero)))
    np.testing.assert_allclose(cm.state.f_prev, f_model, rtol=1e-12)
    assert not np.allclose(f_model, f_lim)
    f_raw = np.linalg.solve(np.array(J), np.array(
        add(sub(torque(B, log.delta_unlimited_deg), cross(w, matvec(J, w))), log.M_aero)))
    assert not np.allclose(c.state.f_prev, f_raw)


def test_ftc_engages_only_after_detection() -> None:
    cfg = Config().with_overrides(fdo={"arm_time_s": 0.0})
    c = Controller(cfg)
    log = c.step(_meas(), 0.0)
    assert not log.alarm and not log.ftc_engaged and log.u_C == (0.0, 0.0, 0.0)
    # a measured rate the model cannot explain trips the observer on the next frame
    log = c.step(_meas(omega=(0.2, 0.0, 0.0)), 0.004)
    assert log.alarm and log.ftc_engaged and any(log.u_C)
    assert c.detection_time_s == 0.004


def test_experiment_cli_writes_everything(tmp_path: Path) -> None:
    out = tmp_path / "exp"
    res = subprocess.run(
        [sys.executable, "-m", "bridge.cli", "experiment", "paper", "--plant", "rigid",
         "--out", str(out), "--duration", "12", "--physics-ratio", "1"],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert res.returncode == 0, res.stderr
    assert "paper experiment on the rigid plant" in res.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["plant"] == "rigid" and s["config"]["controller"]["c1"] == 1.2
    for case in ("healthy_normal", "fault_normal", "fault_ftc"):
        c = s["cases"][case]
        for key in ("detection_time_s", "false_alarms_before_fault", "rms_error_deg_after_fault",
                    "max_abs_error_deg_after_fault", "final_error_deg", "peak_deflection_deg",
                    "saturated_fraction"):
            assert key in c
        assert len(c["rms_error_deg_after_fault"]) == 3
        header = (out / f"{case}.csv").read_text().splitlines()[0].split(",")
        for col in ("t_s", "bank_deg", "bank_cmd_deg", "p_deg_s", "x2d_x_deg_s", "alpha2_x_deg_s",
                    "z1_bank_deg", "z2_x_deg_s", "eta_hat_x_ftlbf", "u_x_ftlbf", "rft_cmd_deg",
                    "rft_pos_deg", "residual_x_rad_s", "threshold_x_rad_s", "alarm",
                    "ftc_engaged"):
            assert col in header
        for fig in ("attitude", "virtual_control", "torques", "deflections", "residuals"):
            assert (out / f"{case}_{fig}.png").stat().st_size > 5000


def test_experiment_cli_rejects_a_bad_config(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[controller]\nk1 = -3\n")
    res = subprocess.run(
        [sys.executable, "-m", "bridge.cli", "experiment", "paper", "--out", str(tmp_path / "o"),
         "--config", str(bad)], capture_output=True, text=True, timeout=120, check=False)
    assert res.returncode == 2
    assert "`controller.k1` must be in" in res.stderr
