"""Write each sensor profile's JSBSim system, ``aircraft/x33/sensors/<profile>/x33-sensors.xml``,
from the profiles' figures in ``aircraft/x33/sensors/profiles.toml`` (``make sensors``).

The IMU is JSBSim's ``<gyro>`` and ``<accelerometer>``: white noise discretised at the 250 Hz
frame, sigma = density / sqrt(frame), as PX4 does, plus bias, lag and quantisation.

The navigation solution is an aided INS's: each error is a stationary first-order
Gauss-Markov process e' = -e/tau + q w(t), of standard deviation sigma = q sqrt(tau/2), built
from JSBSim components in the navigation and air-data channels (one set per error ``x``):

| component               | what it is                                                     |
|-------------------------|----------------------------------------------------------------|
| ``sensors/ins-x-w``     | the walk's drive, white of sigma sigma / sqrt(ca): for attitude |
|                         | and velocity an ``<fcs_function>`` of the IMU's own error (the  |
|                         | sensor less its noiseless twin ``sensors/gyro-x-true``, less    |
|                         | the bias and the quantiser's mean) through E(phi, theta) or     |
|                         | C_bn, scaled; for altitude and air data a ``<sensor>`` on 0     |
| ``sensors/ins-x-walk``  | ``<lag_filter>`` of it, c1 = 1/tau: the process, from 0          |
| ``sensors/ins-x-w0``    | ``<sensor>`` on 0: white noise of sigma sigma                    |
| ``sensors/ins-x-e0``    | ``<switch>`` holding w0 as the run starts: the first error      |
| ``sensors/ins-x-err``   | ``<fcs_function>``: walk + e0 exp(-t / tau), the error e         |
| ``sensors/nav-x``, ...  | ``<summer>``: truth + e + bias (air data: truth (1 + e))         |

JSBSim discretises the lag with Tustin's rule, y_n = ca (x_n + x_{n-1}) + cb y_{n-1}, with
ca = c1 dt / (2 + c1 dt); for white x of variance s^2 the output's stationary variance is
ca s^2, hence s = sigma / sqrt(ca). The lag starts from 0; the error that decays from a
draw of sigma at t = 0 makes the sum stationary from the first frame. For attitude q is the
profile's gyro angle random walk and for velocity its accelerometer velocity random walk
(tau = 2 sigma^2 / q^2 follows); altitude and air data take tau = ``aiding_s``. The error
then changes from one frame to the next by q sqrt(dt / 2), sigma sqrt(dt / tau). Driven by
the IMU's own error, which includes the quantiser's (uniform, step / sqrt(12) a sample),
a quantised IMU's walk moves by a little more than its random walk gives.

The IMU channel runs at the 250 Hz frame too (``execrate="4"``), so that its white noise
has the datasheet's density at the rate the flight software reads it.

Usage: ``python tools/sensor_profiles.py`` (write) or ``--check`` (exit 1 when a committed file
differs from what this writes).
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SENSORS = ROOT / "aircraft" / "x33" / "sensors"
FT = 0.3048
G = 9.80665
DEG = math.pi / 180.0
AXES = ("x", "y", "z")


def _g(x: float) -> str:
    return f"{x:g}"


class GaussMarkov:
    """One navigation error's process at the sample ``dt`` (``sigma`` and ``tau`` in the
    error's unit and seconds)."""

    def __init__(self, sigma: float, tau: float, dt: float) -> None:
        self.sigma, self.tau, self.dt = sigma, tau, dt
        self.c1 = 1.0 / tau
        self.ca = self.c1 * dt / (2.0 + self.c1 * dt)
        self.drive = sigma / math.sqrt(self.ca)

    @classmethod
    def from_walk(cls, sigma: float, q: float, dt: float) -> GaussMarkov:
        """The process of a random walk of density ``q`` [unit/sqrt(s)] held at ``sigma``."""
        return cls(sigma, 2.0 * (sigma / q) ** 2, dt)


def _noise(sigma: float, variation: str = "ABSOLUTE") -> str:
    return f'<noise variation="{variation}" distribution="GAUSSIAN">{_g(sigma)}</noise>'


