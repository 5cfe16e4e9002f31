"""A dispersed plant (bridge/flight/dispersion.py, aircraft/x33/dispersions.toml): the
documented set is the record's fields, a draw reaches JSBSim and changes the flight as it
says, the nominal plant is untouched, the controller keeps the nominal data, and a
campaign's [dispersions] draws a Latin hypercube that every scale and variant share."""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bridge.campaign.plan import axes_row, campaign_from_dict
from bridge.campaign.runner import fly_run
from bridge.experiments.loop import build_case
from bridge.flight.dispersion import (
    MAX_SCALE,
    Dispersion,
    Draw,
    dispersion_arg,
    documented_set,
    draw,
    latin_hypercube,
)
from bridge.flight.record import Flight
from bridge.inputs import InputError
from bridge.plants.faults import Fault
from bridge.plants.jsbsim import JSBSimPlant
from bridge.scenarios import scenario_from_dict
from bridge.sitl.bridge_process import _flight, build_parser
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config


def _steps(p: JSBSimPlant, n: int) -> list[float]:
    for _ in range(n):
        p.step()
    f = p._fdm
    return [f[k] for k in ("velocities/p-rad_sec", "velocities/q-rad_sec",
                           "velocities/r-rad_sec", "aero/alpha-rad", "aero/beta-rad")]


def test_the_documented_set_is_the_record() -> None:
    fields = {f.name for f in dataclasses.fields(Dispersion)} - {"scale", "seed"}
    entries = documented_set()
    assert {e.name for e in entries} == fields and len(entries) == len(fields)
    for e in entries:
        assert e.source and e.three_sigma > 0
    # at least the floors the table is held to: 10 % on the basic moments and the control
    # derivatives, 5 % on inertia, 10 % on density
    by = {e.name: e for e in entries}
    assert by["cm_basic"].three_sigma >= 0.10 and by["density"].three_sigma >= 0.10
    assert all(by[s].three_sigma >= 0.10 for s in load_vehicle().surface_names)
    assert all(by[i].three_sigma >= 0.05 for i in ("ixx", "iyy", "izz"))


def test_the_nominal_plant_is_untouched_and_a_draw_flies_as_it_says() -> None:
    plain = _steps(JSBSimPlant(), 300)
    assert _steps(JSBSimPlant(dispersion=Dispersion()), 300) == plain
    assert _steps(JSBSimPlant(dispersion=draw(0.0, 5)), 300) == plain
    d = draw(1.0, 5)
    p = JSBSimPlant(dispersion=d)
    f, f0 = p._fdm, JSBSimPlant()._fdm
    assert f["atmosphere/rho-slugs_ft3"] / f0["atmosphere/rho-slugs_ft3"] == pytest.approx(
        d.density, rel=1e-9)
    assert f["dispersion/cm-basic-factor"] == d.cm_basic and f["fcs/rft-effectiveness"] == d.rft
    p.set_effectiveness("rft", 0.5)  # a fault's loss multiplies the dispersion's factor
    assert f["fcs/rft-effectiveness"] == 0.5 * d.rft
    _flies_its_mass_balance(p, d)
    moved = _steps(p, 300)
    assert moved != plain
    assert f["atmosphere/wind-east-fps"] * 0.3048 == pytest.approx(d.wind_east_m_s)


def _flies_its_mass_balance(p: JSBSimPlant, d: Dispersion) -> None:
    """JSBSim's own mass balance, with the inertia increments the moments fly, is the draw's:
    the weight, the CG moved by the offset (body axes), and the inertia tensor about it
    (principal factors, Ixz's increment; Ixy and Iyz within what moving the ballast adds)."""
    f, v = p._fdm, p.vehicle
    mb = f.get_mass_balance()
    assert f["inertia/weight-lbs"] == pytest.approx(d.mass * v.mass_lb, rel=1e-12)
    cg = np.array(mb.get_xyz_cg(), dtype=float).reshape(3) / 12.0  # structural: x aft, z up [ft]
    assert (40.0 - cg[0], cg[1], -cg[2]) == pytest.approx(
        (d.cg_x_ft, d.cg_y_ft, d.cg_z_ft), abs=1e-9)
    J = np.array(mb.get_J(), dtype=float).reshape(3, 3)
    for i, ax in enumerate("xyz"):
        J[i, i] += f[f"dispersion/i{ax}{ax}-delta-slugft2"]
    J[0, 2] += f["dispersion/ixz-delta-slugft2"]
    J[2, 0] += f["dispersion/ixz-delta-slugft2"]
    want = np.array(v.inertia_slugft2, dtype=float)
    want[np.diag_indices(3)] *= (d.ixx, d.iyy, d.izz)
    want[0, 2] += d.ixz
    want[2, 0] += d.ixz
    assert np.allclose(J[[0, 1, 2, 0], [0, 1, 2, 2]], want[[0, 1, 2, 0], [0, 1, 2, 2]],
                       rtol=0, atol=1e-6)
    left = 1.01 * v.mass_lb / 32.174049 * (abs(d.cg_x_ft * d.cg_y_ft) + abs(d.cg_y_ft * d.cg_z_ft))
    assert np.max(np.abs(J - want)) <= left + 1e-6


