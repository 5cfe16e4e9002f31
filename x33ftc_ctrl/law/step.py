"""One control frame as a pure function: ``controller_step(p, s, m, t) -> (s', log)``.

| term        | eq.      | module       | reads (state)                    | writes (state)      |
|-------------|----------|--------------|----------------------------------|---------------------|
| observer    | 6        | fdo          | fdo, omega_prev, f_prev, lag_in  | fdo                 |
| attitude x1 | 3        | kinematics   | -                                | -                   |
| B, M_aero   | 1, 4     | vehicle      | -                                | -                   |
| gamma_d     | -        | command      | cmd                              | cmd                 |
| flight path | -        | path, forces | reached_prev                     | -                   |
| residual    | 7-8      | fdo          | fdo                              | fdo (Td), lag_in    |
| positions   | A5       | actuator,    | act, alloc.pos_*, pos_prev       | alloc.pos_*,        |
|             |          | reallocation |                                  | pos_prev            |
| isolation   | I1-I10   | fdi          | B_prev, tau_prev, M_prev, tau0,  | tau0, fdi, tau_f,   |
|             |          |              | fdi, tau_f, delta_f              | delta_f             |
| delta_N     | 12-21/33 | dsc          | dsc                              | dsc                 |
| delta_C     | 29-34    | ftc          | -                                | -                   |
| shaping     | S1-S3    | shaping      | shaping                          | shaping             |
| allocation  | 22, WLS, | reallocation | delta_prev, alloc, wls_active    | alloc, wls_active,  |
|             | G1       |              |                                  | delta_prev          |
| model       | 6        | actuator     | act                              | act, reached_prev,  |
|             |          |              |                                  | f_prev              |
| uncertainty | U1-U6    | fdo, vehicle,| u_prev                           | u_prev              |
|             |          | forces, cg   |                                  |                     |
| navigation  | N3-N5    | navterms     | u_prev                           | u_prev              |
| learning    | L1-L5    | learning,    | learn                            | learn (Td)          |
|             |          | vehicle      |                                  |                     |
| applied     | R1       | actuator     | act_prev, lag_u, B_prev, M_prev, | act, reached_prev,  |
|             |          |              | omega_prev                       | tau_prev, f_prev    |

R1 (beyond the paper, ``fdo.applied = "reported"``): the observer's model and the fits of a
frame assume the command the controller sends is applied over the next frame. When the
measurement reports that the plant held another one (a command that came late, was lost or
delayed on the link, the failsafe's neutral), the last frame's actuator step is done again
from its start with the command applied, and with it the deflection reached, B delta and
the model's derivative f, before the observer is advanced over that frame; the lag's input
of this frame's step is then the applied command. A late frame is then what it is, a
command held one frame longer, and never a residual. Over a gap (states lost or reordered
on the link: the time since the previous step is n > 1 frames) the model steps each of the
n frames, and the observer advances frame by frame with each frame's f, as it would have
with every state: the reported command over the frames it has been in force (the report
says how many), the one held before the previous step over the others. (U5's share,
computed with the planned deflection, is kept: it differs by the bound of one frame's
move.) ``"own"`` takes the controller's own command as applied, as before.

G1 (beyond the paper): the rate window of the allocation, what each surface's rate limit
reaches from the previous command, is n frames' reach after a gap of n frames: the
commands are as far apart in time as the steps, and each is held about as long, so each
may ask the surfaces to move as far as their rate limits reach in that time. With one
frame's reach the commands moved at 1/n of the rate the surfaces have: on a link with 2
frames of jitter (15 frames each way) WLS, which keeps the torque within those windows,
diverged in 5 of 20 healthy runs and alarmed in 19; with n frames' reach none did.

The observer, filter and adaptation are advanced over the time since the previous frame
with that frame's inputs, then this frame's terms are computed (x33ftc_ctrl.law.controller
gives the order in words). :class:`ControllerParams` (x33ftc_ctrl.law.params) is what the
configuration and the vehicle fix for a run, :class:`ControllerState` everything one frame
hands the next (it and :class:`Measurement`: x33ftc_ctrl.law.state); time is passed in,
never read; the same inputs give the same outputs.
"""

from __future__ import annotations

import math
from typing import Final

