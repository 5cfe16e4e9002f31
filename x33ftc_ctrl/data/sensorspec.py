"""The sensor profiles of ``aircraft/<name>/sensors/<profile>/x33-sensors.xml``, as the
flight software reads them (no ``jsbsim`` import).

A profile is one JSBSim ``<system>`` of ``<gyro>``, ``<accelerometer>`` and ``<sensor>``
components (aircraft/x33/README.md, "Sensors"); the flight model flies it (the plant puts
the profile's folder on JSBSim's systems path) and the controller reads from the same
file what its observer must allow for: each rate gyro's white-noise sigma, bias, drift
rate and quantisation step (:class:`GyroSpec`). One description serves both.

``ideal`` holds no gyro: its rates are the truth, and every term is 0.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

from x33ftc_ctrl.data.aircraft import aircraft_file
from x33ftc_ctrl.law.vehicle import VehicleDataError

SYSTEM_FILE = "x33-sensors.xml"
GYRO_AXES = ("x", "y", "z")
GYROS = ("gyro_x", "gyro_y", "gyro_z")
ACCELS = ("accel_x", "accel_y", "accel_z")
SENSOR_TARGETS = GYROS + ACCELS
"""The sensors a fault can name: the rate gyros (roll, pitch, yaw rate) and the
accelerometers, body axes."""


class GyroSpec(NamedTuple):
    """One rate gyro as the profile gives it [rad/s]; 0 where the profile has none."""

    sigma: float
    """Standard deviation of its white noise, per sample."""
    bias: float
    drift_rate: float
    """[rad/s per s]"""
    step: float
    """Quantisation step (span / 2^bits); JSBSim truncates toward the minimum, so the
    error lies in [-step, 0]."""
    lag_rad_s: float
    """Bandwidth of its first-order lag (0: none)."""


IDEAL_GYRO = GyroSpec(0.0, 0.0, 0.0, 0.0, 0.0)


class SensorProfile(NamedTuple):
    name: str
    gyros: tuple[GyroSpec, GyroSpec, GyroSpec]
    noisy: tuple[str, ...]
    """The components with noise (each gets its own seed: ``<name>/randomseed``)."""
    components: tuple[str, ...]
    """Every component's output property, in file order."""


def sensors_dir(root: Path | None = None, name: str = "x33") -> Path:
    return aircraft_file(root, name).parent / "sensors"


def profiles(root: Path | None = None, name: str = "x33") -> list[str]:
    """The profiles shipped with the aircraft (folders holding an ``x33-sensors.xml``)."""
    return list(_profiles(sensors_dir(root, name)))


@lru_cache(maxsize=8)
def _profiles(d: Path) -> tuple[str, ...]:
    """Read once per folder: a configuration checks its profile at every validation (a
    ground station's every PARAM_SET)."""
    return tuple(sorted(p.parent.name for p in d.glob(f"*/{SYSTEM_FILE}")))


def profile_file(profile: str, root: Path | None = None, name: str = "x33") -> Path:
    path = sensors_dir(root, name) / profile / SYSTEM_FILE
    if not path.is_file():
        raise VehicleDataError(f"unknown sensor profile {profile!r}; profiles are"
                               f" {', '.join(profiles(root, name))}")
    return path


def _number(el: ET.Element, tag: str, where: str) -> float:
    sub = el.find(tag)
    if sub is None:
        return 0.0
    try:
        x = float((sub.text or "").strip())
    except ValueError:
        raise VehicleDataError(f"{where}: <{tag}> is not a number: {sub.text!r}") from None
    if not math.isfinite(x):
        raise VehicleDataError(f"{where}: <{tag}> is not finite: {x!r}")
    return x


def _gyro(el: ET.Element, where: str) -> GyroSpec:
    noise = el.find("noise")
    sigma = 0.0
    if noise is not None:
        if (noise.get("variation"), noise.get("distribution")) != ("ABSOLUTE", "GAUSSIAN"):
            raise VehicleDataError(f"{where}: a gyro's noise must be ABSOLUTE and GAUSSIAN"
                                   " (the observer bounds it in rad/s)")
        sigma = _number(el, "noise", where)
    step = 0.0
    q = el.find("quantization")
    if q is not None:
        bits = _number(q, "bits", where)
        step = (_number(q, "max", where) - _number(q, "min", where)) / 2.0 ** bits
    return GyroSpec(abs(sigma), _number(el, "bias", where), _number(el, "drift_rate", where),
                    step, _number(el, "lag", where))


def load_profile(profile: str, root: Path | None = None, name: str = "x33") -> SensorProfile:
    """Parse a profile; a missing or malformed element is a VehicleDataError naming it.
    Parsed once per file (the controller derives its terms again at every
    reconfiguration)."""
    return _load(profile_file(profile, root, name), profile)


