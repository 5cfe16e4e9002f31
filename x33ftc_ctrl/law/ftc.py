"""Fault compensation delta_C (Eq. 29-34).

| symbol    | eq.   | meaning                                                 | unit    | shape |
|-----------|-------|---------------------------------------------------------|---------|-------|
| u_C       | 31/34 | compensation torque, delta_C = B^T (B B^T)^-1 u_C       | ft*lbf  | (3,)  |
| lam       | 31    | the FTC constant lambda                                 | -       | -     |
| sigma_bar | 31    | 1 - max f_i, from the design bound on the LOE           | -       | -     |

u_C = -s(z2) (||B delta_N|| + lam ||B delta_N|| / sigma_bar), s = sign (Eq. 31) or
z2 / (||z2|| + rho2) (Eq. 34). B delta_N = u_N exactly for the unlimited minimum-norm
allocation of a full-rank B, so ||u_N|| is used. delta_F = delta_N + delta_C (Eq. 29) is
allocated as B^T (B B^T)^-1 (u_N + u_C): the allocation is linear.
"""

from __future__ import annotations

from x33ftc_ctrl.law.dsc import switching
from x33ftc_ctrl.law.vec import Vec3, norm, scale


def compensation_torque(
    z2: Vec3, u_N: Vec3, lam: float, sigma_bar: float, rho2: float, use_sign: bool
) -> Vec3:
    """u_C of Eq. 31 (sign) or Eq. 34 (boundary layer)."""
    mag = norm(u_N) * (1.0 + lam / sigma_bar)
    return scale(-mag, switching(z2, rho2, use_sign))
