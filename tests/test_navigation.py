"""The navigation solution as an aided INS gives it (aircraft/x33/sensors/profiles.toml,
tools/sensor_profiles.py), and the command shaping that keeps the sensors' noise off the
surfaces (x33ftc_ctrl.law.shaping)."""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal, stats

from bridge.experiments.paper import run_case
from bridge.flight.record import Sensors
from bridge.flight.spec import paper_flight
from bridge.plants.jsbsim import JSBSimPlant
from tests.test_sensors import allan_deviation
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.shaping import shaping_init, shaping_params, shaping_step

ROOT = Path(__file__).resolve().parent.parent
PROFILES = tomllib.loads((ROOT / "aircraft/x33/sensors/profiles.toml").read_text())
DEG = math.pi / 180.0
FT = 0.3048
DT = 0.004


def _walk(profile: str, kind: str) -> tuple[float, float]:
    """(q, sigma) of the profile's attitude or velocity error, SI."""
    p = PROFILES[profile]
    if kind == "attitude":
        return p["gyro_arw_deg_rt_h"] / 60.0 * DEG, p["attitude_sigma_deg"] * DEG
    return p["accel_vrw_m_s_rt_s"], p["velocity_sigma_m_s"]


def _errors(profile: str, seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n frames of the attitude errors [rad] and the NED velocity errors [m/s], each frame's
    navigation output less the truth (and the attitude's constant bias)."""
    p = JSBSimPlant(sensors=profile, sensor_seed=seed)
    bias = np.array(PROFILES[profile]["attitude_bias_deg"]) * DEG
    att, vel = np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        p.step(4)
        att[k] = [p.property(f"sensors/nav-{a}-rad") - p.property(f"attitude/{a}-rad")
                  for a in ("phi", "theta", "psi")]
        vel[k] = [p.property(f"sensors/nav-{a}-fps") - p.property(f"velocities/{b}-fps")
                  for a, b in (("vn", "v-north"), ("ve", "v-east"), ("vd", "v-down"))]
    return att - bias, vel * FT


def test_the_committed_profiles_are_what_the_tool_writes() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "tools/sensor_profiles.py"), "--check"],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr


def _read_walk(profile: str, kind: str) -> float:
    """The density of the IMU's own error as the strapdown integration reads it: the
    random walk q and, on a quantised IMU, the quantiser's white error (step / sqrt(12)
    a sample, step = 2 range / 2^bits, as JSBSim divides it), SI."""
    p = PROFILES[profile]
    q, _ = _walk(profile, kind)
    if "bits" not in p:
        return q
    span = p["gyro_range_deg_s"] * DEG if kind == "attitude" else p["accel_range_g"] * 9.80665
    step = 2.0 * span / 2 ** p["bits"]
    return math.sqrt(q * q + step * step / 12.0 * DT)


@pytest.mark.parametrize("profile", ["navigation", "tactical", "mems"])
def test_the_errors_change_by_what_the_imu_noise_integrates_to(profile: str) -> None:
    """Frame to frame, each error moves by q sqrt(dt / 2) (Tustin's rule averages two
    samples of the drive): within a factor 3 of the IMU noise integrated over one frame,
    q sqrt(dt), and within 5 % of the model's own figure, where q takes in the quantiser's
    error on mems (8 % of its figure) and the attitude's Euler-rate kinematics add 1-3 %
    (15,000 samples per kind)."""
    att, vel = _errors(profile, 3, 5000)
    for kind, e in (("attitude", att), ("velocity", vel)):
        q, _ = _walk(profile, kind)
        step = float(np.diff(e, axis=0).std())
        assert q * math.sqrt(DT) / 3.0 < step < 3.0 * q * math.sqrt(DT), kind
        assert step == pytest.approx(_read_walk(profile, kind) * math.sqrt(DT / 2.0),
                                     rel=0.05), kind


