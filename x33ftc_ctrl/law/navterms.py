"""N3-N5 at a frame's state (x33ftc_ctrl.law.step's navigation stage, for the next
frame's threshold): what the navigation solution's and the air data's errors (N3) and a
steady wind (N4) can move the observer's model by, and, with the error learned, the gains
L2 takes their frame-to-frame change from (N4's G, N5's H).

| name    | eq.   | meaning                                                        | unit    |
|---------|-------|----------------------------------------------------------------|---------|
| d_ang   | N3    | the navigation's angle error: attitude, then velocity over V   | rad     |
| w_a,w_b | N4    | the wind's, in alpha and in beta (x33ftc_ctrl.law.wind)        | rad     |
| spans   | N3-N4 | d_ang + w_a and d_ang + w_b: where the basic moment is taken   | rad     |
| n3, n4  | N3-N4 | N3 through abs(J^-1), and the wind's share of it               | rad/s^2 |
| D_a,D_b | N4-N5 | the basic moment's central secants over the spans              | ft*lbf  |
| G, H    | N4-N5 | the wind's and the INS errors' gains (x33ftc_ctrl.law.navlearn) | -       |
"""

from __future__ import annotations

import math

from x33ftc_ctrl.law.fdo import navigation_bound
from x33ftc_ctrl.law.navlearn import Gain, nav_gain, no_gain
from x33ftc_ctrl.law.params import ControllerParams
from x33ftc_ctrl.law.vec import Vec3
from x33ftc_ctrl.law.wind import W6, ned_in_body, no_wind, wind_angles, wind_gain

_ZERO: Vec3 = (0.0, 0.0, 0.0)


def navigation_terms(p: ControllerParams, M_aero: Vec3, tau_model: Vec3,
                     q: tuple[float, float, float, float], v: Vec3, omega: Vec3,
                     aoa: float, beta: float, vt: float, vt_fps: float, qbar_psf: float,
                     mach: float) -> tuple[Vec3, Vec3, W6, bool, Gain, bool]:
    """(n3, n4, G, G defined, H, H defined) at this frame's state (``p.nav``): ``M_aero``
    the basic moment and ``tau_model`` the model's B delta here, ``q`` and ``v`` the
    navigation solution's attitude and body velocity [m/s], ``vt`` its speed [m/s]."""
    if not p.nominal_aero:  # no moment model: only q-bar's share of B delta
        n3, n4 = navigation_bound(_ZERO, _ZERO, _ZERO, _ZERO, _ZERO, tau_model, p.nav_q,
                                  p.abs_jinv, 0.0, 0.0, 0.0)
        return n3, n4, no_wind(), False, no_gain(), False
    ned = ned_in_body(q[0], q[1], q[2], q[3])
    s_theta = abs(ned[6])  # |sin theta|: down's body x is -sin theta
    da = math.sqrt(p.nav_a + p.nav_b * s_theta) + p.nav_vel / vt
    w_a = w_b = 0.0
    if p.nav_wind > 0.0:  # N4: the wind's share of the angles' error
        w_a, w_b = wind_angles(p.nav_wind, aoa, beta, vt, ned)
    sa, sb = da + w_a, da + w_b
    Ma = p.M_aero
    a_hi = Ma.at(qbar_psf, mach, aoa + sa, beta, omega, vt_fps)
    a_lo = Ma.at(qbar_psf, mach, aoa - sa, beta, omega, vt_fps)
    b_hi = Ma.at(qbar_psf, mach, aoa, beta + sb, omega, vt_fps)
    b_lo = Ma.at(qbar_psf, mach, aoa, beta - sb, omega, vt_fps)
    n3, n4 = navigation_bound(M_aero, a_hi, a_lo, b_hi, b_lo, tau_model, p.nav_q,
                              p.abs_jinv, da, w_a, w_b)
    wind_g, wind_on, nav_h, nav_on = no_wind(), False, no_gain(), False
    if p.learn and (p.nav_wind > 0.0 or p.nav_learn):  # the slopes of N3's secants
        d_a = ((a_hi[0] - a_lo[0]) / (2.0 * sa), (a_hi[1] - a_lo[1]) / (2.0 * sa),
               (a_hi[2] - a_lo[2]) / (2.0 * sa))
        d_b = ((b_hi[0] - b_lo[0]) / (2.0 * sb), (b_hi[1] - b_lo[1]) / (2.0 * sb),
               (b_hi[2] - b_lo[2]) / (2.0 * sb))
        if p.nav_wind > 0.0:  # N4's G, for L2's dW at the next frame
            wind_g = wind_gain(d_a, d_b, aoa, beta, vt, ned)
            wind_on = True
        if p.nav_learn:  # N5's H, for L2's dN at the next frame
            nav_h, nav_on = nav_gain(d_a, d_b, (M_aero[0] + tau_model[0],
                                                M_aero[1] + tau_model[1],
                                                M_aero[2] + tau_model[2]), aoa, beta, v, ned)
    return n3, n4, wind_g, wind_on, nav_h, nav_on
