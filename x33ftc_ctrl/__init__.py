"""Controller side of x33ftc: the flight software (kinematics, FDO, DSC, FTC, allocation).

Imports neither ``jsbsim`` nor ``bridge``; vehicle data comes from ``aircraft/x33`` through
:mod:`x33ftc_ctrl.vehicle`.
"""

# The hot modules may be compiled in place with mypyc (tools/build_native.py, run by
# ``make``). An extension module shadows its source on import, so a stale one (its source
# edited since) is refused here rather than silently run; X33FTC_PURE=1 imports the sources.
# Compiled, three things still go through the interpreter, and the per-frame code avoids
# them: a NamedTuple's own constructor (records are built whole, ``tuple.__new__(Record,
# (...))``; tests/test_native.py checks each has all its fields), a native class's
# ``__call__`` (the models are called as ``.at``), and a module global not marked ``Final``.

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
    out: dict[str, Path] = {}
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        for p in _HERE.glob(f"*{suffix}"):
            name = p.name[: -len(suffix)]
            if "." not in name:
                out.setdefault(name, p)
    return out


class _SourceFirst(importlib.abc.MetaPathFinder):
    """Finds ``x33ftc_ctrl.<module>`` as its ``.py`` source even where an extension exists."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        pkg, _, name = fullname.partition(".")
        if pkg != __name__ or "." in name or not name:
            return None
        src = _HERE / f"{name}.py"
        return importlib.util.spec_from_file_location(fullname, src) if src.is_file() else None


PURE = os.environ.get("X33FTC_PURE", "") not in ("", "0")
if PURE:
    sys.meta_path.insert(0, _SourceFirst())
    COMPILED: tuple[str, ...] = ()
else:
    _ext = _extensions()
    _stale = sorted(
        n for n, p in _ext.items()
        if (_HERE / f"{n}.py").is_file() and (_HERE / f"{n}.py").stat().st_mtime > p.stat().st_mtime
    )
    if _stale:
        raise ImportError(
            f"compiled x33ftc_ctrl modules are older than their sources: {', '.join(_stale)}; "
            "rebuild with `python tools/build_native.py` (make does), remove them with "
            "`python tools/build_native.py --clean`, or set X33FTC_PURE=1"
        )
    COMPILED = tuple(sorted(_ext))
    """Modules running as mypyc-compiled extensions (empty when interpreted)."""
