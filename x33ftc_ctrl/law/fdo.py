"""Nonlinear fault detection observer with adaptive thresholds (Eq. 6-8).

| symbol      | eq. | meaning                                                   | unit    | shape |
|-------------|-----|-----------------------------------------------------------|---------|-------|
| omega_hat   | 6   | estimated body rates                                      | rad/s   | (3,)  |
| omega_tilde | 7   | residual omega - omega_hat                                | rad/s   | (3,)  |
| lam         | 6   | observer poles lambda_i                                   | 1/s     | (3,)  |
| eps_bar     | 7   | adaptive threshold                                        | rad/s   | (3,)  |
| bound       | 7   | input of the threshold filter (J^-1 eta_bar)_i            | rad/s^2 | (3,)  |
| T0, Td      | 8   | arming time, detection time                               | s       | -     |
| noise       | N1  | measurement-noise term of the threshold                   | rad/s   | (3,)  |
| sigma, q, d | N1  | gyro noise sigma per sample, quantisation step, drift     | rad/s   | (3,)  |
| tau         | N2  | gyro lag time constant (1 / bandwidth)                    | s       | (3,)  |
| U           | U1-4 | what the documented uncertainty can put into the moment  | ft*lbf  | (3,)  |
| d_ang       | N3  | bound on the navigation's error in alpha and in beta      | rad     | -     |
| w_a, w_b    | N4  | the wind's bound on the error in alpha, in beta (law.wind)| rad     | -     |
| e_q         | N3  | bound on the air data's relative error in q-bar           | -       | -     |
| n3          | N3  | what they put into the threshold filter's input           | rad/s^2 | (3,)  |
| u           | U5  | its share of the threshold filter's input                 | rad/s^2 | (3,)  |

Observer (Eq. 6): omega_hat_dot = -lam (omega_hat - omega) + f, with the model
f = J^-1 (-omega x J omega + B delta + M_aero). delta (``fdo.actuators``): 'model', the
deflection the surfaces reach over the frame by the actuator model of
x33ftc_ctrl.law.actuator (A1-A4: aircraft/x33's lag, rate limit and position limits), the
default; 'command', the paper's "deflection commanded after limiting", which leaves
B (delta_commanded - delta_reached) in the residual whenever a command moves faster than
its actuator (a 0.5 deg bank step raised an alarm). What the model leaves out (a command
rounded to float32 on the link, below 1e-5 deg) is far inside the bound.
Threshold (Eq. 7): eps_bar_i = exp(-lam_i t) |omega_tilde_i(0)| + the output of
1/(s + lam_i) driven by bound_i, zero initial condition.

bound: 'abs_bound' uses (|J^-1| eta_bar)_i, the largest |(J^-1 eta)_i| any |eta_j| <=
eta_bar_j can produce, so it bounds the healthy residual. 'paper' uses (J^-1 eta_bar)_i as
printed, which is smaller whenever a row of J^-1 has entries of both signs. For the paper's
J0 (Ixz < 0) every entry of J0^-1 is >= 0 and the two coincide.

Discretisation over dt (control period), zero-order hold on delta and omega: forward Euler
for omega_hat and for the threshold filter, the same rule for both so that the discrete
residual of a healthy plant stays inside the discrete threshold.
Td (Eq. 8): the first step with t > T0 and |omega_tilde_i| > eps_bar_i for some i.

Measurement noise (N1, beyond the paper, which assumes a perfect state): the observer is
driven by the measured rates omega_m = omega + n. Then the residual obeys
omega_tilde' = -lam omega_tilde + (f_true - f) + n', that is
omega_tilde = 1/(s + lam) [model error] + s/(s + lam) n. The impulse response of
s/(s + lam) is delta(t) - lam exp(-lam t), of L1 norm 2, so a noise |n_i| <= n_bar_i adds
at most 2 n_bar_i; a drift d_i (a ramp in n) adds |d_i| / lam_i in steady state; a
constant bias adds nothing (omega_hat(0) = omega_m(0), so there is no transient). With
white Gaussian noise of sigma_i per sample and JSBSim's truncating quantiser (error in
[-q_i, 0]), n_bar_i = k sigma_i + q_i, and
    eps_bar_i += noise_i = 2 (k sigma_i + q_i) + |d_i| / lam_i.
The sigma of the residual's noise is sigma_i sqrt(1 + lam dt / (2 - lam dt)) (1.005 sigma
at lam = 5/s and 250 Hz), so the noise alone crosses 2 k sigma with probability
2 Phi(-2k / 1.005) per axis and frame: 2e-9 at k = 3.

Gyro lag (N2): a first-order lag of time constant tau reads omega - tau omega_dot (to first
order), so the residual gains s/(s + lam) applied to tau omega_dot. With |omega_dot_i| <=
|f_i| + bound_i (the model and the disturbance bound) and
|s/(s + lam) x| <= |x| + lam 1/(s + lam) |x|, the threshold adds
tau_i (|f_i| + bound_i) now, and the threshold's filter is driven by
bound_i + lam_i tau_i (|f_i| + bound_i) (the controller passes both; f of the previous
frame). A 1.6 ms lag (628 rad/s) read 9e-5 rad/s less than the truth while the initial
command pitched the vehicle at 0.056 rad/s^2, above the navigation profile's N1 term.

Navigation and air-data errors (N3, beyond the paper; ``fdo.noise = "bound"`` on a profile
with a navigation solution): the gyros measure omega, but the model f is evaluated at the
navigation solution's alpha and beta and the air data's q-bar. An INS's attitude error
(sigma on each Euler angle on a constant alignment bias b: e_i = k sigma_att + |b_i|,
k = ``noise_sigmas``) turns the body velocity by the rotation it makes in body axes,
(d_phi - sin(theta) d_psi, cos(phi) d_theta + sin(phi) cos(theta) d_psi, ...), whose size
is at most sqrt(e_phi^2 + e_theta^2 + e_psi^2 + 2 |sin theta| e_phi e_psi) (the roll and
yaw axes of Euler angles are not orthogonal);
its velocity error, k sigma_v on each axis, turns it by up to sqrt(3) k sigma_v / V. So
the error (d_alpha, d_beta) has a length of at most
    d_ang = sqrt(e_phi^2 + e_theta^2 + e_psi^2 + 2 |sin theta| e_phi e_psi)
            + sqrt(3) k sigma_v / V
M_aero and B delta both scale with q-bar, so its relative error e_q = k sigma_q moves the
model by e_q |M_aero + B delta| (the two nearly cancel in trim, so this is small there).
Per axis, with M(alpha, beta) the basic moment at this frame's state,
    dM_a,i = max_+- |M_i(alpha +- d_ang, beta) - M_i|,  dM_b,i the same in beta,
    dM_i   = sqrt(dM_a,i^2 + dM_b,i^2) + e_q |M_i + (B delta)_i|
(|M_a d_alpha + M_b d_beta| <= |(M_a, M_b)| |(d_alpha, d_beta)|, with the slopes M_a and
M_b taken over d_ang on either side: exact while no table breakpoint lies within d_ang of
the state, since the tables are linear between breakpoints; a table that turns inside the
span can move the moment a little further than its ends show)
    n3   = |J^-1| dM, added to bound_i like U5 (the previous frame's, as U5).
In a wind (N4, x33ftc_ctrl.law.wind; ``fdo.wind = "documented"`` with the documented
bound) the angles are off by the navigation's error, of length up to d_ang, plus the wind's,
up to w_a in alpha and w_b in beta: the moments are evaluated at alpha +- (d_ang + w_a) and
beta +- (d_ang + w_b), and with their secant slopes s_a = dM_a,i / (d_ang + w_a) and
s_b = dM_b,i / (d_ang + w_b)
    dM_i = d_ang sqrt(s_a^2 + s_b^2) + s_a w_a + s_b w_b + e_q |M_i + (B delta)_i|
(the wind's box added to the navigation's disk; without the wind, the form above).
Without the moment model (``controller.nominal_aero`` false) only q-bar's share of B delta
remains.
With the model error learned, the errors N3 bounds are learned with it (N5,
x33ftc_ctrl.law.navlearn, ``fdo.learn_navigation``): each is a Gauss-Markov process on a
constant bias, so the learned test takes only how far they can move over a frame.
A constant error of 1 deg in beta (a MEMS heading bias) moved the yaw model by more than the
paper's eta_bar and raised false alarms on healthy flights. Left out: the Mach error (from
the temperature's, 0.1-0.4 %), B's own slope in alpha, and the damping terms' share of
the gyro noise.

Model uncertainty (U1-U6, beyond the paper, ``fdo.uncertainty = "documented"``): the
paper's eta_bar is a constant, while the plant's moments differ from the model's by
amounts that grow with the moments themselves. With the documented spreads of
aircraft/x33/dispersions.toml at a scale s (each a 3-sigma relative bound e_k on a term of
the basic moment, e_j on surface j's control derivatives, an increment dC_i of each moment
coefficient, e_J,i on each principal inertia, e_xz on Ixz, e_r on the CG's offset):
    U1_i = sum_k e_k |M_k,i|               (the basic moment's terms, at this frame's state)
    U2_i = sum_j e_j |B_ij delta_j|        (delta: the deflection the model reaches)
    U3_i = qbar S l_i dC_i                 (l: span for roll and yaw, chord for pitch)
    U6_i = |e_r x F_bar|_i                 (the aerodynamic force about an unknown CG:
                                            x33ftc_ctrl.law.cg)
    U_i  = U1_i + U2_i + U3_i + U6_i       [ft*lbf], so |M_true - M_model|_i <= U_i
    U4:  J_true = J + dJ, |dJ| <= [[e_J,x Ixx, 0, e_xz], [0, e_J,y Iyy, 0], [e_xz, 0,
         e_J,z Izz]], adds |J^-1| |dJ| |f| to |f_true - f| (first order in dJ; f the
         model's derivative)
    U5:  u = |J^-1| U + |J^-1| dJ |f|, added to bound_i, so the threshold filter of Eq. 7
         carries the bound of the whole model error, as the adaptive thresholds for
         uncertain nonlinear systems do (Zhang, Polycarpou, Parisini): the healthy residual
         of any plant within the documented set stays below the threshold.
The density is not in it: the observer uses the measured dynamic pressure. On ideal
sensors the angles are air-relative, so a wind moves nothing the model reads; on a
navigation solution they come from the inertial velocity and are off the air-relative ones
by up to W/V (0.97 deg for the documented 42 m/s at 2,500 m/s): N4 bounds that
(``fdo.wind = "documented"``, the default, at ``uncertainty_scale`` like the rest; "none" is
the form before, under which campaign dispersed-navigation measured 2 of 300 runs on the
navigation INS in the documented wind alarming in their first 50 ms, neither without its
wind).

"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from x33ftc_ctrl.law.allocation import BMatrix
from x33ftc_ctrl.law.vec import Mat3, Vec3, as_mat3, as_vec3, matvec


class FdoState(NamedTuple):
    omega_hat: Vec3
    filt: Vec3
    """Second term of Eq. 7 (the 1/(s + lam) filter state)."""
    residual0: Vec3
    """|omega_tilde(0)|, for the first term of Eq. 7."""
    t0_s: float
    """Time the observer started."""
    td_s: float | None
    """Detection time Td, latched (None before detection)."""


class FdoTerms(NamedTuple):
    residual: Vec3
    threshold: Vec3
    exceeded: bool
    """|omega_tilde_i| > eps_bar_i for some i at this step, after T0."""
    alarm: bool
    """Latched: Td has been reached."""


def threshold_bound(Jinv: Mat3, eta_bar: Sequence[float], use_abs: bool) -> Vec3:
    """(|J^-1| eta_bar) when ``use_abs`` else (J^-1 eta_bar) as printed in Eq. 7."""
    e = as_vec3(eta_bar)
    if use_abs:
        return matvec(as_mat3([[abs(x) for x in row] for row in Jinv]), e)
    return matvec(Jinv, e)


def noise_term(sigma: Sequence[float], step: Sequence[float], drift: Sequence[float],
               lam: Sequence[float], k: float) -> Vec3:
    """N1: 2 (k sigma_i + q_i) + |d_i| / lam_i per axis [rad/s]."""
    out = [2.0 * (k * abs(sigma[i]) + abs(step[i])) + abs(drift[i]) / lam[i]
           for i in range(3)]
    return (out[0], out[1], out[2])


def navigation_bound(m0: Vec3, a_hi: Vec3, a_lo: Vec3, b_hi: Vec3, b_lo: Vec3, tau: Vec3,
                     e_q: float, abs_jinv: Mat3, rho: float, w_a: float, w_b: float
                     ) -> tuple[Vec3, Vec3]:
    """N3: |J^-1| dM [rad/s^2], and the wind's share of it (N4, zeros without a wind), with
    ``m0`` the basic moment at this frame's alpha and beta, ``a_hi``/``a_lo`` at
    alpha +- (rho + w_a), ``b_hi``/``b_lo`` at beta +- (rho + w_b), ``tau`` the model's
    B delta and ``e_q`` the relative q-bar bound; ``rho`` is d_ang and ``w_a``, ``w_b``
    N4's wind (x33ftc_ctrl.law.wind; both 0 without it)."""
    d = [0.0, 0.0, 0.0]
    dw = [0.0, 0.0, 0.0]
    wind = w_a > 0.0 or w_b > 0.0
    span_a, span_b = rho + w_a, rho + w_b
    for i in range(3):
        da = max(abs(a_hi[i] - m0[i]), abs(a_lo[i] - m0[i]))
        db = max(abs(b_hi[i] - m0[i]), abs(b_lo[i] - m0[i]))
        if wind:  # the secant slopes over each span: rho's disk, then the wind's box
            sa = da / span_a if span_a > 0.0 else 0.0
            sb = db / span_b if span_b > 0.0 else 0.0
            dw[i] = sa * w_a + sb * w_b
            d[i] = rho * math.sqrt(sa * sa + sb * sb) + dw[i]
        else:
            d[i] = math.sqrt(da * da + db * db)
        d[i] += e_q * abs(m0[i] + tau[i])
    n3 = matvec(abs_jinv, (d[0], d[1], d[2]))
    if not wind:
        return n3, (0.0, 0.0, 0.0)
    return n3, matvec(abs_jinv, (dw[0], dw[1], dw[2]))


