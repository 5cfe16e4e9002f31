"""The paper's Section 4 experiment, in-process, on the rigid-body or the JSBSim plant.

Three cases, each at a fixed control rate with the physics rate an integer multiple:
``healthy_normal`` (no fault, delta_N), ``fault_normal`` (right body flap loses 50 % at
10 s, delta_N only) and ``fault_ftc`` (same fault, delta_F = delta_N + delta_C from Td).
Each case writes a CSV time history and PNG figures; ``summary.json`` holds the plant, the
full resolved configuration, the experiment settings and the per-case figures.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from bridge.faults import Fault, FaultInjector
from bridge.metrics import CaseResult, summarise
from bridge.plant import JSBSimPlant, PlantState
from bridge.rigid import RigidBodyPlant
from x33ftc_ctrl.config import Config
from x33ftc_ctrl.controller import Controller, Measurement
from x33ftc_ctrl.kinematics import attitude_from_reentry
from x33ftc_ctrl.steplog import StepLog, log_columns, log_scales, log_values
from x33ftc_ctrl.vehicle import Vehicle, load_vehicle, qbar_psf_from_pa
from x33ftc_ctrl.wire import (
    CommandFrame,
    Packer,
    StateFrame,
    controls_from_deflections,
    deflections_from_controls,
    round_trip_command,
    round_trip_state,
    time_usec,
)
from x33ftc_ctrl.wire import measurement as wire_measurement

DEG = 180.0 / math.pi
PLANTS = ("rigid", "jsbsim")
CASES: tuple[tuple[str, bool, bool], ...] = (
    ("healthy_normal", False, False),
    ("fault_normal", True, False),
    ("fault_ftc", True, True),
)
"""(name, fault injected, FTC enabled)."""


PAPER_FAULT = Fault(surface="rft", kind="loe", onset_s=10.0, magnitude=0.5)
"""The paper's fault: the right body flap loses 50 % of its effectiveness at 10 s."""


@dataclass(frozen=True)
class ExperimentSpec:
    duration_s: float = 30.0
    physics_ratio: int = 4
    """Physics steps per control frame (250 Hz control -> 1 kHz physics)."""
    fault: Fault = PAPER_FAULT
    """The fault of the fault cases (the fault table of scenarios and campaigns)."""
    eta_amplitude: float = 1.0e3
    """Amplitude of the paper's disturbance, injected into both plants; 0 switches it off."""
    eta_phase_rad: float = 0.0
    gamma0_deg: tuple[float, float, float] | None = None
    """Initial [bank, aoa, beta]; None: the attitude of reentry.xml (0, 0, 0). On JSBSim
    the first entry sets the roll angle (equal to the bank angle at zero alpha, beta and
    flight-path angle)."""
    actuator_limits: bool = True
    """Rigid plant: position and rate limits of aircraft/x33 in plant and controller (False:
    the paper's unlimited model)."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"`duration_s` must be > 0, got {self.duration_s!r}")
        if not (isinstance(self.physics_ratio, int) and self.physics_ratio >= 1):
            raise ValueError(f"`physics_ratio` must be an integer >= 1, got {self.physics_ratio!r}")


def state_frame(s: PlantState) -> StateFrame:
    """What the bridge sends for plant state ``s`` (the wire contract of x33ftc_ctrl.wire)."""
    return StateFrame(time_usec(s.t_s), s.q_nb, s.v_body_m_s, s.omega_rad_s, s.alt_m,
                      s.qbar_pa, s.pressure_pa, s.temperature_k)


class Plant(Protocol):
    @property
    def t_s(self) -> float: ...

    def set_malfunction(self, surface: str, kind: str, on: bool) -> None: ...
    def set_bias(self, surface: str, bias_deg: float) -> None: ...

    def measurement(self) -> Measurement: ...
    def set_commands(self, deg: Sequence[float]) -> None: ...
    def applied_deg(self) -> tuple[float, ...]: ...
    def set_effectiveness(self, surface: str, value: float) -> None: ...
    def advance(self, n: int) -> None: ...
    def condition(self) -> tuple[float, float, float]:
        """qbar [Pa], Mach, altitude [m] (for the log)."""
        ...


class JSBSimAdapter:
    """JSBSim plant with the paper's disturbance (evaluated by JSBSim every physics step)."""

    def __init__(self, physics_hz: float, spec: ExperimentSpec) -> None:
        self.plant = JSBSimPlant(physics_hz=physics_hz, initial_attitude_deg=spec.gamma0_deg)
        self.plant.set_disturbance(spec.eta_amplitude, spec.eta_phase_rad)
        self.vehicle = self.plant.vehicle
        self._last: PlantState | None = None
        self._positions: tuple[float, ...] | None = None
        """The surface positions of the last state read, until the next step (surfaces move
        only when JSBSim steps)."""

    @property
    def t_s(self) -> float:
        return self.plant.t_s

    def measurement(self) -> Measurement:
        s = self.plant.state()
        self._last, self._positions = s, s.surface_pos_deg
        return Measurement(s.q_nb, s.v_body_m_s, s.omega_rad_s, s.qbar_pa, s.mach)

    def set_commands(self, deg: Sequence[float]) -> None:
        self.plant.set_commands(deg)

    def applied_deg(self) -> tuple[float, ...]:
        pos = self._positions
        return pos if pos is not None else self.plant.surface_positions_deg()

    def set_effectiveness(self, surface: str, value: float) -> None:
        self.plant.set_effectiveness(surface, value)

    def set_malfunction(self, surface: str, kind: str, on: bool) -> None:
        self.plant.set_malfunction(surface, kind, on)

    def set_bias(self, surface: str, bias_deg: float) -> None:
        self.plant.set_bias(surface, bias_deg)

    def wire_state(self) -> StateFrame:
        """The state as the bridge puts it on the wire (same fields, before float32)."""
        s = self.plant.state()
        self._last, self._positions = s, s.surface_pos_deg
        return state_frame(s)

    def advance(self, n: int) -> None:
        self._positions = None
        self.plant.step(n)

    def condition(self) -> tuple[float, float, float]:
        s = self._last
        return (math.nan, math.nan, math.nan) if s is None else (s.qbar_pa, s.mach, s.alt_m)


