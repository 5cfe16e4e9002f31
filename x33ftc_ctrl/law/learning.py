"""The observer learns the model error it sees in healthy flight (L1-L5, beyond the paper;
``fdo.learn_s`` > 0 with ``fdo.uncertainty = "documented"``).

| symbol  | eq. | meaning                                                        | unit    | shape |
|---------|-----|----------------------------------------------------------------|---------|-------|
| T_L, a  | L1  | learning time constant, a = dt / T_L                           | s, -    | -     |
| bias    | L1  | the residual's low-pass: the model error learned so far        | rad/s   | (3,)  |
| dx      | L2  | bound on how far the model error moved over one frame          | rad/s^2 | (3,)  |
| b       | L2  | bound on the model error's part not yet learned                | rad/s^2 | (3,)  |
| lfilt   | L3  | 1/(s + lam) driven by b                                        | rad/s   | (3,)  |
| Z, lz   | L4  | Eq. 7's threshold without U5, and its low-pass                 | rad/s   | (3,)  |
| w       | L4  | the gyros' white noise's share of Z that lz leaves out         | rad/s   | (3,)  |
| thr_l   | L5  | the learned test's threshold                                   | rad/s   | (3,)  |

Why: the documented bound (x33ftc_ctrl.law.fdo U1-U5) must cover the whole model error a
plant within the documented set can have, about 10 % of each moment; at the reentry point
that is as much as a 20 % loss of one body flap, so a loss hides under it. But the error of
one vehicle is not any error of the set: it is one draw, and it moves only as the flight
condition moves. So the observer learns it, and tests only what it has not learned.

The residual of Eq. 7 is omega_tilde = H[x] + y, with H = 1/(s + lam) (Euler, as fdo), x
the model error J^-1 (eta) the documented set bounds (|x| <= U5's u, with N4's wind share on
a navigation solution in the documented wind) and y the rest, which Eq. 7's other terms
bound (|y| <= Z: eta_bar, N1-N3, N3 without the wind's share). Per axis, on the frames k:
    L1  bias_{k+1} = bias_k + a (omega_tilde_k - bias_k),  bias_0 = 0,  a = dt / T_L
        (lam J bias is the moment error learned: a first-order low-pass of the residual)
    L2  |x_k - x_{k-1}| <= dx_k = |J^-1| (dU1 + dU2 + dU3 + dU6) + |J^-1| dJ |f_k - f_{k-1}|,
        with
            dU1_i = sum_k e_k |M_k,i(k) - M_k,i(k-1)|          (the terms of U1)
            dU2_i = sum_j e_j |B_ij delta_j (k) - B_ij delta_j (k-1)|
            dU3_i = S l_i dC_i |qbar(k) - qbar(k-1)|
            dU6_i = |e_r x dF|_i                     (x33ftc_ctrl.law.cg)
        and, on a navigation solution in the documented wind, |J^-1| dW (x33ftc_ctrl.law.wind:
        the wind's share of N3 is then part of x, u_0 with it, and no longer of y); with
        ``fdo.learn_navigation`` |J^-1| dN (x33ftc_ctrl.law.navlearn: the whole of N3 is then
        part of x, and y holds eta_bar, N1 and N2)
        b_k = (1 - a) b_{k-1} + dx_k,  b_0 = u_0
    L3  lfilt_{k+1} = (1 - lam dt) lfilt_k + dt b_k,  lfilt_0 = 0
    L4  Z_k = exp(-lam t) |omega_tilde(0)| + (Eq. 7's filter without U5) + N1-N2's noise,
        lz_{k+1} = lz_k + a (Z_k - w - lz_k),  lz_0 = 0,
        w = k sigma (2 - c): of N1's white-noise share 2 k sigma, lz keeps k c sigma, the
        k-sigma bound of the noise's low-pass (below)
    L5  |omega_tilde_k - bias_k| > lfilt_k + Z_k + lz_k on some axis, after T0: a detection,
        beside Eq. 8's (either one sets Td).
The bound holds because omega_tilde - bias = HP[omega_tilde], HP = 1 - (the low-pass of
L1), a linear filter that commutes with H: HP[H[x]] = H[HP[x]], and HP[x]_k =
(x_k - x_{k-1}) + (1 - a) HP[x]_{k-1} with HP[x]_0 = x_0, so |HP[x]_k| <= b_k (L2), and
H's impulse response is >= 0, so |H[HP[x]]| <= H[b] (L3); and |HP[y]_k| <= |y_k| +
|LP[y]_k| <= Z_k + lz_k (L4): |LP[y]| <= LP[|y|] for every part of y but the gyros'
white noise, whose share of the residual (s/(s + lam) n, N1) averages out under L1's
low-pass instead of adding up. Its low-pass is the noise through
    a z^-1 (1 - z^-1) / ((1 - p1 z^-1) (1 - p2 z^-1)),  p1 = 1 - lam dt, p2 = 1 - a
(Eq. 6's Euler step and L1), a Gaussian of sigma c sigma per axis with
    c = a sqrt(A^2 / (1 - p1^2) + B^2 / (1 - p2^2) + 2 A B / (1 - p1 p2)),
    A = (p1 - 1) / (p1 - p2),  B = (p2 - 1) / (p2 - p1)
(the impulse response A p1^k + B p2^k, its sum of squares; c = 0.0096 at lam = 5/s,
250 Hz, T_L = 2 s), so its k-sigma bound is k c sigma where LP[|y|] takes 2 k sigma, and
lz's input leaves out the difference w (zero on ideal sensors, where lz is as before, bit
for bit). What the documented set allows is then what the error can
have moved within about T_L of now, not the error itself: b_k falls from u_0 by
(1 - a)^k while the condition holds still (at the paper's 10 s with T_L = 2 s, to
exp(-5) = 0.7 % of it), and grows again as the moments move.

What it costs: a fault is learned too. A step is seen by L5 at up to 78 % of its size in
the residual (the peak of H[HP[step]] over the step's 1/lam, at lam = 5/s, T_L = 2 s, dt =
4 ms: the observer's 1/lam = 0.2 s is short against T_L) before it decays over about T_L;
a fault that grows over R >> T_L is seen at about T_L / R of its size by L5, and whole by
Eq. 8's test, which still runs beside it. T_L = 2 s forgets the start's error to 0.7 % by
the paper's 10 s (docs/controller.md gives the probe that chose it).
The changes are those of the model's own terms at the measured state, as U1's terms are.
The proof takes one frame time: over a gap in the frames (R1: n frames since the previous
step) Eq. 7's filter without U5 and L3 step frame by frame as the observer does, with the
latest b and N3, while L1, L2 and L4 step once for the gap (L2 with the changes measured
across it, and N5's errors' moves over its n frames); and a frame time that varies
(real time) makes H vary where HP does not. Both are approximations the bound does not
cover, as U5's planned deflection is one.
"""

