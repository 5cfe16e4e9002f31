"""Compile the controller's hot modules with mypyc, in place (``make`` runs this).

The same sources run interpreted or compiled; the compiled extension modules sit next to
the ``.py`` files (``x33ftc_ctrl/<module>.cpython-*.so``, ignored by git) and take
precedence on import. ``x33ftc_ctrl/__init__.py`` refuses stale ones (a source newer than
its extension) with a message naming this script, and ``X33FTC_PURE=1`` makes the package
import its sources instead.

Usage: ``python tools/build_native.py`` (build), ``--clean`` (remove the extensions) or
``--sources`` (list the compiled sources, for make).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "x33ftc_ctrl"
# the per-frame path: control law, tables, codec, log buffer
MODULES = ("vec", "kinematics", "dsc", "fdo", "ftc", "allocation", "vehicle", "controller",
           "wire", "binlog", "wls", "fdi", "steplog", "actuator", "path", "command", "forces",
           "reallocation")


def compiled_files() -> list[Path]:
    pkg = ROOT / PACKAGE
    out = [p for m in MODULES for p in pkg.glob(f"{m}.*.so")]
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
    setup(
        name="x33ftc-native",
        packages=[],
        py_modules=[],
        ext_modules=mypycify(
            [f"{PACKAGE}/{m}.py" for m in MODULES], opt_level="3", group_name=PACKAGE,
        ),
        script_args=["build_ext", "--inplace", "--build-temp", "build/native",
                     "--build-lib", "build/native-lib"],
    )
    built = compiled_files()
    # build_ext copies an up-to-date extension with its old mtime; these were all built
    # from the sources just read, so stamp them now for the package's staleness check
    for p in built:
        os.utime(p)
    if len(built) != len(MODULES) + 1:
        sys.exit(f"build_native: expected {len(MODULES) + 1} extension files, found "
                 f"{[p.name for p in built]}")
    print(f"compiled {len(MODULES)} modules of {PACKAGE} with mypyc")


if __name__ == "__main__":
    if sys.argv[1:] == ["--clean"]:
        clean()
    elif sys.argv[1:] == ["--sources"]:
        print(" ".join(f"{PACKAGE}/{m}.py" for m in MODULES))
    elif sys.argv[1:]:
        sys.exit(f"usage: {sys.argv[0]} [--clean] (got {sys.argv[1:]})")
    else:
        build()