def _own_errors(p: JSBSimPlant, profile: str) -> tuple[np.ndarray, np.ndarray]:
    """One frame of the IMU's own error as the strapdown integration maps it: the gyros'
    (gyro less its noiseless twin, less the bias) through E(phi, theta), and the
    accelerometers' through C_bn [rad/s, ft/s^2]."""
    prof = PROFILES[profile]
    gb = prof["gyro_bias_deg_h"] / 3600.0 * DEG
    ab = prof["accel_bias_ug"] * 1e-6 * 9.80665 / FT
    g = [p.property(f"sensors/gyro-{a}") - p.property(f"sensors/gyro-{a}-true") - gb
         for a in "xyz"]
    f = np.array([p.property(f"sensors/accel-{a}") - p.property(f"sensors/accel-{a}-true") - ab
                  for a in "xyz"])
    ph, th, ps = (p.property(f"attitude/{a}-rad") for a in ("phi", "theta", "psi"))
    sp, cp, st, ct, ss, cs = (math.sin(ph), math.cos(ph), math.sin(th), math.cos(th),
                              math.sin(ps), math.cos(ps))
    euler = np.array([g[0] + sp * st / ct * g[1] + cp * st / ct * g[2],
                      cp * g[1] - sp * g[2], (sp * g[1] + cp * g[2]) / ct])
    c_bn = np.array([[ct * cs, sp * st * cs - cp * ss, cp * st * cs + sp * ss],
                     [ct * ss, sp * st * ss + cp * cs, cp * st * ss - sp * cs],
                     [-st, sp * ct, cp * ct]])
    return euler, c_bn @ f


@pytest.mark.parametrize("profile", ["navigation", "tactical"])
def test_the_ins_error_integrates_the_imus_own_error(profile: str) -> None:
    """The attitude and velocity errors are driven by the IMU the controller reads, as a
    strapdown integration's are: each frame's change of every error follows the gyros'
    own error through E(phi, theta), and the accelerometers' through C_bn, as Tustin's
    rule sums two samples of it (correlation above 0.999 over 1,500 frames; an error
    driven by a noise of its own would be uncorrelated with it)."""
    p = JSBSimPlant(sensors=profile, sensor_seed=7)
    n = 1500
    err, drive = np.empty((n, 6)), np.empty((n, 6))
    for k in range(n):
        p.step(4)
        err[k] = [p.property(f"sensors/ins-{a}-err")
                  for a in ("phi", "theta", "psi", "vn", "ve", "vd")]
        drive[k] = np.concatenate(_own_errors(p, profile))
    change, pair = np.diff(err, axis=0), drive[1:] + drive[:-1]
    for ax in range(6):
        assert np.corrcoef(change[:, ax], pair[:, ax])[0, 1] > 0.999, ax


@pytest.mark.parametrize("twin", ["gyro-y-true", "accel-z-true"])
def test_a_noiseless_twin_with_an_error_is_refused_naming_it(tmp_path: Path, twin: str) -> None:
    """The INS's error is the sensor less its twin: a twin that carries noise, a bias, a
    drift or a quantiser would take that out of it, and the profile is refused."""
    import shutil

    from x33ftc_ctrl.data.sensorspec import load_profile
    from x33ftc_ctrl.law.vehicle import VehicleDataError

    shutil.copytree(ROOT / "aircraft" / "x33", tmp_path / "aircraft" / "x33")
    prof = tmp_path / "aircraft" / "x33" / "sensors" / "twin"
    prof.mkdir()
    src = (tmp_path / "aircraft/x33/sensors/tactical/x33-sensors.xml").read_text()
    kind = "gyro" if twin.startswith("gyro") else "accelerometer"
    head = f'<{kind} name="sensors/{twin}">'
    assert head in src
    (prof / "x33-sensors.xml").write_text(src.replace(head, head + "<bias>1e-4</bias>", 1))
    with pytest.raises(VehicleDataError, match=rf"sensors/{twin} is a noiseless twin: "
                                               r"no <bias>"):
        load_profile("twin", tmp_path)


@pytest.mark.parametrize("profile", ["navigation", "tactical"])
def test_the_allan_deviation_is_the_profiles_random_walk(profile: str) -> None:
    """The attitude error is the integral of white rate noise of density q (the gyro's
    ARW): the overlapping Allan deviation of its rate is q / sqrt(T), here at T = 0.04 to
    1 s, far below the aiding's tau (7,200 s and 46 s), over three axes of 20 s."""
    att, _ = _errors(profile, 11, 5000)
    q, _ = _walk(profile, "attitude")
    for m in (10, 50, 250):
        T = m * DT
        devs = [allan_deviation(att[:, ax], m, DT) for ax in range(3)]
        assert float(np.mean(devs)) == pytest.approx(q / math.sqrt(T), rel=0.25), T


