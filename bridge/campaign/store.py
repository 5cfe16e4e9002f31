"""A campaign's directory: what is recorded, and how it survives a killed driver.

    DIR/campaign.json        the spec, the versions, start and end, the counts
    DIR/journal.jsonl        each finished run, one JSON line, written as it arrives
    DIR/runs.parquet/        part files (pyarrow), read as one dataset
    DIR/series/<id>.parquet  time series of the chosen runs

A run's row goes to the journal the moment the driver has it (one write, flushed), so a
driver killed with SIGKILL loses only the runs in flight. Rows move from the journal into
a new part file every :data:`PART_ROWS` rows and at the end (the part is written to a
temporary name and renamed, then the journal is emptied); reading takes the parts and
the journal and keeps each run id once, so a kill between the two steps duplicates
nothing.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import math
import os
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from bridge.campaign.plan import axes_types
from bridge.flight.run_metrics import SCALES, scale_key
from bridge.inputs import InputError

PART_ROWS = 200

def _arrow(annotation: str) -> pa.DataType:
    """The Parquet type of a record field's annotation (a dict is stored as JSON)."""
    base = annotation.split("|")[0].strip()
    types = {"str": pa.string(), "float": pa.float64(), "int": pa.int64(), "bool": pa.bool_()}
    if base.startswith("dict"):
        return pa.string()
    if base not in types:
        raise TypeError(f"no Parquet column for a field of type {annotation!r}")
    return types[base]


AXES = [(name, _arrow(t)) for name, t in axes_types().items()]
"""The run's axes, one column per field of :class:`RunSpec` and of its flight."""
RUN = [("status", pa.string()), ("error", pa.string()), ("wall_s", pa.float64()),
       ("worker", pa.string()), ("retries", pa.int64())]
METRICS = ([("frames", pa.int64()), ("detected", pa.bool_()), ("td_s", pa.float64()),
            ("delay_s", pa.float64()), ("false_alarm", pa.bool_()),
            ("peak_ratio_before", pa.float64())]
           + [(scale_key(s), pa.float64()) for s in SCALES]
           + [(f"{m}_err_{ax}_deg", pa.float64()) for ax in ("bank", "aoa", "beta")
              for m in ("rms", "max", "final")]
           + [("saturated_fraction", pa.float64()), ("peak_deflection_deg", pa.float64()),
              ("recovered", pa.bool_()), ("diverged", pa.bool_()),
              ("diverged_why", pa.string()), ("isolated_surface", pa.string()),
              ("isolation_right", pa.bool_()), ("isolation_s", pa.float64()),
              ("isolated_class", pa.string()), ("isolated_wrong_frames", pa.int64())]
           + [(f"run_{m}_err_{ax}_deg", pa.float64()) for ax in ("bank", "aoa", "beta")
              for m in ("rms", "max")]
           + [("max_beta_reversal_deg", pa.float64()), ("mach0", pa.float64()),
              ("mach_min", pa.float64()), ("mach_max", pa.float64()),
              ("alt_min_m", pa.float64()), ("cmd_rate_rms_deg_s", pa.float64()),
              ("cmd_at_rate_limit", pa.float64()), ("cmd_travel_deg_s", pa.float64())]
           + [(f"law_rms_err_{ax}_deg", pa.float64()) for ax in ("bank", "aoa", "beta")])
SCHEMA = pa.schema(AXES + RUN + METRICS)
METRIC_NAMES = [n for n, _ in METRICS]
"""What a rerun must reproduce exactly (the run's own figures)."""
VOLATILE = ("wall_s", "worker", "retries")
"""Columns that differ between engines and runs of the same id."""


def versions() -> dict[str, str]:
    """What a run's result depends on besides its parameters: the flight code, the
    aircraft data and JSBSim."""
    import bridge
    import x33ftc_ctrl
    from x33ftc_ctrl.data.aircraft import load_vehicle

    ctrl_dir, bridge_dir = Path(x33ftc_ctrl.__file__).parent, Path(bridge.__file__).parent
    h = hashlib.sha256()
    # the flight software (all five wings), the ground floor (plants, faults, the flight
    # record, the link model, the run metrics), the closed loop and the campaign's runner
    code = (sorted(ctrl_dir.rglob("*.py")) + sorted((bridge_dir / "plants").glob("*.py"))
            + sorted((bridge_dir / "flight").glob("*.py"))
            + [bridge_dir / "experiments" / "loop.py", bridge_dir / "campaign" / "runner.py"])
    for p in code:
        name = p.relative_to(bridge_dir.parent).as_posix()
        h.update(name.encode() + b"\0" + p.read_bytes())
    a = hashlib.sha256()
    data = load_vehicle().root / "aircraft" / "x33"
    for p in sorted(data.rglob("*")):  # the sensor profiles' folders too
        if p.is_file():
            a.update(p.relative_to(data).as_posix().encode() + b"\0" + p.read_bytes())
    import jsbsim

    try:
        pkg = importlib.metadata.version("x33ftc")
    except importlib.metadata.PackageNotFoundError:
        pkg = "unknown"
    return {"code": h.hexdigest()[:16], "aircraft": a.hexdigest()[:16],
            "jsbsim": str(jsbsim.__version__), "x33ftc": pkg, "lock": lock_hash()}


