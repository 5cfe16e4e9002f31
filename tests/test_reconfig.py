"""Fault isolation on JSBSim, and the reconfiguring controller: in-process, refused
estimates, and over MAVLink in lockstep."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bridge.experiments.paper import run_case
from bridge.flight.spec import paper_flight
from bridge.plants.faults import Fault
from bridge.scenarios import load_scenario
from bridge.sitl.orchestrator import resolve_config, run
from tests.test_sitl import _csv
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.controller import Controller
from x33ftc_ctrl.law.reallocation import allocate_reconfigured

NAMES = load_vehicle().surface_names
RECONF = {"controller": {"allocation": "wls", "reconfigure": True}, "ftc": {"enabled": False}}
ISOLATE = {"fdi": {"enabled": True}}
"""The paper's controller with isolation on (it runs without it by default)."""


def _fly(fault: Fault | None, cfg: Config | None = None, seconds: float = 14.0):
    cfg = cfg or Config().with_overrides(**ISOLATE)
    return run_case("jsbsim", cfg, paper_flight(duration_s=seconds), "x", fault is not None,
                    cfg.ftc.enabled, faults=[fault] if fault else [])


@pytest.mark.parametrize("fault", [
    Fault("rft", "loe", 10.0, magnitude=0.5), Fault("rft", "stuck", 10.0, magnitude=5.0),
    Fault("rft", "floating", 10.0), Fault("rft", "hardover", 10.0),
    Fault("rft", "bias", 10.0, magnitude=2.0), Fault("lft", "loe", 10.0, magnitude=0.5),
    Fault("lft", "stuck", 10.0, magnitude=-5.0), Fault("rei", "loe", 10.0, magnitude=1.0)],
    ids=lambda f: f"{f.surface}-{f.kind}")
def test_the_failed_surface_is_isolated_on_jsbsim(fault: Fault) -> None:
    """Each kind on the paper's surface, its left twin, an inboard elevon: after detection
    the right surface is named, and no frame ever names another."""
    res = _fly(fault)
    iso = res.col("fdi_isolated")
    assert res.summary["detection_time_s"] is not None
    named = {NAMES[int(i)] for i in iso if i >= 0}
    assert named == {fault.surface}
    assert iso[-1] == NAMES.index(fault.surface)
    t_first = res.col("t_s")[np.argmax(iso >= 0)]
    assert t_first <= res.summary["detection_time_s"] + 0.5


def test_the_loss_of_the_left_flap_is_estimated() -> None:
    res = _fly(Fault("lft", "loe", 10.0, magnitude=0.5))
    t, k = res.col("t_s"), res.col("fdi_k_lft")
    td = res.summary["detection_time_s"]
    late = (t >= td + 1.0) & (t <= td + 2.0)
    assert np.all(np.abs(k[late] - 0.5) <= 0.1)


def test_a_healthy_run_with_the_disturbance_isolates_nothing() -> None:
    res = _fly(None, seconds=30.0)
    assert res.summary["detection_time_s"] is None
    assert np.all(res.col("fdi_isolated") == -1) and not np.any(res.col("reconfigured"))


def test_the_reconfiguring_controller_holds_the_isolated_surface() -> None:
    cfg = Config().with_overrides(**RECONF)
    res = _fly(Fault("rft", "floating", 10.0), cfg)
    on = res.col("reconfigured") > 0.5
    assert on.any() and not on[res.col("t_s") < 10.0].any()
    t, held = res.col("t_s")[on], res.col("rft_cmd_deg")[on]
    probe = t < t[0] + cfg.fdi.probe_s
    # the probe: a square wave of probe_deg around the command of the isolation; then held
    assert set(np.round(np.abs(held[probe] - held[0] + cfg.fdi.probe_deg), 9)) <= {
        0.0, round(cfg.fdi.probe_deg, 9)}
    assert np.all(held[~probe] == held[0] - cfg.fdi.probe_deg)
    ref = _fly(Fault("rft", "floating", 10.0), Config().with_overrides(ftc={"enabled": True}))
    rms = max(res.summary["rms_error_deg_after_fault"])
    assert rms < max(ref.summary["rms_error_deg_after_fault"])


