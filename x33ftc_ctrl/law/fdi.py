"""Fault isolation and estimation after detection: a bank of single-surface hypotheses,
each fitted by least squares with forgetting to the torque residual.

| symbol  | eq. | meaning                                                       | unit        |
|---------|-----|---------------------------------------------------------------|-------------|
| tau     | I1  | torque residual: what the rates did minus what the model said | ft*lbf      |
| tau0    | I2  | the healthy residual (model error), averaged before Td        | ft*lbf      |
| d       | I3  | W (tau - tau0), W = diag(1 / J_ii): as angular acceleration   | rad/s^2     |
| g_i     | I4  | W b_i, b_i column i of B (per degree, the previous frame's)    | rad/s^2/deg |
| theta_i | I5  | hypothesis i: d = g_i (theta_i delta_i + c_i)                 | -           |
| c_i     | I5  | (delta_i the command of the previous frame)                   | deg         |
| e_i     | I6  | discounted squared fit error of hypothesis i; e_0 = no fault  | rad^2/s^4   |
| rho_ij  | I9  | correlation of the commands of surfaces i and j (memory)     | -           |

I1  tau = J (omega - omega_prev) / dt + omega_prev x J omega_prev - M_aero_prev - B_prev delta_prev
I2  before Td: tau0 <- tau0 + (dt / baseline_s) (tau - tau0); frozen from Td on
I3  d = W (tau - tau0)
I4  g_i = W b_i
I5  per hypothesis, with mu = exp(-dt / memory_s): R_i <- mu R_i + phi_i^T phi_i,
    r_i <- mu r_i + phi_i^T d, S <- mu S + |d|^2, phi_i = [g_i delta_i, g_i] (3x2), and
    (theta_i, c_i) = (R_i + ridge)^-1 r_i
I6  e_i = S - 2 x_i.r_i + x_i^T R_i x_i (x_i = (theta_i, c_i)); e_0 = S
I7  isolation, from ``min_time_s`` after Td: best = argmin e_i. Explained fraction
    fit = 1 - e_best / e_0. The candidate set A = {j : e_j <= ambiguity * e_best + F_j, or
    |cos(g_j, g_best)| >= collinear and |rho_j,best| >= apart}, with the uncertainty floor
    F_j = floor * n * |W eta_bar|^2 (n of I9) for the near-parallel columns, |cos(g_j,
    g_best)| >= near, and 0 for the others: two columns that point nearly the same way
    differ in their fits only by the small part of the residual across them, and the
    energy that the uncertainty the observer's threshold allows (|eta| <= eta_bar, Eq. 7)
    can put there over the memory is no evidence for one against the other. A column
    that points the
    way of the best one, commanded in step with it, cannot be told from it whatever the
    fit says (with exact data the fit would still pick one). None if fit < fit_min; the
    surface if A = {best}; else ambiguous (A), with the estimate of the surface isolated
    last when it is among A. Confidence 1 - e_best / e_second.
I8  class of the isolated surface: the best of three one-parameter fits on its sums,
    loss (c = 0, theta = r1 / R11 within [-1, 0], k = 1 + theta; a floating surface,
    trailing at 0 deg, gives no moment: k = 0), stuck (theta = -1, c = (r2 + R12) / R22;
    hard-over when |c| is within 10 % of a limit) and bias (theta = 0, c = r2 / R22); an
    offset below c_min is no stuck position or bias, and a loss within ``tie`` of the
    best is taken (while the command holds still the three fit alike).
I9  from Td, with the same mu, for the pairs of like columns (|cos| >= collinear) at the
    first frame after Td: n <- mu n + 1, s_i <- mu s_i + delta_i,
    q_i <- mu q_i + delta_i^2, p_ij <- mu p_ij + delta_i delta_j, and
    rho_ij = (n p_ij - s_i s_j) / sqrt((n q_i - s_i^2)(n q_j - s_j^2)); |rho| = 1 when a
    command held still (its variance below (1e-3 deg)^2) and for any other pair (I7 then
    keeps like columns together, as without I9).
I10 an ambiguous set A of collinear columns (|cos(g_j, g_top)| >= collinear) whose
    commands moved apart (|rho_j,top| < apart) is told by the thetas of I5:
    top = argmax |theta_j| over A is isolated when |theta_top| >= theta_min and every
    other |theta_j| <= |theta_top| / 2 (confidence 1 - |theta_second| / |theta_top|),
    unless another surface was isolated before. The faulty surface's moment follows its
    own command (theta = k - 1, or -1 stuck), a healthy one's does not (theta ~ 0); the
    errors of I6 cannot show it while the offset c dominates both fits. Columns that
    differ (the elevons of one side, |cos| = 0.989) are left to I7's errors: the thetas
    of their fits also take up the fault's onset, and told a bias on one for the other
    on JSBSim.

Why this method: a fault of surface i changes the torque only along b_i (d = g_i times a
scalar), so the direction of the residual names the surface, and the scalar's dependence
on the command separates a loss (proportional to delta_i) from a stuck surface or a bias
(an offset). Least squares with forgetting is recursive least squares written in its
information form; with one direction per hypothesis it needs two dot products per surface
a frame. Two columns that point the same way (the inboard and outboard elevon of one
side) fit alike: A then holds both and nothing is guessed. Their hypotheses differ only
through the commands: b_i (theta delta_i + c) and b_j (theta' delta_j + c') fit the same
data whenever delta_j is an affine function of delta_i, which is what one allocation does
to two like columns, so they are told apart only once the commands have moved
independently (I9; the reconfiguring controller probes them so). A bias (theta = 0) on one
of two identical columns adds the same moment as on the other: no command tells them
apart, and it stays ambiguous.
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple

from x33ftc_ctrl.law.allocation import BMatrix
from x33ftc_ctrl.law.vec import Mat3, Vec3, cross, matvec, norm

CLASS_NONE: Final = 0
CLASS_LOE: Final = 1
CLASS_STUCK: Final = 2
CLASS_HARDOVER: Final = 3
CLASS_BIAS: Final = 4
CLASS_NAMES = ("none", "loe", "stuck", "hardover", "bias")
ISOLATED_NONE: Final = -1
ISOLATED_AMBIGUOUS: Final = -2


class FdiParams(NamedTuple):
    baseline_s: float
    memory_s: float
    min_time_s: float
    fit_min: float
    ambiguity: float
    c_min_deg: float
    ridge: float
    collinear: float
    tie: float
    apart: float
    theta_min: float
    floor: float
    """floor * |W eta_bar|^2: F of I7 per sample (rad^2/s^4)."""
    near: float
    """I7: F applies to the columns with |cos(g_j, g_best)| at least this."""


class FdiState(NamedTuple):
    """From Td on (before it only tau0 of I2 is kept, by :func:`fdi_baseline`)."""

    R: tuple[tuple[float, float, float], ...]
    """Per surface (R11, R12, R22) of I5."""
    r: tuple[tuple[float, float], ...]
    S: float
    samples: int
    t_iso_s: float | None
    """First time a single surface was isolated (latched)."""
    last: int
    """The surface isolated last (-1: none yet)."""
    last_terms: tuple[int, float, float, float]
    """Its class, k, offset and shift at that frame."""
    n: float
    """I9: the discounted count."""
    pairs: tuple[tuple[int, int], ...]
    """I9: the pairs i < j of like columns at the first frame after Td, whose commands'
    correlation is kept."""
    psums: tuple[tuple[float, float, float, float, float], ...]
    """Per pair: (s_i, s_j, q_i, q_j, p_ij)."""


class FdiTerms(NamedTuple):
    isolated: int
    """Surface index, ISOLATED_NONE or ISOLATED_AMBIGUOUS."""
    candidates: tuple[int, ...]
    """The set A (the isolated surface alone, or the ambiguous ones)."""
    fault_class: int
    k_hat: tuple[float, ...]
    """Estimated effectiveness per surface (1 where nothing is isolated)."""
    offset_deg: float
    """Stuck position or bias of the isolated surface (deg), 0 otherwise."""
    theta: float
    shift_deg: float
    """The isolated surface's moment error where it is commanded now, in degrees of its
    nominal deflection: theta delta + c of the two-parameter fit (I5), what a surface
    held at that command is off by; 0 otherwise."""
    confidence: float
    fit: float
    t_iso_s: float
    alike: bool
    """An ambiguous set whose columns all point the way of the best one (|cos| >=
    collinear): only commands that move apart can tell them (I10)."""


def fdi_init(m: int) -> FdiState:
    return FdiState(((0.0, 0.0, 0.0),) * m, ((0.0, 0.0),) * m, 0.0, 0,
                    None, -1, (CLASS_NONE, 1.0, 0.0, 0.0), 0.0, (), ())


def command_correlation(state: FdiState, i: int, j: int) -> float:
    """|rho_ij| of I9: 1 when either command held still, before any sample, and for a
    pair not kept (columns unlike at the first frame after Td)."""
    a, b = (i, j) if i < j else (j, i)
    for k in range(len(state.pairs)):
        pr = state.pairs[k]
        if pr[0] == a and pr[1] == b:
            sa, sb, qa, qb, pab = state.psums[k]
            n = state.n
            va = n * qa - sa * sa
            vb = n * qb - sb * sb
            floor = 1e-6 * n * n
            if va <= floor or vb <= floor:
                return 1.0
            return min(1.0, abs(n * pab - sa * sb) / math.sqrt(va * vb))
    return 1.0


def _like_pairs(gs: list[Vec3], collinear: float) -> tuple[tuple[int, int], ...]:
    """The pairs i < j whose columns point the same way (|cos| >= collinear)."""
    out: list[tuple[int, int]] = []
    for i in range(len(gs)):
        for j in range(i + 1, len(gs)):
            if _abs_cos(gs[i], gs[j]) >= collinear:
                out.append((i, j))
    return tuple(out)


def _column(w: Vec3, B: BMatrix, i: int) -> Vec3:
    """I4: g_i = W b_i (computed where needed rather than kept: compiled, a Vec3 returned
    is a C struct, a list of them boxes every number)."""
    return (w[0] * B[0][i], w[1] * B[1][i], w[2] * B[2][i])


def _fit(R11: float, R12: float, R22: float, r1: float, r2: float, ridge: float
         ) -> tuple[float, float]:
    """I5's (theta_i, c_i). The ridge, relative to the information in each direction,
    keeps the 2x2 solvable when the command did not vary (theta and c then cannot be told
    apart)."""
    a11 = R11 + ridge * (R22 * 100.0 + 1e-30)
    a22 = R22 + ridge * (R22 + 1e-30)
    det = a11 * a22 - R12 * R12
    return (a22 * r1 - R12 * r2) / det, (a11 * r2 - R12 * r1) / det


def _theta(R: tuple[float, float, float], r: tuple[float, float], ridge: float) -> float:
    return _fit(R[0], R[1], R[2], r[0], r[1], ridge)[0]


def _abs_cos(a: Vec3, b: Vec3) -> float:
    """|cos| of the angle between two columns (0 when either is zero)."""
    return abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b) + 1e-300)


def torque_residual(J: Mat3, omega: Vec3, omega_prev: Vec3, dt: float, M_aero_prev: Vec3,
                    tau_model_prev: Vec3) -> Vec3:
    """I1, with tau_model_prev = B_prev delta_prev."""
    Jw = matvec(J, omega_prev)
    gyro = cross(omega_prev, Jw)
    dw = ((omega[0] - omega_prev[0]) / dt, (omega[1] - omega_prev[1]) / dt,
          (omega[2] - omega_prev[2]) / dt)
    Jdw = matvec(J, dw)
    return (Jdw[0] + gyro[0] - M_aero_prev[0] - tau_model_prev[0],
            Jdw[1] + gyro[1] - M_aero_prev[1] - tau_model_prev[1],
            Jdw[2] + gyro[2] - M_aero_prev[2] - tau_model_prev[2])


def fdi_baseline(tau0: Vec3, tau: Vec3, dt: float, p: FdiParams) -> Vec3:
    """I2 before Td: the healthy residual's average, the only isolation work before Td."""
    a = min(1.0, dt / p.baseline_s)
    return (tau0[0] + a * (tau[0] - tau0[0]), tau0[1] + a * (tau[1] - tau0[1]),
            tau0[2] + a * (tau[2] - tau0[2]))


