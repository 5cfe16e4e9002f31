"""The JSBSim definition loads cleanly, standalone and through the project."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from x33ftc_ctrl.data.aircraft import default_root

ROOT = default_root()
BAD = re.compile(r"unknown|not found|could not|does not exist|error|warning", re.IGNORECASE)


def _jsbsim_exe() -> str:
    exe = Path(sys.executable).parent / "jsbsim"
    found = str(exe) if exe.exists() else shutil.which("jsbsim")
    if found is None:
        pytest.fail("the jsbsim wheel's standalone executable is not installed")
    return found


def _run_standalone(root: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [_jsbsim_exe(), f"--root={root}", "--aircraft=x33", "--initfile=reentry", "--end=1"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_standalone_jsbsim_loads_without_unknown_properties() -> None:
    res = _run_standalone(ROOT)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-2000:]
    assert "End of vehicle configuration loading" in out
    assert "JSBSim Execution beginning" in out
    assert not BAD.findall(out), [ln for ln in out.splitlines() if BAD.search(ln)]


def test_standalone_check_catches_a_misspelled_property(tmp_path: Path) -> None:
    """Negative control: a typo in a property name must show up in JSBSim's output."""
    shutil.copytree(ROOT / "aircraft", tmp_path / "aircraft")
    xml = tmp_path / "aircraft" / "x33" / "x33.xml"
    text = xml.read_text()
    typo = text.replace("<property>aero/bi2vel</property>", "<property>aero/bi2vell</property>", 1)
    assert typo != text
    xml.write_text(typo)
    res = _run_standalone(tmp_path)
    assert BAD.search(res.stdout + res.stderr) or res.returncode != 0


def test_project_load_prints_no_unknown_property_messages() -> None:
    code = (
        "from bridge.plants.jsbsim import JSBSimPlant\n"
        "p = JSBSimPlant(debug_level=1)\n"
        "p.step(10)\n"
        "print('loaded', p.t_s)\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-2000:]
    assert "loaded 0.01" in out
    assert not BAD.findall(out), [ln for ln in out.splitlines() if BAD.search(ln)]
