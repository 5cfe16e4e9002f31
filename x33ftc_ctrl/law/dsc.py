"""Normal control delta_N by adaptive dynamic surface control (Eq. 9-21, 33).

| symbol      | eq.   | meaning                                              | unit        | shape |
|-------------|-------|------------------------------------------------------|-------------|-------|
| x1          | 9     | attitude gamma                                       | rad         | (3,)  |
| x2          | 9     | body rates omega                                     | rad/s       | (3,)  |
| gamma_d     | 14    | commanded attitude                                   | rad         | (3,)  |
| z1          | 14    | first error surface x1 - gamma_d                     | rad         | (3,)  |
| x2d         | 16    | virtual control                                      | rad/s       | (3,)  |
| alpha2      | 17    | x2d filtered, eps2 alpha2_dot + alpha2 = x2d         | rad/s       | (3,)  |
| z2          | 18    | second error surface x2 - alpha2                     | rad/s       | (3,)  |
| eta_hat     | 13/21 | adaptive estimate, eta_hat_dot = c1 z2               | ft*lbf      | (3,)  |
| u_N         | 20/33 | normal torque, delta_N = B^T (B B^T)^-1 u_N          | ft*lbf      | (3,)  |
| M_aero      | -     | nominal clean-configuration aero moment (extension)  | ft*lbf      | (3,)  |
| zeta        | I1    | integral of z1 (extension), while z1 is steady       | rad*s       | (3,)  |
| z1_bar      | I1    | z1 low-passed over T_s                               | rad         | (3,)  |
| calm        | I1    | how long z1 has been steady                          | s           | (3,)  |
| ki          | I1    | its gain; |ki zeta| <= the limit per axis           | 1/s^2       | -     |

u_N = -k2 z2 + x2 x (J x2) - s(z2) * eta_hat + J alpha2_dot - M_aero, where s(z2) is
sign(z2) (Eq. 20) or z2 / (||z2|| + rho1) (Eq. 33) and * is element-wise.

Virtual control: 'convergent' x2d = R^-1(x1) (-k1 z1 + gamma_d_dot), which gives
z1_dot = -k1 z1 when x2 = x2d; 'literal' is Eq. 16 as printed, x2d = -k1 z1 +
R^-1(x1) gamma_d_dot, which gives z1_dot = -k1 R(x1) z1 and diverges with R2 (eigenvalues
of R2 are +1, +1, -1: the sideslip channel gets positive feedback).

Integral action (I1, beyond the paper; on a sensor profile with noise): x2d takes -ki zeta
beside -k1 z1 (inside R^-1 in the convergent form, beside -k1 z1 in the literal one), and
zeta_dot = z1 on each axis once z1 has been steady for T_s (conditional integration):
steady while |z1 - z1_bar| < band and |z1| < span, z1_bar being z1 low-passed over T_s
(1 s, 1 / k1 at the default k1). On a decay of time constant T much longer than T_s,
z1 - z1_bar is about z1 T_s / T; on the first surface's own decay (T = 1/k1) it is about
z1 itself; either way a transient is integrated only once it is well inside the band, and
the hold of T_s keeps out the moment a rise and its decay cross their own low-pass. A
steady error below span is integrated once z1_bar has reached it; while the integral
removes a large one faster than the band allows, the integration stops and starts again
after each hold, so a large bias is taken out in steps. ki |zeta| is clamped to the limit.

Why: a navigation solution's constant attitude bias reads as a constant moment the model
does not have (a heading bias is a sideslip the plant flies and the model does not
see); the rate loop then holds a steady z2 and the first surface a steady z1 of about
z2 / k1, which no term of Eq. 14-21 removes: eta_hat enters through s(z2), which the
boundary layer makes z2 / rho1 near z2 = 0. With ki = k1^2 / 4 (the default at k1 = 1)
the small-error loop s^2 + k1 s + ki is critically damped. zeta, z1_bar and calm start at 0.

The filter (Eq. 17) and the adaptation (Eq. 13) are advanced with their exact zero-order-
hold solution and forward Euler, respectively, over the step dt.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from x33ftc_ctrl.law.kinematics import Kinematics, R_inv
from x33ftc_ctrl.law.vec import Mat3, Vec3, add, cross, matvec, norm, scale, sign, sub


class DscParams(NamedTuple):
    kinematics: Kinematics
    literal_virtual_control: bool
    sign_switching: bool
    k1: float
    k2: float
    eps2: float
    c1: float
    rho1: float
    integral: bool
    ki_k1: float
    """ki / k1."""
    lp: float
    """z1_bar's step, 1 - exp(-dt / T_s)."""
    band: float
    """|z1 - z1_bar| inside which zeta integrates [rad]."""
    span: float
    """|z1| inside which zeta integrates [rad]."""
    settle: float
    """T_s: how long z1 must have been steady before zeta integrates [s]."""
    cap: float
    """|zeta| <= cap = limit / ki [rad*s]."""


class DscState(NamedTuple):
    alpha2: Vec3
    eta_hat: Vec3
    zeta: Vec3
    z1_bar: Vec3
    calm: Vec3


class DscTerms(NamedTuple):
    z1: Vec3
    x2d: Vec3
    alpha2: Vec3
    alpha2_dot: Vec3
    z2: Vec3
    eta_hat: Vec3
    u_N: Vec3