from __future__ import annotations

import math
from typing import final

from x33ftc_ctrl.law.allocation import BMatrix
from x33ftc_ctrl.law.navlearn import Gain
from x33ftc_ctrl.law.vec import Mat3, Vec3, matvec
from x33ftc_ctrl.law.wind import W6


@final
class LearnState:
    """L1-L5's state, a record never changed once built (a compiled class, so that its
    vectors stay native: x33ftc_ctrl.law.state's note on the records)."""

    filt_o: Vec3
    """Eq. 7's threshold filter driven by its input without U5 (eta_bar, N2, N3)."""
    lfilt: Vec3
    """L3."""
    lz: Vec3
    """L4's low-pass of Z."""
    bias: Vec3
    """L1: the learned residual."""
    b: Vec3
    """L2's b of the latest frame (the input of the next frame's L3)."""
    n3: Vec3
    """N3 of the latest frame (the next frame's filt_o takes it)."""
    terms: tuple[float, ...]
    """U1's weighted terms of the latest frame (L2's dU1)."""
    qbar_psf: float
    """The latest frame's q-bar (L2's dU3)."""
    aero: tuple[float, ...]
    """The latest frame's model force (D, Y, L) [lbf] (L2's dU6; empty without a CG offset
    to bound)."""
    tw2b: Mat3
    """The latest frame's wind-to-body matrix (L2's dU6)."""
    wind_g: W6
    """The latest frame's wind gain G (L2's dW, x33ftc_ctrl.law.wind; zeros without N4)."""
    nav_h: Gain
    """The latest frame's navigation gain H (L2's dN, x33ftc_ctrl.law.navlearn)."""
    nav_on: bool
    """Whether nav_h is one (N5 on and H defined at that frame)."""

    def __init__(self, filt_o: Vec3, lfilt: Vec3, lz: Vec3, bias: Vec3, b: Vec3, n3: Vec3,
                 terms: tuple[float, ...], qbar_psf: float, aero: tuple[float, ...],
                 tw2b: Mat3, wind_g: W6, nav_h: Gain, nav_on: bool) -> None:
        self.filt_o, self.lfilt, self.lz, self.bias = filt_o, lfilt, lz, bias
        self.b, self.n3, self.terms, self.qbar_psf = b, n3, terms, qbar_psf
        self.aero, self.tw2b, self.wind_g, self.nav_h = aero, tw2b, wind_g, nav_h
        self.nav_on = nav_on

    def __repr__(self) -> str:
        return (f"LearnState(filt_o={self.filt_o!r}, lfilt={self.lfilt!r}, lz={self.lz!r},"
                f" bias={self.bias!r}, b={self.b!r}, n3={self.n3!r}, terms={self.terms!r},"
                f" qbar_psf={self.qbar_psf!r}, aero={self.aero!r}, tw2b={self.tw2b!r},"
                f" wind_g={self.wind_g!r}, nav_h={self.nav_h!r}, nav_on={self.nav_on!r})")


