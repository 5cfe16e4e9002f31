"""Ctrl-C (SIGINT) in every phase of a campaign, decided by events, never by speed.

A real process pool runs the tiny campaign of ``tests.test_campaign`` in a process of its
own (tests/campaign_gate.py); its one worker is held at a gate before a chosen job, and
the signal is sent only once the worker is there. What the driver has recorded when the
signal arrives is therefore known exactly:
- during the runs (after two): 2 runs recorded, ``interrupted``, exit 130;
- after the last run, while the chosen time series are flown: every run recorded,
  ``interrupted``, exit 130, and the rerun writes the series and says ``complete``;
- while the record is being closed: the signal is ignored, the record is whole.
The command line is checked once with its worker stopped (SIGSTOP) after two runs."""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from bridge.campaign import driver
from bridge.campaign.driver import run_campaign
from bridge.campaign.plan import load_campaign
from bridge.campaign.store import Store
from tests.test_campaign import ROOT, _comparable, _pool_workers, _spec, _wait_for_runs
from tests.test_campaign import reference as _reference

reference = _reference  # the uninterrupted tiny campaign (a fixture of tests.test_campaign)


SIGINT_AS_A_TERMINAL = ("import signal, sys; signal.signal(signal.SIGINT,"
                        " signal.default_int_handler); from bridge.cli import main;"
                        " sys.exit(main(sys.argv[1:]))")
"""The command line with Ctrl-C as a terminal gives it. A suite started in the background
by a shell has SIGINT ignored, every child inherits that, and a Python started so keeps
ignoring it: a run of this suite in the background once saw the interrupted campaign
finish all its runs. (tests/campaign_gate.py does the same for itself.)"""


def _meta(out: Path) -> dict[str, Any]:
    meta: dict[str, Any] = json.loads((out / "campaign.json").read_text())
    return meta


def _interrupted_at_gate(tmp: Path, after: int) -> tuple[Path, int]:
    """The tiny campaign in tests/campaign_gate.py, its worker held before job ``after`` + 1,
    SIGINT sent once it is held there; its directory and exit code."""
    out, reached = tmp / "out", tmp / "reached"
    p = subprocess.Popen([sys.executable, str(ROOT / "tests" / "campaign_gate.py"),
                          str(_spec(tmp)), str(out), str(after), str(reached)],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 600  # a bound for a broken run, not a timing
    while not reached.exists() and p.poll() is None and time.monotonic() < end:
        time.sleep(0.01)
    assert reached.exists(), p.communicate(timeout=60)
    # the worker is held, but the last run's row may still be on its way to the driver:
    # wait until the record holds every run before the gate
    def recorded() -> int:
        try:
            return len(Store(out).rows())
        except (OSError, ValueError):  # read while the driver moves its journal
            return 0

    while recorded() < after and p.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    assert recorded() >= after, p.communicate(timeout=60)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=300)
    assert "campaign exit" in stdout, stderr
    return out, p.returncode


def test_ctrl_c_during_the_runs_keeps_what_is_recorded_and_the_rerun_goes_on(
        reference: Path, tmp_path: Path) -> None:
    out, rc = _interrupted_at_gate(tmp_path, 2)
    assert rc == 130
    meta = _meta(out)
    assert meta["status"] == "interrupted" and meta["counts"]["runs"] == 2
    assert not (out / "journal.jsonl").exists()  # compacted into a part file
    assert not (out / "series").exists()
    camp = load_campaign(str(_spec(tmp_path)))
    assert run_campaign(camp, out, driver.pool_engine(1), None, 2, quiet=True) == 0
    assert _meta(out)["status"] == "complete"
    assert _comparable(out) == _comparable(reference)


def test_ctrl_c_after_the_last_run_keeps_every_run_and_the_rerun_writes_the_series(
        reference: Path, tmp_path: Path) -> None:
    camp = load_campaign(str(_spec(tmp_path)))
    out, rc = _interrupted_at_gate(tmp_path, len(camp.runs))  # held at the first series job
    assert rc == 130
    meta = _meta(out)
    assert meta["status"] == "interrupted" and meta["counts"]["runs"] == len(camp.runs)
    assert meta["counts"]["ok"] == len(camp.runs)
    assert not list((out / "series").glob("*.parquet")) if (out / "series").exists() else True
    want = sorted(p.name for p in (reference / "series").glob("*.parquet"))
    assert want
    assert run_campaign(camp, out, driver.pool_engine(1), None, 2, quiet=True) == 0
    assert _meta(out)["status"] == "complete"
    assert sorted(p.name for p in (out / "series").glob("*.parquet")) == want
    assert _comparable(out) == _comparable(reference)


def test_ctrl_c_while_the_record_is_closed_is_ignored(reference: Path, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    camp = load_campaign(str(_spec(tmp_path)))
    sent: list[bool] = []
    compact = Store.compact

    def interrupted_compact(self: Store) -> None:
        os.kill(os.getpid(), signal.SIGINT)  # the signal arrives mid-compaction
        sent.append(True)
        compact(self)

    monkeypatch.setattr(Store, "compact", interrupted_compact)
    out = tmp_path / "out"
    # Ctrl-C as a terminal gives it, also where the suite runs with SIGINT ignored
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert run_campaign(camp, out, driver.pool_engine(1), None, 2, quiet=True) == 0
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, before)
    assert sent
    meta = _meta(out)
    assert meta["status"] == "complete" and meta["counts"]["runs"] == len(camp.runs)
    assert not (out / "journal.jsonl").exists()
    assert _comparable(out) == _comparable(reference)


def test_the_command_line_exits_130_on_ctrl_c(tmp_path: Path) -> None:
    """Its one pool worker is stopped (SIGSTOP) once two runs are recorded, so no run can
    end between that and the signal; it goes on once the driver has said it stops."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-c", SIGINT_AS_A_TERMINAL, "campaign", "run",
           str(_spec(tmp_path)), "--out", str(out), "--workers", "1"]
    p = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE, text=True)
    assert p.stderr is not None
    workers: list[int] = []

    def one_worker() -> bool:
        workers[:] = _pool_workers(p.pid)
        return len(workers) >= 1

    _wait_for_runs(p, out, 2, one_worker)
    assert p.poll() is None and workers
    for w in workers:
        os.kill(w, signal.SIGSTOP)
    try:
        p.send_signal(signal.SIGINT)
        err, end = "", time.monotonic() + 120
        with selectors.DefaultSelector() as sel:
            sel.register(p.stderr, selectors.EVENT_READ)
            while "interrupted" not in err and time.monotonic() < end:
                if sel.select(timeout=1.0):
                    line = p.stderr.readline()
                    if not line:
                        break
                    err += line
    finally:
        for w in workers:
            os.kill(w, signal.SIGCONT)
    rest = p.communicate(timeout=120)[1]
    assert p.returncode == 130, err + rest
    assert "interrupted" in err
    meta = _meta(out)
    assert meta["status"] == "interrupted" and 2 <= meta["counts"]["runs"] < 20
