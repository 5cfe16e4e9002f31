"""What the configuration and the vehicle fix for a run: :class:`ControllerParams`, built
once by :func:`controller_params` from the configuration, the vehicle and its per-frame
tables (:func:`controller_models`), for x33ftc_ctrl.law.step's frame.

| group        | fields                                       | from                        |
|--------------|----------------------------------------------|-----------------------------|
| vehicle      | J, Jinv, B, M_aero, F_aero, pp               | aircraft/x33                |
| command      | prof, gamma_d                                | [command], [reference]      |
| DSC, I1      | dsc, r2, path, nominal_aero                  | [controller], the profile   |
| observer     | lam, bound, noise, tau, arm_s (Eq. 6-8, N1-2)| [fdo], the sensor profile   |
| N3           | nav, nav_a, nav_b, nav_vel, nav_q            | aircraft/x33/sensors        |
| N4           | nav_wind                                     | aircraft/x33/dispersions    |
| N5           | nav_learn, nav_ebar, nav_delta               | aircraft/x33/sensors        |
| U1-U6        | uncertain, M_spread, inc, eps_b, abs_jinv,   | aircraft/x33/dispersions    |
|              | jdj, cg_on, cg_e, force_e                    |                             |
| L1-L5        | learn, learn_a, learn_white                  | [fdo] learn_s, the profile  |
| isolation    | fdi, fdi_idle, lp_s, isolate                 | [fdi]                       |
| allocation   | realloc, wls, reconfigure                    | [controller], [fdi]         |
| shaping      | shaped, shaping                              | [controller]                |
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, NamedTuple, final

from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.actuator import ActuatorParams, actuator_params
from x33ftc_ctrl.law.command import ProfileParams
from x33ftc_ctrl.law.dsc import DscParams
from x33ftc_ctrl.law.fdi import FdiParams, FdiTerms, fdi_idle
from x33ftc_ctrl.law.fdo import lag_times, noise_term, threshold_bound
from x33ftc_ctrl.law.forces import ForceModel
from x33ftc_ctrl.law.kinematics import Kinematics
from x33ftc_ctrl.law.learning import white_share
from x33ftc_ctrl.law.moments import BasicMomentModel, EffectivenessLookup
from x33ftc_ctrl.law.navlearn import Row7, frame_change
from x33ftc_ctrl.law.path import PathParams, path_params
from x33ftc_ctrl.law.reallocation import ReallocParams
from x33ftc_ctrl.law.shaping import ShapingParams, shaping_params
from x33ftc_ctrl.law.vec import Mat3, Vec3, as_mat3, inv3
from x33ftc_ctrl.law.vehicle import Vehicle

_LB_TO_KG: Final = 0.45359237
_ZERO: Final[Vec3] = (0.0, 0.0, 0.0)


@final
@dataclass(frozen=True)
class ControllerParams:
    """What the configuration and the vehicle fix for a run (:func:`controller_params`)."""

    period: float
    J: Mat3
    Jinv: Mat3
    B: EffectivenessLookup
    M_aero: BasicMomentModel
    F_aero: ForceModel
    pp: PathParams
    prof: ProfileParams
    gamma_d: Vec3
    """The reference attitude (``[reference]``); ground-station targets replace it."""
    nominal_aero: bool
    r2: bool
    path: bool
    dsc: DscParams
    lam: Vec3
    bound: Vec3
    """|J^-1| eta_bar (Eq. 7), the threshold filter's input."""
    noise: Vec3
    """The sensor noise's share of the threshold (N1); zero on ``ideal``."""
    tau: Vec3
    """The gyros' lag times (N2); ``lagged`` when one is not zero."""
    lagged: bool
    arm_s: float
    monitor: bool
    pos_tol: float
    act: ActuatorParams
    model_actuators: bool
    isolate: bool
    fdi: FdiParams
    fdi_idle: FdiTerms
    lp_s: float
    lp_on: bool
    ftc_on: bool
    lambda_ftc: float
    sigma_bar: float
    rho2: float
    wls: bool
    reconfigure: bool
    realloc: ReallocParams
    follow_applied: bool
    """R1: the observer's model follows the command the plant reports it applied."""
    uncertain: bool
    """U1-U5: the threshold also bounds the documented model uncertainty."""
    M_spread: BasicMomentModel
    """U1: the basic moment's terms weighted by their relative spreads."""
    inc: Vec3
    """U3: S l_i dC_i per axis [ft^3], to multiply by q-bar."""
    eps_b: tuple[float, ...]
    """U2: each surface's relative spread."""
    abs_jinv: Mat3
    """|J^-1| (U5, N3, L2)."""
    jdj: Mat3
    """U4: |J^-1| dJ (the principal inertias' spreads and Ixz's)."""
    cg_on: bool
    """U6: the documented set has a CG offset to bound."""
    cg_e: Vec3
    """U6: e_r, the CG offset's bound per body axis [ft]."""
    force_e: Vec3
    """U6: e_F, the aerodynamic force's relative spreads (drag, side force, lift)."""
    shaped: bool
    """S1: the demanded torque is shaped (a noisy profile, a corner set)."""
    shaping: ShapingParams
    nav: bool
    """N3: the threshold also bounds the navigation and air-data errors (a profile with a
    navigation solution, ``fdo.noise = "bound"``)."""
    nav_a: float
    """N3: e_phi^2 + e_theta^2 + e_psi^2 (e = k sigma_att + |b| per Euler angle) [rad^2]."""
    nav_b: float
    """N3: 2 e_phi e_psi [rad^2], times |sin theta| in the attitude's share of d_ang."""
    nav_vel: float
    """N3: sqrt(3) k sigma_v [m/s], divided by the speed for its share of d_ang."""
    nav_q: float
    """N3: e_q = k sigma_q."""
    nav_wind: float
    """N4: W, the documented wind's largest speed at the bound's scale [m/s] (0: off)."""
    nav_learn: bool
    """N5: the observer learns N3's errors with the model's (``fdo.learn_navigation``)."""
    nav_ebar: Row7
    """N5: e_bar, the seven errors' bounds (attitude [rad], velocity [m/s], q-bar)."""
    nav_delta: Row7
    """N5: delta, how far each moves over a frame."""
    learn: bool
    """L1-L5: the observer learns the model error, and a second test takes the rest."""
    learn_a: float
    """L1: a = dt / T_L."""
    learn_white: Vec3
    """L4: w, the gyros' white noise's share of Z that lz leaves out (zero on ideal)."""


