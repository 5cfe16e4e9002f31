"""A load for benchmarks that measure under it: busy processes, started and stopped here."""

from __future__ import annotations

import os
import subprocess
import sys


def cores() -> int:
    return len(os.sched_getaffinity(0))


class Load:
    """``n`` busy processes (a Python loop each) for the ``with`` block; 0: none. They run at
    niceness 0, ordinary work, whatever the niceness of the benchmark that starts them."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.procs: list[subprocess.Popen[bytes]] = []

    def __enter__(self) -> Load:
        self.procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                      for _ in range(self.n)]
        for p in self.procs:
            os.setpriority(os.PRIO_PROCESS, p.pid, 0)
        return self

    def __exit__(self, *exc: object) -> None:
        for p in self.procs:
            p.kill()
            p.wait()
