"""Controller side of x33ftc: the flight software, in five wings.

- :mod:`x33ftc_ctrl.law`: the control law, pure functions of NamedTuples (kinematics, FDO,
  DSC, FTC, isolation, allocation), the vehicle's per-frame tables and the controller shell;
- :mod:`x33ftc_ctrl.codec`: the bytes of each frame (the MAVLink 2 contract with the flight
  model, the binary per-frame log);
- :mod:`x33ftc_ctrl.link`: the MAVLink commands between the two processes, the UDP sockets,
  the lockstep waits, the cycle trace;
- :mod:`x33ftc_ctrl.process`: the ``x33ftc-ctrl`` process, what both processes do alike,
  and the ground-station side (:mod:`x33ftc_ctrl.process.gcs`);
- :mod:`x33ftc_ctrl.data`: what the controller is given: the aircraft reader, the sensor
  profiles, the configuration and its command profile.

``law`` and ``codec`` are the per-frame path: the native build compiles every module in
them (``WINGS`` in tools/build_native.py), and neither imports ``link`` or ``process`` (an
import-linter contract). The package imports neither ``jsbsim`` nor ``bridge``; vehicle data
comes from ``aircraft/x33`` through :mod:`x33ftc_ctrl.data.aircraft`.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

_HERE = Path(__file__).resolve().parent


def _extensions() -> dict[str, Path]:
    """Compiled extension modules by dotted name below the package (``law.dsc``)."""
    out: dict[str, Path] = {}
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        for p in _HERE.rglob(f"*{suffix}"):
            stem = p.name[: -len(suffix)]
            if "." not in stem:
                out.setdefault(".".join((*p.parent.relative_to(_HERE).parts, stem)), p)
    return out


def _source(name: str) -> Path:
    return _HERE.joinpath(*name.split(".")).with_suffix(".py")


class _SourceFirst(importlib.abc.MetaPathFinder):
    """Finds ``x33ftc_ctrl.<wing>.<module>`` as its source even where an extension exists."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        pkg, _, name = fullname.partition(".")
        if pkg != __name__ or not name:
            return None
        src = _source(name)
        return importlib.util.spec_from_file_location(fullname, src) if src.is_file() else None


PURE = os.environ.get("X33FTC_PURE", "") not in ("", "0")
if PURE:
    sys.meta_path.insert(0, _SourceFirst())
    COMPILED: tuple[str, ...] = ()
else:
    _ext = _extensions()
    _stale = sorted(
        n for n, p in _ext.items()
        if _source(n).is_file() and _source(n).stat().st_mtime > p.stat().st_mtime
    )
    if _stale:
        raise ImportError(
            f"compiled x33ftc_ctrl modules are older than their sources: {', '.join(_stale)}; "
            "rebuild with `python tools/build_native.py` (make does), remove them with "
            "`python tools/build_native.py --clean`, or set X33FTC_PURE=1"
        )
    COMPILED = tuple(sorted(_ext))
    """Modules running as mypyc-compiled extensions (empty when interpreted)."""
