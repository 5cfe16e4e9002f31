"""The observer follows the command the flight model applied (x33ftc_ctrl.law.step R1): a
command that came late, was lost or delayed on the link is a command held longer, never a
residual; ``fdo.applied = "own"`` keeps the form that reads it as a fault."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from bridge.experiments.loop import History, build_case, fly
from bridge.flight.dispersion import draw
from bridge.flight.link import LinkSpec
from bridge.flight.record import Flight
from bridge.sitl.orchestrator import run
from tests.test_gcs import Vehicle, read_columns
from x33ftc_ctrl.codec.wire import (
    Packer,
    StateFrame,
    measurement,
    parse_state_datagram,
    round_trip_state,
)
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError

OWN = {"fdo": {"applied": "own"}}


def _fly(cfg: Config, link: LinkSpec | None, frames: int) -> tuple[np.ndarray, list[str]]:
    veh = load_vehicle()
    _, ctrl, plant, inj = build_case(cfg, Flight(duration_s=frames / 250.0), veh)
    h = History("rft")
    fly(ctrl, plant, inj, frames, 4, [h], link=link)
    from bridge.experiments.loop import columns

    return h.table(veh.surface_names), columns(veh.surface_names)


def _peak_ratio(data: np.ndarray, cols: list[str]) -> float:
    """The healthy residual's peak over its threshold, any axis."""
    r = np.abs(data[:, [cols.index(f"residual_{a}_rad_s") for a in "xyz"]])
    th = data[:, [cols.index(f"threshold_{a}_rad_s") for a in "xyz"]]
    return float(np.max(r / th))


def test_on_time_reports_change_nothing() -> None:
    """Without a link model every command answers the state before it: the step is bit for
    bit the one that takes its own command (the paper's flight's first second)."""
    a, _ = _fly(Config(), None, 250)
    b, _ = _fly(Config().with_overrides(**OWN), None, 250)
    assert np.array_equal(a, b)


def test_a_delayed_link_is_no_fault_when_the_observer_follows_what_was_applied() -> None:
    """2 frames (8 ms) each way: every command is applied 4 frames after its state. Taking
    its own command, the observer alarms in the initial transient; following the report, the
    healthy residual stays as far below its threshold as without a delay."""
    link = LinkSpec(down_frames=2, up_frames=2)
    own, cols = _fly(Config().with_overrides(**OWN), link, 250)
    assert np.any(own[:, cols.index("alarm")] > 0.5)
    rep, _ = _fly(Config(), link, 500)
    ref, _ = _fly(Config(), None, 500)
    assert not np.any(rep[:, cols.index("alarm")] > 0.5)
    assert _peak_ratio(rep[5:], cols) < 1.0
    assert _peak_ratio(rep[5:], cols) < 1.2 * _peak_ratio(ref[5:], cols)


def test_states_lost_or_reordered_are_stepped_frame_by_frame() -> None:
    """Up to 2 frames of jitter each way: about a third of the states reach the controller
    after a newer one and are dropped, so its steps see gaps. The model steps every frame
    of a gap; the form that takes its own command alarms in the initial transient."""
    link = LinkSpec(jitter_frames=2, seed=3)
    own, cols = _fly(Config().with_overrides(**OWN), link, 250)
    assert np.any(own[:, cols.index("alarm")] > 0.5)
    rep, _ = _fly(Config(), link, 500)
    t = rep[:, cols.index("t_s")]
    assert np.sum(np.diff(t) > 1.5 / 250.0) > 50  # the gaps are there
    assert not np.any(rep[:, cols.index("alarm")] > 0.5)
    assert _peak_ratio(rep[5:], cols) < 1.0


def _gap_moves(data: np.ndarray, cols: list[str]) -> tuple[float, float]:
    """Over the steps of a flight (its repeated frames left out): the largest command move
    after a gap relative to one frame's rate reach, and the largest relative to the gap's."""
    veh = load_vehicle()
    reach = np.array([s.rate_limit_deg_s for s in veh.surfaces]) / 250.0
    t = data[:, cols.index("t_s")]
    step = np.r_[True, np.diff(t) > 0.0]
    cmd = data[step][:, [cols.index(f"{n}_cmd_deg") for n in veh.surface_names]]
    n = np.rint(np.diff(t[step]) * 250.0)
    move = np.abs(np.diff(cmd, axis=0)) / reach
    gap = n >= 2
    return float(move[gap].max()), float((move / n[:, None]).max())


