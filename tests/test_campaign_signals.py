"""Ctrl-C (SIGINT) in every phase of a campaign, decided by events, never by speed.

A real process pool runs the tiny campaign of ``tests.test_campaign``; its one worker is
held at a gate (a multiprocessing event) before a chosen job, and the signal is sent only
once the worker has reached it. What the driver has recorded when the signal arrives is
therefore known exactly:
- during the runs (after two): 2 runs recorded, ``interrupted``, exit 130;
- after the last run, while the chosen time series are flown: every run recorded,
  ``interrupted``, exit 130, and the rerun writes the series and says ``complete``;
- while the record is being closed: the signal is ignored, the record is whole.
The command line is checked once with its worker stopped (SIGSTOP) after two runs."""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import selectors
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import pytest

from bridge.campaign import driver
from bridge.campaign.driver import Engine, run_campaign
from bridge.campaign.spec import load_campaign
from bridge.campaign.store import Store
from tests.test_campaign import ROOT, _comparable, _pool_workers, _spec, _wait_for_runs
from tests.test_campaign import reference as _reference

reference = _reference  # the uninterrupted tiny campaign (a fixture of tests.test_campaign)

_GATE: dict[str, Any] = {}


def _gate_init(hold: Any, reached: Any, after: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as the driver's own pool workers do
    _GATE.update(hold=hold, reached=reached, after=after, jobs=0)


def _gated(fn: Callable[..., Any], *args: Any) -> Any:
    _GATE["jobs"] += 1
    if _GATE["jobs"] > _GATE["after"]:
        _GATE["reached"].set()
        _GATE["hold"].wait()
    return fn(*args)


class GatedPool(ProcessPoolExecutor):
    """One worker that holds every job after the first ``after`` until ``hold`` is set."""

    def __init__(self, after: int) -> None:
        ctx = mp.get_context("fork")
        self.hold, self.reached = ctx.Event(), ctx.Event()
        super().__init__(1, mp_context=ctx, initializer=_gate_init,
                         initargs=(self.hold, self.reached, after))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        return super().submit(_gated, fn, *args)


def _release(pool: GatedPool) -> None:
    """Let the held worker go and wait until the pool, its worker and its threads are gone:
    a later pool forks its workers from this process, and a fork while another pool's
    threads hold their locks can leave the new worker blocked on one for ever (seen under
    load: the rerun's worker waiting on a lock no thread would release)."""
    pool.hold.set()
    pool.shutdown(wait=True, cancel_futures=True)


@pytest.fixture
def gated() -> Iterator[Callable[[int], tuple[Engine, GatedPool]]]:
    pools: list[GatedPool] = []

    def make(after: int) -> tuple[Engine, GatedPool]:
        pool = GatedPool(after)
        pools.append(pool)
        return Engine("gated pool", 1, lambda: pool, (BrokenProcessPool,)), pool

    yield make
    for pool in pools:
        _release(pool)


def _sigint_when_reached(pool: GatedPool) -> threading.Thread:
    def go() -> None:
        if pool.reached.wait(timeout=600):
            os.kill(os.getpid(), signal.SIGINT)

    th = threading.Thread(target=go, daemon=True)
    th.start()
    return th


def _meta(out: Path) -> dict[str, Any]:
    meta: dict[str, Any] = json.loads((out / "campaign.json").read_text())
    return meta


def test_ctrl_c_during_the_runs_keeps_what_is_recorded_and_the_rerun_goes_on(
        reference: Path, tmp_path: Path, gated: Any) -> None:
    camp = load_campaign(str(_spec(tmp_path)))
    engine, pool = gated(2)
    th = _sigint_when_reached(pool)
    out = tmp_path / "out"
    assert run_campaign(camp, out, engine, None, 2, quiet=True) == 130
    th.join(timeout=60)
    _release(pool)
    meta = _meta(out)
    assert meta["status"] == "interrupted" and meta["counts"]["runs"] == 2
    assert not (out / "journal.jsonl").exists()  # compacted into a part file
    assert not (out / "series").exists()
    assert run_campaign(camp, out, driver.pool_engine(1), None, 2, quiet=True) == 0
    assert _meta(out)["status"] == "complete"
    assert _comparable(out) == _comparable(reference)


def test_ctrl_c_after_the_last_run_keeps_every_run_and_the_rerun_writes_the_series(
        reference: Path, tmp_path: Path, gated: Any) -> None:
    camp = load_campaign(str(_spec(tmp_path)))
    engine, pool = gated(len(camp.runs))  # held at the first time-series job
    th = _sigint_when_reached(pool)
    out = tmp_path / "out"
    assert run_campaign(camp, out, engine, None, 2, quiet=True) == 130
    th.join(timeout=60)
    _release(pool)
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
    assert run_campaign(camp, out, driver.pool_engine(1), None, 2, quiet=True) == 0
    assert sent
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    meta = _meta(out)
    assert meta["status"] == "complete" and meta["counts"]["runs"] == len(camp.runs)
    assert not (out / "journal.jsonl").exists()
    assert _comparable(out) == _comparable(reference)


def test_the_command_line_exits_130_on_ctrl_c(tmp_path: Path) -> None:
    """Its one pool worker is stopped (SIGSTOP) once two runs are recorded, so no run can
    end between that and the signal; it goes on once the driver has said it stops."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "bridge.cli", "campaign", "run", str(_spec(tmp_path)),
           "--out", str(out), "--workers", "1"]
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