def fdi_step(state: FdiState, t0: Vec3, tau: Vec3, w: Vec3, B_prev: BMatrix,
             delta_prev: tuple[float, ...], t_s: float, td_s: float, dt: float,
             lo: tuple[float, ...], hi: tuple[float, ...], p: FdiParams
             ) -> tuple[FdiState, FdiTerms]:
    """One frame of I3-I10 from Td on; ``t0``: tau0 of I2, frozen at Td. ``B_prev``: the
    previous frame's B (rows L, M, N); ``delta_prev`` the deflections it acted on."""
    m = len(delta_prev)
    d0 = w[0] * (tau[0] - t0[0])
    d1 = w[1] * (tau[1] - t0[1])
    d2 = w[2] * (tau[2] - t0[2])
    mu = math.exp(-dt / p.memory_s)
    S = mu * state.S + d0 * d0 + d1 * d1 + d2 * d2
    R: list[tuple[float, float, float]] = []
    r: list[tuple[float, float]] = []
    errs: list[float] = []
    for i in range(m):
        g0, g1, g2 = _column(w, B_prev, i)
        gg = g0 * g0 + g1 * g1 + g2 * g2
        gd = g0 * d0 + g1 * d1 + g2 * d2
        di = delta_prev[i]
        R11, R12, R22 = state.R[i]
        R11 = mu * R11 + gg * di * di
        R12 = mu * R12 + gg * di
        R22 = mu * R22 + gg
        r1, r2 = state.r[i]
        r1 = mu * r1 + gd * di
        r2 = mu * r2 + gd
        R.append((R11, R12, R22))
        r.append((r1, r2))
        th, c = _fit(R11, R12, R22, r1, r2, p.ridge)
        e = S - 2.0 * (th * r1 + c * r2) + th * th * R11 + 2.0 * th * c * R12 + c * c * R22
        errs.append(max(e, 0.0))
    # I9: the like pairs chosen once, at the first frame after Td
    pairs = state.pairs
    psums = state.psums
    if state.samples == 0:
        pairs = _like_pairs([_column(w, B_prev, i) for i in range(m)], p.collinear)
        psums = ((0.0, 0.0, 0.0, 0.0, 0.0),) * len(pairs)
    ps: list[tuple[float, float, float, float, float]] = []
    for ip in range(len(pairs)):
        pa, pb = pairs[ip]
        da, db = delta_prev[pa], delta_prev[pb]
        sa, sb, qa, qb, pab = psums[ip]
        ps.append((mu * sa + da, mu * sb + db, mu * qa + da * da, mu * qb + db * db,
                   mu * pab + da * db))
    # (built whole: a NamedTuple's _replace is an interpreted call, compiled or not)
    new = tuple.__new__(FdiState, (tuple(R), tuple(r), S, state.samples + 1, state.t_iso_s,
                                   state.last, state.last_terms, mu * state.n + 1.0, pairs,
                                   tuple(ps)))
    if t_s - td_s < p.min_time_s or S <= 0.0:
        return new, _nothing(m, state.t_iso_s)
    best = 0
    for i in range(1, m):
        if errs[i] < errs[best]:
            best = i
    eb = errs[best]
    second = math.inf
    for i in range(m):
        if i != best and errs[i] < second:
            second = errs[i]
    fit = 1.0 - eb / S
    if fit < p.fit_min:
        return new, _nothing(m, state.t_iso_s)
    floor = p.floor * new.n
    cl: list[int] = []
    alike = True
    g_best = _column(w, B_prev, best)
    for i in range(m):
        cos = _abs_cos(_column(w, B_prev, i), g_best)
        if i == best or errs[i] <= p.ambiguity * eb + (floor if cos >= p.near else 0.0) or (
                cos >= p.collinear and command_correlation(new, i, best) >= p.apart):
            cl.append(i)
            alike = alike and cos >= p.collinear
    cands = tuple(cl)
    conf = 1.0 - eb / second if second > 0.0 else 0.0
    if len(cands) > 1:  # I10: a set whose commands moved apart is told by its thetas
        top, t1, t2 = -1, 0.0, 0.0
        for i in cands:
            ti = abs(_theta(R[i], r[i], p.ridge))
            if ti > t1:
                top, t1, t2 = i, ti, t1
            elif ti > t2:
                t2 = ti
        # never away from the surface isolated last (as for a single candidate, it is kept)
        told = (top >= 0 and (state.last < 0 or state.last == top) and t1 >= p.theta_min
                and t2 <= 0.5 * t1)
        if told:
            g_top = _column(w, B_prev, top)
            for i in cands:
                if i != top and (_abs_cos(_column(w, B_prev, i), g_top) < p.collinear
                                 or command_correlation(new, i, top) >= p.apart):
                    told = False
        if told:
            best, cands, conf = top, (top,), 1.0 - t2 / t1
    if len(cands) > 1:
        lc, lk, lo_, ls = state.last_terms
        if state.last >= 0 and state.last in cands:  # keep the last isolation's estimate
            ks0 = tuple([lk if i == state.last else 1.0 for i in range(m)])
            return new, tuple.__new__(FdiTerms, (ISOLATED_AMBIGUOUS, cands, lc, ks0, lo_, 0.0,
                                                 ls, conf, fit, _t(state.t_iso_s), alike))
        return new, tuple.__new__(FdiTerms, (ISOLATED_AMBIGUOUS, cands, CLASS_NONE, (1.0,) * m,
                                             0.0, 0.0, 0.0, conf, fit, _t(state.t_iso_s), alike))
    cls, k, off, th = classify(R[best], r[best], S, lo[best], hi[best], p.c_min_deg, p.tie)
    ks = tuple([k if i == best else 1.0 for i in range(m)])
    t_iso = state.t_iso_s if state.t_iso_s is not None else t_s
    Rb, rb = R[best], r[best]
    th2, c2 = _fit(Rb[0], Rb[1], Rb[2], rb[0], rb[1], p.ridge)
    shift = th2 * delta_prev[best] + c2
    return (tuple.__new__(FdiState, (new.R, new.r, S, new.samples, t_iso, best,
                                     (cls, k, off, shift), new.n, pairs, new.psums)),
            tuple.__new__(FdiTerms, (best, cands, cls, ks, off, th, shift, conf, fit, t_iso,
                                     False)))