def test_after_a_gap_the_rate_window_is_the_gap_s_reach() -> None:
    """G1: WLS's bounds after a gap of n frames are what the rate limits reach in n frames;
    on a link of 15 frames each way with 2 of jitter (60-68 ms, inside the 72-ms margin)
    WLS and the pseudo-inverse fly the healthy paper case without an alarm and settle,
    their commands moving more than one frame's reach after some gaps and never more than
    the gap's. With one frame's reach after every gap WLS's commands moved at a fraction
    of the surfaces' rate and its loop diverged (25 deg of bank by 10 s on this link)."""
    from bridge.experiments.margin import CONTROLLERS
    from x33ftc_ctrl.law.params import controller_models, controller_params
    from x33ftc_ctrl.law.reallocation import wls_bounds

    wls = Config().with_overrides(**CONTROLLERS["reconfiguring"][0])
    veh = load_vehicle()
    rp = controller_params(wls, veh, controller_models(veh)).realloc
    prev = tuple(0.5 * (a + b) for a, b in zip(rp.wls_lo, rp.wls_hi, strict=True))
    lo1, hi1 = wls_bounds(rp, prev)
    lo3, hi3 = wls_bounds(rp, prev, 3)
    assert np.allclose(np.subtract(hi3, prev), 3 * np.subtract(hi1, prev))
    assert np.allclose(np.subtract(prev, lo3), 3 * np.subtract(prev, lo1))
    link = LinkSpec(down_frames=15, up_frames=15, jitter_frames=2, seed=3)
    for cfg in (wls, Config()):
        data, cols = _fly(cfg, link, 15 * 250)
        t = data[:, cols.index("t_s")]
        assert np.sum(np.diff(t) > 1.5 / 250.0) > 500  # the gaps are there
        assert not np.any(data[:, cols.index("alarm")] > 0.5)
        assert np.max(np.abs(data[t > 10.0, cols.index("z1_bank_deg")])) < 0.05
        beyond_one, of_gap = _gap_moves(data, cols)
        assert beyond_one > 1.05 and of_gap <= 1.0 + 1e-9


def test_the_report_crosses_the_wire() -> None:
    """HIL_ACTUATOR_CONTROLS in the state datagram: the controls and the answered state's
    time, or none answered; without it the state reads as before."""
    s = StateFrame(5_000_000, (1.0, 0.0, 0.0, 0.0), (2490.0, 0.0, 175.0), (0.001, 0.0, 0.0),
                   40000.0, 12486.0, 287.8, 250.3, (1.0,) * 8, (0.0, 0.0, -9.8),
                   (0.25, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), 4_996_000, 3)
    p = Packer(1, 1)
    for got in (parse_state_datagram(p.state(s)), round_trip_state(p, s)):
        assert got is not None
        assert got.applied_usec == 4_996_000 and got.applied_controls[:8] == s.applied_controls
        m, t = measurement(got, (30.0,) * 8)
        assert t == 5.0 and m.applied_t_s == pytest.approx(4.996)
        assert m.applied_deg[:2] == (7.5, -15.0) and m.applied_frames == got.applied_frames == 3
    none = parse_state_datagram(p.state(s._replace(applied_usec=-1)))
    assert none is not None and none.applied_usec == -1
    assert np.isnan(measurement(none, (30.0,) * 8)[0].applied_t_s)
    bare = parse_state_datagram(p.state(s._replace(applied_controls=())))
    assert bare is not None and bare.applied_controls == ()
    assert measurement(bare, (30.0,) * 8)[0].applied_deg == ()


def test_the_applied_setting_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"fdo\.applied"):
        Config().with_overrides(fdo={"applied": "late"})


def _alarms(out: Path) -> np.ndarray:
    log = read_columns(out / "controller.csv")
    return np.asarray(log["t_s"][log["alarm"] > 0.5])


def test_real_time_with_late_commands_is_no_fault(tmp_path: Path) -> None:
    """The real-time loop with 2 frames each way on the link model: every command arrives
    late by construction, whatever the machine's speed. The observer that follows the
    report raises no alarm; the one that takes its own command does."""
    sc = tmp_path / "late.toml"
    sc.write_text('name = "late"\nduration_s = 2.0\n[link]\ndown_frames = 2\nup_frames = 2\n')
    own = tmp_path / "own.toml"
    own.write_text('[fdo]\napplied = "own"\n')
    for name, cfg in (("reported", None), ("own", own)):
        rc, _ = run(str(sc), "realtime", tmp_path / name, config=cfg, figures=False,
                    quiet=True, timeout_s=120)
        assert rc == 0
    assert _alarms(tmp_path / "reported").size == 0
    assert _alarms(tmp_path / "own").size > 0


