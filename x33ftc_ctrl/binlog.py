"""A per-frame log that costs the loop almost nothing: float64 rows appended to a binary
file, flushed every ``flush_rows`` rows (memory stays flat), turned into CSV on close.

The CSV uses ``%.17g``, which reads back to the same float64 bit for bit. ``scales``
multiplies each column on the way to CSV (radians to degrees, say), so the loop stores raw
values. If the process dies without closing, ``<csv>.f64`` holds every flushed row
(little-endian float64, row-major, len(columns) per row); :func:`convert` turns it into CSV.
"""

from __future__ import annotations

import json
from array import array
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np


class BinaryLog:
    def __init__(self, csv_path: Path, columns: Sequence[str],
                 scales: Sequence[float] | None = None, flush_rows: int = 250) -> None:
        self.csv_path = Path(csv_path)
        self.raw_path = self.csv_path.with_suffix(self.csv_path.suffix + ".f64")
        self.columns = list(columns)
        self.scales = list(scales) if scales is not None else [1.0] * len(self.columns)
        if len(self.scales) != len(self.columns):
            raise ValueError("one scale per column is required")
        self.raw_path.with_suffix(".json").write_text(json.dumps(
            {"columns": self.columns, "scales": self.scales}))
        self._fh = self.raw_path.open("wb")
        self._buf = array("d")
        self._limit = flush_rows * len(self.columns)
        self.rows = 0

    def append(self, values: Iterable[float]) -> None:
        n = len(self._buf)
        self._buf.extend(values)
        got = len(self._buf) - n
        if got != len(self.columns):
            del self._buf[n:]
            raise ValueError(f"row of {got} values, expected {len(self.columns)}")
        self.rows += 1
        if len(self._buf) >= self._limit:
            self.flush()

    def flush(self) -> None:
        self._buf.tofile(self._fh)
        self._fh.flush()
        del self._buf[:]

    def close(self) -> None:
        """Flush, write the CSV, remove the binary file."""
        if self._fh.closed:
            return
        self.flush()
        self._fh.close()
        convert(self.raw_path, self.csv_path, self.columns, self.scales)
        self.raw_path.unlink()
        self.raw_path.with_suffix(".json").unlink()


def convert(raw: Path, csv_path: Path, columns: Sequence[str], scales: Sequence[float],
            chunk_rows: int = 20000) -> None:
    """Binary rows to CSV, a chunk at a time (memory stays small for long runs)."""
    width = len(columns)
    k = np.asarray(scales, dtype=float)
    rows = raw.stat().st_size // (8 * width)
    with csv_path.open("w") as fh, raw.open("rb") as src:
        fh.write(",".join(columns) + "\n")
        done = 0
        while done < rows:
            n = min(chunk_rows, rows - done)
            data = np.fromfile(src, dtype="<f8", count=n * width).reshape(n, width) * k
            np.savetxt(fh, data, delimiter=",", fmt="%.17g")
            done += n
