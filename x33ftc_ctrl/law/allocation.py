"""Control allocation: torque -> surface deflections, and the deflection limits.

| symbol | eq.   | meaning                                  | unit         | shape |
|--------|-------|------------------------------------------|--------------|-------|
| B      | u=Bd  | control effectiveness                    | ft*lbf/deg   | (3,m) |
| u      | 12    | commanded torque                         | ft*lbf       | (3,)  |
| delta  | 12    | deflections B^T (B B^T)^-1 u             | deg          | (m,)  |

The minimum-norm allocation B^T (B B^T)^-1 (Eq. 12, 20, 31) satisfies B delta = u exactly
when no surface is limited. Limiting clips each deflection to its position limits and to
what its rate limit can reach since the previous command (``max_step``: one frame's reach,
or a gap's, x33ftc_ctrl.law.step G1); the clipped vector is what is commanded and what the
observer uses.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from x33ftc_ctrl.law.vec import Vec3, as_vec3, inv3, matvec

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
    m = len(b0)
    if len(b1) != m or len(b2) != m:
        raise ValueError(f"B rows differ in length: {len(b0)}, {len(b1)}, {len(b2)}")
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0
    for k in range(m):
        x, y, z = b0[k], b1[k], b2[k]
        s00 += x * x
        s01 += x * y
        s02 += x * z
        s11 += y * y
        s12 += y * z
        s22 += z * z
    w0, w1, w2 = matvec(inv3(((s00, s01, s02), (s01, s11, s12), (s02, s12, s22))), as_vec3(u))
    return tuple([b0[k] * w0 + b1[k] * w1 + b2[k] * w2 for k in range(m)])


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
    lo: Row,
    hi: Row,
    prev: Row | None = None,
    max_step: Row | None = None,
) -> Allocation:
    """Minimum-norm allocation of ``u``, limited to [lo, hi] and, when ``prev`` and
    ``max_step`` are given, to prev +- max_step (what the rate limits reach since the
    previous command)."""
    raw = pseudo_inverse_apply(B, u)
    if prev is None or max_step is None:
        lim, sat = limit(raw, lo, hi)
        return tuple.__new__(Allocation, (lim, raw, sat, torque(B, lim)))
    m = len(raw)
    if not len(lo) == len(hi) == len(prev) == len(max_step) == m:
        raise ValueError(
            f"allocation sizes differ: {m} surfaces, limits {len(lo)}/{len(hi)}, previous"
            f" {len(prev)}, max step {len(max_step)}"
        )
    b0, b1, b2 = B
    out: list[float] = []
    sat = False
    L = M = N = 0.0
    for k in range(m):
        d = raw[k]
        p, s = prev[k], max_step[k]
        a = lo[k]
        if p - s > a:
            a = p - s
        b = hi[k]
        if p + s < b:
            b = p + s
        if d < a:
            d, sat = a, True
        elif d > b:
            d, sat = b, True
        out.append(d)
        L += b0[k] * d
        M += b1[k] * d
        N += b2[k] * d
    return tuple.__new__(Allocation, (tuple(out), raw, sat, (L, M, N)))


def torque(B: BMatrix, delta: tuple[float, ...]) -> Vec3:
    """u = B delta (an index loop: compiled, zip over four sequences is a generic call)."""
    BL, BM, BN = B
    if not len(BL) == len(BM) == len(BN) == len(delta):
        raise ValueError(f"B has {len(BL)} columns, delta {len(delta)} entries")
    L = M = N = 0.0
    for j in range(len(delta)):
        d = delta[j]
        L += BL[j] * d
        M += BM[j] * d
        N += BN[j] * d
    return (L, M, N)
