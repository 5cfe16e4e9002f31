"""Controller configuration: one typed, frozen structure, loaded from TOML.

Every default is documented here; paper values are marked (paper), the others are this
project's choices with their reason. Units: torques ft*lbf, rates rad/s, times s.

TOML layout (every key optional; unknown keys are an error)::

    [reference]       bank_deg, aoa_deg, beta_deg
    [controller]      rate_hz, kinematics, virtual_control, switching, k1, k2, eps2, c1,
                      rho1, rho2, eta_bar, limit_deflections, allocation, wls_gamma,
                      reconfigure, nominal_aero, shaping_rad_s, shaping_zeta,
                      integral_ki, integral_band_deg, integral_settle_s, integral_span_deg,
                      integral_limit_deg_s
    [fdo]             lambda_obs, threshold, arm_time_s, actuators, actuator_substeps,
                      position_monitor, position_tolerance_deg, sensors, noise,
                      noise_sigmas, uncertainty, uncertainty_scale, learn_s, wind,
                      learn_navigation, applied
    [fdi]             enabled, baseline_s, memory_s, noise_filter_s, min_time_s, fit_min, ambiguity,
                      c_min_deg, ridge, collinear, tie, apart, theta_min, floor, near,
                      probe_deg, probe_s, probe_hz
    [ftc]             enabled, lambda_ftc, loe_bound
    [command]         filter, omega_rad_s, zeta, rate_deg_s, accel_deg_s2, schedule,
                      schedule_x, schedule_aoa_deg, [[command.segment]] (x33ftc_ctrl.data.profile)
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from x33ftc_ctrl.data.inputs import InputError, check_keys
from x33ftc_ctrl.data.profile import CommandParams, ProfileError, command_from_raw
from x33ftc_ctrl.law.kinematics import Kinematics


class ConfigError(InputError):
    """A configuration value is missing its allowed range or type (an input error)."""


def _vec3(x: Any, name: str) -> tuple[float, float, float]:
    if isinstance(x, int | float) and not isinstance(x, bool):
        x = [x, x, x]
    if not (isinstance(x, list | tuple) and len(x) == 3):
        raise ConfigError(f"`{name}` must be a number or a list of 3 numbers, got {x!r}")
    out = []
    for v in x:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ConfigError(f"`{name}` must hold numbers, got {v!r}")
        out.append(float(v))
    return (out[0], out[1], out[2])


@dataclass(frozen=True)
class Reference:
    """The commanded attitude gamma_d (paper Section 4: bank 2, alpha 4, sideslip 0 deg)."""

    bank_deg: float = 2.0
    aoa_deg: float = 4.0
    beta_deg: float = 0.0

    def gamma_d_rad(self) -> tuple[float, float, float]:
        return (math.radians(self.bank_deg), math.radians(self.aoa_deg),
                math.radians(self.beta_deg))


@dataclass(frozen=True)
class ControllerParams:
    """Dynamic surface control (Eq. 12-21, 33)."""

    rate_hz: float = 250.0
    """Control rate. Not given by the paper; 250 Hz is a common flight-control frame rate and
    leaves > 8 samples per actuator time constant (1/30 s)."""
    kinematics: Kinematics = Kinematics.R2_PATH
    """'R2-path': the reentry kinematics R2 with the flight-path terms (x33ftc_ctrl.law.path: the
    turning of the velocity vector under the aerodynamic force and gravity, and of the local
    vertical over a round Earth) as known feed-forward; without them the healthy vehicle
    holds a steady angle-of-attack error of about 0.18 deg at the paper's condition, the
    path rate over k1. 'R2': the paper's Eq. 3 as printed (the rigid-body plant's exact
    kinematics, which it forces). 'R1': ascent."""
    virtual_control: str = "convergent"
    """'convergent': x2d = R^-1(x1) (-k1 z1 + gamma_d_dot), which converges with R2.
    'literal': the paper's Eq. 16, x2d = -k1 z1 + R^-1(x1) gamma_d_dot, which diverges with
    R2 (det R2 = -1 gives positive feedback in the sideslip channel)."""
    switching: str = "boundary_layer"
    """'boundary_layer': z2 / (||z2|| + rho) (Eq. 33/34, the default); 'sign': sign(z2)
    (Eq. 12/31)."""
    k1: float = 1.0
    """First surface gain [1/s] (not given by the paper). z1 decays as exp(-k1 t). At the
    reentry dynamic pressure the surfaces give only ~0.1 rad/s^2 of pitch acceleration, so
    a faster attitude loop only saturates them longer after the step command."""
    k2: float = 4.0e6
    """Second surface gain [ft*lbf per rad/s] (not given). In Eq. 20 k2 multiplies z2 inside
    the torque bracket, so the rate-loop bandwidth is k2/J_ii: 7.2, 3.5 and 2.9 rad/s in
    roll, pitch and yaw with J0 -- fast against k1, slow against the 30 rad/s actuators."""
    eps2: float = 0.02
    """Filter time constant of Eq. 17 [s] (not given): 5 control frames at 250 Hz, well
    below 1/k1."""
    c1: float = 1.2
    """Adaptation gain of Eq. 13/21 (paper)."""
    rho1: float = 2.5
    """Boundary layer of Eq. 33 [rad/s] (paper)."""
    rho2: float = 2.5
    """Boundary layer of Eq. 34 [rad/s] (paper)."""
    eta_bar: tuple[float, float, float] = (2.0e3, 2.0e3, 2.0e3)
    """Bound on the lumped uncertainty eta per axis [ft*lbf] (paper: 2e3)."""
    limit_deflections: bool = True
    """Clip the allocated deflections to the surfaces' position limits and to what their rate
    limits reach since the previous command (aircraft/x33; one frame, or a gap's frames,
    x33ftc_ctrl.law.step G1); saturation is reported. The surfaces start
    from 0 deg. False reproduces the paper's unlimited model."""
    allocation: str = "pseudo-inverse"
    """'pseudo-inverse': B^T (B B^T)^-1 u, then each deflection clipped to its limits (Eq. 12,
    the paper's). 'wls': weighted least squares within the limits (x33ftc_ctrl.law.wls,
    Härkegård's active set): under saturation the other surfaces take up what a limited one
    cannot give, so the torque keeps its direction where they can."""
    wls_gamma: float = 1.0e-4
    """Weight of the deflection term of the 'wls' allocation, relative to the largest entry
    of B squared (not given). 1e-4 leaves a torque error of ~3e-4 of the command when
    nothing is limited and keeps the problem well conditioned."""
    reconfigure: bool = False
    """The reconfiguring controller (beyond the paper): once fault isolation
    (x33ftc_ctrl.law.fdi) names one surface, its command is held where it was, the fault torque
    the isolation estimates there counts as known, and the WLS allocation spreads the rest
    over the other surfaces. With ``allocation = "wls"`` it allocates by WLS from the first
    frame; with 'pseudo-inverse' it allocates as delta_N does until it holds a surface (or
    probes a set), then by WLS; either holds delta_N's healthy delay margin of 72 ms, and
    keeps it after the paper's fault (``x33-sitl experiment delay-margin``). The paper's
    delta_C can be combined ([ftc] enabled)."""
    nominal_aero: bool = True
    """Include the clean-configuration aerodynamic moment of aircraft/x33 in the model
    (Eq. 2 becomes J w_dot = -w x J w + M_aero(x) + B delta + eta). The paper has no such
    term; on the JSBSim plant the trim moment (~5e4 ft*lbf) is 25 x eta_bar, so without it
    the observer alarms at once. The rigid-body plant has no aerodynamics and runs with it
    off."""
    shaping_rad_s: tuple[float, float, float] = (15.0, 15.0, 10.0)
    """On a sensor profile with noise (``fdo.sensors`` other than ``ideal``): the corner
    [rad/s] per axis (roll, pitch, yaw) of the second-order low-pass on the demanded torque
    before its allocation (x33ftc_ctrl.law.shaping), so that the sensors' noise above the
    rate loop's bandwidth (k2 / J: 7.2, 3.5 and 2.9 rad/s) does not reach the surfaces
    (docs/controller.md, "Command shaping"). 0 on an axis: none there; 0 on all, as on
    ``ideal``, where the paper's law is flown unshaped."""
    shaping_zeta: float = 0.7071067811865476
    """The shaping filter's damping (Butterworth)."""
    integral_ki: float = 0.25
    """On a sensor profile with noise (``fdo.sensors`` other than ``ideal``): the gain
    [1/s^2] of the integral of z1 in the virtual control, x2d = R^-1 (gamma_d_dot - k1 z1 -
    ki zeta) (x33ftc_ctrl.law.dsc, I1, beyond the paper), which takes out the steady error a
    navigation solution's constant attitude bias leaves in the law's tracking (the true
    attitude keeps the bias; docs/controller.md, "Integral action"). k1^2 / 4 at the
    default k1 = 1 (the small-error loop critically damped; not rescaled with k1). 0: none,
    as on ``ideal``, where the paper's law is flown without it."""
    integral_band_deg: float = 0.05
    """The integral runs on an axis only while z1 is steady: z1 within this [deg] of z1
    low-passed over ``integral_settle_s`` (conditional integration), so that the decay
    after a commanded step or the start is integrated only once it is nearly over and does
    not wind the integral up, while a steady error below the span is."""
    integral_settle_s: float = 1.0
    """The time constant [s] of that low-pass (1 / k1 at the default k1), and how long z1
    must have been steady before it is integrated (the hold keeps out the moment a rise and
    its decay cross their low-pass). Chosen on the first five healthy runs per profile of
    `campaign run actuators` (1 and 2 s; docs/controller.md, "Integral action")."""
    integral_span_deg: float = 1.0
    """... and only while |z1| is below this [deg]: an error larger than any navigation
    bias leaves (a saturated loop after a fault) is not integrated."""
    integral_limit_deg_s: float = 0.5
    """The most the integral may add to the virtual control on an axis, |ki zeta| [deg/s]."""