def lag_times(lag_rad_s: Sequence[float]) -> Vec3:
    """N2's tau_i = 1 / bandwidth (0 without a lag)."""
    out = [1.0 / x if x > 0.0 else 0.0 for x in lag_rad_s]
    return (out[0], out[1], out[2])


def uncertainty_bound(spread_m: Vec3, qbar_psf: float, inc: Vec3, B: BMatrix,
                      delta: tuple[float, ...], eps_b: tuple[float, ...], abs_jinv: Mat3,
                      jdj: Mat3, f: Vec3, cg_m: Vec3) -> Vec3:
    """U5: |J^-1| (U1 + U2 + U3 + U6) + |J^-1| dJ |f| [rad/s^2] (``jdj`` = |J^-1| dJ,
    ``cg_m`` U6: x33ftc_ctrl.law.cg). B's rows are read as tuples (compiled, a Sequence's
    items are a generic call each), each row's sum in the surfaces' order."""
    BL, BM, BN = B
    sL = sM = sN = 0.0
    for j in range(len(delta)):
        d, e = delta[j], eps_b[j]
        sL += e * abs(BL[j] * d)
        sM += e * abs(BM[j] * d)
        sN += e * abs(BN[j] * d)
    a = matvec(abs_jinv, (spread_m[0] + qbar_psf * inc[0] + sL + cg_m[0],
                          spread_m[1] + qbar_psf * inc[1] + sM + cg_m[1],
                          spread_m[2] + qbar_psf * inc[2] + sN + cg_m[2]))
    b = matvec(jdj, (abs(f[0]), abs(f[1]), abs(f[2])))
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def fdo_init(omega: Sequence[float], t_s: float) -> FdoState:
    """omega_hat(0) = omega(0), so omega_tilde(0) = 0."""
    return FdoState((omega[0], omega[1], omega[2]), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), t_s, None)


