"""A campaign's progress: runs done and failed, rate and ETA, on every engine.

With a terminal, a tqdm bar updates in place; without one (CI, a log file) a line every
:data:`LINE_EVERY_S` seconds and at the end.
"""

from __future__ import annotations

import sys
import time
from typing import Any

LINE_EVERY_S = 10.0


class Progress:
    def __init__(self, total: int, already: int, quiet: bool = False) -> None:
        self.total, self.already = total, already
        self.n = already
        self.failed = 0
        self.retries = 0
        self.quiet = quiet
        self.t0 = time.perf_counter()
        self._last_line = self.t0
        self.bar: Any = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=already, unit="run", dynamic_ncols=True,
                            desc="campaign")
        elif not quiet and already:
            print(f"campaign: {already} of {total} runs already recorded", file=sys.stderr,
                  flush=True)

    def done(self, row: dict[str, Any]) -> None:
        self.n += 1
        if row.get("status") != "ok":
            self.failed += 1
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, retries=self.retries, refresh=False)
        elif not self.quiet:
            now = time.perf_counter()
            if now - self._last_line >= LINE_EVERY_S or self.n == self.total:
                self._last_line = now
                print(self.line(), file=sys.stderr, flush=True)

    def retry(self) -> None:
        self.retries += 1

    def line(self) -> str:
        el = time.perf_counter() - self.t0
        new = self.n - self.already
        rate = new / el if el > 0 else 0.0
        eta = (self.total - self.n) / rate if rate > 0 else float("nan")
        return (f"campaign: {self.n}/{self.total} runs, {self.failed} failed,"
                f" {self.retries} retries, {rate:.2f} runs/s, ETA {eta:.0f} s")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