def reentry_condition() -> PlantState:
    """The flight condition of aircraft/x33/reentry.xml, as JSBSim initialises it."""
    return JSBSimPlant().state()


class RigidAdapter:
    """The paper's rigid plant at the reentry flight condition of aircraft/x33."""

    def __init__(self, vehicle: Vehicle, physics_hz: float, spec: ExperimentSpec,
                 ic: PlantState) -> None:
        self.vehicle = vehicle
        self._qbar_pa, self._mach, self._vt, self._alt = ic.qbar_pa, ic.mach, ic.vt_m_s, ic.alt_m
        B = vehicle.control_effectiveness(qbar_psf_from_pa(ic.qbar_pa), ic.mach,
                                          ic.aoa_rad * DEG)
        rows = B.tolist()
        self.plant = RigidBodyPlant(
            vehicle, (tuple(rows[0]), tuple(rows[1]), tuple(rows[2])),
            gamma0=tuple(math.radians(x) for x in spec.gamma0_deg or (0.0, 0.0, 0.0)),
            physics_hz=physics_hz,
            actuator_limits=spec.actuator_limits, eta_amplitude=spec.eta_amplitude,
            eta_phase_rad=spec.eta_phase_rad,
        )

    @property
    def t_s(self) -> float:
        return self.plant.t_s

    def measurement(self) -> Measurement:
        q, v = attitude_from_reentry(self.plant.gamma, self._vt)
        return Measurement(q, v, self.plant.omega, self._qbar_pa, self._mach)

    def set_commands(self, deg: Sequence[float]) -> None:
        self.plant.set_commands(deg)

    def applied_deg(self) -> tuple[float, ...]:
        return tuple(self.plant.delta_deg)

    def set_effectiveness(self, surface: str, value: float) -> None:
        self.plant.set_effectiveness(surface, value)

    def set_malfunction(self, surface: str, kind: str, on: bool) -> None:
        raise ValueError(f"the rigid plant has no actuator malfunctions (asked {kind!r})")

    def set_bias(self, surface: str, bias_deg: float) -> None:
        raise ValueError("the rigid plant has no bias faults")

    def advance(self, n: int) -> None:
        self.plant.step(n)

    def condition(self) -> tuple[float, float, float]:
        return (self._qbar_pa, self._mach, self._alt)


