"""Small fixed-size vector helpers on plain floats (the control law's hot path).

3-vectors are tuples of three floats; 3x3 matrices are tuples of three row tuples. At this
size plain Python is several times faster than numpy, whose per-call overhead dominates.
The fixed-size tuple types matter when the package is compiled with mypyc (``make``
does): they become unboxed C structs. Convert other sequences at the edges with
:func:`as_vec3` / :func:`as_mat3`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


def add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(k: float, a: Vec3) -> Vec3:
    return (k * a[0], k * a[1], k * a[2])


def mul(a: Vec3, b: Vec3) -> Vec3:
    """Element-wise product."""
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


def norm(a: Vec3) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def matvec(M: Mat3, v: Vec3) -> Vec3:
    r0, r1, r2 = M[0], M[1], M[2]
    x, y, z = v[0], v[1], v[2]
    return (
        r0[0] * x + r0[1] * y + r0[2] * z,
        r1[0] * x + r1[1] * y + r1[2] * z,
        r2[0] * x + r2[1] * y + r2[2] * z,
    )


def finite(x: float) -> bool:
    """``math.isfinite`` in arithmetic (x - x is 0 unless x is NaN or infinite): compiled,
    it stays a C expression, where ``math.isfinite`` is a call through the interpreter."""
    return x - x == 0.0


def inv3(M: Mat3) -> Mat3:
    """Inverse of a 3x3 matrix by cofactors; ValueError when singular."""
    (a, b, c), (d, e, f), (g, h, i) = M
    A, B, C = e * i - f * h, -(d * i - f * g), d * h - e * g
    det = a * A + b * B + c * C
    if det == 0.0 or not finite(det):
        raise ValueError(f"matrix is singular (det = {det!r})")
    r = 1.0 / det
    return (
        (A * r, -(b * i - c * h) * r, (b * f - c * e) * r),
        (B * r, (a * i - c * g) * r, -(a * f - c * d) * r),
        (C * r, -(a * h - b * g) * r, (a * e - b * d) * r),
    )


def sign(a: Vec3) -> Vec3:
    return (
        float((a[0] > 0) - (a[0] < 0)),
        float((a[1] > 0) - (a[1] < 0)),
        float((a[2] > 0) - (a[2] < 0)),
    )


def as_vec3(a: Sequence[float]) -> Vec3:
    return (float(a[0]), float(a[1]), float(a[2]))


def as_mat3(M: Sequence[Sequence[float]]) -> Mat3:
    return (as_vec3(M[0]), as_vec3(M[1]), as_vec3(M[2]))