from x33ftc_ctrl.law.actuator import (
    ActuatorState,
    actuator_step,
    position_error,
)
from x33ftc_ctrl.law.allocation import Allocation, BMatrix, allocate, torque
from x33ftc_ctrl.law.cg import cg_bound, force_bound, force_change, wind_to_body
from x33ftc_ctrl.law.command import (
    command_init,
    command_step,
)
from x33ftc_ctrl.law.dsc import dsc_init, dsc_step
from x33ftc_ctrl.law.fdi import (
    ISOLATED_AMBIGUOUS,
    fdi_baseline,
    fdi_step,
    torque_residual,
)
from x33ftc_ctrl.law.fdo import (
    FdoTerms,
    fdo_check,
    fdo_init,
    fdo_propagate,
    uncertainty_bound,
)
from x33ftc_ctrl.law.ftc import compensation_torque
from x33ftc_ctrl.law.kinematics import quat_to_euler, reentry_attitude
from x33ftc_ctrl.law.learning import (
    initial_term,
    learn_check,
    learn_frame,
    learn_propagate,
    model_change,
)
from x33ftc_ctrl.law.navlearn import nav_change, no_gain
from x33ftc_ctrl.law.navterms import navigation_terms
from x33ftc_ctrl.law.params import (
    ControllerParams,
)
from x33ftc_ctrl.law.path import path_rates
from x33ftc_ctrl.law.reallocation import (
    allocate_probing,
    allocate_reconfigured,
    allocate_wls,
    position_isolation,
    with_position_fault,
)
from x33ftc_ctrl.law.shaping import (
    shaping_init,
    shaping_step,
)
from x33ftc_ctrl.law.state import (
    ControllerError,
    ControllerState,
    Measurement,
    NonFiniteMeasurementError,
)
from x33ftc_ctrl.law.steplog import StepLog, surface_bits
from x33ftc_ctrl.law.vec import Mat3, Vec3, add, cross, finite, matvec, sub
from x33ftc_ctrl.law.wind import no_wind, wind_change

_PA_TO_PSF: Final = 0.3048**2 / 4.4482216152605
_M_TO_FT: Final = 1.0 / 0.3048
_LBF_TO_N: Final = 4.4482216152605
_DEG: Final = 180.0 / math.pi
_ZERO: Final[Vec3] = (0.0, 0.0, 0.0)
_EYE: Final[Mat3] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_GAP_FRAMES: Final = 256
"""R1: the most frames a gap is stepped in (a longer one's frames share them); G1: the
most frames' reach a rate window is given."""


def model_derivative(p: ControllerParams, tau: Vec3, omega: Vec3, M: Vec3) -> Vec3:
    """The observer's model f = J^-1 (B delta - omega x J omega + M_aero) (Eq. 6), with
    ``tau`` = B delta."""
    return matvec(p.Jinv, add(sub(tau, cross(omega, matvec(p.J, omega))), M))


def _held(p: ControllerParams, act: ActuatorState, lag_u: tuple[float, ...],
          held: tuple[float, ...], before: tuple[float, ...], last: int, frames: int,
          B: BMatrix, omega: Vec3, M: Vec3
          ) -> tuple[ActuatorState, tuple[float, ...], Vec3, tuple[Vec3, ...]]:
    """R1: the actuator model and the observer's model redone from ``act`` (the model at
    the previous step, the lag's input ``lag_u``) over the ``frames`` since: ``held`` in
    force over the ``last`` of them, ``before`` (what was held before the previous step)
    over the others. The model's state, the last deflection and B delta, and f of each
    frame."""
    fs: list[Vec3] = []
    reached: tuple[float, ...] = held
    tau: Vec3 = _ZERO
    for k in range(frames):
        c = held if k >= frames - last else before
        if p.model_actuators:
            act, reached = actuator_step(act, lag_u, c, p.act)
        else:
            reached = c
        lag_u = c
        tau = torque(B, reached)
        fs.append(model_derivative(p, tau, omega, M))
    return act, reached, tau, tuple(fs)


def attitude(p: ControllerParams, m: Measurement) -> Vec3:
    """x1 = gamma in the configured kinematics' convention."""
    if p.r2:
        return reentry_attitude(m.q_nb, m.v_body_m_s)
    return quat_to_euler(m.q_nb)