def _bias_span(p: dict[str, Any], short: str) -> tuple[float, float]:
    """A gyro's or an accelerometer's bias and half its range, JSBSim's units."""
    if short == "gyro":
        return p["gyro_bias_deg_h"] / 3600.0 * DEG, p.get("gyro_range_deg_s", 0.0) * DEG
    return p["accel_bias_ug"] * 1e-6 * G / FT, p.get("accel_range_g", 0.0) * G / FT


def _head(kind: str, name: str, ax: str, loc: list[float], lag: float | None) -> list[str]:
    """A gyro's or an accelerometer's opening: its name, place, axis and lag."""
    out = [f'    <{kind} name="{name}">']
    if kind == "accelerometer":
        out.append(f'      <location unit="FT"><x>{_g(loc[0])}</x><y>{_g(loc[1])}</y>'
                   f'<z>{_g(loc[2])}</z></location>')
    out.append(f"      <axis>{ax.upper()}</axis>")
    if lag:
        out.append(f"      <lag>{_g(lag)}</lag>")
    return out


def _imu(p: dict[str, Any], dt: float, loc: list[float]) -> list[str]:
    gyro_sigma = p["gyro_arw_deg_rt_h"] / 60.0 * DEG / math.sqrt(dt)
    acc_sigma = p["accel_vrw_m_s_rt_s"] / math.sqrt(dt) / FT
    lag = p.get("lag_rad_s")
    bits = p.get("bits")
    out = ['  <channel name="IMU" execrate="4">']
    kinds = (("gyro", "gyro", gyro_sigma), ("accelerometer", "accel", acc_sigma))
    for kind, short, sigma in kinds:
        bias, span = _bias_span(p, short)
        for ax in AXES:
            out += _head(kind, f"sensors/{short}-{ax}", ax, loc, lag)
            out.append(f"      {_noise(sigma)}")
            if bias:
                out.append(f"      <bias>{_g(bias)}</bias>")
            if bits:
                out += ["      <quantization>", f"        <bits>{bits}</bits>",
                        f"        <min>{_g(-span)}</min>", f"        <max>{_g(span)}</max>",
                        "      </quantization>"]
            out.append(f"    </{kind}>")
    if gyro_sigma or acc_sigma:  # the truth beside it: the same sensor without its errors
        for kind, short, _ in kinds:
            for ax in AXES:
                out += _head(kind, f"sensors/{short}-{ax}-true", ax, loc, lag)
                out.append(f"    </{kind}>")
    out.append("  </channel>")
    return out


def _own_error(p: dict[str, Any], short: str) -> list[str]:
    """The IMU's own error on each axis, as the navigation sees it: the sensor less its
    noiseless twin, less the bias and the quantiser's mean (the aiding has estimated
    both)."""
    bias, span = _bias_span(p, short)
    bits = p.get("bits")
    mean = bias - (0.5 * 2.0 * span / 2 ** bits if bits else 0.0)  # JSBSim: span / 2^bits
    return [f"<difference><property>sensors/{short}-{ax}</property>"
            f"<property>sensors/{short}-{ax}-true</property><value>{mean!r}</value>"
            "</difference>" for ax in AXES]


def _error(name: str, gm: GaussMarkov, unit: str, drive: str = "") -> list[str]:
    """The five components of one error ``sensors/ins-<name>-err`` [unit]: the walk, the
    first draw and the sum. The walk is driven by ``drive``, a function of white noise of
    sigma ``gm.drive`` (the IMU's own error, scaled), or without it by its own noise."""
    b = f"sensors/ins-{name}"
    walk_in = ([f'    <fcs_function name="{b}-w">', f"      <function>{drive}</function>",
                "    </fcs_function>"] if drive else
               [f'    <sensor name="{b}-w">', "      <input>sensors/ins-zero</input>",
                f"      {_noise(gm.drive)}", "    </sensor>"])
    return [
        f"    <!-- {name}: sigma {_g(gm.sigma)} {unit}, tau {_g(gm.tau)} s -->",
        *walk_in,
        f'    <sensor name="{b}-w0">', "      <input>sensors/ins-zero</input>",
        f"      {_noise(gm.sigma)}", "    </sensor>",
        f'    <lag_filter name="{b}-walk">', f"      <input>{b}-w</input>",
        f"      <c1>{gm.c1!r}</c1>", "    </lag_filter>",
        f'    <switch name="{b}-e0">', f'      <default value="{b}-e0"/>',
        f'      <test value="{b}-w0">simulation/sim-time-sec le 0</test>', "    </switch>",
        f'    <fcs_function name="{b}-err">', "      <function><sum>",
        f"        <property>{b}-walk</property>",
        f"        <product><property>{b}-e0</property><exp><product><value>{-gm.c1!r}</value>"
        "<property>simulation/sim-time-sec</property></product></exp></product>",
        "      </sum></function>", "    </fcs_function>",
    ]