def test_each_run_starts_with_an_error_of_the_documented_sigma() -> None:
    """The error is stationary: at t = 0 it is a draw of sigma (tactical, 40 runs, three
    attitude axes: the sample variance inside its 99 % interval), and a run's own seed
    gives it."""
    _, sigma = _walk("tactical", "attitude")
    first = []
    for seed in range(40):
        p = JSBSimPlant(sensors="tactical", sensor_seed=seed)
        first += [p.property(f"sensors/ins-{a}-err") for a in ("phi", "theta", "psi")]
    again = JSBSimPlant(sensors="tactical", sensor_seed=39)
    assert again.property("sensors/ins-psi-err") == first[-1]
    n = len(first)
    lo, hi = stats.chi2.ppf([0.005, 0.995], n) / n
    assert lo * sigma**2 < float(np.mean(np.square(first))) < hi * sigma**2


def test_the_air_data_errors_are_relative_and_smooth() -> None:
    p = JSBSimPlant(sensors="tactical", sensor_seed=2)
    ratio = []
    for _ in range(500):
        p.step(4)
        ratio.append(p.property("sensors/ad-qbar-psf") / p.property("aero/qbar-psf") - 1.0)
    r = np.array(ratio)
    sigma, tau = PROFILES["tactical"]["qbar_sigma"], PROFILES["tactical"]["aiding_s"]
    assert float(np.abs(r).max()) < 5.0 * sigma
    assert float(np.diff(r).std()) == pytest.approx(sigma * math.sqrt(DT / tau), rel=0.15)


@settings(max_examples=40, deadline=None)
@given(wc=st.floats(1.0, 300.0), zeta=st.floats(0.3, 2.0),
       x=st.lists(st.floats(-1e5, 1e5), min_size=3, max_size=3))
def test_the_shaping_filter_is_scipys_bilinear_low_pass(wc: float, zeta: float,
                                                        x: list[float]) -> None:
    """S2-S3 against scipy: the analog low-pass wc^2 / (s^2 + 2 zeta wc s + wc^2) through
    the bilinear transform prewarped at wc, on a step from rest; at rest on x it stays x."""
    p = shaping_params((wc, wc, 0.0), zeta, DT)
    wp = 2.0 / DT * math.tan(wc * DT / 2.0)  # the analog corner that maps onto wc
    num, den = signal.zpk2tf(*signal.bilinear_zpk(
        [], np.roots([1.0, 2.0 * zeta * wp, wp * wp]), wp * wp, 1.0 / DT))
    assert np.allclose([p.b0[0], p.b1[0], p.b2[0]], num, rtol=1e-9, atol=1e-12)
    assert np.allclose([1.0, p.a1[1], p.a2[1]], den, rtol=1e-9, atol=1e-12)
    s = shaping_init(p, (x[0], x[1], x[2]))
    s, y = shaping_step(p, s, (x[0], x[1], x[2]))
    assert np.allclose(y, x, rtol=1e-9, atol=1e-6)  # at rest: x held gives x
    u = np.ones(50)
    ref = signal.lfilter(num, den, u)
    s = shaping_init(p, (0.0, 0.0, 0.0))
    out = []
    for v in u:
        s, y = shaping_step(p, s, (v, 2.0 * v, -v))
        out.append(y)
    o = np.array(out)
    assert np.allclose(o[:, 0], ref, atol=1e-9)
    assert np.allclose(o[:, 1], 2.0 * ref, atol=1e-9)
    assert np.array_equal(o[:, 2], -u)  # a corner of 0: that axis unshaped


