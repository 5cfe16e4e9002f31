"""Vehicle data API: parsed from aircraft/x33 alone, no jsbsim import."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import J0_PAPER, PAPER_SURFACE_ORDER
from x33ftc_ctrl.data.aircraft import default_root, load_vehicle
from x33ftc_ctrl.law.moments import BasicMomentModel
from x33ftc_ctrl.law.vehicle import Vehicle, VehicleDataError

REPO = Path(__file__).resolve().parents[1]

# Estimated B at qbar 260.8 psf, Mach 7.88, alpha 20 deg (shared data sheet), ft*lbf/deg.
B_DATASHEET = np.array(
    [
        [-4240, 4240, -2400, 2400, 370, 370, -4620, 4620],
        [-3260, -3260, -5230, -5230, 0, 0, -2080, -2080],
        [1960, -1960, 440, -440, -650, -650, 1600, -1600],
    ],
    dtype=float,
)


def test_surface_order_is_the_papers(vehicle: Vehicle) -> None:
    assert vehicle.surface_names == PAPER_SURFACE_ORDER


def test_inertia_is_J0(vehicle: Vehicle) -> None:
    np.testing.assert_array_equal(vehicle.inertia_slugft2, J0_PAPER)


def test_limits(vehicle: Vehicle) -> None:
    by = {s.name: s for s in vehicle.surfaces}
    assert (by["rft"].min_deg, by["rft"].max_deg, by["rft"].rate_limit_deg_s) == (-15, 25, 30)
    for n in ("rei", "lei", "reo", "leo", "rvr", "lvr"):
        assert (by[n].min_deg, by[n].max_deg, by[n].rate_limit_deg_s) == (-30, 30, 60)
    assert all(s.lag_rad_s == 30 for s in vehicle.surfaces)


def test_B_reproduces_the_data_sheet_estimate(vehicle: Vehicle) -> None:
    B = vehicle.control_effectiveness(260.8, 7.88, 20.0)
    assert B.shape == (3, 8)
    np.testing.assert_allclose(B, B_DATASHEET, rtol=0.03, atol=15.0)


def test_B_scales_with_dynamic_pressure_and_grows_with_alpha(vehicle: Vehicle) -> None:
    B1 = vehicle.control_effectiveness(100.0, 7.88, 20.0)
    B2 = vehicle.control_effectiveness(200.0, 7.88, 20.0)
    np.testing.assert_allclose(B2, 2.0 * B1, rtol=1e-12)
    B30 = vehicle.control_effectiveness(100.0, 7.88, 30.0)
    flaps = [0, 1, 2, 3, 6, 7]
    ratio = B30[1, flaps] / B1[1, flaps]
    np.testing.assert_allclose(ratio, 1.347, rtol=0.01)


def test_table_lookup_clamps_like_jsbsim(vehicle: Vehicle) -> None:
    tab = vehicle.derivative_tables[2][1]  # rft Cm
    assert tab.at(7.88, -50.0) == tab.at(7.88, tab.cols[0])
    assert tab.at(99.0, 20.0) == tab.at(tab.rows[-1], 20.0)


def test_unknown_surface_is_a_clear_error(vehicle: Vehicle) -> None:
    with pytest.raises(VehicleDataError, match=r"unknown surface 'xyz'.*rei, lei"):
        vehicle.surface_index("xyz")


def test_missing_aircraft_directory_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(VehicleDataError, match="aircraft definition not found"):
        load_vehicle(tmp_path)


def test_missing_table_is_named(tmp_path: Path) -> None:
    src = default_root() / "aircraft" / "x33"
    dst = tmp_path / "aircraft" / "x33"
    dst.mkdir(parents=True)
    text = (src / "x33.xml").read_text()
    (dst / "x33.xml").write_text(
        text.replace('name="aero/coefficient/Cn_per_deg_lvr"', 'name="aero/coefficient/gone"')
    )
    with pytest.raises(VehicleDataError, match="Cn_per_deg_lvr"):
        load_vehicle(tmp_path)


def test_vehicle_module_does_not_import_jsbsim() -> None:
    code = (
        "import sys\n"
        "import x33ftc_ctrl.data.aircraft, x33ftc_ctrl.law.vehicle, x33ftc_ctrl.law.kinematics\n"
        "x33ftc_ctrl.data.aircraft.load_vehicle()\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in ('jsbsim', 'bridge')]\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_vehicle_data_from_an_installed_wheel(tmp_path: Path) -> None:
    """The wheel carries aircraft/ as package data and the API finds it there."""
    # the project's own build backend (hatchling, from the lock), as any installer calls it
    subprocess.run(
        [sys.executable, "-m", "hatchling", "build", "-t", "wheel", "-d", str(tmp_path / "dist")],
        check=True, capture_output=True, timeout=300, cwd=REPO,
    )
    (wheel,) = (tmp_path / "dist").glob("x33ftc-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        assert "x33ftc_ctrl/data/aircraft/x33/x33.xml" in zf.namelist()
        assert "x33ftc_ctrl/data/aircraft/x33/reentry.xml" in zf.namelist()
        zf.extractall(site)
    code = (
        "import x33ftc_ctrl.data.aircraft as v\n"
        "V = v.load_vehicle()\n"
        "print(v.__file__)\n"
        "print(V.root)\n"
        "print(V.surface_names)\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True,
        cwd=tmp_path, env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
    )
    file_, root, names = res.stdout.strip().splitlines()
    assert file_.startswith(str(site))
    assert root.startswith(str(site))
    assert "rei" in names


def test_derived_data_is_per_vehicle_even_when_ids_are_reused(tmp_path: Path) -> None:
    """Derived tables are cached per vehicle. Regression guard: the cache was keyed by
    id(vehicle) alone, so a vehicle loaded after another was freed could reuse its id and get
    the other aircraft's B. Now each entry holds its vehicle (the id cannot be reused while
    the entry lives) and a hit is checked by identity."""
    import gc
    import re
    import shutil

    from x33ftc_ctrl.law import moments as moments_mod
    from x33ftc_ctrl.law.moments import EffectivenessLookup

    shutil.copytree(default_root() / "aircraft", tmp_path / "aircraft")
    xml = tmp_path / "aircraft" / "x33" / "x33.xml"
    text = xml.read_text()
    # double the right body flap's pitch derivative table entries
    head, sep, rest = text.partition('name="aero/coefficient/Cm_per_deg_rft"')
    body, end, tail = rest.partition("</function>")
    doubled = re.sub(r"-?\d\.\d+e-\d+", lambda m: repr(2 * float(m.group(0))), body)
    xml.write_text(head + sep + doubled + end + tail)
    ref = load_vehicle()
    b_ref = np.array(EffectivenessLookup(ref).at(260.8, 7.88, 20.0))
    m_ref = ref.basic_moment(260.8, 7.88, 0.05, 0.0, (0.0, 0.0, 0.0), 8202.0)
    del ref
    gc.collect()
    for _ in range(5):
        v = load_vehicle(tmp_path)
        b = np.array(EffectivenessLookup(v).at(260.8, 7.88, 20.0))
        np.testing.assert_allclose(b[1, 2], 2 * b_ref[1, 2], rtol=1e-3)
        np.testing.assert_allclose(b[1, 3], b_ref[1, 3], rtol=1e-12)
        np.testing.assert_allclose(v.control_effectiveness(260.8, 7.88, 20.0), b, rtol=1e-12)
        assert v.basic_moment(260.8, 7.88, 0.05, 0.0, (0.0, 0.0, 0.0), 8202.0) == m_ref
        assert moments_mod._STACK_CACHE[id(v)][0] is v
        assert moments_mod._MODEL_CACHE[id(v)][0] is v
        del v
        gc.collect()


@settings(max_examples=300, deadline=None)
@given(qbar=st.floats(1.0, 2000.0), mach=st.floats(0.0, 30.0), aoa=st.floats(-1.0, 1.0),
       beta=st.floats(-0.5, 0.5), p=st.floats(-2.0, 2.0), q=st.floats(-2.0, 2.0),
       r=st.floats(-2.0, 2.0), vt=st.floats(100.0, 30000.0), forces=st.booleans())
def test_the_fast_moment_model_is_the_general_loop_bit_for_bit(
        qbar: float, mach: float, aoa: float, beta: float, p: float, q: float, r: float,
        vt: float, forces: bool) -> None:
    """The per-frame form (each variable read from native locals) against the general
    loop over one tuple of variables: the same products in the same order, so equal."""
    model = _MODELS.setdefault(forces, BasicMomentModel(load_vehicle(), forces=forces))
    args = (qbar, mach, aoa, beta, (p, q, r), vt)
    assert model.at(*args) == model._general(*args)


_MODELS: dict[bool, BasicMomentModel] = {}