@dataclass(frozen=True)
class FdoParams:
    """Fault detection observer (Eq. 6-8)."""

    lambda_obs: tuple[float, float, float] = (5.0, 5.0, 5.0)
    """Observer poles lambda_i [1/s] (not given). 5/s: residual settles in < 1 s, and the
    threshold's steady value (|J^-1| eta_bar)/lambda stays far above sampling noise."""
    threshold: str = "abs_bound"
    """'abs_bound': Eq. 7 with |J^-1| eta_bar (element-wise absolute value), a true bound on
    the healthy residual. 'paper': Eq. 7 as printed, (J^-1 eta_bar)_i, which the negative
    product of inertia makes smaller than the residual a healthy vehicle can produce."""
    arm_time_s: float = 0.0
    """T0 of Eq. 8 [s] (not given): the observer is armed from its first frame. With the
    actuators modelled (``actuators``) the initial step to the commanded attitude, which
    saturates them, leaves the healthy residual at 0.65 of the threshold at most (61
    healthy JSBSim runs armed at 0 s, no alarm); with the command in the model every one
    of those runs alarmed at 0.004 s, which is why the paper's form needs T0 = 3 s."""
    actuators: str = "model"
    """The deflection in the observer's model f (Eq. 6) and the isolation fits: 'model', the
    deflection the surfaces reach by a model of each actuator (lag, rate limit, position
    limits of aircraft/x33; x33ftc_ctrl.law.actuator); 'command', the paper's "deflection
    commanded after limiting", which puts B (delta_commanded - delta_actual) into the
    residual whenever a command moves faster than the actuator follows."""
    actuator_substeps: int = 4
    """Substeps of the actuator model per control frame: the flight model's physics steps
    per frame (4 at 250 Hz control and 1 kHz physics), so the model repeats its arithmetic."""
    position_monitor: bool = False
    """Beyond the paper and the residual: the vehicle measures its surface positions (the
    bridge sends them, ACTUATOR_OUTPUT_STATUS), and a measured position further than
    ``position_tolerance_deg`` from the actuator model's (x33ftc_ctrl.law.actuator A5) is a
    detection too. Needs ``actuators = "model"``."""
    sensors: str = "ideal"
    """The sensor profile the vehicle flies (aircraft/x33/sensors/<profile>): the observer
    reads its rate gyros' noise, quantisation and drift from the same file as the flight
    model. The rig sets it to the profile it flies; ``ideal`` (the truth) has none."""
    noise: str = "bound"
    """'bound': the threshold (Eq. 7) gains the measurement's terms of x33ftc_ctrl.law.fdo:
    the gyros' noise bound passed through the observer (N1), their lag (N2), and what the
    navigation solution's and the air data's errors move the observer's model by (N3);
    'gyros': N1 and N2 alone (the form before N3); 'paper': Eq. 7 as printed, which assumes
    a perfect measurement."""
    noise_sigmas: float = 3.0
    """k of N1: the noise bound is k sigma per sample (plus the quantisation step). With
    k = 3 the residual's noise alone crosses the threshold with probability 2e-9 per axis
    and frame (its sigma is the gyro's, the bound 2 k sigma): 5e-5 in a 30-s run at 250 Hz."""
    uncertainty: str = "none"
    """'none': the threshold bounds the model error by the paper's constant eta_bar alone
    (Eq. 7), which assumes the model is the plant; 'documented': it also bounds what the
    vehicle's documented uncertainty (aircraft/x33/dispersions.toml, at
    ``uncertainty_scale``) can put into the residual at each frame's state (x33ftc_ctrl.law.fdo
    U1-U5)."""
    uncertainty_scale: float = 1.0
    """The scale of the documented set the threshold bounds ('documented' only): 1 covers
    every plant within the documented 3-sigma spreads."""
    learn_s: float = 0.0
    """T_L [s] of x33ftc_ctrl.law.learning (L1-L5, 'documented' only; 0: off): the observer
    learns the model error it sees as a low-pass of the residual over T_L, and a second
    test, beside Eq. 8's, takes only what the documented set lets the error move since,
    so that a fault need not exceed the whole documented error to be seen. A fault that
    grows over much longer than T_L is learned too, and left to Eq. 8's test."""
    wind: str = "documented"
    """'documented': on a navigation solution (``noise = "bound"``) with the documented
    bound, N3 also bounds how far the documented wind puts the inertial velocity's angles
    off the air-relative ones (x33ftc_ctrl.law.wind, N4; at ``uncertainty_scale``), and with
    ``learn_s`` the observer learns it as it learns the moments' error; 'none': the form
    before, which leaves a wind's sideslip in the residual unbounded."""
    learn_navigation: bool = True
    """With ``learn_s``, on a navigation solution: the observer learns the navigation and
    air-data errors N3 bounds as it learns the model's (x33ftc_ctrl.law.navlearn, N5: each
    a Gauss-Markov process on a constant bias, whose change over a frame the profile's
    figures bound), so the learned test takes only how far they move; false: the learned
    test takes N3 whole (the form before)."""
    applied: str = "reported"
    """'reported': the observer's model and the isolation fits take the command the flight
    model reports it held over the last frame (x33ftc_ctrl.law.step R1), so a command that
    came late, was lost or delayed on the link, or the failsafe's neutral is a command held
    longer, never a residual; 'own': they take the controller's own last command as applied
    on time, which reads a late frame as a fault (the form before)."""
    position_tolerance_deg: float = 0.5
    """A5's tolerance [deg]. In lockstep and in process the model repeats JSBSim's actuators
    (0 difference but float32 rounding); a command applied late is followed (``applied``),
    where it left a surface at its 60 deg/s rate limit 0.24 deg off."""