def case_config(cfg: Config, plant: str, ftc: bool, spec: ExperimentSpec) -> Config:
    """The configuration a case runs with: FTC on or off; the rigid plant has no aero, and
    without actuator limits (the paper's model) the controller does not limit either."""
    over: dict[str, dict[str, Any]] = {"ftc": {"enabled": ftc}}
    if plant == "rigid":
        over["controller"] = {"nominal_aero": False}
        if not spec.actuator_limits:
            over["controller"]["limit_deflections"] = False
    return cfg.with_overrides(**over)


def make_plant(plant: str, cfg: Config, spec: ExperimentSpec, vehicle: Vehicle) -> Plant:
    physics_hz = cfg.controller.rate_hz * spec.physics_ratio
    if plant == "jsbsim":
        return JSBSimAdapter(physics_hz, spec)
    if plant == "rigid":
        return RigidAdapter(vehicle, physics_hz, spec, reentry_condition())
    raise ValueError(f"unknown plant {plant!r}; plants are {', '.join(PLANTS)}")


def columns(surfaces: tuple[str, ...]) -> list[str]:
    """The controller log's columns, then what the plant applied and the flight condition."""
    return [*log_columns(surfaces), *(f"{s}_pos_deg" for s in surfaces),
            "fault_effectiveness", "qbar_pa", "mach", "alt_m"]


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
        self.conds: list[tuple[float, float, float]] = []

    def frame(self, k: int, log: StepLog, plant: Plant, injector: FaultInjector) -> bool:
        self.logs.append(log)
        self.applied.append(plant.applied_deg())
        self.effs.append(injector.effectiveness[self.watched])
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
    return ccfg, Controller(ccfg, vehicle), make_plant(plant_name, ccfg, spec, vehicle), injector


def fly(ctrl: Controller, plant: Plant, injector: FaultInjector, n: int, physics_ratio: int,
        observers: Sequence[FrameObserver], wire: bool = False,
        progress: Callable[[int], None] | None = None) -> int:
    """The closed loop, ``n`` frames: faults at the frame boundary, measurement, controller
    step, commands (with any stuck override), the observers, then ``physics_ratio`` plant
    steps. ``wire`` passes state and commands through the MAVLink codec in memory (float32
    quantisation and all), exactly as the SITL bridge and controller exchange them over
    UDP: the in-process twin of a lockstep run (JSBSim only). Returns the frames flown."""
    scale = [s.max_abs_deg for s in ctrl.vehicle.surfaces]
    packer = Packer(1, 1)
    if wire and not isinstance(plant, JSBSimAdapter):
        raise ValueError("wire quantisation is for the JSBSim plant (the SITL's flight model)")
    for k in range(n):
        t = plant.t_s
        injector.apply(plant, t, plant.applied_deg)
        if wire:
            assert isinstance(plant, JSBSimAdapter)
            meas, tc = wire_measurement(round_trip_state(packer, plant.wire_state()))
        else:
            meas, tc = plant.measurement(), t
        log = ctrl.step(meas, tc)
        cmd = log.delta_deg
        if wire:
            c = round_trip_command(packer, CommandFrame(
                time_usec(tc), controls_from_deflections(cmd, scale), 0, 1), len(scale))
            cmd = deflections_from_controls(c.controls[: len(scale)], scale)
        plant.set_commands(injector.commands(cmd))
        go = True
        for ob in observers:
            go = ob.frame(k, log, plant, injector) and go
        if not go:
            return k + 1
        plant.advance(physics_ratio)
        if progress is not None and k % 250 == 0:
            progress(k)
    return n