def learn_propagate(ls: LearnState, bound_o: Vec3, lam: Vec3, dt: float) -> LearnState:
    """Advance Eq. 7's filter without U5 (input ``bound_o``) and L3 over dt."""
    fo, lf, b = ls.filt_o, ls.lfilt, ls.b
    fo_next = (fo[0] + dt * (-lam[0] * fo[0] + bound_o[0]),
               fo[1] + dt * (-lam[1] * fo[1] + bound_o[1]),
               fo[2] + dt * (-lam[2] * fo[2] + bound_o[2]))
    lf_next = (lf[0] + dt * (-lam[0] * lf[0] + b[0]), lf[1] + dt * (-lam[1] * lf[1] + b[1]),
               lf[2] + dt * (-lam[2] * lf[2] + b[2]))
    return LearnState(fo_next, lf_next, ls.lz, ls.bias, b, ls.n3, ls.terms, ls.qbar_psf,
                      ls.aero, ls.tw2b, ls.wind_g, ls.nav_h,
                      ls.nav_on)


def learn_check(ls: LearnState, residual: Vec3, initial: Vec3, noise: Vec3, white: Vec3,
                a: float, armed: bool) -> tuple[LearnState, Vec3, Vec3, bool]:
    """L1, L4, L5 at this frame: ``residual`` is Eq. 7's omega_tilde, ``initial`` its first
    term exp(-lam t) |omega_tilde(0)|, ``noise`` N1-N2's term, ``white`` L4's w
    (:func:`white_share`). Returns the next state, L5's residual (omega_tilde - bias) and
    threshold (lfilt + Z + lz), and whether it is exceeded."""
    fo, bias, lz, lf = ls.filt_o, ls.bias, ls.lz, ls.lfilt
    z = (initial[0] + fo[0] + noise[0], initial[1] + fo[1] + noise[1],
         initial[2] + fo[2] + noise[2])
    r = (residual[0] - bias[0], residual[1] - bias[1], residual[2] - bias[2])
    thr = (lf[0] + z[0] + lz[0], lf[1] + z[1] + lz[1], lf[2] + z[2] + lz[2])
    exceeded = armed and (abs(r[0]) > thr[0] or abs(r[1]) > thr[1] or abs(r[2]) > thr[2])
    bias_next = (bias[0] + a * r[0], bias[1] + a * r[1], bias[2] + a * r[2])
    lz_next = (lz[0] + a * (z[0] - white[0] - lz[0]), lz[1] + a * (z[1] - white[1] - lz[1]),
               lz[2] + a * (z[2] - white[2] - lz[2]))
    return (LearnState(fo, lf, lz_next, bias_next, ls.b, ls.n3, ls.terms, ls.qbar_psf,
                       ls.aero, ls.tw2b, ls.wind_g, ls.nav_h,
                      ls.nav_on), r,
            thr, exceeded)