@dataclass(frozen=True)
class FtcParams:
    """Fault compensation (Eq. 29, 31, 34)."""

    enabled: bool = True
    """Engage delta_F = delta_N + delta_C at the detection time Td (Eq. 29)."""
    lambda_ftc: float = 10.0
    """lambda of Eq. 31/34 (not given). With the paper's rho2 = 2.5 rad/s the compensation
    torque is ||B delta_N|| (1 + lambda/sigma_bar) z2/(||z2|| + rho2); lambda = 10 makes it
    about a tenth of the k2 feedback at trim loads. Smaller values leave it negligible."""
    loe_bound: float = 0.5
    """Design bound on the loss of effectiveness, max f_i; sigma_bar = 1 - loe_bound."""

    @property
    def sigma_bar(self) -> float:
        return 1.0 - self.loe_bound


@dataclass(frozen=True)
class FdiParams:
    """Fault isolation and estimation after detection (x33ftc_ctrl.law.fdi, I1-I10)."""

    enabled: bool = False
    """Run fault isolation from Td on (beyond the paper). The reconfiguring controller
    (``controller.reconfigure``) needs it and always runs it; the paper's controller runs
    without it (it acts on nothing there, and costs about a quarter of its step), so a
    campaign or an experiment that reports what delta_N or delta_F would have isolated
    switches it on."""

    baseline_s: float = 1.0
    """Time constant of the healthy torque residual's average before Td [s]."""
    memory_s: float = 1.0
    """Forgetting of the hypothesis fits [s]: a fault seen for this long dominates."""
    min_time_s: float = 0.2
    """No decision in the first part of a second after Td: the fits need some samples."""
    noise_filter_s: float = 0.04
    """On a sensor profile with noise (``fdo.sensors`` other than ``ideal``): the time
    constant [s] of the first-order low-pass applied alike to the torque residual (I1,
    which differentiates the measured rates) and to the commands the isolation fits take
    (I5), so that their static relation is kept. White gyro noise of sigma per sample puts
    2 sigma^2 / dt^2 of energy into each sample of d; the filter keeps dt / (2 tau) of it
    (5 % at 0.04 s and 250 Hz), and delays the fits by about tau. 0: unfiltered, as on
    ``ideal``, where the fits take the signals as they are."""
    fit_min: float = 0.5
    """The best hypothesis must explain this fraction of the residual's energy."""
    ambiguity: float = 4.0
    """Hypotheses whose fit error is within this factor of the best are candidates too.
    Over every surface and kind on JSBSim (62 detected faults), 2 named 43 right and 3
    wrong (inboard for outboard elevon), 4 names 39 right and 1 wrong, 10 names 30 and 0:
    a wrong surface held is worse than none, so 4."""
    c_min_deg: float = 0.5
    """An offset below this [deg] is no stuck position or bias."""
    ridge: float = 1.0e-3
    """Regularisation of each 2x2 fit, relative to its information."""
    collinear: float = 0.99
    """Columns of W B whose directions have |cos| at least this are not told apart."""
    tie: float = 0.1
    """The loss hypothesis is taken when its fit error is within this fraction of the best
    class's (a command that holds still cannot tell a loss from an offset)."""
    apart: float = 0.5
    """An ambiguous set is told apart once its commands' correlation over the memory,
    |rho|, is below this (I9, I10): one allocation commands like columns in step
    (|rho| = 1), and then no fit can separate them."""
    theta_min: float = 0.2
    """I10: the surface told from an ambiguous set must have its moment off by at least
    this fraction of its own command's (a loss of 20 %)."""
    floor: float = 0.2
    """I7: a hypothesis whose fit error is within floor * n * |W eta_bar|^2 of the best's
    (n the discounted count of samples, eta_bar the controller's uncertainty bound) is a
    candidate too: what the bounded uncertainty alone can put into the residual cannot
    tell two surfaces apart. 0 switches it off."""
    near: float = 0.95
    """I7: the floor applies to the columns with |cos| to the best's at least this (the
    inboard and outboard elevon of one side have 0.989; 0 applies it to all)."""
    probe_deg: float = 1.0
    """Reconfiguration: amplitude of the square wave put on the held surface after its
    isolation [deg] (0: none). While the command holds still a loss, a stuck surface and a
    bias fit alike; the probe makes them differ. On JSBSim at the paper's condition it
    turned the classes of the six flap and elevon faults of ``x33-sitl experiment faults``
    from four right to six under the reconfiguring controller, tracking unchanged (RMS within 0.0011
    deg)."""
    probe_s: float = 2.0
    """How long the probe lasts after the isolation [s]."""
    probe_hz: float = 2.0
    """The probe's frequency [Hz]."""


