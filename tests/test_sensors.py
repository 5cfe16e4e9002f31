"""Sensors as hardware gives them (aircraft/x33/sensors/, bridge.plants.sensors): noise
statistics against the profile, bias and drift over a long run, seeds (a rerun is
bit-identical, another seed differs), the sensor faults from a scenario and from a ground
station's INJECT_FAILURE, the observer's noise term (no alarm on healthy noisy runs,
counted), the link model (delay, jitter, loss), and lockstep over MAVLink with sensors and
the link model on, bit for bit its in-process twin."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink
from scipy import stats

from bridge.experiments.loop import History, build_case, fly
from bridge.experiments.paper import run_case
from bridge.flight.link import LinkModel, LinkSpec
from bridge.flight.record import Flight, Sensors
from bridge.flight.spec import paper_flight
from bridge.inputs import InputError
from bridge.plants.adapters import JSBSimAdapter
from bridge.plants.faults import Fault, FaultInjector, fault_class
from bridge.plants.jsbsim import JSBSimPlant, PlantError
from bridge.scenarios import load_scenario, scenario_from_dict
from bridge.sitl.orchestrator import resolve_config, run
from tests.test_sitl import _csv
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.data.sensorspec import load_profile, profiles
from x33ftc_ctrl.link.failure import FailureRefusedError, parse_inject_failure

DEG = math.pi / 180.0


def _gyro_error(plant: JSBSimPlant, n: int, axis: str = "x") -> np.ndarray:
    """Gyro output less the true inertial rate, one sample per 4 physics steps (250 Hz).
    The IMU samples in the frame's last physics step, before it integrates: the truth it
    saw is the state after the first three."""
    truth = {"x": "velocities/pi-rad_sec", "y": "velocities/qi-rad_sec",
             "z": "velocities/ri-rad_sec"}[axis]
    out = np.empty(n)
    for k in range(n):
        plant.step(3)
        seen = plant.property(truth)
        plant.step(1)
        out[k] = plant.property(f"sensors/gyro-{axis}") - seen
    return out


def allan_deviation(theta: np.ndarray, m: int, dt: float) -> float:
    """The overlapping Allan deviation, at the averaging time m dt, of the rate whose
    integral (an angle sampled every dt) is ``theta``."""
    d = theta[2 * m:] - 2.0 * theta[m:-m] + theta[:-2 * m]
    return math.sqrt(float(np.mean(d * d)) / 2.0) / (m * dt)


def test_the_profiles_are_shipped_and_read() -> None:
    assert profiles() == ["ideal", "mems", "navigation", "tactical"]
    mems = load_profile("mems").gyros[0]
    # the ICM-42688-P's gyro rate noise density, 0.0028 deg/s/sqrt(Hz), at the 250 Hz frame
    assert mems.sigma == pytest.approx(0.0028 * DEG / math.sqrt(0.004), rel=1e-4)
    assert mems.step == pytest.approx(2 * 34.9066 / 2**16, rel=1e-6)
    assert load_profile("ideal").gyros[0].sigma == 0.0


def test_mems_gyro_noise_matches_its_profile() -> None:
    """Sample variance inside its 99 % interval. The 16-bit step (1.07e-3 rad/s) is larger
    than the ICM-42688-P's sigma (7.7e-4): the quantiser's error is then not uniform and
    independent, so the expected variance and mean are those of the same truncation applied
    to the same true rates with Gaussian noise of the profile's sigma (numpy, 200 draws)."""
    spec = load_profile("mems").gyros[0]
    truth, e = [], []
    for seed in (5, 6, 7):  # three runs of 12 s
        plant = JSBSimPlant(sensors="mems", sensor_seed=seed)
        for _ in range(3000):
            plant.step(3)
            truth.append(plant.property("velocities/pi-rad_sec"))
            plant.step(1)
            e.append(plant.property("sensors/gyro-x") - truth[-1])
    t, err = np.array(truth), np.array(e)
    lo_q = -2000.0 * DEG
    rng = np.random.default_rng(1)
    x = t + spec.sigma * rng.standard_normal((200, len(t)))
    sim = lo_q + spec.step * np.floor((x - lo_q) / spec.step) - t
    var, mean = float(sim.var()), float(sim.mean())
    n = len(err)
    lo, hi = stats.chi2.ppf([0.005, 0.995], n - 1) / (n - 1)
    assert lo * var < err.var(ddof=1) < hi * var
    assert abs(err.mean() - mean) < stats.norm.ppf(0.995) * math.sqrt(var / n)
    assert var == pytest.approx(spec.sigma**2, rel=0.25)


