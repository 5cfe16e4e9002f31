"""What the sensors of a profile give the flight software, and the sensor faults.

The sensors are JSBSim components (``aircraft/x33/sensors/<profile>/x33-sensors.xml``);
:class:`SensorReader` turns their outputs into one :class:`Measured`:

| measured            | from                                                          |
|---------------------|---------------------------------------------------------------|
| body rates          | ``sensors/gyro-x|y|z``: JSBSim's ``<gyro>`` (inertial rates)   |
| specific force      | ``sensors/accel-x|y|z``: ``<accelerometer>`` at the IMU       |
| attitude            | ``sensors/nav-phi|theta|psi-rad``: the navigation solution    |
| velocity, body axes | C_bn(measured attitude) * ``sensors/nav-vn|ve|vd-fps`` (the   |
|                     | navigation velocity; air-relative, as there is no wind)       |
| altitude            | ``sensors/nav-h-ft``                                          |
| air data            | ``sensors/ad-p-psf``, ``ad-qbar-psf``, ``ad-T-R``              |

So alpha and beta, which the controller derives from attitude and velocity, carry the
navigation solution's errors: above Mach 5 entry vehicles take them from navigation (the
Shuttle's air-data probes deployed below Mach 5; the X-33's flush air data system was for
the low-speed part of its flight). Under ``ideal`` every value but the specific force is
JSBSim's own state, read exactly as without sensors.

:class:`SensorFaults` applies the sensor faults of the fault table (``gyro_x`` ...
``accel_z``; stuck, bias, drift, noise) to what the reader gives, in the bridge: JSBSim's
sensor malfunctions offer stuck, low and high only, and the faults must act under every
profile, ``ideal`` included, whose rates do not pass through a component. The noise of a
burst has its own seeded generator per fault.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from x33ftc_ctrl.data.sensorspec import SENSOR_TARGETS, SensorProfile
from x33ftc_ctrl.law.kinematics import euler_to_quat

FT_TO_M = 0.3048
PSF_TO_PA = 4.4482216152605 / FT_TO_M**2
DEG = math.pi / 180.0

SENSOR_KINDS = {"gyro": ("stuck", "bias", "drift", "noise"), "accel": ("stuck", "bias")}
"""Sensor fault kinds: stuck (holds its output of the onset's frame), bias (a jump of
``magnitude``), drift (grows at ``magnitude`` per second), noise (a burst: white noise of
sigma ``magnitude``). Gyro magnitudes in deg/s (deg/s^2 for a drift), accelerometer in m/s^2."""

_READ = ("sensors/gyro-x", "sensors/gyro-y", "sensors/gyro-z",
         "sensors/nav-phi-rad", "sensors/nav-theta-rad", "sensors/nav-psi-rad",
         "sensors/nav-vn-fps", "sensors/nav-ve-fps", "sensors/nav-vd-fps", "sensors/nav-h-ft",
         "sensors/ad-p-psf", "sensors/ad-qbar-psf", "sensors/ad-T-R")
_ACCEL = ("sensors/accel-x", "sensors/accel-y", "sensors/accel-z")


def controller_sensors(configured: str, flown: str) -> str:
    """The profile the controller is configured for (``fdo.sensors``): the one flown,
    unless its configuration names another than ``ideal`` (a controller set up for other
    sensors than it flies). The paper's threshold for a perfect measurement is
    ``fdo.noise = "paper"``."""
    return flown if configured == "ideal" else configured


class Measured(NamedTuple):
    """The sensors' view of one state, SI units."""

    t_s: float
    q_nb: tuple[float, float, float, float]
    v_body_m_s: tuple[float, float, float]
    omega_rad_s: tuple[float, float, float]
    alt_m: float
    qbar_pa: float
    pressure_pa: float
    temperature_k: float
    accel_m_s2: tuple[float, float, float]
    """Specific force at the IMU, body axes."""


def c_bn(q: tuple[float, float, float, float], v: tuple[float, float, float]
         ) -> tuple[float, float, float]:
    """A NED vector in body axes, for the attitude quaternion q = [w, x, y, z]."""
    w, x, y, z = q
    n, e, d = v
    return ((1 - 2 * (y * y + z * z)) * n + 2 * (x * y + w * z) * e + 2 * (x * z - w * y) * d,
            2 * (x * y - w * z) * n + (1 - 2 * (x * x + z * z)) * e + 2 * (y * z + w * x) * d,
            2 * (x * z + w * y) * n + 2 * (y * z - w * x) * e + (1 - 2 * (x * x + y * y)) * d)