def test_the_ballast_sits_at_the_cg_and_moves_nothing_nominally() -> None:
    """The dispersions' ballast (bridge.flight.dispersion.ballast takes its location for
    the CG) is at the nominal plant's CG, and its weight is counted in the vehicle's."""
    from bridge.flight.dispersion import BALLAST

    p = JSBSimPlant()
    f = p._fdm
    cg = np.array(f.get_mass_balance().get_xyz_cg(), dtype=float).reshape(3)
    assert [f[k] for k in BALLAST[1:]] == pytest.approx(list(cg), abs=1e-12)
    assert f[BALLAST[0]] + f["inertia/empty-weight-lbs"] == p.vehicle.mass_lb
    assert f["inertia/weight-lbs"] == p.vehicle.mass_lb


def test_a_mass_and_cg_draw_flies_as_it_says() -> None:
    """A draw at 3 sigma in mass, CG and the products: JSBSim's mass balance is the draw's,
    and the pitch moment about the moved CG changes by -dx x F, the aerodynamic force's
    moment (JSBSim's own arm: the aerodynamic reference point stays where it was)."""
    d = Dispersion(scale=1.0, mass=1.01, cg_x_ft=0.35, cg_y_ft=-0.05, cg_z_ft=0.17,
                   ixx=1.05, iyy=0.95, izz=1.03, ixz=-5000.0)
    at = (0.0, 8.0, 0.0)
    p = JSBSimPlant(dispersion=d, initial_attitude_deg=at)
    p0 = JSBSimPlant(initial_attitude_deg=at)
    _flies_its_mass_balance(p, d)
    for q in (p, p0):
        q._fdm.run()
    f, f0 = p._fdm, p0._fdm
    fx, fz = f["forces/fbx-aero-lbs"], f["forces/fbz-aero-lbs"]
    assert abs(fz) > 100.0
    dm = f["moments/m-aero-lbsft"] - f0["moments/m-aero-lbsft"]
    # -dr x F, pitch: -(dz Fx - dx Fz) (body axes); the two plants' forces differ slightly
    assert dm == pytest.approx(-(d.cg_z_ft * fx - d.cg_x_ft * fz), rel=0.02)


def test_an_inertia_increment_flies_as_a_larger_inertia() -> None:
    """A pitch moment step on a plant with Iyy x 1.1 gives 1/1.1 of the pitch acceleration."""
    rates = []
    for iyy in (1.0, 1.1):
        p = JSBSimPlant(dispersion=Dispersion(scale=1.0, iyy=iyy))
        p._fdm["disturbance/pitch-bias-lbsft"] = 2.0e5
        for _ in range(3):
            p.step()
        q0 = p._fdm["velocities/q-rad_sec"]
        for _ in range(50):
            p.step()
        rates.append(p._fdm["velocities/q-rad_sec"] - q0)
    assert rates[1] / rates[0] == pytest.approx(1 / 1.1, rel=0.02)


def test_the_controller_keeps_the_nominal_model() -> None:
    v = load_vehicle()
    # the increments are 0 nominally: not terms of the controller's model at all
    assert not any("increment" in t.name for axis in v.basic_terms for t in axis)
    cfg = Config()
    _, nominal, plant, _ = build_case(cfg, Flight(), v)
    _, dispersed, other, _ = build_case(cfg, Flight(dispersion=draw(1.0, 2)), v)
    # the same measurements give the same steps: the dispersion reached the plant only
    for _ in range(50):
        m, t = plant.measurement(), plant.t_s
        assert nominal.step(m, t) == dispersed.step(m, t)
        plant.advance(4)
        other.advance(4)
    assert other.t_s == plant.t_s and other.measurement() != plant.measurement()