def test_the_allan_deviation_falls_as_angle_random_walk() -> None:
    """White rate noise integrates to angle random walk: the overlapping Allan deviation of
    the rate falls with slope -1/2 against the averaging time, and at tau it is
    sigma / sqrt(tau / dt) (tactical: the HG1700's ARW)."""
    sigma = load_profile("tactical").gyros[1].sigma
    e = _gyro_error(JSBSimPlant(sensors="tactical", sensor_seed=9), 6000, "y")
    # the lag (628 rad/s) shapes the noise below 2 samples: average from 4 samples on
    taus = np.array([4, 8, 16, 32, 64])
    theta = np.cumsum(e) * 0.004
    adev = [allan_deviation(theta, int(m), 0.004) for m in taus]
    slope = np.polyfit(np.log(taus), np.log(adev), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.08)
    assert adev[2] == pytest.approx(sigma / math.sqrt(16), rel=0.15)


def test_bias_and_drift_match_over_a_long_run(tmp_path: Path) -> None:
    """A profile of its own (a copy of aircraft/x33 beside it): bias 0.01 rad/s, drift
    1e-3 rad/s per s, noise 1e-4; 20 s at 250 Hz."""
    shutil.copytree(load_vehicle().root / "aircraft" / "x33", tmp_path / "aircraft" / "x33")
    prof = tmp_path / "aircraft" / "x33" / "sensors" / "biased"
    prof.mkdir()
    src = (tmp_path / "aircraft/x33/sensors/navigation/x33-sensors.xml").read_text()
    gyro = src.split('<gyro name="sensors/gyro-x">')[1].split("</gyro>")[0]
    src = src.replace(gyro, "\n      <axis>X</axis>\n      <noise variation=\"ABSOLUTE\""
                      " distribution=\"GAUSSIAN\">1e-4</noise>\n      <bias>0.01</bias>\n"
                      "      <drift_rate>1e-3</drift_rate>\n    ")
    (prof / "x33-sensors.xml").write_text(src)
    e = _gyro_error(JSBSimPlant(root=tmp_path, sensors="biased"), 5000)
    t = np.arange(len(e)) * 0.004
    slope, icept = np.polyfit(t, e, 1)
    assert slope == pytest.approx(1e-3, rel=0.01)
    # the bias, and the drift of the plant's settling evaluations before t = 0 (at most
    # 0.2 s of it: a sensor on before the run began)
    assert 0.01 - 2e-5 < icept < 0.01 + 0.2e-3


def test_a_seed_reruns_bit_for_bit_and_another_differs() -> None:
    def seq(seed: int) -> np.ndarray:
        p = JSBSimPlant(sensors="tactical", sensor_seed=seed)
        rows = []
        for _ in range(50):
            m = p.measured()
            rows.append([*m.omega_rad_s, *m.accel_m_s2, *m.q_nb, *m.v_body_m_s, m.qbar_pa])
            p.step(4)
        return np.array(rows)

    a, b, c = seq(7), seq(7), seq(8)
    assert np.array_equal(a, b)
    assert not np.any(a[:, :3] == c[:, :3])


def test_ideal_is_the_truth_bit_for_bit() -> None:
    p = JSBSimPlant()
    p.step(40)
    s, m = p.state(), p.measured()
    assert (m.q_nb, m.v_body_m_s, m.omega_rad_s, m.qbar_pa, m.alt_m) == (
        s.q_nb, s.v_body_m_s, s.omega_rad_s, s.qbar_pa, s.alt_m)