def lock_hash() -> str:
    """The hash of the lock the environment was installed from (uv.lock beside the sources;
    "none" for an installation without one): every package version a result rests on."""
    import bridge

    lock = Path(bridge.__file__).resolve().parent.parent / "uv.lock"
    return hashlib.sha256(lock.read_bytes()).hexdigest()[:16] if lock.is_file() else "none"


def clean(v: Any) -> Any:
    """JSON has no NaN: a non-finite float is recorded as null."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


class DamagedPartError(InputError):
    """A part of ``runs.parquet`` cannot be read."""

    def __init__(self, out: Path, damaged: list[tuple[Path, str]]) -> None:
        self.damaged = damaged
        names = ", ".join(f"{p.relative_to(out)} ({why})" for p, why in damaged)
        super().__init__(f"{out}: damaged result part(s): {names}; `x33-sitl campaign run"
                         f" SPEC --out {out}` (a resume) sets them aside as *.damaged and"
                         " flies their runs again")


class Store:
    def __init__(self, out: Path) -> None:
        self.out = out
        self.parts = out / "runs.parquet"
        self.journal_path = out / "journal.jsonl"
        self.series = out / "series"
        self._journal: Any = None
        self._pending = 0

    # -- reading -------------------------------------------------------------------------------
    def part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet")) if self.parts.is_dir() else []

    def _read_parts(self) -> tuple[list[dict[str, Any]], list[tuple[Path, str]]]:
        """Every row of the readable parts, and the damaged parts with what is wrong."""
        rows: list[dict[str, Any]] = []
        damaged: list[tuple[Path, str]] = []
        for part in self.part_files():
            try:
                rows += pq.read_table(part, schema=SCHEMA).to_pylist()
            except (pa.ArrowException, OSError, ValueError) as exc:
                damaged.append((part, str(exc).splitlines()[0] if str(exc) else repr(exc)))
        return rows, damaged

    def damaged_parts(self) -> list[tuple[Path, str]]:
        return self._read_parts()[1]

    def set_aside_damaged(self) -> list[Path]:
        """Move each unreadable part to ``<part>.damaged`` beside it (its bytes are kept);
        its runs are then no longer recorded, so a resume flies them again."""
        moved = []
        for part, _ in self.damaged_parts():
            target = part.with_name(part.name + ".damaged")
            os.replace(part, target)
            moved.append(target)
        return moved

    def rows(self) -> list[dict[str, Any]]:
        """Every recorded run once (parts first, then the journal), in campaign order. A
        damaged part is refused by name (:class:`DamagedPartError`)."""
        seen: dict[str, dict[str, Any]] = {}
        part_rows, damaged = self._read_parts()
        if damaged:
            raise DamagedPartError(self.out, damaged)
        for row in part_rows:
            seen.setdefault(row["run_id"], row)
        if self.journal_path.exists():
            for line in self.journal_path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut by a kill mid-write: that run is run again
                seen.setdefault(row["run_id"], row)
        return sorted(seen.values(), key=lambda r: r["index"])

    def table(self) -> pa.Table:
        return pa.Table.from_pylist(self.rows(), schema=SCHEMA)

    # -- writing -------------------------------------------------------------------------------
    def open(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        self.parts.mkdir(exist_ok=True)
        self._pending = (len(self.journal_path.read_text().splitlines())
                         if self.journal_path.exists() else 0)
        self._journal = self.journal_path.open("a")

    def record(self, row: dict[str, Any]) -> None:
        full = {name: clean(row.get(name)) for name in SCHEMA.names}
        self._journal.write(json.dumps(full) + "\n")
        self._journal.flush()
        self._pending += 1
        if self._pending >= PART_ROWS:
            self.compact()

    def compact(self) -> None:
        """Journal rows not yet in a part become a new part file; the journal empties."""
        if self._journal is not None:
            self._journal.flush()
        recorded = {row["run_id"] for row in self._read_parts()[0]}
        fresh: dict[str, dict[str, Any]] = {}
        if self.journal_path.exists():
            for line in self.journal_path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if row["run_id"] not in recorded:
                    fresh.setdefault(row["run_id"], row)
        if fresh:
            # past every part's number, set-aside ones included: a name is never reused
            n = 1 + max((int(q.name[5:10]) for q in self.parts.glob("part-*")
                         if q.name[5:10].isdigit()), default=-1)
            tmp = self.parts / f".part-{n:05d}.tmp"
            pq.write_table(pa.Table.from_pylist(list(fresh.values()), schema=SCHEMA), tmp)
            os.replace(tmp, self.parts / f"part-{n:05d}.parquet")
        if self._journal is not None:
            self._journal.close()
        self.journal_path.write_text("")
        self._journal = self.journal_path.open("a")
        self._pending = 0

    def close(self) -> None:
        if self._journal is not None:
            self.compact()
            self._journal.close()
            self._journal = None
        if self.journal_path.exists() and not self.journal_path.read_text():
            self.journal_path.unlink()

    def write_series(self, run_id: str, cols: list[str], data: Any) -> Path:
        self.series.mkdir(parents=True, exist_ok=True)
        p = self.series / f"{run_id}.parquet"
        tmp = self.series / f".{run_id}.tmp"
        pq.write_table(pa.table({c: data[:, i] for i, c in enumerate(cols)}), tmp)
        os.replace(tmp, p)
        return p