def test_a_latin_hypercube_fills_every_stratum_of_every_quantity() -> None:
    u = latin_hypercube(25, 4)
    assert u.shape == (25, len(documented_set()))
    for j in range(u.shape[1]):
        assert sorted((u[:, j] * 25).astype(int)) == list(range(25))
    assert np.array_equal(u, latin_hypercube(25, 4))
    assert not np.array_equal(u, latin_hypercube(25, 5))


def test_a_campaign_flies_each_case_at_each_scale_on_the_same_draw() -> None:
    c = campaign_from_dict({
        "name": "d", "duration_s": 3.0, "seed": 2,
        "variants": {"a": {"ftc": {"enabled": False}}, "b": {"ftc": {"enabled": True}}},
        "faults": {"surfaces": ["rft"], "kinds": ["loe"], "onset_s": [1.0],
                   "magnitude": {"loe": [0.5]}},
        "healthy": {"runs": 2}, "dispersions": {"scale": [0.0, 0.5, 1.0]}}, "t.toml")
    assert len(c.runs) == 3 * 2 * 3
    assert {r.variant for r in c.runs} == {f"{v}~{s}x" for v in "ab" for s in ("0", "0.5", "1")}
    rows = [axes_row(r, str(i), i) for i, r in enumerate(c.runs)]
    for case in range(3):
        mine = rows[case * 6:(case + 1) * 6]
        half = [r for r in mine if r["disp_scale"] == 0.5]
        full = [r for r in mine if r["disp_scale"] == 1.0]
        zero = [r for r in mine if r["disp_scale"] == 0.0]
        assert all(r["disp_rft"] == 1.0 and r["disp_wind_east_m_s"] == 0.0 for r in zero)
        # the same quantiles at every scale and under every variant
        assert half[0]["disp_rft"] == half[1]["disp_rft"]
        assert (full[0]["disp_rft"] - 1.0) == pytest.approx(2 * (half[0]["disp_rft"] - 1.0))
    assert len({r["disp_rft"] for r in rows if r["disp_scale"] == 1.0}) == 3
    # a rerun of a dispersed row is the row, bit for bit
    r = next(x for x in c.runs if x.flight.dispersion.scale == 1.0 and x.fault() is not None)
    a, _, _ = fly_run(r)
    b, _, _ = fly_run(r)
    assert a == b
    plain = next(x for x in c.runs if x.flight.dispersion.scale == 0.0
                 and x.fault() == r.fault() and x.base_variant == r.base_variant)
    assert fly_run(plain)[0]["rms_err_bank_deg"] != a["rms_err_bank_deg"]


@pytest.mark.parametrize(("raw", "message"), [
    ({"dispersions": {"scale": [-1.0]}}, r"\[dispersions\] scale = \[-1.0\]"),
    ({"dispersions": {"scale": []}}, r"\[dispersions\] scale = \[\]"),
    ({"dispersions": {"scales": [1.0]}}, r"\[dispersions\]: unknown key\(s\) scales"),
    ({"dispersions": {"scale": [1.0]}, "plant": "rigid"}, "needs plant = \"jsbsim\""),
])
def test_a_bad_dispersion_axis_is_refused_naming_it(raw: dict, message: str) -> None:
    base = {"name": "d", "duration_s": 3.0, "faults": {"kinds": ["loe"], "surfaces": ["rft"],
                                                       "onset_s": [1.0],
                                                       "magnitude": {"loe": [0.5]}}}
    with pytest.raises(InputError, match=message):
        campaign_from_dict({**base, **raw}, "t.toml")


def test_a_scenario_and_the_bridge_name_a_draw() -> None:
    sc = scenario_from_dict({"duration_s": 2.0, "dispersion": {"scale": 1.0, "seed": 4}},
                            "s.toml")
    assert sc.dispersion == draw(1.0, 4) and not sc.dispersion.nominal
    assert "dispersed plant (scale 1, seed 4" in sc.dispersion.describe()
    flown = _flight(build_parser().parse_args(["--out", "x"]), sc)
    assert flown.dispersion == sc.dispersion
    flown = _flight(build_parser().parse_args(["--out", "x", "--dispersion", "0"]), sc)
    assert flown.dispersion.nominal and "undispersed" in flown.dispersion.describe()
    with pytest.raises(InputError, match=r"s.toml: \[dispersion\]: dispersion `scale` must"):
        scenario_from_dict({"dispersion": {"scale": 9.0}}, "s.toml")
    with pytest.raises(InputError, match=r"\[dispersion\] `seed` must be an integer"):
        scenario_from_dict({"dispersion": {"seed": 1.5}}, "s.toml")