def dsc_init(x2: Sequence[float]) -> DscState:
    """Eq. 17's initial condition alpha2(0) = x2(0); eta_hat(0) = 0; zeta, z1_bar = 0."""
    zero = (0.0, 0.0, 0.0)
    return DscState((x2[0], x2[1], x2[2]), zero, zero, zero, zero)


def switching(z2: Vec3, rho: float, use_sign: bool) -> Vec3:
    """sign(z2) (Eq. 12/31) or the boundary layer z2 / (||z2|| + rho) (Eq. 33/34)."""
    if use_sign:
        return sign(z2)
    return scale(1.0 / (norm(z2) + rho), z2)


def virtual_control(
    x1: Vec3, z1: Vec3, gamma_d_dot: Vec3, k1: float, kinematics: Kinematics, literal: bool
) -> Vec3:
    """x2d: Eq. 16 as printed (literal) or its convergent form (see module docstring)."""
    Ri = R_inv(kinematics, x1)
    if literal:
        return add(scale(-k1, z1), matvec(Ri, gamma_d_dot))
    return matvec(Ri, sub(gamma_d_dot, scale(k1, z1)))


def _calm(calm: float, z1: float, z1_bar: float, p: DscParams, dt: float) -> float:
    """I1 on one axis: how long z1 has been steady [s], 0 when it is not."""
    if abs(z1 - z1_bar) < p.band and abs(z1) < p.span:
        return calm + dt
    return 0.0


def _integrate(zeta: float, z1: float, calm: float, p: DscParams, dt: float) -> float:
    """I1 on one axis: zeta + z1 dt once z1 has been steady for T_s, held otherwise,
    |zeta| <= cap."""
    if calm < p.settle:
        return zeta
    cap = p.cap
    zn = zeta + z1 * dt
    if zn > cap:
        return cap
    if zn < -cap:
        return -cap
    return zn


def dsc_step(
    state: DscState,
    x1: Vec3,
    x2: Vec3,
    gamma_d: Vec3,
    gamma_d_dot: Vec3,
    J: Mat3,
    M_aero: Vec3,
    p: DscParams,
    dt: float,
) -> tuple[DscState, DscTerms]:
    """One step of Eq. 14-21 (33): the normal torque u_N and the next (alpha2, eta_hat)."""
    z1 = (x1[0] - gamma_d[0], x1[1] - gamma_d[1], x1[2] - gamma_d[2])
    zeta, zb, calm = state.zeta, state.z1_bar, state.calm
    if p.integral:  # I1: -k1 z1 - ki zeta, the integral entering as k1 z1 does
        r = p.ki_k1
        ze = (z1[0] + r * zeta[0], z1[1] + r * zeta[1], z1[2] + r * zeta[2])
        x2d = virtual_control(x1, ze, gamma_d_dot, p.k1, p.kinematics,
                              p.literal_virtual_control)
        calm = (_calm(calm[0], z1[0], zb[0], p, dt), _calm(calm[1], z1[1], zb[1], p, dt),
                _calm(calm[2], z1[2], zb[2], p, dt))
        zeta = (_integrate(zeta[0], z1[0], calm[0], p, dt),
                _integrate(zeta[1], z1[1], calm[1], p, dt),
                _integrate(zeta[2], z1[2], calm[2], p, dt))
        lp = p.lp
        zb = (zb[0] + lp * (z1[0] - zb[0]), zb[1] + lp * (z1[1] - zb[1]),
              zb[2] + lp * (z1[2] - zb[2]))
    else:
        x2d = virtual_control(x1, z1, gamma_d_dot, p.k1, p.kinematics,
                              p.literal_virtual_control)
    a2 = state.alpha2
    ie = 1.0 / p.eps2
    a2dot = ((x2d[0] - a2[0]) * ie, (x2d[1] - a2[1]) * ie, (x2d[2] - a2[2]) * ie)
    z2 = (x2[0] - a2[0], x2[1] - a2[1], x2[2] - a2[2])
    s = switching(z2, p.rho1, p.sign_switching)
    eh = state.eta_hat
    gyro = cross(x2, matvec(J, x2))
    Ja = matvec(J, a2dot)
    k2 = p.k2
    u_N = (
        -k2 * z2[0] + gyro[0] - s[0] * eh[0] + Ja[0] - M_aero[0],
        -k2 * z2[1] + gyro[1] - s[1] * eh[1] + Ja[1] - M_aero[1],
        -k2 * z2[2] + gyro[2] - s[2] * eh[2] + Ja[2] - M_aero[2],
    )
    decay = math.exp(-dt * ie)
    alpha2_next = (
        x2d[0] + decay * (a2[0] - x2d[0]),
        x2d[1] + decay * (a2[1] - x2d[1]),
        x2d[2] + decay * (a2[2] - x2d[2]),
    )
    g = p.c1 * dt
    eta_next = (eh[0] + g * z2[0], eh[1] + g * z2[1], eh[2] + g * z2[2])
    return (tuple.__new__(DscState, (alpha2_next, eta_next, zeta, zb, calm)),
            tuple.__new__(DscTerms, (z1, x2d, a2, a2dot, z2, eh, u_N)))
