"""Command shaping (beyond the paper): a second-order low-pass on the torque the control
law demands, before it is allocated to the surfaces (``controller.shaping_rad_s``, on a
sensor profile with noise).

| symbol   | eq. | meaning                                                     | unit   | shape |
|----------|-----|-------------------------------------------------------------|--------|-------|
| u        | S1  | demanded torque u_N + u_C                                   | ft*lbf | (3,)  |
| u_s      | S1  | shaped torque, H(s) = wc^2 / (s^2 + 2 zeta wc s + wc^2)     | ft*lbf | (3,)  |
| wc, zeta | S1  | the corner (per axis; 0: none) and the damping              | rad/s  | (3,)  |
| K        | S2  | tan(wc dt / 2): Tustin's rule, prewarped at wc              | -      | -     |
| b0..a2   | S2  | b0 = K^2 / D, b1 = 2 b0, b2 = b0, a1 = 2 (K^2 - 1) / D,     | -      | -     |
|          |     | a2 = (1 - 2 zeta K + K^2) / D, D = 1 + 2 zeta K + K^2       |        |       |
| z1, z2   | S3  | direct form II transposed: y = b0 x + z1,                   | ft*lbf | (3,)  |
|          |     | z1' = b1 x - a1 y + z2, z2' = b2 x - a2 y                   |        |       |

Why: at the reentry point the surfaces give little moment for the inertia, so the rate
loop's gain k2 B^+ is some 50 degrees of surface per degree per second of rate error, and
the dynamic surface controller's J alpha2_dot differentiates the measured attitude once
more (Eq. 17). White gyro noise and the navigation solution's random walk then drive every
surface at its rate limit on a tactical-grade IMU. Above the rate loop's bandwidth
(k2 / J: 2.9-7.2 rad/s) the shaping takes both away at 40 dB per decade. The allocated
deflections are those of the shaped torque, so the observer's model (B delta) stays the
command the surfaces get. The filter starts at rest on the first demand (S3 with y = x
held).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from x33ftc_ctrl.law.vec import Vec3


class ShapingParams(NamedTuple):
    """S2's coefficients, per axis."""

    b0: Vec3
    b1: Vec3
    b2: Vec3
    a1: Vec3
    a2: Vec3


class ShapingState(NamedTuple):
    z1: Vec3
    z2: Vec3


def _coefficients(wc: float, zeta: float, dt: float) -> tuple[float, float, float, float,
                                                              float]:
    if wc <= 0.0:  # no shaping on this axis: y = x
        return 1.0, 0.0, 0.0, 0.0, 0.0
    k = math.tan(0.5 * wc * dt)
    d = 1.0 + 2.0 * zeta * k + k * k
    b0 = k * k / d
    return b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) / d, (1.0 - 2.0 * zeta * k + k * k) / d


def shaping_params(wc: Vec3, zeta: float, dt: float) -> ShapingParams:
    """S2 for the corners ``wc`` [rad/s] per axis, the damping ``zeta`` and the frame
    ``dt`` [s]."""
    c0 = _coefficients(wc[0], zeta, dt)
    c1 = _coefficients(wc[1], zeta, dt)
    c2 = _coefficients(wc[2], zeta, dt)
    return ShapingParams((c0[0], c1[0], c2[0]), (c0[1], c1[1], c2[1]), (c0[2], c1[2], c2[2]),
                         (c0[3], c1[3], c2[3]), (c0[4], c1[4], c2[4]))


def shaping_init(p: ShapingParams, x: Vec3) -> ShapingState:
    """At rest on ``x``: the state whose output is ``x`` while ``x`` is held."""
    b1, b2, a1, a2 = p.b1, p.b2, p.a1, p.a2
    c20, c21, c22 = b2[0] - a2[0], b2[1] - a2[1], b2[2] - a2[2]
    return ShapingState(((b1[0] - a1[0] + c20) * x[0], (b1[1] - a1[1] + c21) * x[1],
                         (b1[2] - a1[2] + c22) * x[2]), (c20 * x[0], c21 * x[1], c22 * x[2]))


def shaping_step(p: ShapingParams, s: ShapingState, x: Vec3) -> tuple[ShapingState, Vec3]:
    """S3: this frame's shaped torque and the next state."""
    z1, z2 = s.z1, s.z2
    b0, b1, b2, a1, a2 = p.b0, p.b1, p.b2, p.a1, p.a2
    y0 = b0[0] * x[0] + z1[0]
    y1 = b0[1] * x[1] + z1[1]
    y2 = b0[2] * x[2] + z1[2]
    n1 = (b1[0] * x[0] - a1[0] * y0 + z2[0], b1[1] * x[1] - a1[1] * y1 + z2[1],
          b1[2] * x[2] - a1[2] * y2 + z2[2])
    n2 = (b2[0] * x[0] - a2[0] * y0, b2[1] * x[1] - a2[1] * y1, b2[2] * x[2] - a2[2] * y2)
    return ShapingState(n1, n2), (y0, y1, y2)