@given(st.text(max_size=12))
def test_a_dispersion_option_is_read_or_refused(text: str) -> None:
    try:
        got = dispersion_arg(text)
    except argparse.ArgumentTypeError as exc:
        assert "SCALE[:SEED]" in str(exc)
        return
    assert isinstance(got, Draw) and 0.0 <= got.scale <= MAX_SCALE and got.seed >= 0
    assert math.isfinite(got.scale)


def test_the_uncertainty_bound_is_its_formula() -> None:
    """U5 = |J^-1| (U1 + U2 + U3 + U6) + |J^-1| dJ |f| (x33ftc_ctrl.law.fdo), against numpy."""
    from x33ftc_ctrl.law.fdo import uncertainty_bound

    rng = np.random.default_rng(3)
    for _ in range(20):
        sm, inc, f = rng.random(3), rng.random(3), rng.normal(size=3)
        B = rng.normal(size=(3, 8))
        delta, eps = rng.normal(size=8), rng.random(8)
        ajinv, jdj = np.abs(rng.normal(size=(3, 3))), np.abs(rng.normal(size=(3, 3)))
        qbar, cg = float(rng.random() * 100), rng.random(3)
        got = uncertainty_bound(tuple(sm), qbar, tuple(inc), tuple(tuple(r) for r in B),
                                tuple(delta), tuple(eps), tuple(map(tuple, ajinv)),
                                tuple(map(tuple, jdj)), tuple(f), tuple(cg))
        u = sm + qbar * inc + np.abs(B * delta) @ eps + cg
        assert np.allclose(got, ajinv @ u + jdj @ np.abs(f), rtol=1e-12)


def test_the_documented_bound_holds_where_the_paper_threshold_alarms() -> None:
    """Healthy flights on plants dispersed at the documented 1x: the paper's constant
    threshold alarms, the documented bound (fdo.uncertainty) does not; on the nominal plant
    both hold, and the bound still detects a hard-over."""
    from bridge.experiments.loop import History, fly

    v = load_vehicle()

    def alarms(uncertainty: str, dispersion: Dispersion,
               faults: tuple[Fault, ...] = ()) -> tuple[int, float]:
        cfg = Config().with_overrides(ftc={"enabled": False},
                                      fdo={"uncertainty": uncertainty})
        flight = Flight(duration_s=12.0, dispersion=dispersion, faults=faults)
        _, ctrl, plant, inj = build_case(cfg, flight, v)
        h = History("rft")
        fly(ctrl, plant, inj, 3000, 4, [h])
        peak = max((abs(r) / t for lg in h.logs
                    for r, t in zip(lg.residual, lg.threshold, strict=True) if t > 0),
                   default=0.0)
        return sum(lg.alarm for lg in h.logs), peak

    paper_alarms = 0
    for seed in (1, 2, 3):
        d = draw(1.0, seed)
        n, peak = alarms("documented", d)
        assert n == 0 and peak < 1.0, (seed, peak)
        paper_alarms += alarms("none", d)[0] > 0
    assert paper_alarms >= 2
    assert alarms("none", Dispersion())[0] == 0 and alarms("documented", Dispersion())[0] == 0
    # a hard-over still reads as a fault (a loss of effectiveness mostly does not yet:
    # docs/results.md, "A plant that is not its model")
    assert alarms("documented", draw(1.0, 1), (Fault("rft", "hardover", 6.0),))[0] > 0


@given(st.lists(st.tuples(st.floats(0.05, 1.0), st.booleans()), min_size=1, max_size=40))
def test_the_smallest_detectable_loss_is_its_definition(runs: list[tuple[float, bool]]) -> None:
    """smallest_detectable against the definition, by brute force: the smallest magnitude
    m flown with at least 90 % of the runs of a loss >= m detected."""
    from bridge.campaign.report_dispersion import smallest_detectable

    rows = [{"magnitude": m, "detected": d} for m, d in runs]
    m, n = smallest_detectable(rows)
    ok = []
    for x, _ in runs:
        above = [d for y, d in runs if y >= x]
        if sum(above) >= 0.9 * len(above):
            ok.append((x, len(above)))
    if not ok:
        assert (m, n) == (None, 0)
    else:
        x, k = min(ok)
        assert m == x and n == k


