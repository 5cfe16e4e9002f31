"""The controller shell: holds the state of FDO, DSC and FTC between steps.

``Controller.step(measurement, t_s)`` runs one control frame: it advances the filter,
adaptation and observer over the time since the previous frame (with the inputs of that
frame), then computes the attitude, the residual check (Eq. 7-8), the normal torque
(Eq. 12-21/33), the compensation (Eq. 31/34) once engaged at Td (Eq. 29), the fault
isolation and estimation from Td on (x33ftc_ctrl.law.fdi, beyond the paper), the allocation
with limits (with ``controller.reconfigure``, once a surface is isolated: that surface held
and its estimated fault torque known, the others by WLS; while isolation names an
ambiguous set of up to three like columns, those probed independently so that the fit
can tell them apart), and returns the limited deflections with every term worth logging.

Time is passed in, never read; the same inputs give the same outputs.
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple

from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.data.profile import ProfileError, check_tables
from x33ftc_ctrl.law.actuator import (
    actuator_init,
    actuator_params,
    actuator_step,
    position_error,
)
from x33ftc_ctrl.law.allocation import (
    Allocation,
    BMatrix,
    allocate,
    torque,
)
from x33ftc_ctrl.law.command import (
    CommandState,
    ProfileParams,
    command_init,
    command_override,
    command_step,
)
from x33ftc_ctrl.law.dsc import DscParams, DscState, dsc_init, dsc_step
from x33ftc_ctrl.law.fdi import (
    ISOLATED_AMBIGUOUS,
    FdiParams,
    FdiState,
    fdi_baseline,
    fdi_idle,
    fdi_init,
    fdi_step,
    torque_residual,
)
from x33ftc_ctrl.law.fdo import (
    FdoState,
    fdo_check,
    fdo_init,
    fdo_propagate,
    lag_times,
    noise_term,
    threshold_bound,
)
from x33ftc_ctrl.law.forces import ForceModel
from x33ftc_ctrl.law.ftc import compensation_torque
from x33ftc_ctrl.law.kinematics import Kinematics, Quat, quat_to_euler, reentry_attitude
from x33ftc_ctrl.law.path import PathParams, path_params, path_rates
from x33ftc_ctrl.law.reallocation import Reallocation
from x33ftc_ctrl.law.steplog import StepLog, surface_bits
from x33ftc_ctrl.law.vec import Vec3, add, as_mat3, cross, finite, inv3, matvec, sub
from x33ftc_ctrl.law.vehicle import BasicMomentModel, EffectivenessLookup, Vehicle

_PA_TO_PSF: Final = 0.3048**2 / 4.4482216152605
_M_TO_FT: Final = 1.0 / 0.3048
_LBF_TO_N: Final = 4.4482216152605
_LB_TO_KG: Final = 0.45359237
_DEG: Final = 180.0 / math.pi



class Measurement(NamedTuple):
    """What the controller receives each frame (SI units)."""

    q_nb: Quat
    """Attitude quaternion [w, x, y, z], body w.r.t. local NED."""
    v_body_m_s: Vec3
    """Air-relative velocity in body axes."""
    omega_rad_s: Vec3
    qbar_pa: float
    mach: float
    alt_m: float
    """Altitude above sea level (the flight-path terms' gravity and Earth radius)."""
    surface_pos_deg: tuple[float, ...] = ()
    """The measured surface positions, where the vehicle has position sensors (the bridge's
    ``--surface-positions``); ``fdo.position_monitor`` needs them."""


class ControllerError(ValueError):
    """Bad input to the controller (time not increasing, non-finite measurement)."""


class NonFiniteMeasurementError(ControllerError):
    """A measurement with a NaN or infinite value (a diverged or broken plant)."""


def check_profile(config: Config, vehicle: Vehicle) -> None:
    """The command profile against the vehicle's aerodynamic tables (x33ftc_ctrl.data.profile);
    a ConfigError naming the key, the value and the range."""
    tab = vehicle.derivative_tables[0][0]
    try:
        check_tables(config.command, (tab.rows[0], tab.rows[-1]), (tab.cols[0], tab.cols[-1]),
                     config.reference.aoa_deg)
    except ProfileError as exc:
        raise ConfigError(str(exc)) from None


class Controller(Reallocation):
    _period: float
    _nominal_aero: bool
    _r2: bool
    _path: bool
    _pp: PathParams
    _prof: ProfileParams
    _cmd_state: CommandState | None
    _arm_s: float
    _ftc_on: bool
    _lambda_ftc: float
    _sigma_bar: float
    _rho2: float
    _isolate: bool
    _monitor: bool
    _pos_tol: float

    def __init__(self, config: Config | None = None, vehicle: Vehicle | None = None) -> None:
        self.config = config or Config()
        self.vehicle = vehicle or load_vehicle()
        self._J = as_mat3(self.vehicle.inertia_slugft2.tolist())
        self._Jinv = inv3(self._J)
        self._B = EffectivenessLookup(self.vehicle)
        self._M_aero = BasicMomentModel(self.vehicle)
        self._F_aero = ForceModel(self.vehicle)
        self._pp = path_params(self.vehicle.mass_lb * _LB_TO_KG)
        check_profile(self.config, self.vehicle)
        self._derive()
        self.reset()

    def _derive(self) -> None:
        """The constants the step uses, from the configuration."""
        c, f = self.config.controller, self.config.fdo
        m = len(self.vehicle.surfaces)
        if c.limit_deflections:
            self._lo = tuple(float(x) for x in self.vehicle.min_deg)
            self._hi = tuple(float(x) for x in self.vehicle.max_deg)
        else:
            self._lo, self._hi = (-math.inf,) * m, (math.inf,) * m
        self._limit_rates = c.limit_deflections
        self._wls = c.allocation == "wls"
        self._reconfigure = c.reconfigure
        self._wls_active = (0,) * m
        self._wls_gamma = c.wls_gamma
        J = self._J
        self._wls_wu = (1.0 / J[0][0], 1.0 / J[1][1], 1.0 / J[2][2])
        """Torque weights 1 / J_ii: the allocation error is weighed as angular acceleration."""
        if c.limit_deflections:
            self._wls_lo, self._wls_hi = self._lo, self._hi
        else:  # the paper's unlimited model: bounds no allocation reaches
            self._wls_lo, self._wls_hi = (-1.0e9,) * m, (1.0e9,) * m
        self._max_step = tuple(s.rate_limit_deg_s / c.rate_hz for s in self.vehicle.surfaces)
        self._dsc = DscParams(
            c.kinematics, c.virtual_control == "literal", c.switching == "sign",
            c.k1, c.k2, c.eps2, c.c1, c.rho1,
        )
        self._lam = f.lambda_obs
        fi = self.config.fdi
        wu, eb = self._wls_wu, c.eta_bar
        floor = fi.floor * ((wu[0] * eb[0]) ** 2 + (wu[1] * eb[1]) ** 2 + (wu[2] * eb[2]) ** 2)
        self._fdi = FdiParams(fi.baseline_s, fi.memory_s, fi.min_time_s, fi.fit_min,
                              fi.ambiguity, fi.c_min_deg, fi.ridge, fi.collinear,
                              fi.tie, fi.apart, fi.theta_min, floor, fi.near)
        self._fdi_idle = fdi_idle(m)
        self._probe_deg, self._probe_s, self._probe_hz = fi.probe_deg, fi.probe_s, fi.probe_hz
        self._isolate = fi.enabled or c.reconfigure
        self._lp_s = fi.noise_filter_s if f.sensors != "ideal" else 0.0
        self._lp_on = self._lp_s > 0.0
        self._bound = threshold_bound(self._Jinv, c.eta_bar, f.threshold == "abs_bound")
        self._noise: Vec3 = (0.0, 0.0, 0.0)
        self._tau: Vec3 = (0.0, 0.0, 0.0)
        self._lagged = False
        if f.noise == "bound" and f.sensors != "ideal":
            from x33ftc_ctrl.data.sensorspec import load_profile

            g = load_profile(f.sensors, self.vehicle.root).gyros
            self._noise = noise_term([x.sigma for x in g], [x.step for x in g],
                                     [x.drift_rate for x in g], f.lambda_obs, f.noise_sigmas)
            self._tau = lag_times([x.lag_rad_s for x in g])
            self._lagged = self._tau != (0.0, 0.0, 0.0)
        self._gamma_d = self.config.reference.gamma_d_rad()
        self._prof = self.config.command.params()
        # read once here: the configuration's attributes are interpreter lookups compiled
        ft = self.config.ftc
        self._period = 1.0 / c.rate_hz
        self._nominal_aero = c.nominal_aero
        self._r2 = c.kinematics is Kinematics.R2 or c.kinematics is Kinematics.R2_PATH
        self._path = c.kinematics is Kinematics.R2_PATH
        self._arm_s = f.arm_time_s
        self._ftc_on, self._lambda_ftc, self._sigma_bar = ft.enabled, ft.lambda_ftc, ft.sigma_bar
        self._rho2 = c.rho2
        self._model_actuators = f.actuators == "model"
        self._monitor, self._pos_tol = f.position_monitor, f.position_tolerance_deg
        self._act = actuator_params(self.vehicle.surfaces, self._period, f.actuator_substeps)

    def reconfigure(self, config: Config) -> None:
        """New gains or settings from the next step on, keeping the state (filter, adaptation,
        observer, detection). The frame rate, the kinematics and the observer's actuator
        model are fixed for a run (the model's state starts with it). Isolation switched on
        (``fdi.enabled``, ``controller.reconfigure``) starts its fits then: the healthy
        residual's baseline (I2) is kept before Td whatever the setting."""
        old, new = self.config.controller, config.controller
        if new.rate_hz != old.rate_hz or new.kinematics is not old.kinematics:
            raise ConfigError("the control rate and the kinematics cannot change during a run")
        if config.command != self.config.command:
            raise ConfigError("the command profile ([command]) cannot change during a run;"
                              " a ground station sets the targets (REF_*)")
        of, nf = self.config.fdo, config.fdo
        if nf.actuators != of.actuators or nf.actuator_substeps != of.actuator_substeps:
            raise ConfigError("`fdo.actuators` and `fdo.actuator_substeps` cannot change"
                              " during a run")
        ro, rn = self.config.reference.gamma_d_rad(), config.reference.gamma_d_rad()
        self.config = config
        self._derive()
        if self._cmd_state is not None:  # a changed target is a step through the filter
            for a in range(3):
                if rn[a] != ro[a]:
                    self._cmd_state = command_override(self._cmd_state, a, rn[a])

    @property
    def period_s(self) -> float:
        return self._period

    def reset(self) -> None:
        self._t_prev: float | None = None
        self._cmd_state = None
        self._dsc_state: DscState | None = None
        self._fdo_state: FdoState | None = None
        self._omega_prev: Vec3 = (0.0, 0.0, 0.0)
        self._f_prev: Vec3 = (0.0, 0.0, 0.0)
        self._lag_in: Vec3 = (0.0, 0.0, 0.0)
        self._tau_f: Vec3 = (0.0, 0.0, 0.0)
        self._delta_f: tuple[float, ...] = ()
        self._lp_started = False
        self._delta_prev = (0.0,) * len(self.vehicle.surfaces)
        self._act_state = actuator_init(len(self.vehicle.surfaces))
        self._reached_prev: tuple[float, ...] = self._delta_prev
        """The deflection the model of the observer and the fits had in the previous frame:
        the actuator model's (fdo.actuators = 'model') or the command."""
        self._wls_active = (0,) * len(self.vehicle.surfaces)
        self._fdi_state: FdiState = fdi_init(len(self.vehicle.surfaces))
        self._tau0: Vec3 = (0.0, 0.0, 0.0)
        self._B_prev: BMatrix | None = None
        self._tau_prev: Vec3 = (0.0, 0.0, 0.0)
        self._M_prev: Vec3 = (0.0, 0.0, 0.0)
        self._held = -1
        """Reconfiguration: the surface held since its isolation (-1: none)."""
        self._held_deg = 0.0
        self._held_t = 0.0
        self._held_shift = 0.0
        self.estimates_refused = 0
        """Isolation estimates that were not finite or not within the surface's travel and
        so never reached the allocation (which kept the last accepted one)."""
        self._amb = ()
        """Reconfiguration: the ambiguous set being probed (empty: none)."""
        self._amb_deg = ()
        self._amb_t = 0.0
        self._amb_done = False
        self._pos_iso = -1
        """The surface the position monitor found off its model (-1: none), and when."""
        self._pos_t = 0.0
        self._pos_prev = ()
        self._pos_model_prev = math.nan
        self._pos_cls = -1

    @property
    def detection_time_s(self) -> float | None:
        return None if self._fdo_state is None else self._fdo_state.td_s

    def attitude(self, m: Measurement) -> Vec3:
        """x1 = gamma in the configured kinematics' convention."""
        if self._r2:
            return reentry_attitude(m.q_nb, m.v_body_m_s)
        return quat_to_euler(m.q_nb)

    def step(self, m: Measurement, t_s: float) -> StepLog:
        q, v, w = m.q_nb, m.v_body_m_s, m.omega_rad_s
        if not (finite(q[0]) and finite(q[1]) and finite(q[2]) and finite(q[3])
                and finite(v[0]) and finite(v[1]) and finite(v[2]) and finite(w[0])
                and finite(w[1]) and finite(w[2]) and finite(m.qbar_pa) and finite(m.mach)
                and finite(t_s)):
            raise NonFiniteMeasurementError(f"non-finite measurement at t = {t_s!r}: {m!r}")
        omega = m.omega_rad_s
        if self._t_prev is None or self._dsc_state is None or self._fdo_state is None:
            dsc_state = dsc_init(omega)
            fdo_state = fdo_init(omega, t_s)
        else:
            dt = t_s - self._t_prev
            if not dt > 0.0:
                raise ControllerError(
                    f"time must increase between steps: t = {t_s!r} after {self._t_prev!r}"
                )
            dsc_state = self._dsc_state
            bound = self._bound
            if self._lagged:  # N2: the lag's error also drives the threshold's filter
                lg, lam = self._lag_in, self._lam
                bound = (bound[0] + lam[0] * lg[0], bound[1] + lam[1] * lg[1],
                         bound[2] + lam[2] * lg[2])
            fdo_state = fdo_propagate(
                self._fdo_state, self._omega_prev, self._f_prev, self._lam, bound, dt
            )
        x1 = self.attitude(m)
        u_, v_, w_ = m.v_body_m_s
        aoa = math.atan2(w_, u_)
        qbar_psf = m.qbar_pa * _PA_TO_PSF
        B = self._B.at(qbar_psf, m.mach, aoa * _DEG)
        vt = math.sqrt(u_ * u_ + v_ * v_ + w_ * w_)
        vt_fps = vt * _M_TO_FT
        beta = math.atan2(v_, math.sqrt(u_ * u_ + w_ * w_))
        if self._nominal_aero:
            M_aero = self._M_aero.at(qbar_psf, m.mach, aoa, beta, omega, vt_fps)
        else:
            M_aero = (0.0, 0.0, 0.0)
        cs = self._cmd_state if self._cmd_state is not None else command_init(x1)
        self._cmd_state, cmd = command_step(cs, t_s, self._gamma_d, m.mach, vt, self._prof,
                                            self._period)
        gamma_d, gd_dot = cmd.gamma_d, cmd.gamma_d_dot
        if self._path:  # the flight-path terms as known feed-forward: x2d uses gd_dot - f
            F = self._F_aero.at(qbar_psf, m.mach, aoa, beta, vt_fps, self._reached_prev, False)
            f = path_rates(x1, q, v, omega, m.alt_m,
                           (F[0] * _LBF_TO_N, F[1] * _LBF_TO_N, F[2] * _LBF_TO_N), self._pp)
            gd_dot = (gd_dot[0] - f[0], gd_dot[1] - f[1], gd_dot[2] - f[2])

        noise = self._noise
        if self._lagged:  # N2: a gyro lag tau reads omega - tau omega_dot
            fp, bd, ta = self._f_prev, self._bound, self._tau
            lg = (ta[0] * (abs(fp[0]) + bd[0]), ta[1] * (abs(fp[1]) + bd[1]),
                  ta[2] * (abs(fp[2]) + bd[2]))
            self._lag_in = lg
            noise = (noise[0] + lg[0], noise[1] + lg[1], noise[2] + lg[2])
        fdo_state, fdo_terms = fdo_check(fdo_state, omega, t_s, self._lam, self._arm_s, noise)
        if self._monitor:  # A5: the measured positions against the actuator model's
            pos = m.surface_pos_deg
            if len(pos) != len(self._delta_prev):
                raise ControllerError(
                    f"`fdo.position_monitor` needs the {len(self._delta_prev)} surface"
                    f" positions in every measurement, got {len(pos)} at t = {t_s!r} (the"
                    " bridge sends them with --surface-positions)")
            e_pos, j_pos = position_error(self._act_state, pos, self._act)
            if t_s > self._arm_s and e_pos > self._pos_tol:
                if fdo_state.td_s is None:
                    fdo_state = fdo_state._replace(td_s=t_s)
                fdo_terms = fdo_terms._replace(exceeded=True, alarm=True)
                if self._pos_iso < 0:
                    self._pos_iso, self._pos_t = j_pos, t_s
        B_prev = self._B_prev
        fdi = self._fdi_idle
        td = fdo_state.td_s
        if (B_prev is not None and self._t_prev is not None
                and (td is None or self._isolate)):
            dt_prev = t_s - self._t_prev
            tau = torque_residual(self._J, omega, self._omega_prev, dt_prev, self._M_prev,
                                  self._tau_prev)
            dfit = self._reached_prev
            if self._lp_on:  # measured rates: the fits take low-passed signals (I1, I5)
                a = dt_prev / (self._lp_s + dt_prev)
                tf = self._tau_f if self._lp_started else tau
                tau = (tf[0] + a * (tau[0] - tf[0]), tf[1] + a * (tau[1] - tf[1]),
                       tf[2] + a * (tau[2] - tf[2]))
                df = self._delta_f if self._lp_started else dfit
                dfit = tuple([df[i] + a * (dfit[i] - df[i]) for i in range(len(df))])
                self._tau_f, self._delta_f, self._lp_started = tau, dfit, True
            if td is None:  # before Td, isolation keeps only the healthy residual (I2)
                self._tau0 = fdi_baseline(self._tau0, tau, dt_prev, self._fdi)
            else:  # from Td, only where it runs
                self._fdi_state, fdi = fdi_step(
                    self._fdi_state, self._tau0, tau, self._wls_wu, B_prev, dfit,
                    t_s, td, dt_prev, self._lo, self._hi, self._fdi)
        if self._pos_iso >= 0 and self._isolate:  # a measured position names the surface
            fdi = self._position_isolation(m.surface_pos_deg)
        if self._monitor:
            self._pos_prev = m.surface_pos_deg
        dsc_next, d = dsc_step(
            dsc_state, x1, omega, gamma_d, gd_dot, self._J, M_aero, self._dsc,
            self._period,
        )
        engaged = self._ftc_on and fdo_terms.alarm
        if engaged:
            u_C = compensation_torque(
                d.z2, d.u_N, self._lambda_ftc, self._sigma_bar, self._rho2,
                self._dsc.sign_switching,
            )
        else:
            u_C = (0.0, 0.0, 0.0)
        u = add(d.u_N, u_C)
        reconf = False
        probed: Allocation | None = None
        if self._reconfigure and self._held < 0 and fdi.isolated < 0 and (
                self._amb or fdi.isolated == ISOLATED_AMBIGUOUS):
            probed = self._allocate_probing(B, u, fdi.candidates if fdi.alike else (), t_s)
        if self._reconfigure and (self._held >= 0 or fdi.isolated >= 0):
            alloc = self._allocate_reconfigured(B, u, fdi.isolated, fdi.shift_deg, t_s)
            reconf = True
        elif probed is not None:
            alloc = probed
            reconf = True
        elif self._wls:
            alloc = self._allocate_wls(B, u)
        elif self._limit_rates:
            alloc = allocate(B, u, self._lo, self._hi, self._delta_prev, self._max_step)
        else:
            alloc = allocate(B, u, self._lo, self._hi)
        # the observer's model with the deflection the surfaces reach over the next frame
        # (the actuator model), or with the command as the paper has it
        if self._model_actuators:
            self._act_state, reached = actuator_step(self._act_state, self._delta_prev,
                                                     alloc.delta_deg, self._act)
            tau_model = torque(B, reached)
        else:
            reached, tau_model = alloc.delta_deg, alloc.torque
        self._reached_prev = reached
        self._delta_prev = alloc.delta_deg
        Jw = matvec(self._J, omega)
        self._f_prev = matvec(self._Jinv, add(sub(tau_model, cross(omega, Jw)), M_aero))
        self._B_prev, self._tau_prev, self._M_prev = B, tau_model, M_aero
        self._omega_prev = omega
        self._t_prev = t_s
        self._dsc_state = dsc_next
        self._fdo_state = fdo_state
        return tuple.__new__(StepLog, (
            t_s, x1, gamma_d, omega, d.x2d, d.alpha2, d.z1, d.z2, d.eta_hat, d.u_N, u_C,
            u, M_aero, alloc.delta_deg, alloc.delta_unlimited_deg, alloc.saturated,
            fdo_terms.residual, fdo_terms.threshold, fdo_terms.exceeded, fdo_terms.alarm,
            engaged, fdi.isolated, surface_bits(fdi.candidates), fdi.fault_class, fdi.k_hat,
            fdi.offset_deg, fdi.shift_deg, fdi.confidence, fdi.fit,
            fdi.t_iso_s if finite(fdi.t_iso_s) else -1.0, reconf,
        ))