def model_change(d_spread: Vec3, d_qbar_psf: float, inc: Vec3, B: BMatrix,
                 delta: tuple[float, ...], B_prev: BMatrix, delta_prev: tuple[float, ...],
                 eps_b: tuple[float, ...], abs_jinv: Mat3, jdj: Mat3, f: Vec3, f_prev: Vec3,
                 d_cg: Vec3) -> Vec3:
    """L2's dx: ``d_spread`` is dU1 (BasicMomentModel.spread_change), ``d_cg`` dU6
    (x33ftc_ctrl.law.cg), the rest as U5's arguments, at this frame and the previous one."""
    BL, BM, BN = B
    PL, PM, PN = B_prev
    sL = sM = sN = 0.0
    for j in range(len(delta)):
        d, dp, e = delta[j], delta_prev[j], eps_b[j]
        sL += e * abs(BL[j] * d - PL[j] * dp)
        sM += e * abs(BM[j] * d - PM[j] * dp)
        sN += e * abs(BN[j] * d - PN[j] * dp)
    x = matvec(abs_jinv, (d_spread[0] + d_qbar_psf * inc[0] + sL + d_cg[0],
                          d_spread[1] + d_qbar_psf * inc[1] + sM + d_cg[1],
                          d_spread[2] + d_qbar_psf * inc[2] + sN + d_cg[2]))
    y = matvec(jdj, (abs(f[0] - f_prev[0]), abs(f[1] - f_prev[1]), abs(f[2] - f_prev[2])))
    return (x[0] + y[0], x[1] + y[1], x[2] + y[2])


def learn_frame(ls: LearnState | None, a: float, u5: Vec3, n3: Vec3, dx: Vec3,
                terms: tuple[float, ...], qbar_psf: float, aero: tuple[float, ...],
                tw2b: Mat3, wind_g: W6, nav_h: Gain, nav_on: bool) -> LearnState:
    """L2's b at this frame (u5 itself at the first), with what the next frame needs."""
    if ls is None:
        z = (0.0, 0.0, 0.0)
        return LearnState(z, z, z, z, u5, n3, terms, qbar_psf, aero, tw2b, wind_g, nav_h,
                          nav_on)
    g = 1.0 - a
    b = ls.b
    return LearnState(ls.filt_o, ls.lfilt, ls.lz, ls.bias,
                      (g * b[0] + dx[0], g * b[1] + dx[1], g * b[2] + dx[2]), n3, terms,
                      qbar_psf, aero, tw2b, wind_g, nav_h, nav_on)


def white_low_pass(lam: float, dt: float, a: float) -> float:
    """L4's c: the sigma of the low-pass (L1) of the residual's white-noise part (Eq. 6's
    Euler step), per sigma of the noise."""
    p1, p2 = 1.0 - lam * dt, 1.0 - a
    if abs(p1 - p2) < 1e-6:  # (near) a double pole, where A and B cancel: the sum itself
        w_hat = b = total = 0.0
        n = 1.0
        for _ in range(int(50.0 / min(lam * dt, a)) + 1):
            total += b * b
            b += a * (n - w_hat - b)
            w_hat += lam * dt * (n - w_hat)
            n = 0.0
        return math.sqrt(total)
    A, B = (p1 - 1.0) / (p1 - p2), (p2 - 1.0) / (p2 - p1)
    return a * math.sqrt(A * A / (1.0 - p1 * p1) + B * B / (1.0 - p2 * p2)
                         + 2.0 * A * B / (1.0 - p1 * p2))


def white_share(sigma: tuple[float, ...], k: float, lam: Vec3, dt: float, a: float) -> Vec3:
    """L4's w = k sigma_i (2 - c_i) per axis [rad/s] (``sigma``: the gyros' white noise per
    sample)."""
    return (k * abs(sigma[0]) * (2.0 - white_low_pass(lam[0], dt, a)),
            k * abs(sigma[1]) * (2.0 - white_low_pass(lam[1], dt, a)),
            k * abs(sigma[2]) * (2.0 - white_low_pass(lam[2], dt, a)))


def initial_term(lam: Vec3, elapsed_s: float, r0: Vec3) -> Vec3:
    """Eq. 7's first term, exp(-lam t) |omega_tilde(0)|."""
    return (math.exp(-lam[0] * elapsed_s) * r0[0], math.exp(-lam[1] * elapsed_s) * r0[1],
            math.exp(-lam[2] * elapsed_s) * r0[2])
