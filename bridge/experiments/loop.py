"""The closed loop in one process, shared by the experiments and the campaign runs: a case's
configuration, controller, plant and fault injector (:func:`build_case`), the loop itself
(:func:`fly`), and what each frame is kept as (:class:`History`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from bridge.flight.link import LinkModel, LinkSpec
from bridge.flight.spec import ExperimentSpec
from bridge.plants.adapters import JSBSimAdapter, Plant, make_plant
from bridge.plants.faults import Fault, FaultInjector
from bridge.plants.sensors import controller_sensors
from x33ftc_ctrl.codec.wire import (
    CommandFrame,
    Packer,
    controls_from_deflections,
    deflections_from_controls,
    round_trip_command,
    round_trip_state,
    time_usec,
)
from x33ftc_ctrl.codec.wire import measurement as wire_measurement
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.controller import Controller, Measurement
from x33ftc_ctrl.law.kinematics import Kinematics
from x33ftc_ctrl.law.steplog import StepLog, log_columns, log_scales, log_values
from x33ftc_ctrl.law.vehicle import Vehicle


def case_config(cfg: Config, plant: str, ftc: bool, spec: ExperimentSpec) -> Config:
    """The configuration a case runs with: FTC on or off; the rigid plant has no aero, no
    flight path (its kinematics are the paper's R2 exactly) and no actuator lag (the
    observer takes the command, as the paper's model does), and without actuator limits
    (the paper's model) the controller does not limit either. The controller is set up for
    the sensor profile flown (:func:`bridge.plants.sensors.controller_sensors`)."""
    over: dict[str, dict[str, Any]] = {
        "ftc": {"enabled": ftc},
        "fdo": {"sensors": controller_sensors(cfg.fdo.sensors, spec.sensors)}}
    if plant == "rigid":
        over["controller"] = {"nominal_aero": False}
        if cfg.controller.kinematics is Kinematics.R2_PATH:
            over["controller"]["kinematics"] = "R2"
        over["fdo"].update(actuators="command", position_monitor=False)
        if not spec.actuator_limits:
            over["controller"]["limit_deflections"] = False
    return cfg.with_overrides(**over)



def columns(surfaces: tuple[str, ...]) -> list[str]:
    """The controller log's columns, then what the plant applied and the flight condition."""
    return [*log_columns(surfaces), *(f"{s}_pos_deg" for s in surfaces),
            "fault_effectiveness", "qbar_pa", "mach", "alt_m", "path_angle_deg"]


def history_table(logs: Sequence[StepLog], applied: Sequence[Sequence[float]],
                  eff: Sequence[float], cond: Sequence[Sequence[float]],
                  surfaces: tuple[str, ...]) -> np.ndarray:
    """The per-frame records as one array in the order of :func:`columns` (the controller
    part converted exactly as the controller process converts its log)."""
    ctrl = np.array([log_values(lg) for lg in logs], dtype=float) * np.array(
        log_scales(surfaces))
    return np.hstack([ctrl, np.array(applied, dtype=float), np.array(eff, dtype=float)[:, None],
                      np.array(cond, dtype=float)])


class FrameObserver(Protocol):
    def frame(self, k: int, log: StepLog, plant: Plant, injector: FaultInjector) -> bool:
        """Frame ``k`` was computed and commanded, before the plant steps; False stops the
        run there."""
        ...


class History:
    """Keeps every frame (the experiment's CSV and figures)."""

    def __init__(self, watched: str) -> None:
        self.watched = watched
        self.logs: list[StepLog] = []
        self.applied: list[tuple[float, ...]] = []
        self.effs: list[float] = []
        self.conds: list[tuple[float, float, float, float]] = []

    def frame(self, k: int, log: StepLog, plant: Plant, injector: FaultInjector) -> bool:
        self.logs.append(log)
        self.applied.append(plant.applied_deg())
        self.effs.append(injector.effectiveness.get(self.watched, 1.0))  # a sensor: 1
        self.conds.append(plant.condition())
        return True

    def table(self, surfaces: tuple[str, ...]) -> np.ndarray:
        return history_table(self.logs, self.applied, self.effs, self.conds, surfaces)


def build_case(plant_name: str, cfg: Config, spec: ExperimentSpec, faults: Sequence[Fault],
               vehicle: Vehicle, ftc: bool | None = None
               ) -> tuple[Config, Controller, Plant, FaultInjector]:
    """What one case flies: its configuration (``ftc`` sets FTC on or off; None keeps
    ``cfg``'s), the controller, the plant and the fault injector."""
    ccfg = case_config(cfg, plant_name, cfg.ftc.enabled if ftc is None else ftc, spec)
    injector = FaultInjector(faults, vehicle.surface_names)
    plant = make_plant(plant_name, ccfg, spec, vehicle)
    if isinstance(plant, JSBSimAdapter):  # as the bridge's --surface-positions
        plant.send_positions = ccfg.fdo.position_monitor
    return ccfg, Controller(ccfg, vehicle), plant, injector


class _Exchange:
    """What the controller is given and what the plant gets back, through the MAVLink codec
    in memory when ``wire`` (float32 and all, as over UDP; JSBSim only)."""

    def __init__(self, ctrl: Controller, plant: Plant, wire: bool) -> None:
        if wire and not isinstance(plant, JSBSimAdapter):
            raise ValueError("wire quantisation is for the JSBSim plant (the SITL's flight"
                             " model)")
        self.plant, self.wire = plant, wire
        self.scale = [s.max_abs_deg for s in ctrl.vehicle.surfaces]
        self.packer = Packer(1, 1)

    def measure(self, t: float) -> tuple[Measurement, float]:
        """The measurement and its time stamp."""
        if self.wire:
            assert isinstance(self.plant, JSBSimAdapter)
            out = wire_measurement(round_trip_state(self.packer, self.plant.wire_state()))
        else:
            out = (self.plant.measurement(), t)
        return out

    def command(self, log: StepLog) -> Sequence[float]:
        """The deflections of the controller's step ``log`` as the plant receives them."""
        cmd = log.delta_deg
        if not self.wire:
            return cmd
        n = len(self.scale)
        c = round_trip_command(self.packer, CommandFrame(
            time_usec(log.t_s), controls_from_deflections(cmd, self.scale), 0, 1), n)
        return deflections_from_controls(c.controls[:n], self.scale)


def fly(ctrl: Controller, plant: Plant, injector: FaultInjector, n: int, physics_ratio: int,
        observers: Sequence[FrameObserver], wire: bool = False,
        progress: Callable[[int], None] | None = None,
        link: LinkSpec | None = None) -> int:
    """The closed loop, ``n`` frames: faults at the frame boundary, measurement, controller
    step, commands (with any stuck override), the observers, then ``physics_ratio`` plant
    steps. ``wire`` passes state and commands through the MAVLink codec in memory (float32
    quantisation and all), exactly as the SITL bridge and controller exchange them over
    UDP: the in-process twin of a lockstep run (JSBSim only). ``link``: the delay, jitter
    and loss of :mod:`bridge.flight.link` each way (a frame without a new state leaves the
    controller idle and the observers see its last log). Returns the frames flown."""
    if link is not None and not link.identity:
        return _fly_delayed(ctrl, plant, injector, n, physics_ratio, observers, wire,
                            progress, LinkModel(link))
    ex = _Exchange(ctrl, plant, wire)
    for k in range(n):
        t = plant.t_s
        injector.apply(plant, t, plant.applied_deg)
        log = ctrl.step(*ex.measure(t))
        plant.set_commands(injector.commands(ex.command(log)))
        if not _end_frame(k, log, plant, injector, observers, physics_ratio, progress):
            return k + 1
    return n


def _end_frame(k: int, log: StepLog | None, plant: Plant, injector: FaultInjector,
               observers: Sequence[FrameObserver], physics_ratio: int,
               progress: Callable[[int], None] | None) -> bool:
    """Frame ``k`` commanded: the observers (none before a first ``log``), then the plant's
    steps; False when an observer stops the run (the plant does not step then)."""
    go = True
    if log is not None:
        for ob in observers:
            go = ob.frame(k, log, plant, injector) and go
    if not go:
        return False
    plant.advance(physics_ratio)
    if progress is not None and k % 250 == 0:
        progress(k)
    return True


def _fly_delayed(ctrl: Controller, plant: Plant, injector: FaultInjector, n: int,
                 physics_ratio: int, observers: Sequence[FrameObserver], wire: bool,
                 progress: Callable[[int], None] | None,
                 model: LinkModel[Any, tuple[float, ...]]) -> int:
    """:func:`fly` through the link model (the lockstep bridge's sequence, frame by
    frame)."""
    ex = _Exchange(ctrl, plant, wire)
    held: tuple[float, ...] = tuple(plant.applied_deg())
    log: StepLog | None = None
    for k in range(n):
        t = plant.t_s
        injector.apply(plant, t, plant.applied_deg)
        model.down.send(k, ex.measure(t))
        got = model.down.deliver(k)
        if got is not None:
            log = ctrl.step(*got)
            model.up.send(k, tuple(ex.command(log)))
        arrived = model.up.deliver(k)
        if arrived is not None:
            held = arrived
        plant.set_commands(injector.commands(held))
        # the observers start with the first state that arrives
        if not _end_frame(k, log, plant, injector, observers, physics_ratio, progress):
            return k + 1
    return n