def test_the_report_reads_the_smallest_loss_per_surface_and_scale() -> None:
    """The report's dispersed section: per surface and scale, the smallest loss detected 90 %
    of the time from there up, and '-' where even the largest one is not."""
    from bridge.campaign.report_dispersion import dispersion_blocks

    def run(surface: str, m: float, s: float, detected: bool) -> dict:
        return {"variant": f"documented~{s:g}x", "surface": surface, "kind": "loe",
                "magnitude": m, "disp_scale": s, "detected": detected, "false_alarm": False}

    faults = [run("rft", m, 1.0, m >= 0.6) for m in (0.2, 0.4, 0.6, 0.8, 1.0)] + \
        [run("rvr", m, 1.0, False) for m in (0.5, 1.0)] + \
        [run("rft", m, 0.0, m >= 0.2) for m in (0.2, 0.4)]
    healthy = [{"variant": "documented~1x", "disp_scale": 1.0, "false_alarm": False}]
    base_of = {"documented~1x": "documented", "documented~0x": "documented"}
    blocks = dispersion_blocks(faults, healthy, "documented", base_of, lambda k, n: f"{k}/{n}")
    table = [b for b in blocks if b[0] == "table"][-1]
    assert table[1] == ["surface", "scale 0", "scale 1"]
    assert table[2] == [["rft", "20 % (2 runs)", "60 % (3 runs)"], ["rvr", "-", "-"]]


def test_the_report_reads_detection_against_the_ramp() -> None:
    """Losses on a few ramps get a table per variant and ramp (detected, median delay); a
    campaign whose ramps are a range does not."""
    from bridge.campaign.report_dispersion import dispersion_blocks

    def run(v: str, ramp: float, detected: bool, delay: float | None) -> dict:
        return {"variant": v, "surface": "rft", "kind": "loe", "magnitude": 0.5,
                "disp_scale": 1.0, "ramp_s": ramp, "detected": detected,
                "delay_s": delay, "false_alarm": False}

    faults = [run("learned", 0.0, True, 0.2), run("learned", 0.0, True, 0.4),
              run("learned", 10.0, False, None), run("learned", 10.0, True, 3.0),
              run("documented", 0.0, False, None), run("documented", 10.0, False, None)]
    blocks = dispersion_blocks(faults, [], "learned", {}, lambda k, n: f"{k}/{n}")
    ramp = [b for b in blocks if b[0] == "table" and b[1][1] == "ramp"]
    assert ramp and ramp[0][2] == [["learned", "0 s", "2/2", "300 ms"],
                                   ["learned", "10 s", "1/2", "3000 ms"],
                                   ["documented", "0 s", "0/1", "-"],
                                   ["documented", "10 s", "0/1", "-"]]
    spread = [dict(r, ramp_s=0.1 * i) for i, r in enumerate(faults * 2)]
    blocks = dispersion_blocks(spread, [], "learned", {}, lambda k, n: f"{k}/{n}")
    assert not [b for b in blocks if b[0] == "table" and b[1][1] == "ramp"]


def test_the_report_gives_the_roc_per_variant() -> None:
    """With two variants, each one's P(detect) / P(false alarm) at each threshold scale,
    from its own runs only."""
    from bridge.campaign.report import _roc_by_variant
    from bridge.flight.run_metrics import SCALES, scale_key

    def fault(v: str, cross: float | None) -> dict:
        return {"variant": v, **{scale_key(s): (None if cross is None or s > cross else 0.1)
                                 for s in SCALES}}

    faults = [fault("a", 2.0), fault("a", 0.75), fault("b", None)]
    healthy = [{"variant": "a", "peak_ratio_before": 0.6},
               {"variant": "b", "peak_ratio_before": 1.2}]
    blocks = _roc_by_variant(faults, healthy, ["a", "b"])
    rows = {r[0]: r[1:] for r in blocks[-1][2]}
    assert blocks[-1][1] == ["scale s", "a", "b"]
    assert rows["0.5"] == ["2/2 / 1/1", "0/1 / 1/1"]
    assert rows["1"] == ["1/2 / 0/1", "0/1 / 1/1"]
    assert rows["2"] == ["1/2 / 0/1", "0/1 / 0/1"]
    assert _roc_by_variant(faults, healthy, ["a"]) == []