class ControllerModels(NamedTuple):
    """The vehicle's per-frame tables, built once per vehicle (immutable)."""

    B: EffectivenessLookup
    M_aero: BasicMomentModel
    F_aero: ForceModel


def controller_models(vehicle: Vehicle) -> ControllerModels:
    return ControllerModels(EffectivenessLookup(vehicle), BasicMomentModel(vehicle),
                            ForceModel(vehicle))


def controller_params(config: Config, vehicle: Vehicle, models: ControllerModels
                      ) -> ControllerParams:
    """The constants the step uses, from the configuration and the vehicle."""
    c, f, fi, ft = config.controller, config.fdo, config.fdi, config.ftc
    m = len(vehicle.surfaces)
    J = as_mat3(vehicle.inertia_slugft2.tolist())
    Jinv = inv3(J)
    if c.limit_deflections:
        lo = tuple(float(x) for x in vehicle.min_deg)
        hi = tuple(float(x) for x in vehicle.max_deg)
        wls_lo, wls_hi = lo, hi
    else:  # the paper's unlimited model: bounds no allocation reaches
        lo, hi = (-math.inf,) * m, (math.inf,) * m
        wls_lo, wls_hi = (-1.0e9,) * m, (1.0e9,) * m
    wu = (1.0 / J[0][0], 1.0 / J[1][1], 1.0 / J[2][2])
    max_step = tuple(s.rate_limit_deg_s / c.rate_hz for s in vehicle.surfaces)
    eb = c.eta_bar
    floor = fi.floor * ((wu[0] * eb[0]) ** 2 + (wu[1] * eb[1]) ** 2 + (wu[2] * eb[2]) ** 2)
    noise, tau, sigma = _ZERO, _ZERO, _ZERO
    nav_a = nav_b = nav_vel = nav_q = nav_wind = 0.0
    nav_ebar: Row7 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    nav_delta: Row7 = nav_ebar
    if f.noise != "paper" and f.sensors != "ideal":
        from x33ftc_ctrl.data.sensorspec import load_navigation, load_profile

        if f.noise == "bound":
            ns = load_navigation(f.sensors, vehicle.root)
            k = f.noise_sigmas
            e = [k * ns.attitude_sigma_rad + abs(b) for b in ns.attitude_bias_rad]
            nav_a, nav_b = e[0] ** 2 + e[1] ** 2 + e[2] ** 2, 2.0 * e[0] * e[2]
            nav_vel, nav_q = math.sqrt(3.0) * k * ns.velocity_sigma_m_s, k * ns.qbar_sigma
            if f.uncertainty == "documented" and f.wind == "documented":
                nav_wind = _wind_bound(vehicle, f.uncertainty_scale)
            dt = 1.0 / c.rate_hz
            sv, sq = k * ns.velocity_sigma_m_s, k * ns.qbar_sigma
            nav_ebar = (e[0], e[1], e[2], sv, sv, sv, sq)
            da = frame_change(ns.attitude_sigma_rad, ns.attitude_tau_s, k, dt)
            dv = frame_change(ns.velocity_sigma_m_s, ns.velocity_tau_s, k, dt)
            nav_delta = (da, da, da, dv, dv, dv, frame_change(ns.qbar_sigma, ns.qbar_tau_s, k, dt))
        g = load_profile(f.sensors, vehicle.root).gyros
        noise = noise_term([x.sigma for x in g], [x.step for x in g],
                           [x.drift_rate for x in g], f.lambda_obs, f.noise_sigmas)
        tau = lag_times([x.lag_rad_s for x in g])
        sigma = (g[0].sigma, g[1].sigma, g[2].sigma)
    period = 1.0 / c.rate_hz
    lp_s = fi.noise_filter_s if f.sensors != "ideal" else 0.0
    un = _uncertainty(vehicle, models.M_aero, Jinv,
                      f.uncertainty_scale if f.uncertainty == "documented" else 0.0)
    return ControllerParams(
        period=period, J=J, Jinv=Jinv, B=models.B, M_aero=models.M_aero,
        F_aero=models.F_aero, pp=path_params(vehicle.mass_lb * _LB_TO_KG),
        prof=config.command.params(), gamma_d=config.reference.gamma_d_rad(),
        nominal_aero=c.nominal_aero,
        r2=c.kinematics is Kinematics.R2 or c.kinematics is Kinematics.R2_PATH,
        path=c.kinematics is Kinematics.R2_PATH,
        dsc=DscParams(c.kinematics, c.virtual_control == "literal", c.switching == "sign",
                      c.k1, c.k2, c.eps2, c.c1, c.rho1,
                      integral=c.integral_ki > 0.0 and c.k1 > 0.0 and f.sensors != "ideal",
                      ki_k1=c.integral_ki / c.k1 if c.k1 > 0.0 else 0.0,
                      lp=1.0 - math.exp(-period / c.integral_settle_s),
                      band=math.radians(c.integral_band_deg),
                      span=math.radians(c.integral_span_deg), settle=c.integral_settle_s,
                      cap=(math.radians(c.integral_limit_deg_s) / c.integral_ki
                           if c.integral_ki > 0.0 else 0.0)),
        lam=f.lambda_obs, bound=threshold_bound(Jinv, eb, f.threshold == "abs_bound"),
        noise=noise, tau=tau, lagged=tau != _ZERO, arm_s=f.arm_time_s,
        monitor=f.position_monitor, pos_tol=f.position_tolerance_deg,
        act=actuator_params(vehicle.surfaces, period, f.actuator_substeps),
        model_actuators=f.actuators == "model", isolate=fi.enabled or c.reconfigure,
        fdi=FdiParams(fi.baseline_s, fi.memory_s, fi.min_time_s, fi.fit_min, fi.ambiguity,
                      fi.c_min_deg, fi.ridge, fi.collinear, fi.tie, fi.apart, fi.theta_min,
                      floor, fi.near),
        fdi_idle=fdi_idle(m), lp_s=lp_s, lp_on=lp_s > 0.0,
        ftc_on=ft.enabled, lambda_ftc=ft.lambda_ftc, sigma_bar=ft.sigma_bar, rho2=c.rho2,
        wls=c.allocation == "wls", reconfigure=c.reconfigure,
        realloc=ReallocParams(lo, hi, c.limit_deflections, max_step, wls_lo, wls_hi,
                              c.wls_gamma, wu, fi.probe_deg, fi.probe_s, fi.probe_hz),
        follow_applied=f.applied == "reported",
        uncertain=f.uncertainty == "documented", M_spread=un[0], inc=un[1], eps_b=un[2],
        abs_jinv=un[3], jdj=un[4], cg_on=un[5] != _ZERO, cg_e=un[5], force_e=un[6],
        shaped=max(c.shaping_rad_s) > 0.0 and f.sensors != "ideal",
        shaping=shaping_params(c.shaping_rad_s, c.shaping_zeta, period),
        nav=nav_a > 0.0 or nav_vel > 0.0 or nav_q > 0.0 or nav_wind > 0.0, nav_a=nav_a,
        nav_b=nav_b, nav_vel=nav_vel, nav_q=nav_q, nav_wind=nav_wind,
        nav_learn=(f.uncertainty == "documented" and f.learn_s > 0.0 and f.learn_navigation
                   and nav_a + nav_vel + nav_q > 0.0),
        nav_ebar=nav_ebar, nav_delta=nav_delta,
        learn=f.uncertainty == "documented" and f.learn_s > 0.0,
        learn_a=period / f.learn_s if f.learn_s > 0.0 else 0.0,
        learn_white=(white_share(sigma, f.noise_sigmas, f.lambda_obs, period,
                                 period / f.learn_s) if f.learn_s > 0.0 else _ZERO),
    )


