"""Run by tests/test_campaign.py: a process-pool worker dies holding the result queue's lock
while another worker has a result to send, in a pool made as the campaign driver makes it
(inside its SIGTERM-as-interrupt handler, which the workers inherit). With the driver's
clean-up of a broken pool this script exits; without it (``--no-clean-up``) the pool's
SIGTERM only interrupts the blocked worker, which blocks again on the same lock, and
CPython 3.11 spins at exit for ever."""

from __future__ import annotations

import gc
import multiprocessing.queues
import os
import signal
import sys
import time
from concurrent.futures import ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bridge.campaign.driver import _kill_workers, _sigterm_as_interrupt

FLAG = Path(sys.argv[1])


def hold_the_lock_and_die() -> None:
    for q in [o for o in gc.get_objects() if type(o) is multiprocessing.queues.SimpleQueue]:
        q._wlock.acquire()  # the result queue's write lock (the call queue is not simple)
    FLAG.write_text("held")
    os.kill(os.getpid(), signal.SIGKILL)


def answer_after_the_other_holds_it() -> int:
    while not FLAG.exists():  # an event: the other worker holds the lock
        time.sleep(0.01)
    return 1  # its result can never be sent: the lock's holder is dead


if __name__ == "__main__":
    with _sigterm_as_interrupt():
        ex = ProcessPoolExecutor(2)
        a = ex.submit(answer_after_the_other_holds_it)
        b = ex.submit(hold_the_lock_and_die)
        wait([a, b])
        assert isinstance(b.exception(), BrokenProcessPool), b.exception()
        if "--no-clean-up" not in sys.argv:
            _kill_workers(ex)
        ex.shutdown(wait=False, cancel_futures=True)
    print("exiting", flush=True)