def test_estimates_that_are_not_finite_never_reach_the_allocation() -> None:
    cfg = Config().with_overrides(**RECONF, fdi={"probe_deg": 0.0})
    c = Controller(cfg)
    p, s = c.params.realloc, c.state.alloc
    prev = (0.0, 0.0, 5.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    B = c.params.B.at(150.0, 0.9, 5.0)
    u = (100.0, 2000.0, -50.0)
    act = c.state.wls_active
    for bad in (math.nan, math.inf, 1e6):
        s, act, a = allocate_reconfigured(p, s, act, B, u, 2, bad, 0.0, prev)
        assert all(math.isfinite(x) for x in a.delta_deg)
        assert a.delta_deg[2] == 5.0  # held
    assert s.refused == 3 and s.held == 2
    s_good, _, good = allocate_reconfigured(p, s, act, B, u, 2, 0.0, 0.0, prev)
    assert s_good.refused == 3
    _, _, refused = allocate_reconfigured(p, s, act, B, u, 2, math.nan, 0.0, prev)
    assert good.delta_deg == refused.delta_deg  # refused = no shift


def test_reconfiguring_on_the_pseudo_inverse_allocates_as_delta_n_until_it_holds() -> None:
    """``reconfigure`` with the default allocation: every command before the isolation is
    delta_N's (with isolation on), bit for bit; from it the surface is held and the rest
    allocated by WLS, as the reconfiguring controller on WLS does."""
    fault = Fault("rft", "floating", 10.0)
    pinv = _fly(fault, Config().with_overrides(controller={"reconfigure": True},
                                               ftc={"enabled": False}))
    ref = _fly(fault, Config().with_overrides(ftc={"enabled": False}, **ISOLATE))
    on = pinv.col("reconfigured") > 0.5
    first = int(np.argmax(on))
    assert on.any() and not on[:first].any() and pinv.col("t_s")[first] > 10.0
    cmds = [f"{n}_cmd_deg" for n in NAMES]
    before = np.stack([pinv.col(c)[:first] for c in cmds])
    assert np.array_equal(before, np.stack([ref.col(c)[:first] for c in cmds]))
    assert not np.array_equal(np.stack([pinv.col(c)[first:] for c in cmds]),
                              np.stack([ref.col(c)[first:] for c in cmds]))
    wls = _fly(fault, Config().with_overrides(**RECONF))
    assert max(pinv.summary["rms_error_deg_after_fault"]) < 0.5 * max(
        ref.summary["rms_error_deg_after_fault"])
    assert NAMES[int(pinv.col("fdi_isolated")[-1])] == "rft" == NAMES[
        int(wls.col("fdi_isolated")[-1])]


def test_the_reconfiguring_controller_over_mavlink_equals_the_in_process_run(
        tmp_path: Path) -> None:
    (tmp_path / "reconf.toml").write_text(
        '[controller]\nallocation = "wls"\nreconfigure = true\n[ftc]\nenabled = false\n')
    out = tmp_path / "sitl"
    rc, summary = run("paper-fault-normal", "lockstep", out, config=tmp_path / "reconf.toml",
                      extra_bridge=["--duration", "14"], figures=False, quiet=True,
                      timeout_s=600)
    assert rc == 0 and summary["loop"]["completed"]
    scenario, _ = load_scenario("paper-fault-normal")
    cfg = resolve_config(scenario, tmp_path / "reconf.toml")
    assert cfg.controller.reconfigure and not cfg.ftc.enabled
    ref = run_case("jsbsim", cfg, paper_flight(duration_s=14.0), "fault_reconf", True,
                   False, wire=True)
    cols, c = _csv(out / "controller.csv")
    assert np.any(c[:, cols.index("reconfigured")] > 0.5)
    assert np.array_equal(c, ref.data[:, [ref.columns.index(n) for n in cols]])  # bit for bit


def test_the_faults_experiment_compares_the_three_controllers(tmp_path: Path, capsys) -> None:
    from bridge.cli import main

    assert main(["experiment", "faults", "--plant", "rigid", "--out", str(tmp_path)]) == 2
    assert "JSBSim only" in capsys.readouterr().err
    out = tmp_path / "faults"
    assert main(["experiment", "faults", "--plant", "jsbsim", "--out", str(out),
                 "--duration", "20"]) == 0
    import json

    res = json.loads((out / "results.json").read_text())
    runs = res["runs"]
    assert len(runs) == 7 * 3 and set(res["healthy_rms_deg"]) == {"delta_N", "delta_F",
                                                                   "reconfig"}
    for r in runs:  # every fault is detected and the failed surface named, never another;
        assert r["detection_time_s"] is not None  # a rudder only by the probing controller
        if r["fault"].startswith("lvr") and r["controller"] != "reconfig":
            assert r["isolated"] is None and r["ambiguous_first"] == ["rvr", "lvr"]
        else:
            assert r["isolation_right"] is True
    by = {(r["fault"], r["controller"]): r for r in runs}
    # the reconfiguring controller beats the paper's scheme where a surface stops working
    for fault in ("rft loss 50 %", "rft floating", "lei loss 100 %"):
        assert by[(fault, "reconfig")]["rms_error_deg"] < by[(fault, "delta_F")]["rms_error_deg"]
    assert (out / "fdi_estimate.png").stat().st_size > 0
    assert (out / "reallocation.png").stat().st_size > 0
    md = (out / "results.md").read_text()
    assert "| rft floating | reconfig |" in md and "| ambiguous rvr/lvr |" in md


@pytest.mark.parametrize(("fault", "cls", "k", "offset"), [
    (Fault("rft", "loe", 10.0, magnitude=0.5), "loe", 0.5, None),
    (Fault("rft", "stuck", 10.0, magnitude=5.0), "stuck", None, 5.0),
    (Fault("rft", "floating", 10.0), "loe", 0.0, None),  # trails at 0 deg: no moment
    (Fault("rft", "hardover", 10.0), "hardover", None, 25.0),
    (Fault("rft", "bias", 10.0, magnitude=2.0), "bias", None, 2.0),
    (Fault("lft", "stuck", 10.0, magnitude=-5.0), "stuck", None, -5.0),
    (Fault("rei", "loe", 10.0, magnitude=1.0), "loe", 0.0, None)],
    ids=lambda x: f"{x.surface}-{x.kind}" if isinstance(x, Fault) else None)
def test_the_reconfiguring_controller_tells_the_class_with_its_probe(
        fault: Fault, cls: str, k: float | None, offset: float | None) -> None:
    """After the probe on the held surface, the class and the estimate are right: each kind
    on the paper's surface, its left twin stuck, an inboard elevon lost."""
    from x33ftc_ctrl.law.fdi import CLASS_NAMES

    res = _fly(fault, Config().with_overrides(**RECONF), seconds=16.0)
    t, iso = res.col("t_s"), res.col("fdi_isolated")
    first = int(np.argmax(iso >= 0))
    at = int(np.searchsorted(t, t[first] + 2.5))  # the probe lasts 2 s
    assert NAMES[int(iso[first])] == fault.surface
    assert CLASS_NAMES[int(res.col("fdi_class")[at])] == cls
    if k is not None:
        assert abs(res.col(f"fdi_k_{fault.surface}")[at] - k) <= 0.1
    if offset is not None:
        assert abs(res.col("fdi_offset_deg")[at] - offset) <= 1.0


def test_the_reconfiguring_controller_tells_the_rudders_apart_with_its_probe() -> None:
    """The two rudders' columns are identical: without the probe a stuck rudder is only
    ever ambiguous; probed apart (fdi I9, I10), the stuck one is named, the other never."""
    from x33ftc_ctrl.law.fdi import CLASS_NAMES

    fault = Fault("lvr", "stuck", 10.0, magnitude=5.0)
    plain = _fly(fault, Config().with_overrides(ftc={"enabled": False}, **ISOLATE),
                 seconds=14.0)
    iso = plain.col("fdi_isolated")
    assert (iso == -2).any() and not (iso >= 0).any()
    res = _fly(fault, Config().with_overrides(**RECONF), seconds=14.0)
    t, iso, rc = res.col("t_s"), res.col("fdi_isolated"), res.col("reconfigured")
    assert {NAMES[int(i)] for i in iso if i >= 0} == {"lvr"}
    t_amb, t_iso = t[np.argmax(iso == -2)], t[np.argmax(iso >= 0)]
    assert t[np.argmax(rc > 0)] == t_amb < t_iso  # the probe starts at the ambiguity
    # the log names the set, and the time of the isolation from then on
    rudders = 1 << NAMES.index("lvr") | 1 << NAMES.index("rvr")
    assert res.col("fdi_set")[np.argmax(iso == -2)] == rudders  # the set probed
    assert set(res.col("fdi_set")[iso >= 0]) == {1 << NAMES.index("lvr")}
    t_col = res.col("fdi_t_iso_s")
    assert np.all(t_col[t < t_iso] == -1.0) and np.all(t_col[t >= t_iso] == t_iso)
    assert CLASS_NAMES[int(res.col("fdi_class")[-1])] == "stuck"
    # one allocation commands the two alike; the probe moves them apart by its 2 x 1 deg
    lvr, rvr = res.col("lvr_cmd_deg"), res.col("rvr_cmd_deg")
    before, probe = t < t_amb, (t >= t_amb) & (t < t_iso)
    assert np.array_equal(lvr[before], rvr[before])
    assert np.max(np.abs(lvr[probe] - rvr[probe])) == pytest.approx(2.0)


def test_reconfiguration_switched_on_after_detection_isolates_then() -> None:
    """As a ground station's ALLOC_RECONF does: the paper's controller, which runs no
    isolation, is switched to the reconfiguring one 0.5 s after Td. The baseline of the
    healthy residual was kept before Td all the same, so the fits start then and name the
    floating flap, and the controller holds it."""
    from bridge.experiments.loop import build_case, fly

    vehicle = load_vehicle()
    fault = Fault("rft", "floating", 10.0)
    _, ctrl, plant, injector = build_case(Config(), paper_flight(duration_s=14.0,
                                                                  faults=(fault,)),
                                          vehicle, ftc=False)
    logs: list = []

    class Switch:
        def frame(self, k, log, plant, injector) -> bool:
            logs.append(log)
            td = ctrl.detection_time_s
            if td is not None and log.t_s >= td + 0.5 and not ctrl.config.controller.reconfigure:
                ctrl.reconfigure(ctrl.config.with_overrides(**RECONF))
            return True

    fly(ctrl, plant, injector, round(14.0 * 250), 4, [Switch()])
    td = ctrl.detection_time_s
    assert td is not None
    before = [lg for lg in logs if lg.t_s < td + 0.5]
    assert all(lg.fdi_isolated == -1 and not lg.reconfigured for lg in before)
    named = {NAMES[lg.fdi_isolated] for lg in logs if lg.fdi_isolated >= 0}
    assert named == {"rft"}
    assert logs[-1].reconfigured
