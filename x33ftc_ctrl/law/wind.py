"""N4 (beyond the paper, ``fdo.wind = "documented"``): how far an unknown steady wind puts
the navigation solution's angles off the air-relative ones the plant flies.

| symbol | eq. | meaning                                                  | unit       | shape |
|--------|-----|----------------------------------------------------------|------------|-------|
| W      | N4  | the documented wind's largest speed, at the scale        | m/s        | -     |
| v      | N4  | the inertial velocity in body axes (the INS's)           | m/s        | (3,)  |
| V      | N4  | its length                                               | m/s        | -     |
| d_b    | N4  | the local vertical (down), body axes                     | -          | (3,)  |
| n_a    | N4  | where alpha turns v: (-sin alpha, 0, cos alpha)          | -          | (3,)  |
| h_a    | N4  | n_a's horizontal part's length, the norm of n_a x d_b    | -          | -     |
| w_a    | N4  | bound on the wind's error in alpha                       | rad        | -     |
| w_b    | N4  | bound on the wind's error in beta                        | rad        | -     |
| G      | N4  | the wind's moment error per unit wind (north, east)      | ft*lbf*s/m | (3,2) |
| dW     | N4  | L2's share: how far that moment error moves over a frame | rad/s^2    | (3,)  |

An INS gives the inertial velocity v; the aerodynamics see the air-relative v - w, w the
wind (horizontal, |w| <= W: the documented set's north and east components,
aircraft/x33/dispersions.toml). The controller's alpha and beta are v's.
alpha is the angle of v's part in the body x-z plane, p = (v_x, v_z), |p| = V cos(beta).
For two plane vectors p and p - e the angle between them has
sin = |e_perp| / |p - e|, e_perp the part of e across p, here w . n_a, and
|p - e| >= |p| - |e| >= V cos(beta) - W. Over every horizontal w of length up to W,
|w . n_a| <= W h_a, so
    w_a = asin(min(1, W h_a / (V cos(beta) - W)))
beta is the latitude of v's direction over the body x-z plane, and a latitude moves no
further than the direction does: the angle between v and v - w, whose sine is
|w_perp| / |v - w| <= W / (V - W), so
    w_b = asin(min(1, W / (V - W)))
(either is pi/2 once V cos(beta) or V is no more than W). Level and wings level,
n_a . d_b = cos(gamma): a horizontal wind turns alpha only by W |sin gamma| / V, while beta
takes the whole W / V (0.97 deg for 42 m/s at 2,500 m/s); a bank tips the horizontal into
the body x-z plane and w_a grows with it. N3 (x33ftc_ctrl.law.fdo) adds w_a and w_b to the
spans of its alpha and beta. A gust is left out: it is not steady, and the observer's own
angles do not see it (on ideal sensors the angles are air-relative and N4 is off).

With the error learned (x33ftc_ctrl.law.learning), the wind is a model error like the
moments' spreads: one vector w (north, east) for the whole flight, whose moment error moves
only as the frame's state turns the vehicle against it. To first order in W / V the angles'
error is e = (n_a . w_b / (V cos beta), n_b . w_b / V), w_b = w_N north_b + w_E east_b
(NED's north and east in body axes; n_b = (-cos alpha sin beta, cos beta, -sin alpha sin
beta), the direction beta turns v in), and the moment error M(alpha - e_a, beta - e_b) -
M(alpha, beta) = -G w, with
    G_i = D_a,i (n_a . north_b, n_a . east_b) / (V cos beta)
          + D_b,i (n_b . north_b, n_b . east_b) / V          (per axis i, a row of two)
D_a, D_b the moment's slopes in alpha and beta (N3's central secants over its spans). So
over a frame |J^-1 (G_k - G_k-1) w| <= |J^-1| dW with
    dW_i = W |G_k,i - G_k-1,i|                       (the row's Euclidean length)
which L2 adds to dx, as dU1 adds its terms' change; the wind's share of N3 then joins U5's
u as a part the observer learns, and leaves N3's (which the learned test takes whole).
First order: the moment's curvature over the wind's angle (a table breakpoint inside the
span) is left out, as U4's second order in dJ is.
"""

from __future__ import annotations

import math

from x33ftc_ctrl.law.vec import Mat3, Vec3, matvec

NED = tuple[float, float, float, float, float, float, float, float, float]
"""NED's north, east and down unit vectors in body axes, in that order (C_bn's rows; fixed:
native under mypyc)."""


