"""A per-frame log that costs the loop almost nothing: float64 rows appended to a binary
file, flushed every ``flush_rows`` rows (memory stays flat), turned into CSV on close.

The CSV uses ``%.17g``, which reads back to the same float64 bit for bit. ``scales``
multiplies each column on the way to CSV (radians to degrees, say), so the loop stores raw
values. If the process dies without closing, ``<csv>.f64`` holds every flushed row
(little-endian float64, row-major, len(columns) per row); :func:`convert` turns it into CSV.
"""

from __future__ import annotations

import json
import struct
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
        self._row = struct.Struct(f"<{len(self.columns)}d")
        # one preallocated buffer, reused: no allocation per row or per flush
        self._buf = bytearray(self._row.size * flush_rows)
        self._view = memoryview(self._buf)
        self._off = 0
        self.rows = 0

    def append(self, values: Iterable[float]) -> None:
        row = tuple(values)
        if len(row) != len(self.columns):
            raise ValueError(f"row of {len(row)} values, expected {len(self.columns)}")
        self._row.pack_into(self._buf, self._off, *row)
        self._off += self._row.size
        self.rows += 1
        if self._off >= len(self._buf):
            self.flush()

    def flush(self) -> None:
        self._fh.write(self._view[: self._off])
        self._fh.flush()
        self._off = 0

    def close(self) -> None:
        """Flush, write the CSV, remove the binary file."""
        if self._fh.closed:
            return
        self.flush()
        self._fh.close()
        self._view.release()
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
