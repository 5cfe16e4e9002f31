"""Attitude kinematics of the paper (Eq. 3) and frame conversions.

| symbol | eq. | meaning                                               | unit   | shape |
|--------|-----|-------------------------------------------------------|--------|-------|
| gamma  | 3   | attitude: R1 [roll, pitch, yaw], R2 [bank, aoa, beta] | rad    | (3,)  |
| omega  | 1   | body rates [p, q, r]                                  | rad/s  | (3,)  |
| R1     | 3   | ascent kinematics, gamma_dot = R1(gamma) omega        | -      | (3,3) |
| R2     | 3   | reentry kinematics, gamma_dot = R2(gamma) omega       | -      | (3,3) |
| q      | -   | attitude quaternion body w.r.t. local NED, [w,x,y,z]  | -      | (4,)  |

R2 depends only on the angle of attack gamma[1]; it is its own inverse (R2 @ R2 = I,
det R2 = -1). R1 is singular at cos(theta) = 0 (pitch +-90 deg), where a
:class:`KinematicsSingularError` is raised instead of returning NaN or Inf.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import StrEnum
from typing import Final

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

COS_THETA_MIN: Final = 1e-6
"""|cos(theta)| below this makes R1 singular."""


class KinematicsSingularError(ValueError):
    """The kinematics matrix is singular at this attitude (R1 at pitch +-90 deg)."""


class Kinematics(StrEnum):
    """Which attitude kinematics the controller uses: the paper's R1 or R2, or R2 with the
    flight-path terms (x33ftc_ctrl.law.path) as known feed-forward, gamma_dot = R2 omega + f."""

    R1 = "R1"
    R2 = "R2"
    R2_PATH = "R2-path"


def skew(w: Sequence[float]) -> Mat3:
    """The paper's omega^x: skew(w) v = w x v."""
    return ((0.0, -w[2], w[1]), (w[2], 0.0, -w[0]), (-w[1], w[0], 0.0))


def _cos_theta(theta: float) -> float:
    c = math.cos(theta)
    if abs(c) < COS_THETA_MIN:
        raise KinematicsSingularError(
            f"R1 is singular at pitch {math.degrees(theta):.6f} deg (|cos theta| = {abs(c):.3g}"
            f" < {COS_THETA_MIN}); use R2 or keep pitch away from +-90 deg"
        )
    return c


def R1(gamma: Sequence[float]) -> Mat3:
    """Ascent kinematics R1(gamma), gamma = [roll, pitch, yaw] (Eq. 3)."""
    phi, theta = gamma[0], gamma[1]
    c = _cos_theta(theta)
    sp, cp, t = math.sin(phi), math.cos(phi), math.tan(theta)
    return ((1.0, t * sp, t * cp), (0.0, cp, -sp), (0.0, sp / c, cp / c))


def R1_inv(gamma: Sequence[float]) -> Mat3:
    """Inverse of R1: omega = R1_inv(gamma) gamma_dot."""
    phi, theta = gamma[0], gamma[1]
    c = _cos_theta(theta)
    sp, cp, st = math.sin(phi), math.cos(phi), math.sin(theta)
    return ((1.0, 0.0, -st), (0.0, cp, sp * c), (0.0, -sp, cp * c))


def R2(gamma: Sequence[float]) -> Mat3:
    """Reentry kinematics R2(gamma), gamma = [bank, aoa, beta] (Eq. 3)."""
    ca, sa = math.cos(gamma[1]), math.sin(gamma[1])
    return ((ca, 0.0, sa), (0.0, 1.0, 0.0), (sa, 0.0, -ca))


def R2_inv(gamma: Sequence[float]) -> Mat3:
    """Inverse of R2, which is R2 itself."""
    return R2(gamma)


def R(kind: Kinematics, gamma: Sequence[float]) -> Mat3:
    return R1(gamma) if kind is Kinematics.R1 else R2(gamma)


def R_inv(kind: Kinematics, gamma: Sequence[float]) -> Mat3:
    return R1_inv(gamma) if kind is Kinematics.R1 else R2_inv(gamma)