def controller_step(p: ControllerParams, s: ControllerState, m: Measurement, t_s: float
                    ) -> tuple[ControllerState, StepLog]:
    """One frame: the next state and every term worth logging (the table above). A frame
    refused with a ControllerError (a non-finite measurement, time not increasing, the
    position monitor's positions missing) changes nothing: the next state is built at the
    end, so the caller's state stays the one it had."""
    q, v, w = m.q_nb, m.v_body_m_s, m.omega_rad_s
    if not (finite(q[0]) and finite(q[1]) and finite(q[2]) and finite(q[3])
            and finite(v[0]) and finite(v[1]) and finite(v[2]) and finite(w[0])
            and finite(w[1]) and finite(w[2]) and finite(m.qbar_pa) and finite(m.mach)
            and finite(t_s)):
        raise NonFiniteMeasurementError(f"non-finite measurement at t = {t_s!r}: {m!r}")
    t_prev, cmd_state, dsc_prev, fdo_prev = s.t_prev, s.cmd, s.dsc, s.fdo
    omega_prev, f_prev, lag_in, tau_f, delta_f = s.omega_prev, s.f_prev, s.lag_in, s.tau_f, \
        s.delta_f
    lp_started, delta_prev, act_state, reached_prev = s.lp_started, s.delta_prev, s.act, \
        s.reached_prev
    fdi_state, tau0, B_prev, tau_prev, M_prev, ra = s.fdi, s.tau0, s.B_prev, s.tau_prev, \
        s.M_prev, s.alloc
    active, pos_prev, learn = s.wls_active, s.pos_prev, s.learn
    omega = w
    lag_u = delta_prev
    fs: tuple[Vec3, ...] = ()
    # the frames since the previous step: more than one after a gap (a link's jitter or
    # loss, a missed deadline); the model's held frames (R1) and the rate window (G1)
    # a gap counts from over 1.5 periods (R1, G1 and N5 alike); elapsed is uncapped (N5)
    elapsed = 1
    if t_prev is not None:
        gap = t_s - t_prev
        if gap > 1.5 * p.period:
            elapsed = round(gap / p.period)
    frames = min(elapsed, _GAP_FRAMES)
    if p.follow_applied and t_prev is not None and B_prev is not None:
        ap = m.applied_deg
        late = len(ap) == len(delta_prev) and not abs(m.applied_t_s - t_prev) <= 5.0e-7
        if late or frames > 1:  # R1: the model takes what the plant held, frame by frame
            held = ap if late else delta_prev
            last = min(m.applied_frames, frames) if len(ap) == len(delta_prev) else frames
            act_state, reached_prev, tau_prev, fs = _held(
                p, s.act_prev, s.lag_u, held, s.lag_u, max(last, 1), frames, B_prev,
                omega_prev, M_prev)
            f_prev = fs[0]
            lag_u = held
    if t_prev is None or dsc_prev is None or fdo_prev is None:
        dsc_state = dsc_init(omega)
        fdo_state = fdo_init(omega, t_s)
    else:
        dt = t_s - t_prev
        if not dt > 0.0:
            raise ControllerError(
                f"time must increase between steps: t = {t_s!r} after {t_prev!r}"
            )
        dsc_state = dsc_prev
        bound = p.bound
        if p.uncertain or p.nav:  # U5, N3: the model's errors at the previous frame's state
            u0 = s.u_prev
            bound = (bound[0] + u0[0], bound[1] + u0[1], bound[2] + u0[2])
        if p.lagged:  # N2: the lag's error also drives the threshold's filter
            lam = p.lam
            bound = (bound[0] + lam[0] * lag_in[0], bound[1] + lam[1] * lag_in[1],
                     bound[2] + lam[2] * lag_in[2])
        if len(fs) > 1:  # R1 over a gap: one frame at a time, each with its model
            fdo_state = fdo_prev
            h = dt / len(fs)
            for fk in fs:
                fdo_state = fdo_propagate(fdo_state, omega_prev, fk, p.lam, bound, h)
        else:
            fdo_state = fdo_propagate(fdo_prev, omega_prev, f_prev, p.lam, bound, dt)
        if learn is not None:  # L3 and Eq. 7's filter without U5, as the observer steps
            bo, n3p, lam = p.bound, learn.n3, p.lam
            bo = (bo[0] + n3p[0], bo[1] + n3p[1], bo[2] + n3p[2])
            if p.lagged:
                bo = (bo[0] + lam[0] * lag_in[0], bo[1] + lam[1] * lag_in[1],
                      bo[2] + lam[2] * lag_in[2])
            if len(fs) > 1:
                h = dt / len(fs)
                for _ in range(len(fs)):
                    learn = learn_propagate(learn, bo, lam, h)
            else:
                learn = learn_propagate(learn, bo, lam, dt)
    x1 = attitude(p, m)
    u_, v_, w_ = v
    aoa = math.atan2(w_, u_)
    qbar_psf = m.qbar_pa * _PA_TO_PSF
    B = p.B.at(qbar_psf, m.mach, aoa * _DEG)
    vt = math.sqrt(u_ * u_ + v_ * v_ + w_ * w_)
    vt_fps = vt * _M_TO_FT
    beta = math.atan2(v_, math.sqrt(u_ * u_ + w_ * w_))
    u1 = _ZERO
    terms: tuple[float, ...] = ()
    if not p.nominal_aero:
        M_aero = _ZERO
    elif p.learn:  # with U1 and its terms, which L2 compares frame to frame: one evaluation
        M_aero, u1, terms = p.M_spread.evaluate(qbar_psf, m.mach, aoa, beta, omega, vt_fps,
                                                True)
    elif p.uncertain:  # with U1 at this frame's state, for the next frame's threshold
        M_aero, u1 = p.M_spread.moment_and_spread(qbar_psf, m.mach, aoa, beta, omega, vt_fps)
    else:
        M_aero = p.M_aero.at(qbar_psf, m.mach, aoa, beta, omega, vt_fps)
    cs = cmd_state if cmd_state is not None else command_init(x1)
    cmd_state, cmd = command_step(cs, t_s, p.gamma_d, m.mach, vt, p.prof, p.period)
    gamma_d, gd_dot = cmd.gamma_d, cmd.gamma_d_dot
    # the aerodynamic force's parts at this state, for the path's force (the deflection
    # reached over the last frame, no drag) and U6's (the next frame's, with its drag)
    Fc = _ZERO
    slopes: tuple[float, ...] = ()
    if p.path or p.cg_on:
        Fc = p.F_aero.clean(qbar_psf, m.mach, aoa, beta, vt_fps, p.cg_on)
        slopes = p.F_aero.slopes(qbar_psf, m.mach, aoa)
    if p.path:  # the flight-path terms as known feed-forward: x2d uses gd_dot - f
        lift = p.F_aero.lift(Fc[2], slopes, reached_prev)
        f = path_rates(x1, q, v, omega, m.alt_m, (0.0, Fc[1] * _LBF_TO_N, lift * _LBF_TO_N),
                       p.pp)
        gd_dot = (gd_dot[0] - f[0], gd_dot[1] - f[1], gd_dot[2] - f[2])

    noise = p.noise
    if p.lagged:  # N2: a gyro lag tau reads omega - tau omega_dot
        bd, ta = p.bound, p.tau
        lag_in = (ta[0] * (abs(f_prev[0]) + bd[0]), ta[1] * (abs(f_prev[1]) + bd[1]),
                  ta[2] * (abs(f_prev[2]) + bd[2]))
        noise = (noise[0] + lag_in[0], noise[1] + lag_in[1], noise[2] + lag_in[2])
    fdo_state, fdo_terms = fdo_check(fdo_state, omega, t_s, p.lam, p.arm_s, noise)
    l_res = l_thr = _ZERO
    if learn is not None:  # L1, L4, L5
        learn, l_res, l_thr, l_exc = learn_check(
            learn, fdo_terms.residual,
            initial_term(p.lam, t_s - fdo_state.t0_s, fdo_state.residual0), noise,
            p.learn_white, p.learn_a, t_s > p.arm_s)
        if l_exc:
            if fdo_state.td_s is None:
                fdo_state = fdo_state._replace(td_s=t_s)
            fdo_terms = tuple.__new__(FdoTerms, (fdo_terms.residual, fdo_terms.threshold,
                                                 True, True))
    if p.monitor:  # A5: the measured positions against the actuator model's
        pos = m.surface_pos_deg
        if len(pos) != len(delta_prev):
            raise ControllerError(
                f"`fdo.position_monitor` needs the {len(delta_prev)} surface"
                f" positions in every measurement, got {len(pos)} at t = {t_s!r} (the"
                " bridge sends them with --surface-positions)")
        e_pos, j_pos = position_error(act_state, pos, p.act)
        if t_s > p.arm_s and e_pos > p.pos_tol:
            if fdo_state.td_s is None:
                fdo_state = fdo_state._replace(td_s=t_s)
            fdo_terms = fdo_terms._replace(exceeded=True, alarm=True)
            if ra.pos_iso < 0:
                ra = with_position_fault(ra, j_pos, t_s)
    fdi = p.fdi_idle
    td = fdo_state.td_s
    if B_prev is not None and t_prev is not None and (td is None or p.isolate):
        dt_prev = t_s - t_prev
        tau = torque_residual(p.J, omega, omega_prev, dt_prev, M_prev, tau_prev)
        dfit = reached_prev
        if p.lp_on:  # measured rates: the fits take low-passed signals (I1, I5)
            a = dt_prev / (p.lp_s + dt_prev)
            tf = tau_f if lp_started else tau
            tau = (tf[0] + a * (tau[0] - tf[0]), tf[1] + a * (tau[1] - tf[1]),
                   tf[2] + a * (tau[2] - tf[2]))
            df = delta_f if lp_started else dfit
            dfit = tuple([df[i] + a * (dfit[i] - df[i]) for i in range(len(df))])
            tau_f, delta_f, lp_started = tau, dfit, True
        if td is None:  # before Td, isolation keeps only the healthy residual (I2)
            tau0 = fdi_baseline(tau0, tau, dt_prev, p.fdi)
        else:  # from Td, only where it runs
            fdi_state, fdi = fdi_step(fdi_state, tau0, tau, p.realloc.wls_wu, B_prev, dfit,
                                      t_s, td, dt_prev, p.realloc.lo, p.realloc.hi, p.fdi)
    if ra.pos_iso >= 0 and p.isolate:  # a measured position names the surface
        ra, fdi = position_isolation(ra, p.act, act_state, m.surface_pos_deg, pos_prev)
    if p.monitor:
        pos_prev = m.surface_pos_deg
    dsc_next, d = dsc_step(dsc_state, x1, omega, gamma_d, gd_dot, p.J, M_aero, p.dsc,
                           p.period)
    engaged = p.ftc_on and fdo_terms.alarm
    if engaged:
        u_C = compensation_torque(d.z2, d.u_N, p.lambda_ftc, p.sigma_bar, p.rho2,
                                  p.dsc.sign_switching)
    else:
        u_C = _ZERO
    u = add(d.u_N, u_C)
    shaping = s.shaping
    if p.shaped:  # S1-S3: the torque allocated is the demand low-passed
        sh = shaping if shaping is not None else shaping_init(p.shaping, u)
        shaping, u = shaping_step(p.shaping, sh, u)
    reconf = False
    probed: Allocation | None = None
    rp = p.realloc
    if p.reconfigure and ra.held < 0 and fdi.isolated < 0 and (
            ra.amb or fdi.isolated == ISOLATED_AMBIGUOUS):
        ra, active, probed = allocate_probing(rp, ra, active, B, u,
                                              fdi.candidates if fdi.alike else (), t_s,
                                              delta_prev, frames)
    if p.reconfigure and (ra.held >= 0 or fdi.isolated >= 0):
        ra, active, alloc = allocate_reconfigured(rp, ra, active, B, u, fdi.isolated,
                                                  fdi.shift_deg, t_s, delta_prev, frames)
        reconf = True
    elif probed is not None:
        alloc = probed
        reconf = True
    elif p.wls:
        active, alloc = allocate_wls(rp, active, B, u, delta_prev, frames)
    elif rp.limit_rates:
        reach = rp.max_step if frames == 1 else tuple([x * frames for x in rp.max_step])
        alloc = allocate(B, u, rp.lo, rp.hi, delta_prev, reach)
    else:
        alloc = allocate(B, u, rp.lo, rp.hi)
    # the observer's model with the deflection the surfaces reach over the next frame
    # (the actuator model), or with the command as the paper has it
    act_prev = act_state
    if p.model_actuators:
        act_state, reached = actuator_step(act_state, lag_u, alloc.delta_deg, p.act)
        tau_model = torque(B, reached)
    else:
        reached, tau_model = alloc.delta_deg, alloc.torque
    f_next = model_derivative(p, tau_model, omega, M_aero)
    u_next = _ZERO
    cg_m = _ZERO
    aero: tuple[float, ...] = ()
    T = _EYE
    if p.cg_on:  # U6: the force about an unknown CG (only under the documented bound)
        Fw = (Fc[0], Fc[1], p.F_aero.lift(Fc[2], slopes, reached))
        T = wind_to_body(aoa, beta)
        cg_m = cg_bound(p.cg_e, force_bound(T, Fw, p.force_e))
        aero = Fw
    if p.uncertain:  # U1-U6 at this frame's state, for the next frame's threshold
        u_next = uncertainty_bound(u1, qbar_psf, p.inc, B, reached, p.eps_b, p.abs_jinv,
                                   p.jdj, f_next, cg_m)
    u5 = u_next
    n3 = n4 = _ZERO
    wind_g = no_wind()
    wind_on = False
    nav_h = no_gain()
    nav_on = False
    if p.nav:  # N3-N5 at this frame's state, for the next frame's threshold
        n3, n4, wind_g, wind_on, nav_h, nav_on = navigation_terms(
            p, M_aero, tau_model, q, v, omega, aoa, beta, vt, vt_fps, qbar_psf, m.mach)
        u_next = (u_next[0] + n3[0], u_next[1] + n3[1], u_next[2] + n3[2])
    if p.learn:  # L2 at this frame's state, for the next frame's L3
        dx = _ZERO
        if learn is not None and B_prev is not None:
            d_cg = _ZERO
            pa = learn.aero
            if len(aero) == 3 and len(pa) == 3:  # dU6
                d_cg = cg_bound(p.cg_e, force_change(
                    T, learn.tw2b, (aero[0], aero[1], aero[2]), (pa[0], pa[1], pa[2]),
                    p.force_e))
            dx = model_change(
                p.M_spread.spread_change(terms, learn.terms) if p.nominal_aero else _ZERO,
                abs(qbar_psf - learn.qbar_psf), p.inc, B, reached, B_prev, reached_prev,
                p.eps_b, p.abs_jinv, p.jdj, f_next, f_prev, d_cg)
            if wind_on:  # dW: the wind's moment error is learned, as U5's
                dw = wind_change(wind_g, learn.wind_g, p.nav_wind, p.abs_jinv)
                dx = (dx[0] + dw[0], dx[1] + dw[1], dx[2] + dw[2])
            if nav_on and learn.nav_on:  # dN: the navigation's, too
                dn = nav_change(nav_h, learn.nav_h, p.nav_ebar, p.nav_delta, p.abs_jinv,
                                float(elapsed))
                dx = (dx[0] + dn[0], dx[1] + dn[1], dx[2] + dn[2])
        if nav_on:  # the whole of N3 is learned: it joins U5's share
            u5 = (u5[0] + n3[0], u5[1] + n3[1], u5[2] + n3[2])
            n3 = _ZERO
        elif wind_on:  # the wind's share leaves N3 for U5's
            u5 = (u5[0] + n4[0], u5[1] + n4[1], u5[2] + n4[2])
            n3 = (n3[0] - n4[0], n3[1] - n4[1], n3[2] - n4[2])
        learn = learn_frame(learn, p.learn_a, u5, n3, dx, terms, qbar_psf, aero, T, wind_g,
                            nav_h, nav_on)
    state = ControllerState(t_s, cmd_state, dsc_next, fdo_state, omega, f_next, lag_in,
                            tau_f, delta_f, lp_started, alloc.delta_deg, act_state, reached,
                            fdi_state, tau0, B, tau_model, M_aero, ra, active, pos_prev,
                            u_next, act_prev, lag_u, shaping, learn)
    return state, tuple.__new__(StepLog, (
        t_s, x1, gamma_d, omega, d.x2d, d.alpha2, d.z1, d.z2, d.eta_hat, d.u_N, u_C,
        u, M_aero, alloc.delta_deg, alloc.delta_unlimited_deg, alloc.saturated,
        fdo_terms.residual, fdo_terms.threshold, fdo_terms.exceeded, fdo_terms.alarm,
        engaged, fdi.isolated, surface_bits(fdi.candidates), fdi.fault_class, fdi.k_hat,
        fdi.offset_deg, fdi.shift_deg, fdi.confidence, fdi.fit,
        fdi.t_iso_s if finite(fdi.t_iso_s) else -1.0, reconf, l_res, l_thr,
    ))