@pytest.mark.parametrize(("data", "message"), [
    ({"sensors": "hifi"}, "`sensors` must be one of ideal, mems, navigation, tactical"),
    ({"sensor_seed": -1}, "`sensor_seed` must be an integer"),
    ({"fault": [{"surface": "accel_x", "kind": "drift", "onset_s": 1, "magnitude": 1}]},
     "the fault kinds of sensor accel_x are stuck, bias, got 'drift'"),
    ({"fault": [{"surface": "gyro_y", "kind": "noise", "onset_s": 1, "magnitude": 0}]},
     "a noise burst's sigma must be > 0"),
    ({"fault": [{"surface": "gyro_z", "kind": "bias", "onset_s": 1}]},
     "`magnitude` is required"),
    ({"fault": [{"surface": "gyro_q", "kind": "bias", "onset_s": 1, "magnitude": 1}]},
     "fault on unknown surface 'gyro_q'; surfaces are rei"),
    ({"link": {"down_frames": -1}}, "link `down_frames` must be an integer"),
    ({"link": {"loss_up": 1.0}}, "link `loss_up` must be a probability"),
    ({"link": {"delay": 1}}, "[link]: unknown key(s) delay"),
])
def test_bad_sensor_and_link_settings_are_refused_naming_them(data: dict, message: str
                                                               ) -> None:
    with pytest.raises(InputError, match=None) as err:
        sc = scenario_from_dict({"duration_s": 1.0, **data}, "t.toml")
        FaultInjector(sc.faults, load_vehicle().surface_names)
    assert message in str(err.value)


def test_config_names_the_profiles() -> None:
    with pytest.raises(ConfigError, match=r"`fdo\.sensors` must be a sensor profile"):
        Config().with_overrides(fdo={"sensors": "hifi"})
    with pytest.raises(PlantError, match="unknown sensor profile 'hifi'"):
        JSBSimPlant(sensors="hifi")


def test_sensor_faults_act_on_what_the_sensors_give() -> None:
    faults = [Fault("gyro_y", "bias", onset_s=0.2, magnitude=2.0),
              Fault("gyro_x", "stuck", onset_s=0.2, end_s=0.6),
              Fault("gyro_z", "drift", onset_s=0.2, magnitude=1.0),
              Fault("accel_z", "stuck", onset_s=0.2)]
    plain = JSBSimAdapter(1000.0, paper_flight(sensors=Sensors("tactical", 3)))
    faulty = JSBSimAdapter(1000.0, paper_flight(sensors=Sensors("tactical", 3)))
    inj = FaultInjector(faults, faulty.vehicle.surface_names)
    rows = []
    for _ in range(200):
        inj.apply(faulty, faulty.t_s, faulty.applied_deg)
        a, b = plain.frame()[1], faulty.frame()[1]
        rows.append((a.time_usec * 1e-6, *a.omega_rad_s, a.accel_m_s2[2], *b.omega_rad_s,
                     b.accel_m_s2[2]))
        plain.advance(4)
        faulty.advance(4)
    r = np.array(rows)
    t, on = r[:, 0], (r[:, 0] >= 0.2 - 1e-9)
    assert np.array_equal(r[~on, 1:5], r[~on, 5:9])  # nothing before the onset
    assert np.allclose(r[on, 6] - r[on, 2], 2.0 * DEG, atol=1e-12)  # bias jump
    stuck = on & (t < 0.6 - 1e-9)
    assert np.all(r[stuck, 5] == r[stuck, 5][0]) and np.ptp(r[stuck, 1]) > 0
    assert np.array_equal(r[t >= 0.6 - 1e-9, 5], r[t >= 0.6 - 1e-9, 1])  # cleared
    assert np.allclose(r[on, 7] - r[on, 3], DEG * (t[on] - 0.2), atol=1e-9)  # drift
    assert np.all(r[on, 8] == r[on, 8][0])  # accelerometer stuck
    assert fault_class("gyro_y", "bias") == "sensor" and fault_class("rft", "bias") == "bias"


def test_a_noise_burst_has_its_sigma() -> None:
    plain = JSBSimAdapter(1000.0, paper_flight(sensors=Sensors("navigation", 1)))
    faulty = JSBSimAdapter(1000.0, paper_flight(sensors=Sensors("navigation", 1)))
    inj = FaultInjector([Fault("gyro_x", "noise", onset_s=0.0, magnitude=1.0)],
                        faulty.vehicle.surface_names)
    d = []
    for _ in range(2000):
        inj.apply(faulty, faulty.t_s, faulty.applied_deg)
        d.append(faulty.frame()[1].omega_rad_s[0] - plain.frame()[1].omega_rad_s[0])
        plain.advance(4)
        faulty.advance(4)
    lo, hi = stats.chi2.ppf([0.005, 0.995], len(d) - 1) / (len(d) - 1)
    assert lo * DEG**2 < np.var(d, ddof=1) < hi * DEG**2


