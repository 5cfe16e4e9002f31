"""The closed loop in one process, shared by the experiments and the campaign runs: a case's
configuration, controller, plant and fault injector (:func:`build_case`), the loop itself
(:func:`fly`), and what each frame is kept as (:class:`History`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from bridge.flight.frame import Frames, Held, fly_frames, reported
from bridge.flight.link import LinkModel, LinkSpec
from bridge.flight.record import Flight
from bridge.plants.adapters import JSBSimAdapter, Plant, make_plant
from bridge.plants.faults import FaultInjector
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


def case_config(cfg: Config, ftc: bool, flight: Flight) -> Config:
    """The configuration a case runs with: FTC on or off; the rigid plant has no aero, no
    flight path (its kinematics are the paper's R2 exactly) and no actuator lag (the
    observer takes the command, as the paper's model does), and without actuator limits
    (the paper's model) the controller does not limit either. The controller is set up for
    the sensor profile flown (:func:`bridge.plants.sensors.controller_sensors`)."""
    over: dict[str, dict[str, Any]] = {
        "ftc": {"enabled": ftc},
        "fdo": {"sensors": controller_sensors(cfg.fdo.sensors, flight.sensors.profile)}}
    if flight.plant == "rigid":
        over["controller"] = {"nominal_aero": False}
        if cfg.controller.kinematics is Kinematics.R2_PATH:
            over["controller"]["kinematics"] = "R2"
        over["fdo"].update(actuators="command", position_monitor=False)
        if not flight.actuator_limits:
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


@dataclass
class CaseResult:
    name: str
    columns: list[str]
    data: np.ndarray
    summary: dict[str, Any]
    wall_s: float

    def col(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]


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


def build_case(cfg: Config, flight: Flight, vehicle: Vehicle, ftc: bool | None = None
               ) -> tuple[Config, Controller, Plant, FaultInjector]:
    """What ``flight`` flies (its plant, its faults, ``cfg`` with its controller overlay):
    the configuration (``ftc`` sets FTC on or off; None keeps it), the controller, the
    plant and the fault injector."""
    cfg = cfg.with_overrides(**flight.overlay())
    ccfg = case_config(cfg, cfg.ftc.enabled if ftc is None else ftc, flight)
    injector = FaultInjector(flight.faults, vehicle.surface_names)
    plant = make_plant(ccfg, flight, vehicle)
    if isinstance(plant, JSBSimAdapter):  # as the bridge's --surface-positions
        plant.send_positions = ccfg.fdo.position_monitor
    return ccfg, Controller(ccfg, vehicle), plant, injector


class _Exchange:
    """What the controller is given and what the plant gets back, through the MAVLink codec
    in memory when ``wire`` (float32 and all, as over UDP; JSBSim only). A state is the
    plant's measurement with the report of the command held over the last frame (R1 of
    x33ftc_ctrl.law.step), as the SITL bridge sends it: in memory a (Measurement, time) pair,
    through the codec the state frame, decoded when the controller takes it."""

    def __init__(self, ctrl: Controller, plant: Plant, wire: bool) -> None:
        if wire and not isinstance(plant, JSBSimAdapter):
            raise ValueError("wire quantisation is for the JSBSim plant (the SITL's flight"
                             " model)")
        self.plant, self.wire = plant, wire
        self.scale = [s.max_abs_deg for s in ctrl.vehicle.surfaces]
        self.packer = Packer(1, 1)

    def measure(self, t: float) -> Any:
        """The state of the frame at ``t``, without its report."""
        if self.wire:
            assert isinstance(self.plant, JSBSimAdapter)
            return self.plant.wire_state()
        return (self.plant.measurement(), t)

    def unanswered(self, deg: Sequence[float]) -> tuple[Any, Any]:
        """The report of a command that answered no state (the initial hold)."""
        if self.wire:
            return (controls_from_deflections(deg, self.scale), -1)
        return (tuple(deg), math.nan)

    def reported(self, state: Any, held: Held[Any], k: int) -> Any:
        """Frame ``k``'s ``state`` with the report of the command ``held`` keeps in force."""
        if self.wire:
            return reported(state, held, k)
        m, t = state
        r = held.report
        return (m._replace(applied_deg=r[0], applied_t_s=r[1],
                           applied_frames=held.frames(k)), t)

    def taken(self, state: Any) -> tuple[Measurement, float]:
        """The measurement and its time stamp, as the controller takes ``state``."""
        if self.wire:
            return wire_measurement(round_trip_state(self.packer, state), self.scale)
        return state  # type: ignore[no-any-return]

    def command(self, log: StepLog) -> tuple[tuple[float, ...], tuple[Any, Any]]:
        """The deflections of the controller's step ``log`` as the plant receives them, and
        their report."""
        cmd = tuple(log.delta_deg)
        if not self.wire:
            return cmd, (cmd, log.t_s)
        n = len(self.scale)
        c = round_trip_command(self.packer, CommandFrame(
            time_usec(log.t_s), controls_from_deflections(cmd, self.scale), 0, 1), n)
        return deflections_from_controls(c.controls[:n], self.scale), (c.controls[:n],
                                                                         c.time_usec)


class _InProcess:
    """The in-process link of :func:`bridge.flight.frame.fly_frames`: the controller's step
    on the state, through the link model when one is on (its last log is the frame's). Each
    state carries the report of the command in force over the last frame."""

    def __init__(self, ctrl: Controller, ex: _Exchange, model: LinkModel[Any, Any] | None,
                 held: Sequence[float]) -> None:
        self.step, self.ex, self.model = ctrl.step, ex, model
        self.log: StepLog | None = None
        self.held = Held(ex.unanswered(held))

    def begin(self, k: int) -> bool:
        return True

    def exchange(self, k: int, state: Any) -> Sequence[float] | None:
        model, ex, h = self.model, self.ex, self.held
        state = ex.reported(state, h, k)
        if model is None:
            log = self.log = self.step(*ex.taken(state))
            cmd, report = ex.command(log)
            h.took(k, report)
            return cmd
        model.down.send(k, state)
        got = model.down.deliver(k)
        if got is not None:
            log = self.log = self.step(*ex.taken(got))
            model.up.send(k, ex.command(log))
        arrived = model.up.deliver(k)
        if arrived is None:
            return None
        cmd, report = arrived
        h.took(k, report)
        return cmd  # type: ignore[no-any-return]


def fly(ctrl: Controller, plant: Plant, injector: FaultInjector, n: int, physics_ratio: int,
        observers: Sequence[FrameObserver], wire: bool = False,
        progress: Callable[[int], None] | None = None,
        link: LinkSpec | None = None) -> int:
    """The closed loop in one process, ``n`` frames of :func:`bridge.flight.frame.fly_frames`:
    faults at the frame boundary, measurement, controller step, commands (with any stuck
    override), the observers, then ``physics_ratio`` plant steps. ``wire`` passes state and
    commands through the MAVLink codec in memory (float32 quantisation and all), exactly as
    the SITL bridge and controller exchange them over UDP: the in-process twin of a
    lockstep run (JSBSim only). ``link``: the delay, jitter and loss of
    :mod:`bridge.flight.link` each way (a frame without a new state leaves the controller
    idle; the observers start with the first state that arrives and then see the last
    log). Returns the frames flown."""
    ex = _Exchange(ctrl, plant, wire)
    model = None if link is None or link.identity else LinkModel[Any, Any](link)
    side = Frames[Any, Sequence[float]](
        plant, lambda t: injector.apply(plant, t, plant.applied_deg),
        lambda: ex.measure(plant.t_s), injector.commands, plant.advance, physics_ratio)
    held = tuple(plant.applied_deg())
    way = _InProcess(ctrl, ex, model, held)

    def record(k: int, state: Any, held: Sequence[float],
               applied: Sequence[float]) -> bool:
        log = way.log
        go = True
        if log is not None:
            for ob in observers:
                go = ob.frame(k, log, plant, injector) and go
        if go and progress is not None and k % 250 == 0:
            progress(k)
        return go

    return fly_frames(n, side, way, record, held)
