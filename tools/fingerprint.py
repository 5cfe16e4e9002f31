"""A fingerprint of what the rig flies, for changes that must not change it (a refactor).

Prints one JSON object: a SHA-256 (first 16 hex digits) of
- the in-process history (every StepLog term, the plant's positions and condition) of five
  configurations on JSBSim, 20 s, the paper's fault at 10 s: the paper's δ_F, reconfiguring
  with WLS, WLS alone, isolation on, and reconfiguring on navigation sensors; and three
  under the documented bound on a plant dispersed at 1x (the bound, the error learned,
  and both on navigation sensors with their bound);
- the rows (all but run_id, wall time, worker and retries) of the first 20 runs of three
  campaigns (smoke, sensors-reconfig, manoeuvres), flown in this process;
- with ``--sitl``, the controller log and the truth log (without its wall-clock columns)
  of a lockstep SITL run of ``paper-fault-ftc`` (14 s; two processes over UDP);
- with ``--experiments``, the results of ``experiment paper`` (both plants) and
  ``experiment faults``.

Run it before and after the change and compare the two lines:

    .venv/bin/python tools/fingerprint.py [--sitl] [--experiments] > before.json
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CONFIGS: dict[str, tuple[dict[str, dict[str, Any]], str]] = {
    "paper_ftc": ({"ftc": {"enabled": True}}, "ideal"),
    "reconfig_wls": ({"controller": {"allocation": "wls", "reconfigure": True}}, "ideal"),
    "wls": ({"controller": {"allocation": "wls"}}, "ideal"),
    "isolation": ({"fdi": {"enabled": True}}, "ideal"),
    "navigation_reconfig": ({"controller": {"allocation": "wls", "reconfigure": True}},
                            "navigation"),
}

DISPERSED: dict[str, tuple[dict[str, dict[str, Any]], str]] = {
    "documented": ({"fdo": {"uncertainty": "documented"}}, "ideal"),
    "learned": ({"fdo": {"uncertainty": "documented", "learn_s": 2.0}}, "ideal"),
    "learned_navigation": ({"fdo": {"uncertainty": "documented", "learn_s": 2.0,
                                    "noise": "bound"}}, "navigation"),
    "learned_navigation_wind_none": ({"fdo": {"uncertainty": "documented", "learn_s": 2.0,
                                              "noise": "bound", "wind": "none"}},
                                     "navigation"),
    "learned_navigation_nav_off": ({"fdo": {"uncertainty": "documented", "learn_s": 2.0,
                                            "noise": "bound", "learn_navigation": False}},
                                   "navigation"),
}
"""The observer under the documented bound, on a plant dispersed at 1x (draw 3): these
paths fly only with the bound, which none of CONFIGS takes (added after the first hashes).
``learned_navigation`` bounds the wind's share of the INS angles' error (N4, the default
since); ``learned_navigation_wind_none`` leaves it out, the form before, and gives that
form's hash, d36611ae9f449b0d (before N4, as learned_navigation);
``learned_navigation_nav_off`` leaves N3's errors unlearned (N5 off, the form before it).
Each learned configuration also gives ``<name>_learned``, the hash of the learned test's
columns alone (which the histories' hashes leave out): N5 off gave that of
learned_navigation before N5, df6bba5a5a6d4919, until L4 left the gyros' white noise out
of its low-pass (x33ftc_ctrl.law.learning: every learned configuration on noisy gyros
moved then, the ideal ones did not)."""


LEFT_OUT = ("cmd_rate_rms_deg_s", "cmd_at_rate_limit", "cmd_travel_deg_s",
            "law_rms_err_bank_deg", "law_rms_err_aoa_deg", "law_rms_err_beta_deg",
            "gust_onset_s", "gust_peak_m_s", "gust_rise_m", "gust_axis")
"""Columns added after the hashes were first taken (the actuator activity, the gust, none
flown in these runs): left out, so that a hash still says whether what was flown
changed."""

LEFT_OUT_COLUMNS = "learned_"
"""Log columns added after the hashes were first taken (the learned test's, x33ftc_ctrl.law
.learning): left out of the histories and of the controller log, for the same reason."""


def _kept(names: list[str]) -> list[int]:
    return [i for i, n in enumerate(names) if not n.startswith(LEFT_OUT_COLUMNS)]


def _h(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def in_process() -> dict[str, str]:
    from bridge.experiments.loop import History, build_case, columns, fly
    from bridge.flight.dispersion import draw
    from bridge.flight.record import Sensors
    from bridge.flight.spec import paper_flight
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.data.config import Config

    vehicle = load_vehicle()
    out = {}
    cases = [(n, c, None) for n, c in CONFIGS.items()]
    cases += [(f"dispersed_{n}", c, draw(1.0, 3)) for n, c in DISPERSED.items()]
    for name, (overlay, sensors), disp in cases:
        cfg = Config().with_overrides(**overlay)
        changes = {"dispersion": disp} if disp is not None else {}
        spec = paper_flight(duration_s=20.0, sensors=Sensors(sensors, 5), **changes)
        ccfg, ctrl, plant, injector = build_case(cfg, spec, vehicle)
        hist = History("rft")
        n = round(spec.duration_s * ccfg.controller.rate_hz)
        fly(ctrl, plant, injector, n, spec.physics_ratio, [hist])
        names = columns(vehicle.surface_names)
        table = hist.table(vehicle.surface_names)
        out[name] = _h(np.ascontiguousarray(table[:, _kept(names)]).tobytes())
        if "learn_s" in overlay.get("fdo", {}):
            learned = [i for i, n in enumerate(names) if n.startswith(LEFT_OUT_COLUMNS)]
            out[f"{name}_learned"] = _h(np.ascontiguousarray(table[:, learned]).tobytes())
    return out


def campaigns(n: int = 20) -> dict[str, str]:
    from bridge.campaign.plan import load_campaign
    from bridge.campaign.runner import fly_run
    from bridge.campaign.store import VOLATILE

    out = {}
    for name in ("smoke", "sensors-reconfig", "manoeuvres"):
        camp = load_campaign(name)
        rows = []
        for r in camp.runs[:n]:
            row, _, _ = fly_run(r)
            rows.append({k: v for k, v in row.items()
                         if k not in VOLATILE and k not in LEFT_OUT})
        out[name] = _h(json.dumps(rows, sort_keys=True, default=repr).encode())
    return out


def sitl() -> dict[str, str]:
    from bridge.sitl.orchestrator import run

    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "s"
        rc, _ = run("paper-fault-ftc", "lockstep", out, extra_bridge=["--duration", "14"],
                    figures=False, quiet=True, timeout_s=600)
        assert rc == 0
        # the truth log without its two wall-clock columns (period error, latency)
        truth = [",".join(line.split(",")[:-2])
                 for line in (out / "truth.csv").read_text().splitlines()]
        lines = (out / "controller.csv").read_bytes().split(b"\n")
        keep = _kept(lines[0].decode().split(","))
        ctrl = b"\n".join(b",".join(row.split(b",")[i] for i in keep) if row else row
                          for row in lines)
        return {"controller_csv": _h(ctrl),
                "truth_csv": _h("\n".join(truth).encode())}


def experiments() -> dict[str, str]:
    from bridge.experiments.fault_sweep import run_fault_experiment
    from bridge.experiments.paper import run_experiment
    from bridge.flight.spec import paper_flight
    from x33ftc_ctrl.data.config import load_config

    cfg = load_config(None)
    res = {}
    with tempfile.TemporaryDirectory() as d:
        for plant in ("rigid", "jsbsim"):
            out = Path(d) / plant
            run_experiment(plant, cfg, paper_flight(), out, figures=False, quiet=True)
            summary = json.loads((out / "summary.json").read_text())
            for case in summary["cases"].values():
                case.pop("wall_s", None)
                case.pop("real_time_factor", None)
                for k in LEFT_OUT:
                    case.pop(k, None)
            res[f"paper_{plant}"] = _h(json.dumps(summary["cases"], sort_keys=True).encode())
        rows = run_fault_experiment(cfg, Path(d) / "faults", 30.0, figures=False)
        res["faults"] = _h(json.dumps(rows, sort_keys=True, default=repr).encode())
    return res


def main() -> None:
    out: dict[str, Any] = {"in_process": in_process(), "campaigns": campaigns()}
    if "--sitl" in sys.argv:
        out["sitl"] = sitl()
    if "--experiments" in sys.argv:
        out["experiments"] = experiments()
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