def _sum(out_name: str, truth: str, err: str, bias: float = 0.0) -> list[str]:
    lines = [f'    <summer name="{out_name}">', f"      <input>{truth}</input>",
             f"      <input>{err}</input>"]
    if bias:
        lines.append(f"      <bias>{bias!r}</bias>")
    return [*lines, "    </summer>"]


def _relative(out_name: str, truth: str, err: str) -> list[str]:
    return [f'    <fcs_function name="{out_name}">', "      <function><product>",
            f"        <property>{truth}</property>",
            f"        <sum><value>1</value><property>{err}</property></sum>",
            "      </product></function>", "    </fcs_function>"]


_PHI, _THETA, _PSI = ("<property>attitude/phi-rad</property>",
                      "<property>attitude/theta-rad</property>",
                      "<property>attitude/psi-rad</property>")


def _prod(*xs: str) -> str:
    return "<product>" + "".join(xs) + "</product>"


def _row(terms: list[tuple[int, str]]) -> str:
    """A sum of signed products (+1 or -1, the product's XML)."""
    pos = [t for s, t in terms if s > 0]
    neg = [t for s, t in terms if s < 0]
    plus = "<sum>" + "".join(pos) + "</sum>" if len(pos) > 1 else pos[0]
    if not neg:
        return plus
    minus = "<sum>" + "".join(neg) + "</sum>" if len(neg) > 1 else neg[0]
    return "<difference>" + plus + minus + "</difference>"


def _euler_rates(n: list[str]) -> list[str]:
    """E(phi, theta) n: the Euler angles' rates that the body rates n give, row by row."""
    sp, cp, tt, ct = f"<sin>{_PHI}</sin>", f"<cos>{_PHI}</cos>", f"<tan>{_THETA}</tan>", \
        f"<cos>{_THETA}</cos>"
    return [
        _row([(1, n[0]), (1, _prod(sp, tt, n[1])), (1, _prod(cp, tt, n[2]))]),
        _row([(1, _prod(cp, n[1])), (-1, _prod(sp, n[2]))]),
        "<quotient>" + _row([(1, _prod(sp, n[1])), (1, _prod(cp, n[2]))]) + ct + "</quotient>",
    ]


def _to_ned(a: list[str]) -> list[str]:
    """C_bn a: the body vector a in north, east and down, row by row."""
    sp, cp = f"<sin>{_PHI}</sin>", f"<cos>{_PHI}</cos>"
    st, ct = f"<sin>{_THETA}</sin>", f"<cos>{_THETA}</cos>"
    ss, cs = f"<sin>{_PSI}</sin>", f"<cos>{_PSI}</cos>"
    return [
        _row([(1, _prod(ct, cs, a[0])), (1, _prod(sp, st, cs, a[1])), (-1, _prod(cp, ss, a[1])),
              (1, _prod(cp, st, cs, a[2])), (1, _prod(sp, ss, a[2]))]),
        _row([(1, _prod(ct, ss, a[0])), (1, _prod(sp, st, ss, a[1])), (1, _prod(cp, cs, a[1])),
              (1, _prod(cp, st, ss, a[2])), (-1, _prod(sp, cs, a[2]))]),
        _row([(-1, _prod(st, a[0])), (1, _prod(sp, ct, a[1])), (1, _prod(cp, ct, a[2]))]),
    ]