def _activity(profile: str, shaping: float | None) -> tuple[float, float, float]:
    """A healthy paper case of 10 s: the busiest surface's command rate RMS [deg/s] from
    5 s, and the law's RMS bank and alpha errors [deg] (its z1) from 5 s. ``shaping``: one
    corner on every axis (0: none), None: the default. Without the integral (I1), so that
    the shaping alone is compared."""
    ctl: dict[str, object] = {"integral_ki": 0.0}
    if shaping is not None:
        ctl["shaping_rad_s"] = [shaping] * 3
    cfg = Config().with_overrides(controller=ctl)
    res = run_case("jsbsim", cfg, paper_flight(duration_s=10.0, sensors=Sensors(profile, 5)),
                   "healthy", False, False)
    k = res.col("t_s") >= 5.0
    return (float(res.summary["cmd_rate_rms_deg_s"]),  # from RUN_FROM_S = 5 s
            float(np.sqrt(np.mean(res.col("z1_bank_deg")[k] ** 2))),
            float(np.sqrt(np.mean(res.col("z1_aoa_deg")[k] ** 2))))


def test_the_shaping_quiets_the_surfaces_on_a_tactical_imu_and_keeps_the_tracking() -> None:
    """Unshaped, the tactical IMU's noise drives the surfaces near their 60 deg/s limit;
    shaped at the default corner the command rate falls by more than 5 times, and the law's
    tracking stays within 0.005 deg of the unshaped law's."""
    raw, bank_raw, aoa_raw = _activity("tactical", 0.0)
    shaped, bank, aoa = _activity("tactical", None)
    assert raw > 30.0
    assert shaped < raw / 5.0
    assert abs(bank - bank_raw) < 0.005 and abs(aoa - aoa_raw) < 0.005


def test_ideal_flies_the_paper_law_unshaped() -> None:
    """On ideal the shaping and the integral are off whatever their settings: the same
    flight bit for bit."""
    spec = paper_flight(duration_s=1.0)
    a = run_case("jsbsim", Config(), spec, "healthy", False, False)
    b = run_case("jsbsim", Config().with_overrides(controller={
        "shaping_rad_s": [40.0] * 3, "integral_ki": 1.0, "integral_band_deg": 5.0}),
                 spec, "healthy", False, False)
    assert np.array_equal(a.data, b.data)


def _z1(profile: str, ki: float | None) -> np.ndarray:
    """The law's z1 (bank, alpha, beta) [deg] from 8 s of a healthy paper case of 16 s,
    with the integral's gain ``ki`` (None: the default)."""
    cfg = Config().with_overrides(controller={"integral_ki": ki}) if ki is not None \
        else Config()
    res = run_case("jsbsim", cfg, paper_flight(duration_s=16.0, sensors=Sensors(profile, 5)),
                   "healthy", False, False)
    k = res.col("t_s") >= 8.0
    return np.column_stack([res.col(f"z1_{a}_deg")[k] for a in ("bank", "aoa", "beta")])


def test_the_integral_takes_out_the_tactical_attitude_bias_and_tracks_as_ideal() -> None:
    """On the tactical INS (0.2 deg of heading bias) the law without its integral holds a
    steady bank and sideslip error; with it the mean error falls by more than 3 times and
    the law's tracking is within 0.005 deg RMS of ideal's on every axis."""
    without, with_, ideal = _z1("tactical", 0.0), _z1("tactical", None), _z1("ideal", None)
    m0, m1 = np.abs(without.mean(axis=0)), np.abs(with_.mean(axis=0))
    assert m0[0] > 0.015 and m0[2] > 0.01  # the bias's steady error, bank and beta
    assert m1[0] < m0[0] / 3.0 and m1[2] < m0[2] / 3.0
    rms = lambda z: np.sqrt(np.mean(z ** 2, axis=0))  # noqa: E731
    assert np.all(rms(with_) < rms(ideal) + 0.005), (rms(with_), rms(ideal))


@settings(max_examples=60, deadline=None)
@given(st.floats(0.3, 5.0), st.floats(-3.0, 3.0), st.floats(4.0, 10.0), st.floats(0.0, 6.3),
       st.floats(0.0, 1.0))
