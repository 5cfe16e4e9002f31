"""The lock: `uv.lock` agrees with `pyproject.toml`, the environment is the lock's, and a
failed native build says what went wrong and what to do."""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
UV = ROOT / "build" / "uv" / "bin" / "uv"
sys.path.insert(0, str(ROOT / "tools"))
from build_native import explain  # noqa: E402


@pytest.fixture(scope="module")
def uv() -> Path:
    if not UV.exists():
        pytest.skip("uv is installed by `make` (build/uv); run the suite through `make test`")
    return UV


def test_the_lock_agrees_with_pyproject(uv: Path, tmp_path: Path) -> None:
    env = {**os.environ, "UV_PYTHON_DOWNLOADS": "never", "UV_PYTHON": sys.executable}
    res = subprocess.run([str(uv), "lock", "--check", "--offline"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=120, check=False)
    assert res.returncode == 0, res.stderr
    # and the check can fail: a pyproject that asks for what the lock lacks
    (tmp_path / "uv.lock").write_bytes((ROOT / "uv.lock").read_bytes())
    text = (ROOT / "pyproject.toml").read_text().replace(
        '"tqdm>=4.66,<5",', '"tqdm>=4.66,<5",\n    "six>=1.16",')
    (tmp_path / "pyproject.toml").write_text(text)
    res = subprocess.run([str(uv), "lock", "--check", "--offline"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=120, check=False)
    assert res.returncode != 0 and "error" in res.stderr, res.stderr


def test_the_environment_is_the_locks() -> None:
    """Every locked package for this Python is installed at its locked version."""
    lock = tomllib.loads((ROOT / "uv.lock").read_text())
    installed = {re.sub(r"[-_.]+", "-", d.metadata["Name"]).lower(): d.version
                 for d in importlib.metadata.distributions()}
    checked = 0
    for pkg in lock["package"]:
        name = pkg["name"]
        if name == "x33ftc" or name not in installed:
            continue  # the project itself; packages for other Pythons or platforms
        versions = [p["version"] for p in lock["package"] if p["name"] == name]
        assert installed[name] in versions, (name, installed[name], versions)
        checked += 1
    for must in ("mypy", "jsbsim", "numpy", "pymavlink", "mavproxy", "import-linter"):
        assert must in installed, must
    assert checked >= 40


def test_a_failed_native_build_says_what_to_do(tmp_path: Path) -> None:
    """A real mypy failure, as the build would meet it, explained in three lines."""
    bad = tmp_path / "law.py"
    bad.write_text("from typing import Any\n\ndef f(x: Any) -> int:\n    return x\n")
    res = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental",
                          str(bad)], capture_output=True, text=True, timeout=300, check=False)
    assert res.returncode == 1
    msg = explain(res.stdout + res.stderr)
    first, cause, way, log = msg.splitlines()
    assert first.startswith("native build failed: ") and "law.py:4: error: Returning Any" in first
    assert cause.startswith("  cause: mypy") and "uv.lock" in cause
    assert "X33FTC_PURE=1 make run" in way and log == "  the whole log: build-native.log"
    # a compiler failure reads differently
    msg = explain("x33ftc_ctrl/build/__native.c:12:3: error: unknown type name 'foo'\n")
    assert "the C compiler rejects the code mypyc generated" in msg