def _navigation(p: dict[str, Any], dt: float) -> list[str]:
    arw = p["gyro_arw_deg_rt_h"] / 60.0 * DEG           # rad/sqrt(s)
    vrw = p["accel_vrw_m_s_rt_s"] / FT                   # ft/s/sqrt(s)
    att = GaussMarkov.from_walk(p["attitude_sigma_deg"] * DEG, arw, dt)
    vel = GaussMarkov.from_walk(p["velocity_sigma_m_s"] / FT, vrw, dt)
    aid = p["aiding_s"]
    alt = GaussMarkov(p["altitude_sigma_m"] / FT, aid, dt)
    out = ['  <channel name="navigation" execrate="4">']
    # the walks' inputs: the IMU's own error (white of the sensor's sigma q / sqrt(dt)),
    # scaled to the walk's drive and mapped as a strapdown integration maps it
    gn, an = _own_error(p, "gyro"), _own_error(p, "accel")
    ga, aa = att.drive * math.sqrt(dt) / arw, vel.drive * math.sqrt(dt) / vrw
    for ax, row, bias in zip(("phi", "theta", "psi"), _euler_rates(gn),
                             p["attitude_bias_deg"], strict=True):
        out += _error(ax, att, "rad", f"<product><value>{ga!r}</value>{row}</product>")
        out += _sum(f"sensors/nav-{ax}-rad", f"attitude/{ax}-rad", f"sensors/ins-{ax}-err",
                    bias * DEG)
    for ax, truth, row in zip(("vn", "ve", "vd"), ("v-north", "v-east", "v-down"),
                              _to_ned(an), strict=True):
        out += _error(ax, vel, "ft/s", f"<product><value>{aa!r}</value>{row}</product>")
        out += _sum(f"sensors/nav-{ax}-fps", f"velocities/{truth}-fps", f"sensors/ins-{ax}-err")
    out += _error("h", alt, "ft")
    out += _sum("sensors/nav-h-ft", "position/h-sl-ft", "sensors/ins-h-err")
    out.append("  </channel>")
    out.append('  <channel name="air data" execrate="4">')
    for name, truth, key in (("p", "atmosphere/P-psf", "pressure_sigma"),
                             ("qbar", "aero/qbar-psf", "qbar_sigma")):
        out += _error(name, GaussMarkov(p[key], aid, dt), "(relative)")
        out += _relative(f"sensors/ad-{name}-psf", truth, f"sensors/ins-{name}-err")
    out += _error("T", GaussMarkov(p["temperature_sigma_k"] * 1.8, aid, dt), "degR")
    out += _sum("sensors/ad-T-R", "atmosphere/T-R", "sensors/ins-T-err")
    out.append("  </channel>")
    return out


def render(name: str, p: dict[str, Any], top: dict[str, Any]) -> str:
    dt = top["frame_s"]
    head = [
        '<?xml version="1.0"?>',
        "<!--",
        f"  Sensor profile '{name}': {p['title']}.",
        "  Written by tools/sensor_profiles.py from aircraft/x33/sensors/profiles.toml (edit that",
        "  file, then `make sensors`); every number's source: aircraft/x33/README.md, \"Sensors\".",
        "  IMU noise is white, discretised at the 250 Hz frame: sigma = density / sqrt(frame).",
        "  Navigation and air-data errors are stationary Gauss-Markov processes (sigma, tau).",
        "  Units: rad, rad/s, ft/s^2, ft, ft/s, psf, degR.",
        "-->",
        f'<system name="x33-sensors-{name}">',
        '  <property value="0">sensors/ins-zero</property>',
    ]
    body = _imu(p, dt, top["imu_location_ft"]) + _navigation(p, dt)
    return "\n".join([*head, *body, "</system>", ""])


def profiles() -> dict[str, str]:
    top = tomllib.loads((SENSORS / "profiles.toml").read_text())
    return {k: render(k, v, top) for k, v in top.items() if isinstance(v, dict)}


def main(argv: list[str]) -> int:
    stale = []
    for name, text in profiles().items():
        path = SENSORS / name / "x33-sensors.xml"
        if "--check" in argv:
            if not path.is_file() or path.read_text() != text:
                stale.append(str(path.relative_to(ROOT)))
        else:
            path.write_text(text)
    if stale:
        print("not what tools/sensor_profiles.py writes (run `make sensors`): "
              + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