@pytest.mark.parametrize(("params", "request_"), [
    ((0, 2, 0, 0), ("stuck", ("gyro_x", "gyro_y", "gyro_z"), None)),
    ((0, 4, 1, 1.5), ("bias", ("gyro_x", "gyro_y", "gyro_z"), 1.5)),
    ((0, 3, 0, 0.5), ("noise", ("gyro_x", "gyro_y", "gyro_z"), 0.5)),
    ((0, 5, 0, 0.1), ("drift", ("gyro_x", "gyro_y", "gyro_z"), 0.1)),
    ((1, 2, 0, 0), ("stuck", ("accel_x", "accel_y", "accel_z"), None)),
    ((0, 0, 0, 0), ("clear", ("gyro_x", "gyro_y", "gyro_z"), None)),
])
def test_inject_failure_on_the_sensors(params: tuple, request_: tuple) -> None:
    req = parse_inject_failure(tuple(float(x) for x in params), load_vehicle().surface_names)
    assert (req.action, req.surfaces, req.magnitude) == request_


@pytest.mark.parametrize(("params", "result"), [
    ((0, 1, 0, 0), mavlink.MAV_RESULT_UNSUPPORTED),  # gyro OFF
    ((0, 6, 0, 0), mavlink.MAV_RESULT_UNSUPPORTED),  # DELAYED
    ((1, 3, 0, 1), mavlink.MAV_RESULT_UNSUPPORTED),  # accelerometer GARBAGE
    ((3, 2, 0, 0), mavlink.MAV_RESULT_UNSUPPORTED),  # magnetometer
    ((0, 2, 2, 0), mavlink.MAV_RESULT_DENIED),  # a second IMU
    ((0, 4, 0, 0), mavlink.MAV_RESULT_DENIED),  # a bias of 0
])
def test_unsupported_sensor_failures_are_refused_honestly(params: tuple, result: int) -> None:
    with pytest.raises(FailureRefusedError) as err:
        parse_inject_failure(tuple(float(x) for x in params), load_vehicle().surface_names)
    assert err.value.result == result


@pytest.mark.parametrize("profile", ["navigation", "tactical", "mems"])
def test_healthy_noisy_runs_raise_no_alarm(profile: str) -> None:
    """The paper's healthy case with its disturbance, three seeds per profile (counted:
    nine runs of 12 s)."""
    veh = load_vehicle()
    alarms = 0
    peaks = []
    for seed in range(3):
        spec = paper_flight(duration_s=12.0, sensors=Sensors(profile, seed))
        res = run_case("jsbsim", Config(), spec, "healthy", False, False, veh)
        cols = res.columns
        r = np.stack([np.abs(res.data[:, cols.index(f"residual_{a}_rad_s")])
                      / res.data[:, cols.index(f"threshold_{a}_rad_s")] for a in "xyz"])
        peaks.append(float(r.max()))
        alarms += res.summary["detection_time_s"] is not None
    assert alarms == 0, peaks
    assert max(peaks) < 1.0


def test_the_paper_threshold_form_ignores_the_noise() -> None:
    """fdo.noise = 'paper': Eq. 7 as printed, for a perfect measurement; on mems it cries
    wolf at once."""
    spec = paper_flight(duration_s=2.0, sensors=Sensors("mems"))
    cfg = Config().with_overrides(fdo={"noise": "paper"})
    res = run_case("jsbsim", cfg, spec, "healthy", False, False)
    assert res.summary["detection_time_s"] is not None
    assert res.summary["detection_time_s"] < 0.1


def test_the_link_model() -> None:
    m: LinkModel[int, int] = LinkModel(LinkSpec(down_frames=2, jitter_frames=2, seed=4))
    got = []
    for k in range(200):
        m.down.send(k, k)
        got.append(m.down.deliver(k))
    arrived = [g for g in got if g is not None]
    assert got[:2] == [None, None] and arrived == sorted(arrived)  # in order, late
    assert all(k - g >= 2 and k - g <= 4 for k, g in enumerate(got) if g is not None)
    assert m.down.stale + len(arrived) + sum(1 for _ in m.down.queue) == 200
    lossy: LinkModel[int, int] = LinkModel(LinkSpec(loss_down=0.1, seed=1))
    for k in range(10000):
        lossy.down.send(k, k)
    assert stats.binomtest(lossy.down.lost, 10000, 0.1).pvalue > 0.001
    assert LinkSpec().identity and not LinkSpec(up_frames=1).identity