@dataclass(frozen=True)
class Config:
    reference: Reference = field(default_factory=Reference)
    controller: ControllerParams = field(default_factory=ControllerParams)
    fdo: FdoParams = field(default_factory=FdoParams)
    fdi: FdiParams = field(default_factory=FdiParams)
    ftc: FtcParams = field(default_factory=FtcParams)
    command: CommandParams = field(default_factory=CommandParams)

    def __post_init__(self) -> None:
        validate(self)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["controller"]["kinematics"] = self.controller.kinematics.value
        return d

    def with_overrides(self, **sections: dict[str, Any]) -> Config:
        """A copy with some keys of some sections replaced, validated."""
        return from_dict(_merge(self.to_dict(), sections))


def _merge(base: dict[str, Any], over: dict[str, dict[str, Any]]) -> dict[str, Any]:
    out = {k: dict(v) for k, v in base.items()}
    for sec, vals in over.items():
        if sec not in out:
            raise ConfigError(f"unknown configuration section [{sec}]")
        out[sec].update(vals)
    return out


def _range(name: str, v: float, lo: float, hi: float, lo_open: bool = True) -> None:
    ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi
    if not ok:
        lb = "(" if lo_open else "["
        raise ConfigError(f"`{name}` must be in {lb}{lo}, {hi}], got {v!r}")


