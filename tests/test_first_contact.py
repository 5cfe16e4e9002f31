"""A user's first contact: each mistaken input gets one clear line naming what was wrong and
exit status 2, before anything is flown; a shipped name is never shadowed by a folder; an
interrupted or failed child is reported; no process outlives its orchestrator; what a run
writes is strict JSON; the version and the shipped names can be asked for."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _cli(*args: str, cwd: Path = ROOT, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bridge.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, check=False)


def _one_line_refusal(res: subprocess.CompletedProcess[str], *needles: str) -> str:
    """Exit status 2, one line on stderr naming ``needles``, no traceback."""
    err = res.stderr.strip()
    assert res.returncode == 2, (res.returncode, res.stdout[-2000:], err[-2000:])
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, (n, err)
    return err


def _scenario(tmp: Path, text: str) -> Path:
    p = tmp / "s.toml"
    p.write_text(text)
    return p


FAULT = '[[fault]]\nsurface = "rft"\nkind = "{kind}"\nonset_s = {onset}\n{extra}\n'


@pytest.mark.parametrize(("text", "args", "needles"), [
    # a misspelled surface
    (FAULT.format(kind="loe", onset=1.0, extra="magnitude = 0.5").replace("rft", "rtf"), [],
     ["unknown surface 'rtf'", "s.toml"]),
    ('duration_s = inf\n', [], ["`duration_s` must be a finite number, got inf"]),
    # an onset the flight never reaches, in the file and through --duration
    ('duration_s = 3.0\n' + FAULT.format(kind="loe", onset=50.0, extra="magnitude = 0.5"), [],
     ["`onset_s` = 50 is not before the end of the 3 s flight", "s.toml"]),
    (FAULT.format(kind="loe", onset=10.0, extra="magnitude = 0.5"), ["--duration", "3"],
     ["`onset_s` = 10 is not before the end of the 3 s flight"]),
    (FAULT.format(kind="stuck", onset=1.0, extra="magnitude = 90.0"), [],
     ["stuck position) = 90 deg is outside the surface's travel", "allowed: [-"]),
    (FAULT.format(kind="bias", onset=1.0, extra="magnitude = 1e6"), [],
     ["`magnitude` (bias in degrees) must be in [-30, 30], got 1000000.0"]),
    (FAULT.format(kind="loe", onset='"ten"', extra="magnitude = 0.5"), [],
     ["s.toml: [fault 1] `onset_s` must be a finite number, got 'ten'"]),
])
def test_a_bad_scenario_is_refused_in_one_line(tmp_path: Path, text: str, args: list[str],
                                               needles: list[str]) -> None:
    p = _scenario(tmp_path, text)
    out = tmp_path / "out"
    _one_line_refusal(_cli("run", "--scenario", str(p), "--out", str(out), *args), *needles)
    assert not out.exists()  # refused before anything was written


@pytest.mark.parametrize(("args", "needles"), [
    (["run", "--physics-ratio", "-1"], ["argument --physics-ratio: '-1'; allowed: an integer"
                                        " >= 1"]),
    (["run", "--physics-ratio", "0"], ["argument --physics-ratio: '0'"]),
    (["run", "--duration", "nan"], ["argument --duration: 'nan'; allowed: a finite number > 0"]),
    (["run", "--duration", "-5"], ["argument --duration: '-5'"]),
    (["run", "--link-timeout", "-1"], ["argument --link-timeout: '-1'"]),
    (["run", "--rate", "inf"], ["argument --rate: 'inf'"]),
    (["run", "--scenario", "nope"], ["unknown scenario 'nope'; shipped: dispersed-fault, entry"]),
    (["experiment", "paper", "--sensors", "foo"], ["argument --sensors: invalid choice: 'foo'"]),
    (["experiment", "paper", "--duration", "0"], ["argument --duration: '0'"]),
])
def test_bad_options_are_refused_in_one_line(tmp_path: Path, args: list[str],
                                             needles: list[str]) -> None:
    out = tmp_path / "out"
    _one_line_refusal(_cli(*args, "--out", str(out)), *needles)
    assert not out.exists()


@pytest.mark.parametrize("command", [["run"], ["experiment", "paper"],
                                     ["campaign", "run", "smoke"]])
def test_an_output_folder_that_cannot_be_written_is_refused(command: list[str]) -> None:
    _one_line_refusal(_cli(*command, "--out", "/proc/x33ftc-out"),
                      "/proc/x33ftc-out: cannot write there")


def test_a_shipped_scenario_is_not_shadowed_by_a_folder_and_writes_strict_json(
        tmp_path: Path) -> None:
    """`run --scenario entry --out entry`, twice: the folder the first run made never
    stands for the shipped scenario; summary.json is strict JSON (no Infinity)."""
    for _ in range(2):
        res = _cli("run", "--scenario", "entry", "--out", "entry", "--duration", "0.2",
                   "--no-figures", cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        text = (tmp_path / "entry" / "summary.json").read_text()

        def refuse(name: str) -> None:
            raise AssertionError(f"summary.json holds {name}")

        summary = json.loads(text, parse_constant=refuse)
        assert summary["scenario"] == "entry"
        assert summary["loop"]["control_cycles"] == 50
    # a folder given as a scenario is named as one
    (tmp_path / "mine").mkdir()
    _one_line_refusal(_cli("run", "--scenario", "mine", "--out", "o", cwd=tmp_path),
                      "scenario 'mine' is a folder, not a scenario file")


def test_a_failed_bridge_is_its_one_line_and_its_exit_status(tmp_path: Path) -> None:
    """The bridge refuses what the orchestrator let through (a link model it alone reads):
    its line reaches the user, then the orchestrator's, and no traceback."""
    p = _scenario(tmp_path, "[link]\ndown_frames = 1\n")
    from bridge.sitl.orchestrator import RunError, run

    # a rejected --link JSON, which only the bridge reads
    with pytest.raises(RunError) as err:
        run(str(p), "lockstep", tmp_path / "o", extra_bridge=["--link", "{not json"],
            figures=False, quiet=True, timeout_s=120)
    assert err.value.status == 2 and "the bridge stopped with exit status 2" in str(err.value)


