"""``--trace FILE`` (both processes, lockstep): when each cycle reached each of its points.

The clock is ``CLOCK_MONOTONIC`` in nanoseconds (``time.perf_counter_ns`` on Linux), one
clock for every process of the machine, so the two processes' traces line up: the time from
one process's send to the other's wake-up is the difference of two of their marks. The file
holds int64 rows of ``len(columns)`` marks, one row per cycle (``FILE``), and
``FILE.json`` names the columns. ``bench/lockstep_breakdown.py`` reads both processes'
traces and splits the cycle.
"""

from __future__ import annotations

import json
from array import array
from pathlib import Path

BRIDGE_MARKS = ("start", "encoded", "sent", "rows_written", "arrived", "applied", "stepped")
"""The bridge's frame: start (before the faults), encoded (the state datagram built), sent
(sendto returned), rows_written (the previous frame's truth row and the traffic log, while
the controller works), arrived (the command's datagram read), applied (decoded, commands
set), stepped (JSBSim's steps done)."""
CONTROLLER_MARKS = ("arrived", "decoded", "stepped", "encoded", "sent", "logged")
"""The controller's frame: arrived (the state datagram read), decoded, stepped (the control
law), encoded (the command built), sent (sendto returned), logged (the step's log row)."""


class CycleTrace:
    def __init__(self, path: str | Path, columns: tuple[str, ...]) -> None:
        self.path = Path(path)
        self.columns = columns
        self.marks = array("q")
        """Flat: ``len(columns)`` marks per cycle."""

    def close(self) -> None:
        n = len(self.columns)
        whole = len(self.marks) // n * n  # a cycle cut short by the stop is dropped
        with self.path.open("wb") as fh:
            self.marks[:whole].tofile(fh)
        Path(f"{self.path}.json").write_text(json.dumps({"columns": list(self.columns)}))


def load(path: str | Path) -> tuple[tuple[str, ...], list[list[int]]]:
    """(columns, rows) of a trace file."""
    columns = tuple(json.loads(Path(f"{path}.json").read_text())["columns"])
    flat = array("q")
    flat.frombytes(Path(path).read_bytes())
    n = len(columns)
    return columns, [flat[i:i + n].tolist() for i in range(0, len(flat), n)]