def ned_in_body(qw: float, qx: float, qy: float, qz: float) -> NED:
    """North, east and down in body axes (d_b the last three), from the body-to-NED
    quaternion (normalised here): one evaluation for N4's angles, G and N5's H."""
    n = qw * qw + qx * qx + qy * qy + qz * qz
    return ((qw * qw + qx * qx - qy * qy - qz * qz) / n, 2.0 * (qx * qy - qw * qz) / n,
            2.0 * (qx * qz + qw * qy) / n, 2.0 * (qx * qy + qw * qz) / n,
            (qw * qw - qx * qx + qy * qy - qz * qz) / n, 2.0 * (qy * qz - qw * qx) / n,
            2.0 * (qx * qz - qw * qy) / n, 2.0 * (qy * qz + qw * qx) / n,
            (qw * qw - qx * qx - qy * qy + qz * qz) / n)


def wind_angles(wind_m_s: float, aoa: float, beta: float, vt_m_s: float,
                ned: NED) -> tuple[float, float]:
    """(w_a, w_b) [rad]: the most a horizontal wind of up to ``wind_m_s`` puts ``aoa`` and
    ``beta`` (the inertial velocity's, of length ``vt_m_s``) off the air-relative ones."""
    sa, ca = math.sin(aoa), math.cos(aoa)
    dx, dy, dz = ned[6], ned[7], ned[8]
    x, y, z = -ca * dy, ca * dx + sa * dz, -sa * dy  # n_a x d_b: |.| = h_a, no cancellation
    h_a = math.sqrt(x * x + y * y + z * z)
    return (_angle(wind_m_s * h_a, vt_m_s * math.cos(beta) - wind_m_s),
            _angle(wind_m_s, vt_m_s - wind_m_s))


def _angle(across: float, speed: float) -> float:
    """asin(min(1, across / speed)), pi/2 when the speed is no more than 0."""
    if speed <= 0.0 or across >= speed:
        return 0.5 * math.pi
    return math.asin(across / speed)


W6 = tuple[float, float, float, float, float, float]
"""G row by row (fixed: native under mypyc)."""


def no_wind() -> W6:
    """G where there is none (built, not read from a module constant: see no_gain)."""
    return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def wind_gain(d_a: tuple[float, float, float], d_b: tuple[float, float, float], aoa: float,
              beta: float, vt_m_s: float, ne: NED) -> W6:
    """G, row by row (roll north, roll east, pitch north, ...) [ft*lbf per m/s]: ``d_a``,
    ``d_b`` the moment's slopes in alpha and beta [ft*lbf/rad], ``ne`` ned_in_body's (its
    north and east)."""
    sa, ca, sb, cb = math.sin(aoa), math.cos(aoa), math.sin(beta), math.cos(beta)
    an, ae = (-sa * ne[0] + ca * ne[2]), (-sa * ne[3] + ca * ne[5])
    bn = -ca * sb * ne[0] + cb * ne[1] - sa * sb * ne[2]
    be = -ca * sb * ne[3] + cb * ne[4] - sa * sb * ne[5]
    va, vb = vt_m_s * cb, vt_m_s
    if va <= 0.0:
        return no_wind()
    an, ae, bn, be = an / va, ae / va, bn / vb, be / vb
    return (d_a[0] * an + d_b[0] * bn, d_a[0] * ae + d_b[0] * be,
            d_a[1] * an + d_b[1] * bn, d_a[1] * ae + d_b[1] * be,
            d_a[2] * an + d_b[2] * bn, d_a[2] * ae + d_b[2] * be)


def wind_change(g: W6, g_prev: W6, wind_m_s: float, abs_jinv: Mat3) -> Vec3:
    """dW through |J^-1| [rad/s^2]: the most the wind's moment error moves between the two
    frames' gains."""
    xn, xe = g[0] - g_prev[0], g[1] - g_prev[1]
    yn, ye = g[2] - g_prev[2], g[3] - g_prev[3]
    zn, ze = g[4] - g_prev[4], g[5] - g_prev[5]
    return matvec(abs_jinv, (wind_m_s * math.sqrt(xn * xn + xe * xe),
                             wind_m_s * math.sqrt(yn * yn + ye * ye),
                             wind_m_s * math.sqrt(zn * zn + ze * ze)))