def validate(cfg: Config) -> None:
    c, f, t, r = cfg.controller, cfg.fdo, cfg.ftc, cfg.reference
    for nm, deg in (("reference.bank_deg", r.bank_deg), ("reference.aoa_deg", r.aoa_deg),
                    ("reference.beta_deg", r.beta_deg)):
        _range(nm, deg, -90.0, 90.0)
    _range("controller.rate_hz", c.rate_hz, 0.0, 10000.0)
    if not isinstance(c.kinematics, Kinematics):
        raise ConfigError("`controller.kinematics` must be 'R1', 'R2' or 'R2-path', got"
                          f" {c.kinematics!r}")
    if c.virtual_control not in ("convergent", "literal"):
        raise ConfigError(
            "`controller.virtual_control` must be 'convergent' or 'literal',"
            f" got {c.virtual_control!r}"
        )
    if c.switching not in ("boundary_layer", "sign"):
        raise ConfigError(
            f"`controller.switching` must be 'boundary_layer' or 'sign', got {c.switching!r}"
        )
    if c.allocation not in ("pseudo-inverse", "wls"):
        raise ConfigError(
            f"`controller.allocation` must be 'pseudo-inverse' or 'wls', got {c.allocation!r}")
    # below 1e-6 the active set's normal equations, conditioned as 1 / gamma, left the
    # optimum by up to 1e-4 of the objective on rate-window problems of the kind
    # tests/test_wls.py draws (measured at 1e-8 to 1e-7; none off from 1e-6 up)
    _range("controller.wls_gamma", c.wls_gamma, 1e-6, 1.0, lo_open=False)
    _range("controller.k1", c.k1, 0.0, 1e3)
    _range("controller.k2", c.k2, 0.0, 1e12)
    _range("controller.eps2", c.eps2, 0.0, 10.0)
    for i, v in enumerate(c.shaping_rad_s):
        _range(f"controller.shaping_rad_s[{i}]", v, 0.0, 0.5 * math.pi * c.rate_hz,
               lo_open=False)
    _range("controller.shaping_zeta", c.shaping_zeta, 0.0, 10.0)
    _range("controller.integral_ki", c.integral_ki, 0.0, 1e3, lo_open=False)
    _range("controller.integral_band_deg", c.integral_band_deg, 0.0, 180.0)
    _range("controller.integral_span_deg", c.integral_span_deg, 0.0, 180.0)
    _range("controller.integral_settle_s", c.integral_settle_s, 0.0, 1e3)
    _range("controller.integral_limit_deg_s", c.integral_limit_deg_s, 0.0, 1e3)
    _range("controller.c1", c.c1, 0.0, 1e9, lo_open=False)
    _range("controller.rho1", c.rho1, 0.0, 1e6)
    _range("controller.rho2", c.rho2, 0.0, 1e6)
    for i, v in enumerate(c.eta_bar):
        _range(f"controller.eta_bar[{i}]", v, 0.0, 1e12, lo_open=False)
    if c.eps2 * c.rate_hz < 1.0:
        raise ConfigError(
            f"`controller.eps2` must be >= one control period (1/rate_hz = {1 / c.rate_hz:g} s)"
            f" for the discrete filter to be stable, got {c.eps2!r}"
        )
    for i, v in enumerate(f.lambda_obs):
        _range(f"fdo.lambda_obs[{i}]", v, 0.0, 1e4)
    if f.threshold not in ("abs_bound", "paper"):
        raise ConfigError(f"`fdo.threshold` must be 'abs_bound' or 'paper', got {f.threshold!r}")
    _range("fdo.arm_time_s", f.arm_time_s, 0.0, 1e6, lo_open=False)
    if f.actuators not in ("model", "command"):
        raise ConfigError(f"`fdo.actuators` must be 'model' or 'command', got {f.actuators!r}")
    if (isinstance(f.actuator_substeps, bool) or not isinstance(f.actuator_substeps, int)
            or not 1 <= f.actuator_substeps <= 1000):
        raise ConfigError("`fdo.actuator_substeps` must be an integer in [1, 1000], got"
                          f" {f.actuator_substeps!r}")
    _range("fdo.position_tolerance_deg", f.position_tolerance_deg, 0.0, 90.0)
    if f.noise not in ("bound", "gyros", "paper"):
        raise ConfigError(f"`fdo.noise` must be 'bound', 'gyros' or 'paper', got {f.noise!r}")
    _range("fdo.noise_sigmas", f.noise_sigmas, 0.0, 100.0, lo_open=False)
    if f.uncertainty not in ("none", "documented"):
        raise ConfigError(f"`fdo.uncertainty` must be 'none' or 'documented', got"
                          f" {f.uncertainty!r}")
    if f.wind not in ("documented", "none"):
        raise ConfigError(f"`fdo.wind` must be 'documented' or 'none', got {f.wind!r}")
    if f.applied not in ("reported", "own"):
        raise ConfigError(f"`fdo.applied` must be 'reported' or 'own', got {f.applied!r}")
    _range("fdo.uncertainty_scale", f.uncertainty_scale, 0.0, 10.0, lo_open=False)
    _range("fdo.learn_s", f.learn_s, 0.0, 1e4, lo_open=False)
    if f.learn_s > 0.0 and f.uncertainty != "documented":
        raise ConfigError("`fdo.learn_s` learns the documented model error: it needs"
                          f" `fdo.uncertainty = \"documented\"`, got {f.uncertainty!r}")
    if 0.0 < f.learn_s < 1.0 / c.rate_hz:
        raise ConfigError(f"`fdo.learn_s` must be 0 (off) or at least one control period"
                          f" (1/rate_hz = {1 / c.rate_hz:g} s), got {f.learn_s!r}")
    from x33ftc_ctrl.data.sensorspec import profiles

    known = profiles()
    if f.sensors not in known:
        raise ConfigError(f"`fdo.sensors` must be a sensor profile of aircraft/x33"
                          f" ({', '.join(known)}), got {f.sensors!r}")
    if f.position_monitor and f.actuators != "model":
        raise ConfigError("`fdo.position_monitor` compares the measured positions with the"
                          " actuator model's: it needs `fdo.actuators = \"model\"`, got"
                          f" {f.actuators!r}")
    i_ = cfg.fdi
    _range("fdi.baseline_s", i_.baseline_s, 0.0, 1e3)
    _range("fdi.noise_filter_s", i_.noise_filter_s, 0.0, 10.0, lo_open=False)
    _range("fdi.memory_s", i_.memory_s, 0.0, 1e3)
    _range("fdi.min_time_s", i_.min_time_s, 0.0, 1e3, lo_open=False)
    _range("fdi.fit_min", i_.fit_min, 0.0, 1.0, lo_open=False)
    _range("fdi.ambiguity", i_.ambiguity, 1.0, 1e6, lo_open=False)
    _range("fdi.c_min_deg", i_.c_min_deg, 0.0, 90.0, lo_open=False)
    _range("fdi.ridge", i_.ridge, 0.0, 1.0)
    _range("fdi.collinear", i_.collinear, 0.0, 1.0)
    _range("fdi.tie", i_.tie, 0.0, 10.0, lo_open=False)
    _range("fdi.apart", i_.apart, 0.0, 1.0)
    _range("fdi.theta_min", i_.theta_min, 0.0, 1.0)
    _range("fdi.floor", i_.floor, 0.0, 1e3, lo_open=False)
    _range("fdi.near", i_.near, 0.0, 1.0, lo_open=False)
    _range("fdi.probe_deg", i_.probe_deg, 0.0, 10.0, lo_open=False)
    _range("fdi.probe_s", i_.probe_s, 0.0, 60.0, lo_open=False)
    _range("fdi.probe_hz", i_.probe_hz, 0.0, 50.0)
    _range("ftc.lambda_ftc", t.lambda_ftc, 0.0, 1e6)
    _range("ftc.loe_bound", t.loe_bound, 0.0, 0.99, lo_open=False)


