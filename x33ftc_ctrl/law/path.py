"""The flight-path terms of the reentry kinematics (beyond the paper's R2, Eq. 3).

The paper's R2 gives gamma_dot = R2(gamma) omega for gamma = [mu, alpha, beta] (bank about
the velocity vector, angle of attack, sideslip). That is the rotation of the body alone:
it leaves out how the velocity vector itself turns under the aerodynamic force and
gravity, and how the local vertical turns as the vehicle flies over a round Earth. With
``controller.kinematics = "R2-path"`` those are known feed-forward terms:

    gamma_dot = R2(gamma) omega + f_path(x)

| symbol   | eq. | meaning                                                      | unit   | shape |
|----------|-----|--------------------------------------------------------------|--------|-------|
| v        | P1  | air-relative velocity in body axes [u, v, w]; V = |v|        | m/s    | (3,)  |
| d        | P1  | local down in body axes (third column of C_body<-NED)        | -      | (3,)  |
| F_w      | P2  | aerodynamic force in wind axes (-D, Y, -L) (aircraft/x33)    | N      | (3,)  |
| g        | P3  | gravity GM / (R + h)^2                                       | m/s^2  | -     |
| v_dot    | P4  | v_dot = C_bw F_w / m + g d - omega x v                       | m/s^2  | (3,)  |
| alpha    | P5  | alpha_dot = (u w_dot - w u_dot) / (u^2 + w^2)                | rad/s  | -     |
| beta     | P5  | beta_dot = (V v_dot - v V_dot) / (V sqrt(u^2 + w^2))         | rad/s  | -     |
| rho_en   | P6  | transport rate of the local frame, (v_E, -v_N, 0) / (R + h)  | rad/s  | (3,)  |
| d_dot    | P6  | d_dot = -(omega - C_bn rho_en) x d                           | 1/s    | (3,)  |
| mu       | P7  | mu = atan2(M12, M22), M1 = r1 . d, M2 = r2 . d (rows of C_wb)| rad    | -     |
| mu_dot   | P7  | (M22 M12_dot - M12 M22_dot) / (M12^2 + M22^2)                | rad/s  | -     |
| f_path   | P8  | f_path = (mu_dot, alpha_dot, beta_dot) - R2(gamma) omega     | rad/s  | (3,)  |

P4 is Newton's law in body axes for the velocity relative to the Earth, the attitude and
the rates omega relative to the Earth (JSBSim's p, q, r); the Coriolis acceleration
2 Omega_E x v (0.36 m/s^2 at most at 2,500 m/s, 3.7 % of g) needs the latitude, which the
controller is not sent, and is left out. P7 differentiates the bank angle's definition
(x33ftc_ctrl.law.kinematics.reentry_attitude): with r1 = (-ca sb, cb, -sa sb) and
r2 = (-sa, 0, ca), M12_dot = r1_dot . d + r1 . d_dot, M22_dot = r2_dot . d + r2 . d_dot,
r1_dot = alpha_dot (sa sb, 0, -ca sb) + beta_dot (-ca cb, -sb, -sa cb),
r2_dot = alpha_dot (-ca, 0, -sa). At beta = 0 and a level path this is the wind-axes form
alpha_dot = q - tan(beta)(p ca + r sa) - L / (m V cos(beta)) + g cos(gamma) cos(mu) /
(V cos(beta)) and its companions (Stevens and Lewis); on a round Earth the local vertical
turns at V / (R + h), which is where (g - V^2 / r) enters the flight-path angle.

The drag acts along the velocity: it changes V alone, and its parts of P5 cancel exactly
(u w_dot - w u_dot and V v_dot - v V_dot), so the controller passes it as 0 and saves its
table lookup.
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple

from x33ftc_ctrl.law.kinematics import Quat
from x33ftc_ctrl.law.vec import Vec3

GM_EARTH: Final = 3.986004418e14
"""Earth's gravitational parameter [m^3/s^2] (WGS84)."""
R_EARTH_M: Final = 6371000.0
"""Mean Earth radius [m]: the controller is not sent its latitude, so not the ellipsoid's."""