def classify(R: tuple[float, float, float], r: tuple[float, float], S: float, lo: float,
             hi: float, c_min: float, tie: float) -> tuple[int, float, float, float]:
    """I8 on one surface's sums: (class, k, offset [deg], theta) of the best of the three
    one-parameter fits, loss (c = 0), stuck (theta = -1) and bias (theta = 0); a loss
    within ``tie`` of the best wins (without excitation the three fit alike)."""
    R11, R12, R22 = R
    r1, r2 = r
    # a loss keeps k = 1 + theta within [0, 1]: its fit is the best theta in [-1, 0]
    th = min(0.0, max(-1.0, r1 / R11)) if R11 > 0.0 else 0.0
    e_loe = S - 2.0 * th * r1 + th * th * R11
    c_st = (r2 + R12) / R22 if R22 > 0.0 else 0.0
    e_st = S + 2.0 * r1 + R11 - c_st * (r2 + R12)
    c_b = r2 / R22 if R22 > 0.0 else 0.0
    e_b = S - c_b * r2
    if abs(c_st) < c_min:
        e_st = math.inf
    if abs(c_b) < c_min:
        e_b = math.inf
    if e_loe <= (1.0 + tie) * min(e_st, e_b):
        return CLASS_LOE, 1.0 + th, 0.0, th
    if e_st <= e_b:
        span = 0.9 * (hi if c_st > 0.0 else -lo)
        return (CLASS_HARDOVER if abs(c_st) >= span else CLASS_STUCK), 0.0, c_st, -1.0
    return CLASS_BIAS, 1.0, c_b, 0.0


def fdi_idle(m: int) -> FdiTerms:
    """The terms of a frame with nothing isolated (before detection)."""
    return _nothing(m, None)


def _t(t: float | None) -> float:
    return math.nan if t is None else t


def _nothing(m: int, t_iso: float | None) -> FdiTerms:
    return FdiTerms(ISOLATED_NONE, (), CLASS_NONE, (1.0,) * m, 0.0, 0.0, 0.0, 0.0, 0.0,
                    _t(t_iso), False)
