"""The vehicle's fast per-frame models, built once from :class:`x33ftc_ctrl.law.vehicle.Vehicle`:
B [ft*lbf/deg] as row tuples (:class:`EffectivenessLookup`) and the clean configuration's
basic moment or force, its terms and their spreads (:class:`BasicMomentModel`), each the
same numbers as the vehicle's own evaluation, bit for bit (tested).

| symbol  | eq.  | meaning                                                  | unit    | shape  |
|---------|------|----------------------------------------------------------|---------|--------|
| B       | 1    | control effectiveness at (q-bar, Mach, alpha)            | ft*lbf/deg | (3, m) |
| M_aero  | 1    | the basic (clean) moment, the sum of its terms           | ft*lbf  | (3,)   |
| U1      | U1   | sum over the terms of e_k |M_k| per axis                 | ft*lbf  | (3,)   |
| e_k M_k | L2   | each term times its spread, signed (learning's dU1)      | ft*lbf  | (n,)   |
"""

from __future__ import annotations

from typing import final

import numpy as np

from x33ftc_ctrl.law.vehicle import (
    _DEG_PER_RAD,
    BASIC_MOMENT_VARIABLES,
    FloatArray,
    Table,
    Vehicle,
    VehicleDataError,
    _bracket,
)


@final
class Corners:
    """One table cell's four corner values (row i, col j), (i, j+1), (i+1, j), (i+1, j+1):
    a native record, so that a lookup reads unboxed floats (a tuple's are boxed)."""

    a: float
    b: float
    c: float
    d: float

    def __init__(self, a: float, b: float, c: float, d: float) -> None:
        self.a, self.b, self.c, self.d = a, b, c, d


@final
class _Term:
    """One moment or force term as :meth:`BasicMomentModel._sum` reads it: its axis, its
    constant, its number of variables ``n`` and their indices (-1 past ``n``), its table
    with the indices of its row and column variables (-1 none), and its spread weight."""

    axis: int
    const: float
    n: int
    k0: int
    k1: int
    k2: int
    table: Table | None
    row: int
    col: int
    weight: float

    def __init__(self, axis: int, const: float, n: int, k0: int, k1: int, k2: int,
                 table: Table | None, row: int, col: int, weight: float) -> None:
        self.axis, self.const, self.n, self.k0, self.k1, self.k2 = axis, const, n, k0, k1, k2
        self.table, self.row, self.col, self.weight = table, row, col, weight


class EffectivenessLookup:
    """Fast B [ft*lbf/deg] as three row tuples, for the control loop.

    Same numbers as :meth:`Vehicle.control_effectiveness` (tested): for every table cell the
    four corner values of all 3 x m entries are precomputed (scaled by S and the reference
    length), so a lookup is one bilinear blend per entry in plain Python.
    Needs all derivative tables to share breakpoints (they do in aircraft/x33).
    """

    def __init__(self, vehicle: Vehicle) -> None:
        stack = _stacked(vehicle)
        if stack is None:
            raise VehicleDataError(
                "derivative tables do not share Mach/alpha breakpoints; use"
                " Vehicle.control_effectiveness"
            )
        rows, cols, data = stack
        ref = np.array([vehicle.span_ft, vehicle.chord_ft, vehicle.span_ft])
        d = (data * (ref * vehicle.wing_area_ft2)[:, None, None, None]).tolist()
        self._m = len(vehicle.surfaces)
        self._rows, self._cols = rows, cols
        nr, nc = len(rows), len(cols)
        self._cells: list[list[tuple[list[Corners], list[Corners], list[Corners]]]] = []
        for i in range(nr):
            i1 = min(i + 1, nr - 1)
            row_cells = []
            for j in range(nc):
                j1 = min(j + 1, nc - 1)
                ax = [[Corners(d[a][k][i][j], d[a][k][i][j1], d[a][k][i1][j], d[a][k][i1][j1])
                       for k in range(self._m)] for a in range(3)]
                row_cells.append((ax[0], ax[1], ax[2]))
            self._cells.append(row_cells)

    def at(self, qbar_psf: float, mach: float, aoa_deg: float) -> tuple[
        tuple[float, ...], tuple[float, ...], tuple[float, ...]
    ]:
        i, fr = _bracket(self._rows, mach)
        j, fc = _bracket(self._cols, aoa_deg)
        g = 1.0 - fr
        w0, w1 = g * (1.0 - fc) * qbar_psf, g * fc * qbar_psf
        w2, w3 = fr * (1.0 - fc) * qbar_psf, fr * fc * qbar_psf
        L, M, N = self._cells[i][j]
        return (tuple([w0 * k.a + w1 * k.b + w2 * k.c + w3 * k.d for k in L]),
                tuple([w0 * k.a + w1 * k.b + w2 * k.c + w3 * k.d for k in M]),
                tuple([w0 * k.a + w1 * k.b + w2 * k.c + w3 * k.d for k in N]))