class PathParams(NamedTuple):
    mass_kg: float
    gm: float
    r_earth_m: float


def path_params(mass_kg: float) -> PathParams:
    return PathParams(mass_kg, GM_EARTH, R_EARTH_M)


def path_rates(gamma: Vec3, q_nb: Quat, v_body: Vec3, omega: Vec3, alt_m: float,
               force_wind_n: Vec3, p: PathParams) -> Vec3:
    """f_path (P8): what gamma_dot has beyond R2(gamma) omega. ``force_wind_n`` is
    (drag, side force, lift) [N], as JSBSim's aerodynamics defines them."""
    u, v, w = v_body
    uw2 = u * u + w * w
    uw = math.sqrt(uw2)
    vt = math.sqrt(uw2 + v * v)
    ca, sa, cb, sb = u / uw, w / uw, uw / vt, v / vt
    # P1: C_body<-NED from the quaternion; d its third column
    qw, qx, qy, qz = q_nb
    n2 = qw * qw + qx * qx + qy * qy + qz * qz
    c00 = (qw * qw + qx * qx - qy * qy - qz * qz) / n2
    c01 = 2.0 * (qx * qy + qw * qz) / n2
    c10 = 2.0 * (qx * qy - qw * qz) / n2
    c11 = (qw * qw - qx * qx + qy * qy - qz * qz) / n2
    c20 = 2.0 * (qx * qz + qw * qy) / n2
    c21 = 2.0 * (qy * qz - qw * qx) / n2
    dx = 2.0 * (qx * qz - qw * qy) / n2
    dy = 2.0 * (qy * qz + qw * qx) / n2
    dz = (qw * qw - qx * qx - qy * qy + qz * qz) / n2
    # P2: (-D, Y, -L) in wind axes to body axes, C_bw = C_wb^T
    fx, fy, fz = -force_wind_n[0], force_wind_n[1], -force_wind_n[2]
    im = 1.0 / p.mass_kg
    ax = (ca * cb * fx - ca * sb * fy - sa * fz) * im
    ay = (sb * fx + cb * fy) * im
    az = (sa * cb * fx - sa * sb * fy + ca * fz) * im
    # P3, P4
    r = p.r_earth_m + alt_m
    g = p.gm / (r * r)
    pr, qr, rr = omega
    ud = ax + g * dx - (qr * w - rr * v)
    vd = ay + g * dy - (rr * u - pr * w)
    wd = az + g * dz - (pr * v - qr * u)
    # P5
    a_dot = (u * wd - w * ud) / uw2
    vt_dot = (u * ud + v * vd + w * wd) / vt
    b_dot = (vt * vd - v * vt_dot) / (vt * uw)
    # P6: the NED velocity (C_nb v) and the transport rate, in body axes
    vn = c00 * u + c10 * v + c20 * w
    ve = c01 * u + c11 * v + c21 * w
    rn, re = ve / r, -vn / r
    ox = pr - (c00 * rn + c01 * re)
    oy = qr - (c10 * rn + c11 * re)
    oz = rr - (c20 * rn + c21 * re)
    ddx = -(oy * dz - oz * dy)
    ddy = -(oz * dx - ox * dz)
    ddz = -(ox * dy - oy * dx)
    # P7
    m12 = -ca * sb * dx + cb * dy - sa * sb * dz
    m22 = -sa * dx + ca * dz
    m12_dot = (a_dot * (sa * sb * dx - ca * sb * dz) + b_dot * (-ca * cb * dx - sb * dy
               - sa * cb * dz) + (-ca * sb * ddx + cb * ddy - sa * sb * ddz))
    m22_dot = a_dot * (-ca * dx - sa * dz) + (-sa * ddx + ca * ddz)
    mu_dot = (m22 * m12_dot - m12 * m22_dot) / (m12 * m12 + m22 * m22)
    # P8: minus R2(gamma) omega
    cg, sg = math.cos(gamma[1]), math.sin(gamma[1])
    return (mu_dot - (cg * pr + sg * rr), a_dot - qr, b_dot - (sg * pr - cg * rr))