class SensorReader:
    """Reads a profile's outputs; ``node`` looks a JSBSim property up (a clear error when
    the profile lacks one)."""

    def __init__(self, node: Callable[[str], Any], profile: SensorProfile) -> None:
        # a profile without gyros (ideal) is the truth: JSBSim's own state, read as is
        self.ideal = "sensors/gyro-x" not in profile.components
        # a profile without accelerometers gives 0 (HIL_SENSOR's fields then say nothing)
        self._acc = [node(p).get_double_value if p in profile.components else _zero
                     for p in _ACCEL]
        self._get = [] if self.ideal else [node(p).get_double_value for p in _READ]

    def read(self, s: Any) -> Measured:
        """``s``: the plant's true state (a PlantState)."""
        ga, gb, gc = self._acc
        ax, ay, az = ga() * FT_TO_M, gb() * FT_TO_M, gc() * FT_TO_M
        if self.ideal:
            return tuple.__new__(Measured, (s.t_s, s.q_nb, s.v_body_m_s, s.omega_rad_s,
                                            s.alt_m, s.qbar_pa, s.pressure_pa,
                                            s.temperature_k, (ax, ay, az)))
        (p, q, r, phi, theta, psi, vn, ve, vd, h, p_psf, qbar, temp_r) = [
            g() for g in self._get]
        quat = euler_to_quat(phi, theta, psi)
        u, v, w = c_bn(quat, (vn * FT_TO_M, ve * FT_TO_M, vd * FT_TO_M))
        return tuple.__new__(Measured, (s.t_s, quat, (u, v, w), (p, q, r), h * FT_TO_M,
                                        qbar * PSF_TO_PA, p_psf * PSF_TO_PA, temp_r / 1.8,
                                        (ax, ay, az)))


def _zero() -> float:
    return 0.0


class _Active(NamedTuple):
    target: int
    """Index in SENSOR_TARGETS."""
    kind: str
    value: float
    """SI: rad/s (gyro bias, sigma), rad/s^2 (drift), m/s^2 (accelerometer bias)."""
    onset_s: float
    rng: Any


class SensorFaults:
    """The sensor faults in force, applied to each :class:`Measured` (:meth:`apply`)."""

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self._active: dict[int, _Active] = {}
        """By fault number (the injector's index)."""
        self._held: dict[int, float] = {}
        """A stuck sensor's value, by target."""
        self._pending: list[int] = []
        """Targets stuck from this frame on: they hold this frame's output."""

    def __bool__(self) -> bool:
        return bool(self._active)

    def start(self, number: int, target: str, kind: str, magnitude: float | None,
              t: float) -> None:
        i = SENSOR_TARGETS.index(target)
        si = DEG if i < 3 else 1.0
        value = (magnitude or 0.0) * si
        rng = np.random.default_rng([self.seed, number]) if kind == "noise" else None
        self._active[number] = _Active(i, kind, value, t, rng)
        if kind == "stuck":
            self._pending.append(i)

    def stop(self, number: int) -> None:
        f = self._active.pop(number, None)
        if f is not None and f.kind == "stuck":
            self._held.pop(f.target, None)
            if f.target in self._pending:
                self._pending.remove(f.target)

    def apply(self, m: Measured) -> Measured:
        """``m`` with the faults in force. A sensor stuck from this frame on holds what it
        gives in this frame (its other faults included), so nothing before a fault's onset
        needs keeping."""
        if not self._active:
            return m
        vals = list(_values(m))
        for f in self._active.values():
            if f.kind == "bias":
                vals[f.target] += f.value
            elif f.kind == "drift":
                vals[f.target] += f.value * (m.t_s - f.onset_s)
            elif f.kind == "noise":
                vals[f.target] += f.value * float(f.rng.standard_normal())
        for i in self._pending:
            self._held[i] = vals[i]
        self._pending.clear()
        for i, held in self._held.items():
            vals[i] = held
        return m._replace(omega_rad_s=(vals[0], vals[1], vals[2]),
                          accel_m_s2=(vals[3], vals[4], vals[5]))


def _values(m: Measured) -> tuple[float, ...]:
    return (*m.omega_rad_s, *m.accel_m_s2)