_SECTIONS: dict[str, type[Any]] = {
    "reference": Reference,
    "controller": ControllerParams,
    "fdo": FdoParams,
    "fdi": FdiParams,
    "ftc": FtcParams,
    "command": CommandParams,
}


def _build_section(name: str, cls: type[Any], raw: Any) -> Any:
    if cls is CommandParams:
        try:
            return command_from_raw(raw)
        except ProfileError as exc:
            raise ConfigError(str(exc)) from None
    if not isinstance(raw, dict):
        raise ConfigError(f"[{name}] must be a table, got {raw!r}")
    check_keys(raw, (f.name for f in fields(cls)), "", name, ConfigError)
    kwargs: dict[str, Any] = {}
    defaults = cls()
    for key, val in raw.items():
        default = getattr(defaults, key)
        full = f"{name}.{key}"
        if isinstance(default, bool):
            if not isinstance(val, bool):
                raise ConfigError(f"`{full}` must be true or false, got {val!r}")
        elif isinstance(default, Kinematics):
            try:
                val = Kinematics(val)
            except ValueError:
                raise ConfigError(f"`{full}` must be 'R1', 'R2' or 'R2-path', got {val!r}"
                                  ) from None
        elif isinstance(default, tuple):
            val = _vec3(val, full)
        elif isinstance(default, float):
            if isinstance(val, bool) or not isinstance(val, int | float):
                raise ConfigError(f"`{full}` must be a number, got {val!r}")
            val = float(val)
        elif isinstance(default, str) and not isinstance(val, str):
            raise ConfigError(f"`{full}` must be a string, got {val!r}")
        kwargs[key] = val
    return replace(defaults, **kwargs)


def from_dict(data: dict[str, Any]) -> Config:
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise ConfigError(
            f"unknown configuration section(s): {', '.join(unknown)};"
            f" allowed: {', '.join(_SECTIONS)}"
        )
    parts = {name: _build_section(name, cls, data.get(name, {})) for name, cls in
             _SECTIONS.items()}
    return Config(**parts)


def load_config(path: Path | str | None = None) -> Config:
    """Defaults, overridden by the TOML file at ``path`` when given."""
    if path is None:
        return Config()
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise ConfigError(f"configuration file not found: {p}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    try:
        return from_dict(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None
