"""Constrained control allocation: weighted least squares within the limits (active set).

| symbol  | meaning                                                        | unit         | shape |
|---------|----------------------------------------------------------------|--------------|-------|
| B       | control effectiveness                                          | ft*lbf/deg   | (3,m) |
| k       | effectiveness of each surface (1 healthy, 0 lost)              | -            | (m,)  |
| u       | commanded torque                                               | ft*lbf       | (3,)  |
| W_u     | torque weights (diagonal)                                      | 1/(ft*lbf)   | (3,)  |
| W_d     | deflection weights (diagonal)                                  | 1/deg        | (m,)  |
| d_p     | preferred deflections                                          | deg          | (m,)  |
| gamma   | weight of the deflection term, relative to max (W_u B k)^2      | -            | 1     |
| lo, hi  | bounds: position limits and what the rate limit reaches in one  | deg          | (m,)  |
|         | frame; lo = hi pins a surface (stuck at its position)          |              |       |

    min  ||W_u (B diag(k) d - u)||^2 / s^2 + gamma ||W_d (d - d_p)||^2
    s.t. lo <= d <= hi,             s = max |(W_u B diag(k))_ij|

as in Härkegård's active-set WLS (QCAT's ``wls_alloc``): min ||A d - b||^2 with
A = [W_u B k / s; sqrt(gamma) W_d], b = [W_u u / s; sqrt(gamma) W_d d_p]. The primal
active-set method starts from a feasible point and the previous frame's active set,
solves for the free variables with the others held (a 3x3 system whatever the number of
surfaces: A's torque block has three rows), steps to the first bound it meets, and frees
a bound whose multiplier has the wrong sign; it ends at the optimum (KKT) in finitely
many steps. A bound freed and at once met again with no step taken (its multiplier's sign
rounding, as at gamma near 1e-8) is not freed again until a step moves the point: freeing
it cycled. A pinned surface stays at its bound, so its torque counts as known. With no
bound active, k = 1, W_u = W_d = I and gamma -> 0 the solution tends to the minimum-norm
pseudo-inverse B^T (B B^T)^-1 u (tested); unlike clipping it, a saturated solution keeps
the torque direction where the other surfaces can.
"""

from __future__ import annotations

from typing import Final, NamedTuple

from x33ftc_ctrl.law.vec import finite, inv3

Row = tuple[float, ...]

MAX_ITER: Final = 100
_MOVED_DEG: Final = 1e-9
"""A step longer than this [deg] moves the point (far above rounding, far below any
deflection that matters)."""


class WlsError(ValueError):
    """Bad allocation input (sizes, a non-finite value, lo > hi, gamma <= 0)."""


class WlsResult(NamedTuple):
    delta_deg: Row
    """The optimum within [lo, hi]."""
    active: tuple[int, ...]
    """Per surface: -1 at its lower bound, +1 at its upper bound, 0 free (a warm start)."""
    iterations: int
    saturated: bool
    """Some surface is held at a bound (pinned surfaces included)."""


