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

u_N = -k2 z2 + x2 x (J x2) - s(z2) * eta_hat + J alpha2_dot - M_aero, where s(z2) is
sign(z2) (Eq. 20) or z2 / (||z2|| + rho1) (Eq. 33) and * is element-wise.

Virtual control: 'convergent' x2d = R^-1(x1) (-k1 z1 + gamma_d_dot), which gives
z1_dot = -k1 z1 when x2 = x2d; 'literal' is Eq. 16 as printed, x2d = -k1 z1 +
R^-1(x1) gamma_d_dot, which gives z1_dot = -k1 R(x1) z1 and diverges with R2 (eigenvalues
of R2 are +1, +1, -1: the sideslip channel gets positive feedback).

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


class DscState(NamedTuple):
    alpha2: Vec3
    eta_hat: Vec3


class DscTerms(NamedTuple):
    z1: Vec3
    x2d: Vec3
    alpha2: Vec3
    alpha2_dot: Vec3
    z2: Vec3
    eta_hat: Vec3
    u_N: Vec3


def dsc_init(x2: Sequence[float]) -> DscState:
    """Eq. 17's initial condition alpha2(0) = x2(0); eta_hat(0) = 0."""
    return DscState((x2[0], x2[1], x2[2]), (0.0, 0.0, 0.0))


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
    x2d = virtual_control(x1, z1, gamma_d_dot, p.k1, p.kinematics, p.literal_virtual_control)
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
    return (tuple.__new__(DscState, (alpha2_next, eta_next)),
            tuple.__new__(DscTerms, (z1, x2d, a2, a2dot, z2, eh, u_N)))
