"""The rig's output files: an output folder checked before anything is flown
(:func:`writable_dir`), and its JSON files (``summary.json``, ``loop.json``, ``events.json``,
...) as strict JSON: a non-finite number (a fault with no end, ``end_s = inf``; a rate of an
empty run) is written as ``null``, never as ``Infinity`` or ``NaN``, which strict readers
refuse."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def strict(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by None, tuples as lists, numpy scalars
    and arrays as Python numbers and lists, anything else JSON cannot hold as its str."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    if isinstance(obj, dict):
        return {str(k): strict(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [strict(v) for v in obj]
    tolist = getattr(obj, "tolist", None)  # numpy scalars and arrays
    if callable(tolist):
        return strict(tolist())
    return str(obj)


def dumps(obj: Any, indent: int | None = 2) -> str:
    return json.dumps(strict(obj), indent=indent, allow_nan=False)


def write_json(path: Path, obj: Any, indent: int | None = 2) -> None:
    path.write_text(dumps(obj, indent) + "\n")


def writable_dir(out: Path, what: str = "--out") -> Path:
    """``out`` created if need be and shown to be writable, or a ValueError naming it."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".x33ftc-write-check"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"{what} {out}: cannot write there ({exc.strerror or exc})") from None
    return out
