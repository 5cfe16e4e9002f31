"""The controller shell: one control frame per ``Controller.step(measurement, t_s)``.

The frame itself is the pure function x33ftc_ctrl.law.step.controller_step, whose
state (:class:`ControllerState`: the sub-states of FDO, DSC, the command filter, the
isolation and the reallocation) and outputs are in its signature; this shell holds the
run's parameters and the state between frames, and applies a new configuration from a
ground station. In words, a frame advances the filter, adaptation and observer over the
time since the previous frame (with the inputs of that frame), then computes the attitude,
the residual check (Eq. 7-8), the normal torque (Eq. 12-21/33), the compensation (Eq.
31/34) once engaged at Td (Eq. 29), the fault isolation and estimation from Td on
(x33ftc_ctrl.law.fdi, beyond the paper), on a noisy sensor profile the shaping of the
demanded torque (x33ftc_ctrl.law.shaping, beyond the paper), the allocation with limits (with
``controller.reconfigure``, once a surface is isolated: that surface held and its
estimated fault torque known, the others by WLS; while isolation names an ambiguous set of
up to three like columns, those probed independently so that the fit can tell them apart;
x33ftc_ctrl.law.reallocation), and returns the limited deflections with every term worth
logging.

Time is passed in, never read; the same inputs give the same outputs.
"""

from __future__ import annotations

from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.data.profile import ProfileError, check_tables
from x33ftc_ctrl.law.command import command_override
from x33ftc_ctrl.law.params import ControllerParams, controller_models, controller_params
from x33ftc_ctrl.law.state import (
    ControllerError,
    ControllerState,
    Measurement,
    NonFiniteMeasurementError,
    controller_init,
    with_command,
)
from x33ftc_ctrl.law.step import attitude, controller_step
from x33ftc_ctrl.law.steplog import StepLog
from x33ftc_ctrl.law.vec import Vec3
from x33ftc_ctrl.law.vehicle import Vehicle

__all__ = ["Controller", "ControllerError", "ControllerState", "Measurement",
           "NonFiniteMeasurementError", "check_profile"]


def check_profile(config: Config, vehicle: Vehicle) -> None:
    """The command profile against the vehicle's aerodynamic tables (x33ftc_ctrl.data.profile);
    a ConfigError naming the key, the value and the range."""
    tab = vehicle.derivative_tables[0][0]
    try:
        check_tables(config.command, (tab.rows[0], tab.rows[-1]), (tab.cols[0], tab.cols[-1]),
                     config.reference.aoa_deg)
    except ProfileError as exc:
        raise ConfigError(str(exc)) from None


class Controller:
    """The run's parameters (:attr:`params`) and the state between frames (:attr:`state`)."""

    params: ControllerParams
    state: ControllerState

    def __init__(self, config: Config | None = None, vehicle: Vehicle | None = None) -> None:
        self.config = config or Config()
        self.vehicle = vehicle or load_vehicle()
        self._models = controller_models(self.vehicle)
        check_profile(self.config, self.vehicle)
        self.params = controller_params(self.config, self.vehicle, self._models)
        self.reset()

    def reconfigure(self, config: Config) -> None:
        """New gains or settings from the next step on, keeping the state (filter, adaptation,
        observer, detection). The frame rate, the kinematics and the observer's actuator
        model are fixed for a run (the model's state starts with it). Isolation switched on
        (``fdi.enabled``, ``controller.reconfigure``) starts its fits then: the healthy
        residual's baseline (I2) is kept before Td whatever the setting. The WLS warm start
        begins again from an empty active set."""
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
        params = controller_params(config, self.vehicle, self._models)
        self.config, self.params = config, params
        s = self.state
        cmd = s.cmd
        if cmd is not None:  # a changed target is a step through the filter
            for a in range(3):
                if rn[a] != ro[a]:
                    cmd = command_override(cmd, a, rn[a])
        m = len(self.vehicle.surfaces)
        self.state = with_command(s, cmd, (0,) * m)

    @property
    def period_s(self) -> float:
        return self.params.period

    @property
    def estimates_refused(self) -> int:
        """Isolation estimates that were not finite or not within the surface's travel and
        so never reached the allocation (which kept the last accepted one)."""
        return self.state.alloc.refused

    def reset(self) -> None:
        self.state = controller_init(len(self.vehicle.surfaces))

    @property
    def detection_time_s(self) -> float | None:
        fdo = self.state.fdo
        return None if fdo is None else fdo.td_s

    def attitude(self, m: Measurement) -> Vec3:
        """x1 = gamma in the configured kinematics' convention."""
        return attitude(self.params, m)

    def step(self, m: Measurement, t_s: float) -> StepLog:
        self.state, log = controller_step(self.params, self.state, m, t_s)
        return log
