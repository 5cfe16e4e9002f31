"""Run by tests/test_campaign_signals.py: a campaign on a real process pool whose one worker
is held at a gate (a multiprocessing event) before every job after the first ``AFTER``,
in a process of its own, so that the SIGINT the test sends it and whatever that leaves
behind end with it.

    python tests/campaign_gate.py SPEC OUT AFTER REACHED

Once the worker reaches the gate it creates the file REACHED; the test then sends this
process SIGINT. When the campaign returns, the gate opens, the pool is shut down whole,
and the process exits with the campaign's exit code.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import sys
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bridge.campaign.driver import Engine, run_campaign
from bridge.campaign.plan import load_campaign

_GATE: dict[str, Any] = {}


def _gate_init(hold: Any, reached: str, after: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as the driver's own pool workers do
    _GATE.update(hold=hold, reached=reached, after=after, jobs=0)


def _gated(fn: Callable[..., Any], *args: Any) -> Any:
    _GATE["jobs"] += 1
    if _GATE["jobs"] > _GATE["after"]:
        Path(_GATE["reached"]).write_text(str(_GATE["jobs"]))
        _GATE["hold"].wait()
    return fn(*args)


class GatedPool(ProcessPoolExecutor):
    def __init__(self, after: int, reached: Path) -> None:
        ctx = mp.get_context("fork")
        self.hold = ctx.Event()
        super().__init__(1, mp_context=ctx, initializer=_gate_init,
                         initargs=(self.hold, str(reached), after))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        return super().submit(_gated, fn, *args)


def main() -> int:
    # a process started in the background by a shell inherits SIGINT ignored, and Python
    # then keeps ignoring it: take Ctrl-C as a terminal gives it, whatever started us
    signal.signal(signal.SIGINT, signal.default_int_handler)
    spec, out, after, reached = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    pool = GatedPool(after, Path(reached))
    engine = Engine("gated pool", 1, lambda: pool, (BrokenProcessPool,))
    try:
        rc = run_campaign(load_campaign(spec), out, engine, None, 2, quiet=True)
    finally:
        pool.hold.set()
        pool.shutdown(wait=True, cancel_futures=True)
    print(f"campaign exit {rc}", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