def test_the_navigation_share_bounds_the_moment_an_angle_error_moves(
        aoa_deg: float, beta_deg: float, mach: float, theta: float, frac: float) -> None:
    """N3's dM (without q-bar's share) bounds |M(alpha + da, beta + db) - M(alpha, beta)| for
    every error (da, db) of length up to d_ang, at states across the reentry's range."""
    from x33ftc_ctrl.data.aircraft import load_vehicle
    from x33ftc_ctrl.law.fdo import navigation_bound
    from x33ftc_ctrl.law.moments import BasicMomentModel

    M = BasicMomentModel(load_vehicle())
    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    a, b, w, q, vt = math.radians(aoa_deg), math.radians(beta_deg), (0.01, -0.02, 0.005), \
        200.0, mach * 1000.0
    d = math.radians(1.25)  # the mems profile's d_ang
    at = lambda x, y: M.at(q, mach, x, y, w, vt)  # noqa: E731
    m0 = at(a, b)
    bound, _ = navigation_bound(m0, at(a + d, b), at(a - d, b), at(a, b + d), at(a, b - d),
                             (0.0, 0.0, 0.0), 0.0, eye, d, 0.0, 0.0)
    da, db = frac * d * math.cos(theta), frac * d * math.sin(theta)
    moved = at(a + da, b + db)
    for i in range(3):
        assert abs(moved[i] - m0[i]) <= bound[i] * (1.0 + 1e-9) + 1e-9, (i, moved, m0, bound)


def _healthy_mems(noise: str) -> tuple[float | None, float]:
    """A healthy paper case of 25 s on the mems profile (sensor seed 2): the first alarm and
    the roll residual's peak over its threshold after 1 s."""
    res = run_case("jsbsim", Config().with_overrides(fdo={"noise": noise}),
                   paper_flight(duration_s=25.0, sensors=Sensors("mems", 2)), "healthy",
                   False, False)
    t = res.col("t_s")
    alarm = res.col("alarm") > 0.5
    late = t > 1.0
    ratio = np.abs(res.col("residual_x_rad_s"))[late] / res.col("threshold_x_rad_s")[late]
    return (float(t[np.argmax(alarm)]) if np.any(alarm) else None), float(ratio.max())


def test_the_navigation_share_keeps_a_mems_heading_bias_from_reading_as_a_fault() -> None:
    """The mems profile's 1 deg heading bias reads as sideslip and moves the observer's
    model: with the gyros' terms alone (``fdo.noise = "gyros"``) the roll residual climbs
    through the flight to its threshold and the healthy flight alarms (at 23.8 s), with N3
    (the default) it stays near half of it."""
    t_gyros, peak_gyros = _healthy_mems("gyros")
    assert t_gyros is not None and t_gyros > 20.0 and peak_gyros >= 1.0
    t_bound, peak_bound = _healthy_mems("bound")
    assert t_bound is None and peak_bound < 0.65


@pytest.mark.parametrize("key", ["attitude_sigma_deg", "attitude_bias_deg",
                                 "velocity_sigma_m_s", "qbar_sigma", "gyro_arw_deg_rt_h",
                                 "accel_vrw_m_s_rt_s", "aiding_s"])
def test_a_profile_without_an_n3_figure_is_refused_naming_it(tmp_path: Path, key: str) -> None:
    """N3's and N5's figures come from profiles.toml: a profile table that lacks one is an
    error naming the profile and the key, never a silent zero; a bias that is not three
    numbers too."""
    from x33ftc_ctrl.data.sensorspec import NAV_KEYS, _navigation
    from x33ftc_ctrl.law.vehicle import VehicleDataError

    src = Path(__file__).resolve().parent.parent / "aircraft/x33/sensors/profiles.toml"
    table = tomllib.loads(src.read_text())["tactical"]
    lines = ["[tactical]"] + [f"{k} = {table[k]!r}" for k in NAV_KEYS if k != key]
    f = tmp_path / "profiles.toml"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(VehicleDataError, match=rf"\[tactical\] lacks {key}"):
        _navigation(f, "tactical")
    lines = ["[tactical]"] + [f"{k} = {table[k]!r}" for k in NAV_KEYS
                              if k != "attitude_bias_deg"] + ["attitude_bias_deg = [0.1, 0.2]"]
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(VehicleDataError, match="attitude_bias_deg"):
        _navigation(f, "tactical")