class BasicMomentModel:
    """Fast :meth:`Vehicle.basic_moment` for the control loop (same terms, same numbers);
    with ``forces``, the clean configuration's (drag, side force, lift) [lbf] instead.
    ``axes`` keeps the terms of those axes only (the others give 0).

    Each term's variables are read from native locals by index (:func:`_variable`), not
    from a tuple of boxed floats: terms of up to three variables (all of aircraft/x33's);
    a longer product takes the general loop. The products are formed in the file's order,
    so the numbers are the general loop's, bit for bit (tested)."""

    def __init__(self, vehicle: Vehicle, forces: bool = False,
                 axes: tuple[int, ...] = (0, 1, 2),
                 weights: dict[str, float] | None = None) -> None:
        index = {name: n for n, name in enumerate(BASIC_MOMENT_VARIABLES)}
        w = weights or {}
        self._span, self._chord = vehicle.span_ft, vehicle.chord_ft
        self._terms: list[tuple[int, float, tuple[int, ...], Table | None, int, int]] = []
        self._weights: list[float] = []
        """Per term, the relative bound of U1 (0 without ``weights``)."""
        for axis, terms in enumerate(vehicle.force_terms if forces else vehicle.basic_terms):
            if axis not in axes:
                continue
            for t in terms:
                self._weights.append(w.get(t.dispersion, 0.0))
                tab = t.table
                r = index[tab.row_var] if tab is not None else -1
                c = index[tab.col_var] if tab is not None and tab.col_var else -1
                self._terms.append(
                    (axis, t.constant, tuple(index[v] for v in t.variables), tab, r, c)
                )
        self._short = all(len(idx) <= 3 for _, _, idx, _, _, _ in self._terms)
        self._zeros = (0.0,) * len(self._terms)
        self._fast: list[_Term] = []
        for (axis, const, idx, tab, r, c), wt in zip(self._terms, self._weights, strict=True):
            k = (*idx, -1, -1, -1)
            self._fast.append(_Term(axis, const, len(idx), k[0], k[1], k[2], tab, r, c, wt))

    def at(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
    ) -> tuple[float, float, float]:
        """The moment (L, M, N) [ft*lbf]: :meth:`evaluate`'s first part (the spread,
        without ``weights`` zeros, costs a product and a sum a term)."""
        return self.evaluate(qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps,
                             False)[0]

    def moment_and_spread(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """:meth:`at` and U1 (sum over the terms of weight * |term| per axis, the most the
        terms' relative uncertainty can move each axis's moment) from one evaluation."""
        m, u1, _ = self.evaluate(qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps,
                                 False)
        return m, u1

    def evaluate(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
        keep_terms: bool,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, ...]]:
        """The moment, U1 and, with ``keep_terms``, each term times its weight, signed, in
        the order of U1's sum (else empty; L2 of x33ftc_ctrl.law.learning compares them
        frame to frame), from one evaluation of the terms. U1 is :meth:`spread_of` the terms
        bit for bit: each weight is >= 0, so w |v| = |w v|."""
        if not self._short:  # the general loop's products
            vals = self._general_values(qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps)
            out = [0.0, 0.0, 0.0]
            spr = [0.0, 0.0, 0.0]
            for k, v in enumerate(vals):
                axis = self._terms[k][0]
                out[axis] += v
                spr[axis] += self._weights[k] * abs(v)
            kept = (tuple([wt * v for v, wt in zip(vals, self._weights, strict=True)])
                    if keep_terms else ())
            return (out[0], out[1], out[2]), (spr[0], spr[1], spr[2]), kept
        ad, bd = aoa_rad * _DEG_PER_RAD, beta_rad * _DEG_PER_RAD
        bi, ci = self._span / (2.0 * vt_fps), self._chord / (2.0 * vt_fps)
        p, q, r = omega_rad_s
        m0 = m1 = m2 = s0 = s1 = s2 = 0.0
        terms: list[float] | None = [] if keep_terms else None  # no list for the moment alone
        for t in self._fast:
            v = _fast_value(t, qbar_psf, mach, aoa_rad, ad, beta_rad, bd, bi, ci, p, q, r)
            w = t.weight * abs(v)
            if terms is not None:
                terms.append(t.weight * v)
            axis = t.axis
            if axis == 0:
                m0 += v
                s0 += w
            elif axis == 1:
                m1 += v
                s1 += w
            else:
                m2 += v
                s2 += w
        return (m0, m1, m2), (s0, s1, s2), tuple(terms) if terms is not None else ()

    def spread_of(self, terms: tuple[float, ...]) -> tuple[float, float, float]:
        """U1 from the weighted terms (:meth:`evaluate`): the sum of their sizes per axis,
        their change from nothing (x - 0.0 is x, bit for bit)."""
        return self.spread_change(terms, self._zeros)

    def spread_change(self, terms: tuple[float, ...], prev: tuple[float, ...]
                      ) -> tuple[float, float, float]:
        """L2's first part: the sum per axis of how far each weighted term moved since
        ``prev`` (both from :meth:`evaluate`), the most the terms' uncertainty can
        have moved each axis's moment error."""
        out0 = out1 = out2 = 0.0
        for i, t in enumerate(self._fast):
            v = abs(terms[i] - prev[i])
            axis = t.axis
            if axis == 0:
                out0 += v
            elif axis == 1:
                out1 += v
            else:
                out2 += v
        return (out0, out1, out2)

    def _general(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
        spread: bool = False,
    ) -> tuple[float, float, float]:
        """The general loop's moment (with ``spread``, U1), summed per axis in the terms'
        order: the reference the per-frame form is tested against."""
        out = [0.0, 0.0, 0.0]
        vals = self._general_values(qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps)
        for k, v in enumerate(vals):
            axis = self._terms[k][0]
            out[axis] += self._weights[k] * abs(v) if spread else v
        return (out[0], out[1], out[2])

    def _general_values(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
    ) -> list[float]:
        """Each term's value, signed and unweighted, its variables read from one tuple."""
        env = (
            qbar_psf, mach, aoa_rad, aoa_rad * _DEG_PER_RAD, beta_rad, beta_rad * _DEG_PER_RAD,
            self._span / (2.0 * vt_fps), self._chord / (2.0 * vt_fps),
            omega_rad_s[0], omega_rad_s[1], omega_rad_s[2],
        )
        out: list[float] = []
        for _, const, idx, tab, r, c in self._terms:
            v = const
            for k in idx:
                v *= env[k]
            if tab is not None:
                v *= tab.at(env[r], env[c] if c >= 0 else 0.0)
            out.append(v)
        return out