def _steps_run(out: Path, busy: int, extra: list[str]) -> dict:
    """A healthy real-time run with ground-station steps (REF_BANK_DEG, REF_AOA_DEG, each
    set once the vehicle's simulation time passes its moment), beside ``busy`` busy loops,
    stopped (SIGINT) once the vehicle's time has passed the last step's echo by 3 s; its
    loop.json. Every wait is on the vehicle's time, never the wall clock's: on a loaded
    machine the ground station's set may reach the vehicle a second or more after its
    moment, and a run of fixed length then ended before the filter had followed it."""
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(busy)]
    v: Vehicle | None = None
    try:
        v = Vehicle(out, duration=600.0, extra=extra)
        steps = [("REF_BANK_DEG", 4.0, 2.0), ("REF_AOA_DEG", 6.0, 3.5),
                 ("REF_BANK_DEG", -4.0, 5.0)]
        assert v.recv("HEARTBEAT", timeout=60) is not None, "no HEARTBEAT within 60 s"
        for name, value, at_s in steps:
            got = v.recv("ATTITUDE", timeout=60, cond=lambda m, a=at_s: m.time_boot_ms > a * 1e3)
            assert got is not None, f"no ATTITUDE after {at_s} s of simulation"
            v.gcs.mav.param_set_send(1, 1, name.encode(), value,
                                     mavlink.MAV_PARAM_TYPE_REAL32)
            ack = v.recv("PARAM_VALUE", timeout=30,
                         cond=lambda m, n=name: m.param_id == n)
            assert ack is not None, f"{name} = {value} not echoed within 30 s"
            assert ack.param_value == pytest.approx(value), (name, ack.param_value, value)
        echoed = max(m.time_boot_ms for m in v.seen if m.get_type() == "ATTITUDE")
        assert v.recv("ATTITUDE", timeout=120,
                      cond=lambda m: m.time_boot_ms > echoed + 3000) is not None, (
            "the vehicle's time did not pass the last echo by 3 s")
        rc = v.interrupt()
        assert rc == 130, (out.parent / f"{out.name}.stderr").read_text()[-2000:]
    finally:
        for p in loops:
            p.kill()
            p.wait()
        if v is not None:
            if v.proc.poll() is None:
                v.proc.kill()
                v.proc.wait()
            v.gcs.close()
    loop: dict = json.loads((out / "loop.json").read_text())
    assert loop["control_cycles"] > 0, f"no frame flown: {loop}"
    bank = read_columns(out / "controller.csv")["bank_cmd_deg"]  # through the command filter
    assert 3.5 < bank.max() <= 4.0 + 1e-6 and -4.0 - 1e-6 <= bank.min() < -2.5, (
        f"the bank command spans {bank.min():.3f} to {bank.max():.3f} deg, not the steps'"
        " +-4 through the filter")
    return loop


def test_real_time_steps_beside_busy_loops_raise_no_alarm(tmp_path: Path) -> None:
    """Two busy loops take both cores: no alarm, whatever frames came late. The misses are
    counted, not bounded."""
    loop = _steps_run(tmp_path / "run", 2, [])
    print(f"deadline misses {loop['deadline_misses']} of {loop['control_cycles']} frames")
    assert _alarms(tmp_path / "run").size == 0


def test_real_time_steps_on_a_dispersed_plant_raise_no_alarm(tmp_path: Path) -> None:
    """The plant dispersed at the documented 1x (seed 3), the threshold bounding the
    documented uncertainty: no alarm. The paper's constant bound alarms on that plant (in
    process, the same flight's first second)."""
    cfg = tmp_path / "documented.toml"
    cfg.write_text('[fdo]\nuncertainty = "documented"\n')
    _steps_run(tmp_path / "run", 0, ["--dispersion", "1:3", "--config", str(cfg)])
    assert _alarms(tmp_path / "run").size == 0
    flown = json.loads((tmp_path / "run" / "loop.json").read_text())
    assert flown["dispersion"]["scale"] == 1.0
    veh = load_vehicle()
    _, ctrl, plant, inj = build_case(Config(), Flight(duration_s=1.0,
                                                      dispersion=draw(1.0, 3)), veh)
    fly(ctrl, plant, inj, 250, 4, [])
    assert ctrl.detection_time_s is not None