def fdo_check(
    state: FdoState, omega: Vec3, t_s: float, lam: Vec3, arm_time_s: float,
    noise: Vec3 = (0.0, 0.0, 0.0),
) -> tuple[FdoState, FdoTerms]:
    """Residual and threshold at t_s (Eq. 7, with N1's ``noise``) and the detection
    decision (Eq. 8)."""
    r = (omega[0] - state.omega_hat[0], omega[1] - state.omega_hat[1],
         omega[2] - state.omega_hat[2])
    el = t_s - state.t0_s
    f, r0 = state.filt, state.residual0
    thr = (
        math.exp(-lam[0] * el) * r0[0] + f[0] + noise[0],
        math.exp(-lam[1] * el) * r0[1] + f[1] + noise[1],
        math.exp(-lam[2] * el) * r0[2] + f[2] + noise[2],
    )
    exceeded = t_s > arm_time_s and (
        abs(r[0]) > thr[0] or abs(r[1]) > thr[1] or abs(r[2]) > thr[2]
    )
    td = state.td_s
    if td is None and exceeded:
        td = t_s
        state = state._replace(td_s=td)
    return state, tuple.__new__(FdoTerms, (r, thr, exceeded, td is not None))


def fdo_propagate(
    state: FdoState, omega: Vec3, f_model: Vec3, lam: Vec3, bound: Vec3, dt: float
) -> FdoState:
    """Advance omega_hat (Eq. 6) and the threshold filter (Eq. 7) over dt."""
    oh, fl = state.omega_hat, state.filt
    oh_next = (
        oh[0] + dt * (-lam[0] * (oh[0] - omega[0]) + f_model[0]),
        oh[1] + dt * (-lam[1] * (oh[1] - omega[1]) + f_model[1]),
        oh[2] + dt * (-lam[2] * (oh[2] - omega[2]) + f_model[2]),
    )
    fl_next = (
        fl[0] + dt * (-lam[0] * fl[0] + bound[0]),
        fl[1] + dt * (-lam[1] * fl[1] + bound[1]),
        fl[2] + dt * (-lam[2] * fl[2] + bound[2]),
    )
    # built whole: a NamedTuple's _replace is an interpreted call, compiled or not
    return tuple.__new__(FdoState, (oh_next, fl_next, state.residual0, state.t0_s, state.td_s))