def euler_to_quat(roll: float, pitch: float, yaw: float) -> Quat:
    """ZYX Euler angles [rad] -> quaternion [w, x, y, z], body w.r.t. NED."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quat_to_euler(q: Sequence[float]) -> Vec3:
    """Quaternion [w, x, y, z] (body w.r.t. NED) -> ZYX Euler [roll, pitch, yaw] [rad]."""
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


def down_in_body(q: Sequence[float]) -> Vec3:
    """Local 'down' unit vector expressed in body axes (third column of C_body<-NED)."""
    w, x, y, z = q
    n2 = w * w + x * x + y * y + z * z
    return (
        2.0 * (x * z - w * y) / n2,
        2.0 * (y * z + w * x) / n2,
        (w * w - x * x - y * y + z * z) / n2,
    )


def reentry_attitude(q: Sequence[float], v_body: Sequence[float]) -> Vec3:
    """gamma = [bank, aoa, beta] [rad] from attitude quaternion and air-relative velocity.

    ``v_body`` is the air-relative velocity in body axes [u, v, w] (any unit).
    aoa = atan2(w, u), beta = atan2(v, sqrt(u^2 + w^2)) (as JSBSim); the velocity bank
    angle mu is the roll of the wind axes about the velocity vector: with
    M = C_wind<-body C_body<-NED,
    mu = atan2(M[1, 2], M[2, 2]).
    """
    u, v, w = v_body
    uw = math.sqrt(u * u + w * w)
    vt = math.sqrt(uw * uw + v * v)
    if not (uw > 0.0 and vt < math.inf):
        raise ValueError(
            f"reentry attitude needs a finite airspeed with u, w not both 0, got {tuple(v_body)}"
        )
    ca, sa, cb, sb = u / uw, w / uw, uw / vt, v / vt
    dx, dy, dz = down_in_body(q)
    m12 = -ca * sb * dx + cb * dy - sa * sb * dz
    m22 = -sa * dx + ca * dz
    return (math.atan2(m12, m22), math.atan2(w, u), math.atan2(v, uw))


def quat_from_dcm(C: Sequence[Sequence[float]]) -> Quat:
    """Quaternion [w, x, y, z] of the rotation whose matrix C_body<-NED is ``C``."""
    tr = C[0][0] + C[1][1] + C[2][2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = (0.25 * s, (C[1][2] - C[2][1]) / s, (C[2][0] - C[0][2]) / s, (C[0][1] - C[1][0]) / s)
    elif C[0][0] > C[1][1] and C[0][0] > C[2][2]:
        s = 2.0 * math.sqrt(1.0 + C[0][0] - C[1][1] - C[2][2])
        q = ((C[1][2] - C[2][1]) / s, 0.25 * s, (C[0][1] + C[1][0]) / s, (C[0][2] + C[2][0]) / s)
    elif C[1][1] > C[2][2]:
        s = 2.0 * math.sqrt(1.0 + C[1][1] - C[0][0] - C[2][2])
        q = ((C[2][0] - C[0][2]) / s, (C[0][1] + C[1][0]) / s, 0.25 * s, (C[1][2] + C[2][1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + C[2][2] - C[0][0] - C[1][1])
        q = ((C[0][1] - C[1][0]) / s, (C[0][2] + C[2][0]) / s, (C[1][2] + C[2][1]) / s, 0.25 * s)
    return q if q[0] >= 0.0 else (-q[0], -q[1], -q[2], -q[3])


def attitude_from_reentry(gamma: Sequence[float], vt: float) -> tuple[Quat, Vec3]:
    """Quaternion and body air velocity for gamma = [bank, aoa, beta] with a level flight
    path heading north (flight-path angle 0, heading 0): the inverse of
    :func:`reentry_attitude` for that path. C_body<-NED = C_body<-wind R_x(bank)."""
    mu, a, b = gamma
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    cm, sm = math.cos(mu), math.sin(mu)
    # C_body<-wind is the transpose of C_wind<-body
    cbw = ((ca * cb, -ca * sb, -sa), (sb, cb, 0.0), (sa * cb, -sa * sb, ca))
    rx = ((1.0, 0.0, 0.0), (0.0, cm, sm), (0.0, -sm, cm))
    C = tuple(
        tuple(sum(cbw[i][k] * rx[k][j] for k in range(3)) for j in range(3)) for i in range(3)
    )
    v_body = (vt * ca * cb, vt * sb, vt * sa * cb)
    return quat_from_dcm(C), v_body