@pytest.fixture(scope="module")
def noisy_lockstep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The paper's fault flown in lockstep with the navigation sensors and a link with
    delay, jitter and loss each way (6 s)."""
    d = tmp_path_factory.mktemp("noisy")
    sc = d / "noisy.toml"
    sc.write_text('name = "noisy"\nduration_s = 6.0\nsensors = "navigation"\n'
                  "sensor_seed = 11\n"
                  "[link]\ndown_frames = 1\nup_frames = 1\njitter_frames = 1\n"
                  "loss_down = 0.02\nloss_up = 0.02\nseed = 5\n"
                  '[controller.ftc]\nenabled = true\n'
                  '[[fault]]\nsurface = "rft"\nkind = "loe"\nonset_s = 3.0\nmagnitude = 0.5\n'
                  '[[fault]]\nsurface = "gyro_y"\nkind = "bias"\nonset_s = 4.0\n'
                  "magnitude = 0.5\n")
    out = d / "run"
    rc, summary = run(str(sc), "lockstep", out, figures=False, quiet=True, timeout_s=600)
    assert rc == 0 and summary["loop"]["completed"]
    return sc, out


def test_noisy_lockstep_with_the_link_model_is_its_in_process_twin(noisy_lockstep) -> None:
    sc, out = noisy_lockstep
    scenario, _ = load_scenario(str(sc))
    cfg = resolve_config(scenario, None)
    ref = run_case("jsbsim", cfg, scenario, "noisy", True, True, wire=True)
    ccols, c = _csv(out / "controller.csv")
    mine = ref.data[:, [ref.columns.index(n) for n in ccols]]
    t = mine[:, ccols.index("t_s")]
    steps = mine[np.r_[True, np.diff(t) != 0]]  # one row per controller step
    assert c.shape[0] == steps.shape[0] > 1000
    assert np.array_equal(c, steps)
    loop = json.loads((out / "loop.json").read_text())
    assert loop["link"]["states_lost"] > 0 and loop["link"]["commands_lost"] > 0


def test_a_second_seed_flies_differently(noisy_lockstep) -> None:
    sc, out = noisy_lockstep
    scenario, _ = load_scenario(str(sc))
    cfg = resolve_config(scenario, None)
    spec = paper_flight(duration_s=1.0, sensors=Sensors("navigation", 12))
    ref = run_case("jsbsim", cfg, spec, "noisy", False, True, wire=True)
    ccols, c = _csv(out / "controller.csv")
    i = ccols.index("p_deg_s")
    assert not np.array_equal(c[5:200, i], ref.data[5:200, ref.columns.index("p_deg_s")])


def test_the_rigid_plant_refuses_sensors() -> None:
    with pytest.raises(ValueError, match="the rigid plant has no sensors"):
        build_case(Config(), Flight(plant="rigid", sensors=Sensors("mems")), load_vehicle())


def test_fly_with_the_identity_link_is_fly_without_it() -> None:
    veh = load_vehicle()
    out = []
    for link in (None, LinkSpec(seed=9)):
        _, ctrl, plant, inj = build_case(Config(), Flight(), veh)
        h = History("rft")
        fly(ctrl, plant, inj, 100, 4, [h], link=link)
        out.append(h.table(veh.surface_names))
    assert np.array_equal(out[0], out[1])


def _campaign(extra: dict) -> dict:
    return {"name": "rig", "duration_s": 4.0, "seed": 2,
            "variants": {"normal": {"ftc": {"enabled": False}},
                         "reconfig": {"controller": {"reconfigure": True,
                                                     "allocation": "wls"}}},
            "faults": {"surfaces": ["rft"], "kinds": ["loe"], "onset_s": [1.0],
                       "magnitude": {"loe": [0.5]}},
            "healthy": {"runs": 1}, **extra}


def test_a_campaign_crosses_profiles_and_delays_with_its_variants() -> None:
    from bridge.campaign.plan import campaign_from_dict

    c = campaign_from_dict(_campaign({
        "sensors": ["ideal", "mems"], "link": {"delay_frames": [0, 3], "loss": 0.01},
        "sensor_faults": {"sensors": ["gyro_x", "accel_z"], "kinds": ["stuck", "drift"],
                          "onset_s": [1.0], "magnitude": {"drift": [0.1]}}}), "t.toml")
    # cases: 1 surface fault, gyro_x stuck and drift, accel_z stuck (no drift), 1 healthy
    assert len(c.runs) == 5 * 2 * 4
    names = {r.variant for r in c.runs}
    assert "normal@mems+d3" in names and "reconfig@ideal+d0" in names
    r = next(r for r in c.runs if r.variant == "normal@mems+d3"
             and (f := r.fault()) is not None and f.kind == "drift")
    link = r.flight.link
    assert (r.base_variant, r.flight.sensors.profile, link.down_frames, link.up_frames,
            link.loss_down, link.loss_up) == ("normal", "mems", 3, 3, 0.01, 0.01)
    same = {x.seed for x in c.runs if x.fault() == r.fault()}
    assert len(same) == 1  # every profile and delay of a case on the same seed


@pytest.mark.parametrize(("extra", "message"), [
    ({"sensors": ["ideal", "hifi"]}, "`sensors`: unknown profile 'hifi'"),
    ({"sensors": []}, "`sensors` = []"),
    ({"link": {"delay_frames": [-1]}}, "[link] delay_frames = [-1]"),
    ({"link": {"lag": 1}}, "[link]: unknown key"),
    ({"sensor_faults": {"sensors": ["gyro_w"]}}, "[sensor_faults] sensors = ['gyro_w']"),
    ({"sensor_faults": {"kinds": ["drift"], "onset_s": [1.0]}},
     "[sensor_faults].magnitude drift is required"),
    ({"sensor_faults": {"sensors": ["accel_x"], "kinds": ["noise"], "onset_s": [1.0],
                        "magnitude": {"noise": [1.0]}}}, "no case"),
    ({"sensor_faults": {"onset_s": [10.0]}}, "[sensor_faults] onset_s: 10.0 is out of range"),
    ({"plant": "rigid", "sensors": ["mems"]}, "need plant = \"jsbsim\""),
])
def test_bad_rig_axes_are_refused_naming_them(extra: dict, message: str) -> None:
    from bridge.campaign.plan import campaign_from_dict
    from bridge.inputs import InputError

    with pytest.raises(InputError) as err:
        campaign_from_dict(_campaign(extra), "t.toml")
    assert message in str(err.value)


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(
    st.sampled_from(["down_frames", "up_frames", "jitter_frames", "loss_down", "loss_up",
                     "seed", "delay"]),
    st.one_of(st.integers(-3, 2000), st.floats(allow_nan=True), st.booleans(),
              st.text(max_size=3)), max_size=4))
def test_any_link_table_either_validates_or_is_refused_clearly(table: dict) -> None:
    """Hypothesis over a scenario's [link]: a LinkSpec whose model runs, or a InputError
    naming the key."""
    try:
        sc = scenario_from_dict({"duration_s": 1.0, "link": table}, "t.toml")
    except InputError as exc:
        assert "link" in str(exc)
        return
    m: LinkModel[int, int] = LinkModel(sc.link)
    for k in range(50):
        m.down.send(k, k)
        got = m.down.deliver(k)
        assert got is None or got <= k


def test_a_sensor_fault_run_of_a_campaign_flies_and_names_no_surface() -> None:
    """One run of the shipped sensors-reconfig campaign's kind: a gyro bias under the
    reconfiguring controller on navigation, in process, as a worker runs it."""
    from bridge.campaign.plan import campaign_from_dict
    from bridge.campaign.runner import fly_run

    c = campaign_from_dict(_campaign({
        "duration_s": 6.0, "sensors": ["navigation"],
        "sensor_faults": {"sensors": ["gyro_y"], "kinds": ["bias"], "onset_s": [2.0],
                          "magnitude": {"bias": [2.0]}}}), "t.toml")
    r = next(r for r in c.runs if r.variant == "reconfig"
             and (f := r.fault()) is not None and f.surface == "gyro_y")
    row, _, _ = fly_run(r)
    assert row["detected"] and row["isolated_surface"] == "" and row["diverged"] is False


def test_the_delay_margin_finds_where_the_error_passes_one_degree(tmp_path: Path) -> None:
    """bridge.experiments.margin on a short case (10 s): no delay holds, 40 frames (160 ms)
    each way does not, and the margin found lies between, for delta_N; it holds the error
    bound and the rate limits' at the margin and fails one of them a frame later, and the
    error bound alone holds at least as far."""
    from bridge.experiments.margin import delay_margin, worst_error

    cfg = Config()
    assert worst_error(cfg, False, 0, 10.0, "ideal")[0] < 0.1
    assert worst_error(cfg, False, 40, 10.0, "ideal")[0] > 1.0
    res = delay_margin(cfg, tmp_path, duration_s=10.0, max_frames=40)
    assert res["criterion"] == "actuators"
    m = res["controllers"]["delta_N"]["margin_frames"]
    assert 0 < m < 40
    flown = {f["frames"]: f for f in res["controllers"]["delta_N"]["flown"]}
    assert flown[m]["max_error_deg"] <= 1.0 and flown[m]["at_rate_limit"] < 0.01
    nxt = flown.get(m + 1)
    assert nxt is None or nxt["max_error_deg"] is None or nxt["max_error_deg"] > 1.0 \
        or nxt["at_rate_limit"] >= 0.01
    assert json.loads((tmp_path / "margin.json").read_text())["controllers"]
    # the reconfiguring controller on the pseudo-inverse flies delta_N until it holds a
    # surface, so healthy it has delta_N's margin, error for error (delta_F's too: healthy
    # it never engages)
    c = res["controllers"]
    assert c["reconfiguring_pinv"]["flown"] == c["delta_N"]["flown"]
    loose = delay_margin(cfg, tmp_path / "attitude", duration_s=10.0, max_frames=40,
                         criterion="attitude")
    assert loose["controllers"]["delta_N"]["margin_frames"] >= m
    with pytest.raises(ValueError, match="criterion 'phase'"):
        delay_margin(cfg, tmp_path, criterion="phase")
    # with the paper's fault (at 10 s; 12 s flown): the fault's error is in every case
    err0 = worst_error(cfg, False, 0, 12.0, "ideal", fault=True)[0]
    assert err0 > 3 * worst_error(cfg, False, 0, 12.0, "ideal")[0]


def test_a_delay_the_attitude_holds_can_be_a_limit_cycle_on_the_rate_limits() -> None:
    """The paper case (30 s) under delta_N: at 16 frames each way the loop is linear (no
    surface at its rate limit over the last 10 s, the error near the undelayed one's); at
    21 frames the error still stays within 1 deg, but only because the rate limits clip
    an oscillation that has grown to them: the surfaces slew at their limits in a fifth
    of the surface-frames or more, which the default criterion refuses."""
    from bridge.experiments.margin import worst_error

    cfg = Config()
    lin = worst_error(cfg, False, 16, 30.0, "ideal")
    cyc = worst_error(cfg, False, 21, 30.0, "ideal")
    assert lin.at_limit == 0.0 and lin.error_deg < 0.05
    assert cyc.error_deg <= 1.0 and cyc.at_limit > 0.2
    assert cyc.error_deg > 10 * lin.error_deg


@pytest.mark.parametrize(("filter_s", "named"), [(0.04, "rei"), (0.0, "")])
def test_isolation_on_navigation_needs_its_filter(filter_s: float, named: str) -> None:
    """A full loss of rei on the navigation sensors, reconfiguring controller: with the
    fits' low-pass (fdi.noise_filter_s, the default 0.04 s) the surface is named and
    classed; with the fits taking the differentiated noisy rates as they are, the noise's
    energy makes every hypothesis fit alike and nothing is named. Named within 1 s: 0.54 s
    with the command shaping of a noisy profile, whose low-pass slows the torque the fits
    see (under 0.5 s before it)."""
    from bridge.campaign.plan import campaign_from_dict
    from bridge.campaign.runner import fly_run

    c = campaign_from_dict({
        "name": "t", "duration_s": 6.0, "seed": 5, "sensors": ["navigation"],
        "variants": {"reconfig": {"controller": {"reconfigure": True, "allocation": "wls"},
                                  "fdi": {"noise_filter_s": filter_s}}},
        "faults": {"surfaces": ["rei"], "kinds": ["loe"], "onset_s": [2.0],
                   "magnitude": {"loe": [1.0]}}}, "t.toml")
    row, _, _ = fly_run(c.runs[0])
    assert row["detected"] and row["isolated_surface"] == named
    if named:
        assert row["isolated_class"] == "loe" and row["isolation_s"] < 1.0


def test_adding_a_sensor_leaves_the_others_noise_as_it_was(tmp_path: Path) -> None:
    """A copy of the tactical profile with one more noisy sensor first in the file: the
    gyros give the same samples for the same seed (each component seeds its own
    generator from its name)."""
    shutil.copytree(load_vehicle().root / "aircraft" / "x33", tmp_path / "aircraft" / "x33")
    prof = tmp_path / "aircraft" / "x33" / "sensors" / "more"
    prof.mkdir()
    src = (tmp_path / "aircraft/x33/sensors/tactical/x33-sensors.xml").read_text()
    extra = ('<channel name="extra">\n    <sensor name="sensors/extra">\n      <input>'
             'attitude/phi-rad</input>\n      <noise variation="ABSOLUTE" distribution='
             '"GAUSSIAN">0.1</noise>\n    </sensor>\n  </channel>\n  <channel name="IMU">')
    (prof / "x33-sensors.xml").write_text(src.replace('<channel name="IMU">', extra, 1))
    a = _gyro_error(JSBSimPlant(root=tmp_path, sensors="tactical", sensor_seed=4), 200)
    b = _gyro_error(JSBSimPlant(root=tmp_path, sensors="more", sensor_seed=4), 200)
    assert np.array_equal(a, b)


def test_real_time_with_the_link_model_measures_its_latency(tmp_path: Path) -> None:
    """Real time, 5 frames (20 ms) each way: every command is applied at least 10 frames
    after its state was made, so the measured latency is at least 40 ms (a bound that
    slowness only raises); the run completes and loop.json counts the link."""
    sc = tmp_path / "rt.toml"
    sc.write_text('name = "rt"\nduration_s = 3.0\n[link]\ndown_frames = 5\nup_frames = 5\n')
    rc, _ = run(str(sc), "realtime", tmp_path / "run", figures=False, quiet=True,
                timeout_s=120)
    assert rc == 0
    loop = json.loads((tmp_path / "run" / "loop.json").read_text())
    assert loop["completed"] and loop["link"]["spec"]["down_frames"] == 5
    assert loop["command_latency_ms_p50"] >= 39.0


@st.composite
def sensor_fault_files(draw: st.DrawFn) -> dict:
    faults = []
    for _ in range(draw(st.integers(1, 3))):
        target = draw(st.sampled_from(["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y",
                                       "accel_z", "gyro_w"]))
        t: dict = {"surface": target,
                   "kind": draw(st.sampled_from(["stuck", "bias", "drift", "noise", "loe"])),
                   "onset_s": draw(st.floats(min_value=0.0, max_value=0.3))}
        if draw(st.booleans()):
            t["magnitude"] = draw(st.one_of(st.floats(-50, 50), st.just(0.0)))
        if draw(st.booleans()):
            t["end_s"] = t["onset_s"] + draw(st.floats(min_value=1e-6, max_value=0.3))
        faults.append(t)
    return {"duration_s": 0.4, "sensors": draw(st.sampled_from(profiles())),
            "sensor_seed": draw(st.integers(0, 2**21 - 1)), "fault": faults}


@settings(max_examples=40, deadline=None)
@given(sensor_fault_files())
def test_a_sensor_fault_file_either_is_refused_or_flies(data: dict) -> None:
    """Hypothesis over sensor-fault tables: a InputError naming the fault, or a run of
    the plant whose every measurement is finite."""
    try:  # the scenario, then its faults against the aircraft's surfaces (as the bridge)
        sc = scenario_from_dict(data, "t.toml")
        inj = FaultInjector(sc.faults, load_vehicle().surface_names)
    except InputError as exc:
        assert "fault" in str(exc) or "sensor" in str(exc)
        return
    plant = JSBSimAdapter(1000.0, sc)
    for _ in range(100):
        inj.apply(plant, plant.t_s, plant.applied_deg)
        m = plant.frame()[1]
        assert all(map(math.isfinite, (*m.omega_rad_s, *m.accel_m_s2, *m.q_nb)))
        plant.advance(4)


def test_the_controller_is_set_up_for_the_sensors_flown(tmp_path: Path) -> None:
    """fdo.sensors follows the profile flown, in SITL and in process, unless the
    configuration names another than ideal."""
    from bridge.experiments.loop import case_config

    sc = tmp_path / "s.toml"
    sc.write_text('duration_s = 1.0\nsensors = "mems"\n')
    assert resolve_config(load_scenario(str(sc))[0], None).fdo.sensors == "mems"
    sc.write_text('duration_s = 1.0\nsensors = "mems"\n[controller.fdo]\n'
                  'sensors = "navigation"\n')
    assert resolve_config(load_scenario(str(sc))[0], None).fdo.sensors == "navigation"
    spec = paper_flight(sensors=Sensors("tactical"))
    assert case_config(Config(), False, spec).fdo.sensors == "tactical"
    own = Config().with_overrides(fdo={"sensors": "mems"})
    assert case_config(own, False, spec).fdo.sensors == "mems"