def test_a_campaign_too_large_to_hold_is_refused_before_it_is_built(tmp_path: Path) -> None:
    p = tmp_path / "big.toml"
    onsets = ", ".join(f"{1 + i * 0.001:.3f}" for i in range(4000))
    mags = ", ".join(f"{0.01 + i * 0.0009:.4f}" for i in range(1000))
    p.write_text(f'duration_s = 30.0\n[faults]\nkinds = ["loe"]\nonset_s = [{onsets}]\n'
                 f'[faults.magnitude]\nloe = [{mags}]\n')
    t0 = time.monotonic()
    err = _one_line_refusal(_cli("campaign", "run", str(p), "--out", str(tmp_path / "o")),
                            "the campaign plans 32,000,000 runs", "allowed: at most 200,000")
    assert "32,000,000 fault cases" in err
    assert not (tmp_path / "o").exists()
    p.write_text('mode = "sample"\ncount = 100000000\n[faults]\nkinds = ["loe"]\n'
                 '[faults.magnitude]\nloe = { min = 0.1, max = 1.0 }\n')
    _one_line_refusal(_cli("campaign", "run", str(p), "--out", str(tmp_path / "o")),
                      "the campaign plans 100,000,000 runs")
    assert time.monotonic() - t0 < 600  # bounded: nothing was built (a guard, not a speed)


def test_a_campaign_states_how_many_runs_it_plans(tmp_path: Path) -> None:
    from bridge.campaign.plan import load_campaign

    told: list[int] = []
    camp = load_campaign("smoke", announce=told.append)
    assert told == [len(camp.runs)] and told[0] > 0


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_no_process_outlives_a_killed_orchestrator(tmp_path: Path) -> None:
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "bridge.cli", "run", "--scenario",
                          "paper-healthy", "--mode", "realtime", "--out", str(out),
                          "--no-figures"], cwd=ROOT, stdout=subprocess.DEVNULL,
                         start_new_session=True)
    try:
        end = time.monotonic() + 120
        while not (out / "truth.csv.f64").exists() and time.monotonic() < end:
            time.sleep(0.05)
        kids = _children(p.pid)
        assert len(kids) == 2, kids  # the controller and the bridge
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        end = time.monotonic() + 60
        while any(_alive(k) for k in kids) and time.monotonic() < end:
            time.sleep(0.05)
        assert not any(_alive(k) for k in kids), "a child flies on as an orphan"
    finally:
        for k in _children(p.pid):
            os.kill(k, signal.SIGKILL)
        if p.poll() is None:
            p.kill()


def test_the_version_and_the_shipped_names_can_be_asked_for() -> None:
    res = _cli("--version")
    assert res.returncode == 0 and res.stdout.startswith("x33-sitl 0.1.0 (JSBSim 1.")
    assert "lock " in res.stdout
    res = _cli("list")
    assert res.returncode == 0, res.stderr
    from bridge.campaign.plan import shipped_campaigns
    from bridge.scenarios import shipped_scenarios
    from x33ftc_ctrl.data.sensorspec import profiles

    for name in [*shipped_scenarios(), *shipped_campaigns(), *profiles()]:
        assert name in res.stdout
    assert "paper-fault-ftc" in res.stdout and "navigation" in res.stdout


def test_strict_json_writes_no_non_finite_number(tmp_path: Path) -> None:
    import math

    from bridge.files import write_json
    from bridge.plants.faults import Fault

    write_json(tmp_path / "x.json", {"faults": [Fault("rft", "loe", 1.0, magnitude=0.5).__dict__],
                                     "nan": math.nan, "t": (1.0, -math.inf)})
    data = json.loads((tmp_path / "x.json").read_text(), parse_constant=lambda c: 1 / 0)
    assert data == {"faults": [{"surface": "rft", "kind": "loe", "onset_s": 1.0, "end_s": None,
                                "magnitude": 0.5, "ramp_s": 0.0}], "nan": None,
                    "t": [1.0, None]}
