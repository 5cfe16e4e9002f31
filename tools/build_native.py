"""Compile the controller's per-frame path with mypyc, in place (``make`` runs this).

The build compiles every module of the wings in ``WINGS`` (``x33ftc_ctrl/law/``,
``x33ftc_ctrl/codec/``): the folder is the list. The same sources run interpreted or
compiled; the compiled extension modules sit next to the ``.py`` files
(``x33ftc_ctrl/law/<module>.cpython-*.so``, ignored by git) and take
precedence on import. ``x33ftc_ctrl/__init__.py`` refuses stale ones (a source newer than
its extension) with a message naming this script, and ``X33FTC_PURE=1`` makes the package
import its sources instead.

Usage: ``python tools/build_native.py`` (build), ``--clean`` (remove the extensions),
``--sources`` (list the compiled sources, for make) or ``--explain LOG`` (say what a failed
build's log means: its first error, the cause in one line, and the way on).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "x33ftc_ctrl"
# the wings of the per-frame path: the control law and the vehicle's tables; the frame codec
# and the binary log
WINGS = ("law", "codec")


def sources() -> list[Path]:
    """Every module of the compiled wings, ``__init__`` aside."""
    return sorted(p for w in WINGS for p in (ROOT / PACKAGE / w).glob("*.py")
                  if p.name != "__init__.py")


def compiled_files() -> list[Path]:
    out = [p for w in WINGS for p in (ROOT / PACKAGE / w).glob("*.so")]
    return out + list(ROOT.glob(f"{PACKAGE}__mypyc.*.so"))


def clean() -> None:
    for p in compiled_files():
        p.unlink()
        print(f"removed {p.relative_to(ROOT)}")


def build() -> None:
    from mypyc.build import mypycify
    from setuptools import setup

    os.chdir(ROOT)
    clean()
    srcs = sources()
    setup(
        name="x33ftc-native",
        packages=[],
        py_modules=[],
        ext_modules=mypycify(
            [str(p.relative_to(ROOT)) for p in srcs], opt_level="3", group_name=PACKAGE,
        ),
        script_args=["build_ext", "--inplace", "--build-temp", "build/native",
                     "--build-lib", "build/native-lib"],
    )
    built = compiled_files()
    # build_ext copies an up-to-date extension with its old mtime; these were all built
    # from the sources just read, so stamp them now for the package's staleness check
    for p in built:
        os.utime(p)
    if len(built) != len(srcs) + 1:
        sys.exit(f"build_native: expected {len(srcs) + 1} extension files, found "
                 f"{[p.name for p in built]}")
    print(f"compiled {len(srcs)} modules of {PACKAGE} ({', '.join(WINGS)}) with mypyc")


# what a failed build's first error means, most specific first: (pattern, cause, way on)
_CAUSES = (
    (re.compile(r"^(?P<loc>[\w./-]+\.py):\d+: error: "),
     "mypy, which mypyc compiles with, rejects the typed source; a mypy release other than "
     "the lock's (uv.lock) is the usual reason",
     "reinstall from the lock (`make clean`, then the command again)"),
    (re.compile(r"Python\.h: No such file"),
     "the C compiler finds no Python headers for this interpreter",
     "install the headers (Debian: python3-dev)"),
    (re.compile(r"(command '.*' failed|error: command|unable to execute|gcc: not found)"),
     "no working C compiler",
     "install one (Debian: build-essential)"),
    (re.compile(r"\.c:\d+:\d+: error: "),
     "the C compiler rejects the code mypyc generated",
     "report it with build-native.log"),
    (re.compile(r"No module named '?(mypyc|setuptools)"),
     "mypyc or setuptools is not installed in the environment",
     "reinstall from the lock (`make clean`, then the command again)"),
)


def explain(log_text: str, log_name: str = "build-native.log") -> str:
    """The message for a failed build: its first error, the cause, and the way on."""
    lines = log_text.splitlines()
    found = next(((first, cause, way) for pattern, cause, way in _CAUSES
                  for first in (ln.strip() for ln in lines) if pattern.search(first)), None)
    if found is None:
        errors = [ln.strip() for ln in lines if re.search(r"\berror\b", ln, re.I)]
        found = (errors[0] if errors else (lines[-1].strip() if lines else "(empty log)"),
                 "the build stopped (see the log)", "read the log")
    first, cause, way = found
    return (f"native build failed: {first}\n"
            f"  cause: {cause}\n"
            f"  way on: {way}; or run the same sources interpreted, without the build: "
            f"X33FTC_PURE=1 make run (or make test)\n"
            f"  the whole log: {log_name}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--clean"]:
        clean()
    elif sys.argv[1:2] == ["--explain"] and len(sys.argv) == 3:
        log = Path(sys.argv[2])
        sys.exit(explain(log.read_text(errors="replace") if log.exists() else "", str(log)))
    elif sys.argv[1:] == ["--sources"]:
        print(" ".join(str(p.relative_to(ROOT)) for p in sources()))
    elif sys.argv[1:]:
        sys.exit(f"usage: {sys.argv[0]} [--clean] (got {sys.argv[1:]})")
    else:
        build()
