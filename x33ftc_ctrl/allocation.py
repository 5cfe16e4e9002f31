"""Control allocation: torque -> surface deflections, and the deflection limits.

| symbol | eq.   | meaning                                  | unit         | shape |
|--------|-------|------------------------------------------|--------------|-------|
| B      | u=Bd  | control effectiveness                    | ft*lbf/deg   | (3,m) |
| u      | 12    | commanded torque                         | ft*lbf       | (3,)  |
| delta  | 12    | deflections B^T (B B^T)^-1 u             | deg          | (m,)  |

The minimum-norm allocation B^T (B B^T)^-1 (Eq. 12, 20, 31) satisfies B delta = u exactly
when no surface is limited. Limiting clips each deflection to its position limits and to
what its rate limit can reach within the frame; the clipped vector is what is commanded
and what the observer uses.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from x33ftc_ctrl.vec import Vec3, inv3, matvec

Row = tuple[float, ...]
BMatrix = tuple[Row, Row, Row]


class Allocation(NamedTuple):
    delta_deg: tuple[float, ...]
    """Deflections after limiting: what is commanded."""
    delta_unlimited_deg: tuple[float, ...]
    saturated: bool
    """Some surface was limited."""
    torque: Vec3
    """B delta_deg: the torque of the limited deflections."""


def pseudo_inverse_apply(B: BMatrix, u: Sequence[float]) -> tuple[float, ...]:
    """delta = B^T (B B^T)^-1 u (no limits)."""
    b0, b1, b2 = B
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0
    for x, y, z in zip(b0, b1, b2, strict=True):
        s00 += x * x
        s01 += x * y
        s02 += x * z
        s11 += y * y
        s12 += y * z
        s22 += z * z
    w = matvec(inv3(((s00, s01, s02), (s01, s11, s12), (s02, s12, s22))), u)
    return tuple(x * w[0] + y * w[1] + z * w[2] for x, y, z in zip(b0, b1, b2, strict=True))


def limit(
    delta: Sequence[float], lo: Sequence[float], hi: Sequence[float]
) -> tuple[tuple[float, ...], bool]:
    """Clip each deflection to [lo, hi]; also whether any was clipped."""
    out = tuple([a if d < a else b if d > b else d for d, a, b in zip(delta, lo, hi,
                                                                     strict=True)])
    return out, out != tuple(delta)


def allocate(
    B: BMatrix,
    u: Sequence[float],
    lo: Sequence[float],
    hi: Sequence[float],
    prev: Sequence[float] | None = None,
    max_step: Sequence[float] | None = None,
) -> Allocation:
    """Minimum-norm allocation of ``u``, limited to [lo, hi] and, when ``prev`` and
    ``max_step`` are given, to prev +- max_step (the rate limit over one frame)."""
    raw = pseudo_inverse_apply(B, u)
    if prev is None or max_step is None:
        lim, sat = limit(raw, lo, hi)
        return Allocation(lim, raw, sat, torque(B, lim))
    out: list[float] = []
    sat = False
    L = M = N = 0.0
    for d, a, b, p, s, x, y, z in zip(raw, lo, hi, prev, max_step, B[0], B[1], B[2],
                                      strict=True):
        a = max(a, p - s)
        b = min(b, p + s)
        if d < a:
            d, sat = a, True
        elif d > b:
            d, sat = b, True
        out.append(d)
        L += x * d
        M += y * d
        N += z * d
    return Allocation(tuple(out), raw, sat, (L, M, N))


def torque(B: BMatrix, delta: Sequence[float]) -> Vec3:
    """u = B delta."""
    L = M = N = 0.0
    for x, y, z, d in zip(B[0], B[1], B[2], delta, strict=True):
        L += x * d
        M += y * d
        N += z * d
    return (L, M, N)