def wls_allocate(B: tuple[Row, Row, Row], u: tuple[float, float, float], lo: Row, hi: Row,
                 gamma: float, k: Row | None = None, w_u: tuple[float, float, float] = (
                     1.0, 1.0, 1.0), w_d: Row | None = None, d_pref: Row | None = None,
                 start: Row | None = None, active: tuple[int, ...] | None = None) -> WlsResult:
    """The WLS optimum (see the module's table). ``start`` (clipped into the bounds) and
    ``active`` warm-start it, e.g. with the previous frame's solution."""
    m = len(lo)
    if len(hi) != m or len(B[0]) != m or len(B[1]) != m or len(B[2]) != m:
        raise WlsError(f"allocation sizes differ: B rows {len(B[0])}/{len(B[1])}/{len(B[2])},"
                       f" bounds {m}/{len(hi)}")
    if not (finite(gamma) and gamma > 0.0):
        raise WlsError(f"allocation: gamma must be finite and > 0, got {gamma!r}")
    kk = k if k is not None else (1.0,) * m
    wd = w_d if w_d is not None else (1.0,) * m
    dp = d_pref if d_pref is not None else (0.0,) * m
    if len(kk) != m or len(wd) != m or len(dp) != m:
        raise WlsError(f"allocation: k, w_d and d_pref need {m} entries, got {len(kk)},"
                       f" {len(wd)} and {len(dp)}")
    if not (finite(u[0]) and finite(u[1]) and finite(u[2])
            and finite(w_u[0]) and finite(w_u[1]) and finite(w_u[2])):
        raise WlsError(f"allocation: u or w_u is not finite: {u!r}, {w_u!r}")
    # A's torque block, scaled so that gamma is dimensionless (s found while checking)
    s = 0.0
    for i in range(m):
        if not (finite(kk[i]) and finite(wd[i]) and wd[i] > 0.0
                and finite(dp[i]) and finite(lo[i]) and finite(hi[i])):
            raise WlsError(f"allocation: surface {i}: k {kk[i]!r}, w_d {wd[i]!r}, d_pref"
                           f" {dp[i]!r}, lo {lo[i]!r}, hi {hi[i]!r} (finite, w_d > 0)")
        if lo[i] > hi[i]:
            raise WlsError(f"allocation: surface {i} has lo {lo[i]!r} > hi {hi[i]!r}")
        s = max(s, abs(w_u[0] * B[0][i] * kk[i]))
        s = max(s, abs(w_u[1] * B[1][i] * kk[i]))
        s = max(s, abs(w_u[2] * B[2][i] * kk[i]))
    if s == 0.0:
        s = 1.0
    inv = 1.0 / s
    # A's torque column i and W_d's weight are formed where used (as _column and _weight
    # give them, the same products in the same order), not kept in lists: compiled, that is
    # arithmetic on C doubles, where a list boxes each; B's rows and W_u are read once
    B0, B1, B2 = B[0], B[1], B[2]
    wu0, wu1, wu2 = w_u[0], w_u[1], w_u[2]
    b0, b1, b2 = w_u[0] * u[0] * inv, w_u[1] * u[1] * inv, w_u[2] * u[2] * inv
    # a feasible start (clipped into the bounds) and its active set
    x = [0.0] * m
    W = [0] * m
    warm = active is not None and len(active) == m
    for i in range(m):
        xi = start[i] if start is not None and len(start) == m else 0.0
        xi = lo[i] if xi < lo[i] else hi[i] if xi > hi[i] else xi
        wi = 0
        if lo[i] == hi[i]:
            wi = -1  # pinned
        elif warm and active is not None and active[i] != 0:
            wi = -1 if active[i] < 0 else 1
            xi = lo[i] if wi < 0 else hi[i]
        x[i], W[i] = xi, wi
    p = [0.0] * m
    # a bound just freed whose own free optimum at once lies beyond it, with no step taken:
    # its multiplier's sign was rounding (gamma near its floor), and freeing it again would
    # cycle; it stays held until a step moves the point
    blocked = [False] * m
    freed = -1
    it = 0
    while it < MAX_ITER:
        it += 1
        # the free variables' optimum with the others held: a 3x3 system, since A's torque
        # block has three rows (push-through, with Q = gamma W_d^2 on the free ones:
        # (A_F^T A_F + Q)^-1 A_F^T = Q^-1 A_F^T (A_F Q^-1 A_F^T + I)^-1)
        r0, r1, r2 = b0, b1, b2
        m00 = m01 = m02 = m11 = m12 = m22 = 0.0
        for i in range(m):
            ki = kk[i]
            c0, c1, c2 = wu0 * B0[i] * ki * inv, wu1 * B1[i] * ki * inv, wu2 * B2[i] * ki * inv
            if W[i] != 0:
                xi = x[i]
            else:
                xi = dp[i]
                iw = 1.0 / _weight(gamma, wd, i)
                m00 += c0 * c0 * iw
                m01 += c0 * c1 * iw
                m02 += c0 * c2 * iw
                m11 += c1 * c1 * iw
                m12 += c1 * c2 * iw
                m22 += c2 * c2 * iw
            r0 -= c0 * xi
            r1 -= c1 * xi
            r2 -= c2 * xi
        Mi = inv3(((m00 + 1.0, m01, m02), (m01, m11 + 1.0, m12), (m02, m12, m22 + 1.0)))
        y0 = Mi[0][0] * r0 + Mi[0][1] * r1 + Mi[0][2] * r2
        y1 = Mi[1][0] * r0 + Mi[1][1] * r1 + Mi[1][2] * r2
        y2 = Mi[2][0] * r0 + Mi[2][1] * r1 + Mi[2][2] * r2
        feasible = True
        for i in range(m):
            if W[i] == 0:
                ki = kk[i]
                c0, c1, c2 = wu0 * B0[i] * ki * inv, wu1 * B1[i] * ki * inv, wu2 * B2[i] * ki * inv
                target = dp[i] + (c0 * y0 + c1 * y1 + c2 * y2) / _weight(gamma, wd, i)
                p[i] = target - x[i]
                if target < lo[i] or target > hi[i]:
                    feasible = False
            else:
                p[i] = 0.0
        if feasible:
            moved = False
            for i in range(m):
                if W[i] == 0:
                    x[i] = x[i] + p[i]
                    if abs(p[i]) > _MOVED_DEG:
                        moved = True
            if moved:  # the point has moved: a blocked bound's multiplier is new
                for i in range(m):
                    blocked[i] = False
            # multipliers of the active bounds: the gradient, signed by the bound
            e0, e1, e2 = -b0, -b1, -b2
            for i in range(m):
                ki = kk[i]
                c0, c1, c2 = wu0 * B0[i] * ki * inv, wu1 * B1[i] * ki * inv, wu2 * B2[i] * ki * inv
                e0 += c0 * x[i]
                e1 += c1 * x[i]
                e2 += c2 * x[i]
            worst, i_worst = 0.0, -1
            for i in range(m):
                if W[i] == 0 or lo[i] == hi[i] or blocked[i]:
                    continue
                ki = kk[i]
                c0, c1, c2 = wu0 * B0[i] * ki * inv, wu1 * B1[i] * ki * inv, wu2 * B2[i] * ki * inv
                grad = (c0 * e0 + c1 * e1 + c2 * e2
                        + _weight(gamma, wd, i) * (x[i] - dp[i]))
                lam = grad if W[i] < 0 else -grad  # >= 0 at the optimum
                if lam < worst - 1e-13:
                    worst, i_worst = lam, i
            if i_worst < 0:
                sat = False
                for i in range(m):
                    if W[i] != 0:
                        sat = True
                return tuple.__new__(WlsResult, (tuple(x), tuple(W), it, sat))
            W[i_worst] = 0
            freed = i_worst
        else:
            alpha, i_alpha, side = 1.0, -1, 0
            for i in range(m):
                if W[i] != 0:
                    continue
                if p[i] < 0.0:
                    a = (lo[i] - x[i]) / p[i]
                    if a < alpha:
                        alpha, i_alpha, side = a, i, -1
                elif p[i] > 0.0:
                    a = (hi[i] - x[i]) / p[i]
                    if a < alpha:
                        alpha, i_alpha, side = a, i, 1
            alpha = max(alpha, 0.0)
            if alpha > 0.0:
                for i in range(m):
                    blocked[i] = False
            elif i_alpha >= 0 and i_alpha == freed:
                blocked[i_alpha] = True
            freed = -1
            for i in range(m):
                if W[i] == 0:
                    x[i] = x[i] + alpha * p[i]
            if i_alpha >= 0:
                x[i_alpha] = lo[i_alpha] if side < 0 else hi[i_alpha]
                W[i_alpha] = side
    raise WlsError(f"allocation: no optimum after {MAX_ITER} active-set iterations")


def _column(B: tuple[Row, Row, Row], w_u: tuple[float, float, float], k: Row, inv: float,
            i: int) -> tuple[float, float, float]:
    """Column i of A's torque block, W_u B k / s."""
    return (w_u[0] * B[0][i] * k[i] * inv, w_u[1] * B[1][i] * k[i] * inv,
            w_u[2] * B[2][i] * k[i] * inv)


def _weight(gamma: float, w_d: Row, i: int) -> float:
    """gamma W_d,i^2, the deflection term's weight."""
    return gamma * w_d[i] * w_d[i]