def _wind_bound(vehicle: Vehicle, scale: float) -> float:
    """N4's W: the largest horizontal wind the documented set holds at ``scale`` [m/s], the
    length of its components' bounds (north and east, each its 3-sigma or half-width)."""
    from x33ftc_ctrl.data.uncertainty import documented_set

    w = [e.three_sigma for e in documented_set(vehicle.root) if e.kind == "wind"]
    return scale * math.sqrt(sum(x * x for x in w))


def _uncertainty(vehicle: Vehicle, M_aero: BasicMomentModel, Jinv: Mat3, scale: float
                 ) -> tuple[BasicMomentModel, Vec3, tuple[float, ...], Mat3, Mat3, Vec3, Vec3]:
    """U1-U4's and U6's constants at ``scale`` times aircraft/x33's documented spreads, and
    |J^-1| (N3 takes it too); at scale 0 (the bound off) zeros, and the vehicle's own moment
    model in U1's place, unused."""
    from x33ftc_ctrl.data.uncertainty import named_spreads, spreads

    a = [[abs(x) for x in row] for row in Jinv]
    if scale == 0.0:
        zero = as_mat3([[0.0] * 3] * 3)
        return (M_aero, _ZERO, (0.0,) * len(vehicle.surfaces), as_mat3(a), zero, _ZERO, _ZERO)

    e = {k: scale * v for k, v in spreads(vehicle.root).items()}
    n = {k: scale * v for k, v in named_spreads(vehicle.root).items()}
    S, b, c = vehicle.wing_area_ft2, vehicle.span_ft, vehicle.chord_ft
    inc = (S * b * e.get("dispersion/cl-increment", 0.0),
           S * c * e.get("dispersion/cm-increment", 0.0),
           S * b * e.get("dispersion/cn-increment", 0.0))
    eps_b = tuple(e.get(f"dispersion/{s.name}-factor", 0.0) for s in vehicle.surfaces)
    J = vehicle.inertia_slugft2
    dJ = [[0.0] * 3 for _ in range(3)]
    for i, ax in enumerate("xyz"):
        dJ[i][i] = e.get(f"dispersion/i{ax}{ax}-delta-slugft2", 0.0) * float(J[i][i])
    dJ[0][2] = dJ[2][0] = n.get("ixz", 0.0)  # an increment [slug*ft^2], not a factor
    jdj = as_mat3([[sum(a[i][m] * dJ[m][k] for m in range(3)) for k in range(3)]
                   for i in range(3)])
    cg_e = (n.get("cg_x_ft", 0.0), n.get("cg_y_ft", 0.0), n.get("cg_z_ft", 0.0))
    lift = max([n.get("lift", 0.0)] + [n.get(s.name, 0.0) for s in vehicle.surfaces])
    force_e = (n.get("drag", 0.0), n.get("cy_beta", 0.0), lift)
    return (BasicMomentModel(vehicle, weights=e), inc, eps_b, as_mat3(a), jdj, cg_e, force_e)