def _fast_value(t: _Term, qbar: float, mach: float, a: float, ad: float, b: float, bd: float,
                bi: float, ci: float, p: float, q: float, r: float) -> float:
    """Term ``t``'s value (up to three variables and a table), in the file's order."""
    v = t.const
    n = t.n
    if n > 0:
        v *= _variable(t.k0, qbar, mach, a, ad, b, bd, bi, ci, p, q, r)
    if n > 1:
        v *= _variable(t.k1, qbar, mach, a, ad, b, bd, bi, ci, p, q, r)
    if n > 2:
        v *= _variable(t.k2, qbar, mach, a, ad, b, bd, bi, ci, p, q, r)
    tab = t.table
    if tab is not None:
        x = _variable(t.row, qbar, mach, a, ad, b, bd, bi, ci, p, q, r)
        tc = t.col
        y = _variable(tc, qbar, mach, a, ad, b, bd, bi, ci, p, q, r) if tc >= 0 else 0.0
        v *= tab.at(x, y)
    return v


def _variable(k: int, qbar: float, mach: float, a: float, ad: float, b: float, bd: float,
              bi: float, ci: float, p: float, q: float, r: float) -> float:
    """Variable ``k`` of BASIC_MOMENT_VARIABLES, from its value among the arguments."""
    if k < 4:
        return qbar if k == 0 else mach if k == 1 else a if k == 2 else ad
    if k < 8:
        return b if k == 4 else bd if k == 5 else bi if k == 6 else ci
    return p if k == 8 else q if k == 9 else r


# Per-vehicle derived data, keyed by id() and holding the vehicle itself (so the id cannot
# be reused by another vehicle while the entry lives, and a hit is checked by identity).
_MODEL_CACHE: dict[int, tuple[Vehicle, BasicMomentModel]] = {}


def basic_model(v: Vehicle) -> BasicMomentModel:
    """The vehicle's :class:`BasicMomentModel`, built once per vehicle."""
    hit = _MODEL_CACHE.get(id(v))
    if hit is None or hit[0] is not v:
        hit = _MODEL_CACHE[id(v)] = (v, BasicMomentModel(v))
    return hit[1]


_Stack = tuple[tuple[float, ...], tuple[float, ...], FloatArray]
_STACK_CACHE: dict[int, tuple[Vehicle, _Stack | None]] = {}


def _stacked(v: Vehicle) -> _Stack | None:
    """All derivative tables as one (3, m, rows, cols) array when they share breakpoints."""
    key = id(v)
    hit = _STACK_CACHE.get(key)
    if hit is None or hit[0] is not v:
        first = v.derivative_tables[0][0]
        same = all(
            t.rows == first.rows and t.cols == first.cols and t.col_var == first.col_var
            and t.row_var == first.row_var and t.col_var is not None
            for tabs in v.derivative_tables for t in tabs
        )
        if same:
            data = np.array([[t.data for t in (tabs[a] for tabs in v.derivative_tables)]
                             for a in range(3)])
            hit = _STACK_CACHE[key] = (v, (first.rows, first.cols, data))
        else:
            hit = _STACK_CACHE[key] = (v, None)
    return hit[1]