@lru_cache(maxsize=16)
def _load(path: Path, profile: str) -> SensorProfile:
    try:
        top = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise VehicleDataError(f"{path}: not valid XML ({exc})") from None
    gyros = dict.fromkeys(GYRO_AXES, IDEAL_GYRO)
    noisy: list[str] = []
    comps: list[str] = []
    for ch in top.findall("channel"):
        for el in ch:
            nm = el.get("name", "")
            if not nm.startswith("sensors/"):
                raise VehicleDataError(f"{path}: component {nm!r} must be named sensors/...")
            comps.append(nm)
            if el.find("noise") is not None:
                noisy.append(nm)
            if nm.endswith("-true"):  # a gyro's or accelerometer's twin: the truth the
                for bad in ("noise", "bias", "drift_rate", "quantization"):  # INS's error
                    if el.find(bad) is not None:  # is taken from
                        raise VehicleDataError(f"{path}: {nm} is a noiseless twin: no <{bad}>")
            elif el.tag == "gyro":
                ax = nm.removeprefix("sensors/gyro-")
                if ax not in gyros:
                    raise VehicleDataError(f"{path}: gyro {nm!r} is not sensors/gyro-x|y|z")
                gyros[ax] = _gyro(el, f"{path}: {nm}")
    g = tuple(gyros[a] for a in GYRO_AXES)
    return SensorProfile(profile, (g[0], g[1], g[2]), tuple(noisy), tuple(comps))


PROFILES_FILE = "profiles.toml"


class NavSpec(NamedTuple):
    """A profile's navigation and air-data errors as the observer bounds them (N3), from
    ``aircraft/<name>/sensors/profiles.toml``, the file its XML is written from
    (tools/sensor_profiles.py; a test checks that the committed XML is what it writes), so
    the plant and the observer still read one description. Each error is a stationary
    Gauss-Markov process of this sigma, on a constant alignment bias. A profile the file
    does not list (``ideal``, or a hand-written XML) has none: zero."""

    attitude_sigma_rad: float
    attitude_bias_rad: tuple[float, float, float]
    velocity_sigma_m_s: float
    qbar_sigma: float
    """Relative."""
    attitude_tau_s: float = math.inf
    """The attitude error's correlation time, 2 sigma^2 / ARW^2 (N5; inf: constant)."""
    velocity_tau_s: float = math.inf
    """The velocity error's, 2 sigma^2 / VRW^2."""
    qbar_tau_s: float = math.inf
    """The air data's, the aiding time."""


IDEAL_NAV = NavSpec(0.0, (0.0, 0.0, 0.0), 0.0, 0.0)
NAV_KEYS = ("attitude_sigma_deg", "attitude_bias_deg", "velocity_sigma_m_s", "qbar_sigma",
            "gyro_arw_deg_rt_h", "accel_vrw_m_s_rt_s", "aiding_s")
"""What a profile's table in profiles.toml must give for N3 and N5."""


def _tau(sigma: float, walk: float) -> float:
    """A Gauss-Markov error's correlation time from its sigma and its driving random walk
    (tools/sensor_profiles.py's GaussMarkov.from_walk); inf without a walk."""
    return 2.0 * sigma * sigma / (walk * walk) if walk > 0.0 else math.inf


def load_navigation(profile: str, root: Path | None = None, name: str = "x33") -> NavSpec:
    """The navigation errors of ``profile``; a malformed entry is a VehicleDataError."""
    return _navigation(sensors_dir(root, name) / PROFILES_FILE, profile)


@lru_cache(maxsize=16)
def _navigation(path: Path, profile: str) -> NavSpec:
    import tomllib

    if not path.is_file():
        return IDEAL_NAV
    try:
        table = tomllib.loads(path.read_text()).get(profile)
    except tomllib.TOMLDecodeError as exc:
        raise VehicleDataError(f"{path}: not valid TOML ({exc})") from None
    if not isinstance(table, dict):
        return IDEAL_NAV

    def number(key: str, x: object) -> float:
        if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) \
                or (x < 0.0 and key != "attitude_bias_deg"):
            raise VehicleDataError(f"{path}: [{profile}] {key} = {x!r} is not a finite"
                                   " number (>= 0 but for a bias)")
        return float(x)

    missing = [k for k in NAV_KEYS if k not in table]
    if missing:
        raise VehicleDataError(f"{path}: [{profile}] lacks {', '.join(missing)} (the"
                               " navigation errors the observer bounds)")
    bias = table["attitude_bias_deg"]
    if not isinstance(bias, list) or len(bias) != 3:
        raise VehicleDataError(f"{path}: [{profile}] attitude_bias_deg = {bias!r} is not"
                               " three numbers (roll, pitch, yaw)")
    b = [math.radians(number("attitude_bias_deg", x)) for x in bias]
    att = math.radians(number("attitude_sigma_deg", table["attitude_sigma_deg"]))
    vel = number("velocity_sigma_m_s", table["velocity_sigma_m_s"])
    arw = math.radians(number("gyro_arw_deg_rt_h", table["gyro_arw_deg_rt_h"]) / 60.0)
    vrw = number("accel_vrw_m_s_rt_s", table["accel_vrw_m_s_rt_s"])
    aid = number("aiding_s", table["aiding_s"])
    return NavSpec(att, (b[0], b[1], b[2]), vel, number("qbar_sigma", table["qbar_sigma"]),
                   _tau(att, arw), _tau(vel, vrw), aid if aid > 0.0 else math.inf)
