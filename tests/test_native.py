"""The mypyc-compiled control law (``make`` builds it) against the interpreted sources:
the same paper case gives bit-identical histories, and stale extensions are refused."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import x33ftc_ctrl

ROOT = Path(__file__).resolve().parent.parent

_PROBE = """
import hashlib, sys
import x33ftc_ctrl, x33ftc_ctrl.law.controller as c
from bridge.experiments.paper import run_case
from bridge.flight.record import Sensors
from bridge.flight.spec import paper_flight
from x33ftc_ctrl.data.config import Config
spec = paper_flight(duration_s=12.0, physics_ratio=2, sensors=Sensors(sys.argv[3], 5))
cfg = Config().with_overrides(controller={"allocation": sys.argv[2]})
res = run_case(sys.argv[1], cfg, spec, "fault_ftc", True, True)
print(c.__file__)
print(res.summary["detection_time_s"])
print(hashlib.sha256(res.data.tobytes()).hexdigest())
"""


def _probe(plant: str, pure: bool, allocation: str, sensors: str) -> list[str]:
    env = {**os.environ, "X33FTC_PURE": "1" if pure else "0"}
    out = subprocess.run([sys.executable, "-c", _PROBE, plant, allocation, sensors], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=300, check=True)
    return out.stdout.split()


@pytest.mark.parametrize(("plant", "allocation", "sensors"),
                         [("rigid", "pseudo-inverse", "ideal"),
                          ("jsbsim", "pseudo-inverse", "ideal"),
                          ("jsbsim", "wls", "ideal"),
                          ("jsbsim", "pseudo-inverse", "tactical")])
def test_compiled_and_interpreted_runs_are_identical(plant: str, allocation: str,
                                                     sensors: str) -> None:
    """The last case flies a noisy profile: the shaping, N3 and the first surface's
    integral (I1) compiled."""
    if "law.controller" not in x33ftc_ctrl.COMPILED:
        pytest.skip("x33ftc_ctrl is not compiled here (make native builds it)")
    compiled = _probe(plant, False, allocation, sensors)
    pure = _probe(plant, True, allocation, sensors)
    assert compiled[0].endswith(".so") and pure[0].endswith("controller.py")
    if plant == "jsbsim" and sensors == "ideal":
        assert 10.0 < float(compiled[1]) < 10.5
    assert compiled[1:] == pure[1:]


def test_a_stale_extension_is_refused(tmp_path: Path) -> None:
    """A source newer than its compiled module: the package will not import it."""
    pkg = tmp_path / "x33ftc_ctrl"
    (pkg / "law").mkdir(parents=True)
    (pkg / "__init__.py").write_text((ROOT / "x33ftc_ctrl" / "__init__.py").read_text())
    (pkg / "law" / "__init__.py").write_text("")
    ext = pkg / "law" / "dsc.cpython-311-x86_64-linux-gnu.so"
    ext.write_bytes(b"")
    src = pkg / "law" / "dsc.py"
    src.write_text("X = 1\n")
    os.utime(ext, (1_000_000, 1_000_000))
    env = {**os.environ, "X33FTC_PURE": "0", "PYTHONPATH": str(tmp_path)}
    r = subprocess.run([sys.executable, "-c", "import x33ftc_ctrl"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0
    assert "older than their sources: law.dsc" in r.stderr and "build_native" in r.stderr
    # with X33FTC_PURE=1 the source is imported instead
    env["X33FTC_PURE"] = "1"
    r = subprocess.run([sys.executable, "-c", "import x33ftc_ctrl.law.dsc as d; print(d.X)"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "1"


def _records_built_whole() -> list[tuple[str, int, str, int]]:
    """Every ``tuple.__new__(Record, (...))`` in the flight software and the rig: module,
    line, record, fields."""
    import ast

    out = []
    for path in sorted([*(ROOT / "x33ftc_ctrl").rglob("*.py"), *(ROOT / "bridge").rglob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "__new__" and isinstance(node.func.value, ast.Name)
                    and node.func.value.id == "tuple"):
                cls, fields = node.args
                assert isinstance(cls, ast.Name) and isinstance(fields, ast.Tuple), (
                    f"{path.name}:{node.lineno}: a record is built from a name and a tuple")
                assert not any(isinstance(e, ast.Starred) for e in fields.elts)
                module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
                out.append((module, node.lineno, cls.id, len(fields.elts)))
    return out


def test_records_built_without_their_constructor_have_every_field() -> None:
    """The per-frame NamedTuples are built as ``tuple.__new__(Record, (...))``: compiled,
    a NamedTuple's own constructor is an interpreted call (about 0.3-0.8 us each), this is
    not; the rig's per-frame records (the plant's state, the sensors', the wire's) are
    built the same way. It also skips the arity check and the defaults, so this test is
    that check."""
    import importlib

    built = _records_built_whole()
    assert len(built) >= 25  # the control law's steps, the codec, the allocation, the plant
    for module, line, name, n in built:
        cls = getattr(importlib.import_module(module), name)
        assert issubclass(cls, tuple) and hasattr(cls, "_fields"), f"{module}:{line} {name}"
        assert n == len(cls._fields), (
            f"{module}:{line}: {name} has {len(cls._fields)} fields, built"
            f" with {n}")