def run_case(
    plant_name: str, cfg: Config, spec: ExperimentSpec, name: str, fault: bool, ftc: bool,
    vehicle: Vehicle | None = None, progress: Callable[[str], None] | None = None,
    wire: bool = False, faults: Sequence[Fault] | None = None,
) -> CaseResult:
    """One case. ``fault`` injects the paper's fault (``spec.fault``); ``faults`` replaces it
    with any list. ``wire``: see :func:`fly`."""
    vehicle = vehicle or load_vehicle()
    fault_list = list(faults) if faults is not None else ([spec.fault] if fault else [])
    watched = fault_list[0].surface if fault_list else vehicle.surface_names[0]
    ccfg, ctrl, plant, injector = build_case(plant_name, cfg, spec, fault_list, vehicle, ftc)
    n = round(spec.duration_s * ccfg.controller.rate_hz)
    cols = columns(vehicle.surface_names)
    hist = History(watched)
    wall0 = time.perf_counter()
    last_print = [wall0]

    def show(k: int) -> None:
        now = time.perf_counter()
        if progress is not None and now - last_print[0] > (0.2 if sys.stdout.isatty() else 2.0):
            last_print[0] = now
            progress(f"{plant_name} {name}: t = {k / ccfg.controller.rate_hz:6.2f} s of"
                     f" {spec.duration_s:g} s ({100 * (k + 1) / n:5.1f} %)")

    fly(ctrl, plant, injector, n, spec.physics_ratio, [hist], wire, show)
    if progress is not None:
        progress(f"{plant_name} {name}: t = {spec.duration_s:6.2f} s of {spec.duration_s:g} s"
                 f" (100.0 %)")
    data = hist.table(vehicle.surface_names)
    wall = time.perf_counter() - wall0
    td = ctrl.detection_time_s
    summary = summarise(cols, data, spec.fault if fault else None, spec.fault.onset_s,
                        ccfg.fdo.arm_time_s, None if td is None else round(td, 6),
                        vehicle.surface_names)
    summary["wall_s"] = round(wall, 3)
    summary["real_time_factor"] = round(spec.duration_s / wall, 2)
    return CaseResult(name, cols, data, summary, wall)


def write_csv(res: CaseResult, path: Path) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(res.columns)
        for row in res.data:
            w.writerow([repr(float(x)) for x in row])


def _progress_printer() -> Callable[[str], None]:
    tty = sys.stdout.isatty()

    def show(msg: str) -> None:
        if tty:
            print("\r" + msg.ljust(70), end="", flush=True)
        else:
            print(msg, flush=True)

    return show


def results_table(summaries: dict[str, dict[str, Any]], title: str) -> str:
    lines = [title,
             f"{'case':<16}{'Td [s]':>9}{'false al.':>10}{'RMS err after fault [deg]':>30}"
             f"{'final err [deg]':>27}{'peak defl':>11}{'sat frac':>9}"]
    for name, s in summaries.items():
        td = "-" if s["detection_time_s"] is None else f"{s['detection_time_s']:.3f}"
        rms = " ".join(f"{x:8.4f}" for x in s["rms_error_deg_after_fault"] or [math.nan] * 3)
        fin = " ".join(f"{x:8.4f}" for x in s["final_error_deg"])
        lines.append(f"{name:<16}{td:>9}{s['false_alarms_before_fault']:>10}{rms:>30}{fin:>27}"
                     f"{s['peak_deflection_deg']:>11.2f}{s['saturated_fraction']:>9.3f}")
    return "\n".join(lines)


def run_experiment(plant_name: str, cfg: Config, spec: ExperimentSpec, out: Path,
                   figures: bool = True, quiet: bool = False) -> dict[str, Any]:
    if plant_name not in PLANTS:
        raise ValueError(f"unknown plant {plant_name!r}; plants are {', '.join(PLANTS)}")
    out.mkdir(parents=True, exist_ok=True)
    vehicle = load_vehicle()
    show = None if quiet else _progress_printer()
    results: list[CaseResult] = []
    for name, fault, ftc in CASES:
        res = run_case(plant_name, cfg, spec, name, fault, ftc, vehicle, show)
        write_csv(res, out / f"{name}.csv")
        results.append(res)
    if show is not None and sys.stdout.isatty():
        print()
    if figures:
        from bridge.figures import plot_case

        for res in results:
            plot_case(res, out, vehicle.surface_names, spec.fault.onset_s)
    summary: dict[str, Any] = {
        "plant": plant_name,
        "config": cfg.to_dict(),
        "experiment": {**asdict(spec), "fault": {k: v for k, v in asdict(spec.fault).items()
                                                 if not (k == "end_s" and v == math.inf)}},
        "cases": {r.name: r.summary for r in results},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if not quiet:
        print(results_table(summary["cases"], f"paper experiment on the {plant_name} plant"
                            f" ({out / 'summary.json'})"))
    return summary
