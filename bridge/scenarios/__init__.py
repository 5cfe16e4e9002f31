"""SITL scenarios: the shipped ones (TOML files beside this module) and the reading of any.

A scenario names its duration, the controller options it needs and a list of faults (the
fault table of :mod:`bridge.plants.faults`, shared with the experiments and campaigns):

    name = "paper-fault-ftc"
    description = "..."
    duration_s = 30.0
    initial_condition = "reentry"   # aircraft/x33/<name>.xml: reentry (default) or entry
    sensors = "ideal"       # aircraft/x33/sensors/<profile>: ideal (the truth), navigation,
                            # tactical, mems; the controller's fdo.sensors follows it
                            # unless [controller.fdo] names another than ideal
    sensor_seed = 0         # the sensors' noise seed
    [link]                  # the link's delay, jitter and loss, each way (bridge.flight.link)
    down_frames = 0         # state to controller, whole frames; up_frames the other way
    jitter_frames = 0       # seeded, uniform 0..jitter_frames more
    loss_down = 0.0         # probability a state is lost; loss_up a command
    seed = 0
    [controller]            # overrides of the controller configuration, by section
    command = { ... }       # the command profile (x33ftc_ctrl.data.profile), as any section
    ftc = { enabled = true }
    [[fault]]
    surface = "rft"         # a surface of aircraft/x33, or a sensor: gyro_x|y|z, accel_x|y|z
    kind = "loe"            # loe | stuck | floating | hardover | bias; a sensor's:
                            # stuck | bias | drift | noise (gyros; deg/s, deg/s^2, deg/s)
    onset_s = 10.0
    end_s = 1e9             # optional: the fault clears at end_s
    magnitude = 0.5         # loe: fraction of effectiveness lost (0..1); bias: degrees;
                            # stuck: position in degrees (optional: stuck where it is)
    ramp_s = 0.0            # loe only: the loss grows linearly over ramp_s
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from bridge.flight.link import LinkSpec
from bridge.plants.faults import Fault, ScenarioError, check_flight


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    duration_s: float = 30.0
    controller: dict[str, dict[str, Any]] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()
    initial_condition: str = "reentry"
    sensors: str = "ideal"
    sensor_seed: int = 0
    link: LinkSpec = field(default_factory=LinkSpec)


def initial_conditions() -> list[str]:
    """The initial-condition files of aircraft/x33 (every XML there but the aircraft's)."""
    from x33ftc_ctrl.data.aircraft import aircraft_file

    here = aircraft_file().parent
    return sorted(p.stem for p in here.glob("*.xml") if p.stem != here.name)


def _fault_from_table(raw: Any, where: str) -> Fault:
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: each [[fault]] must be a table")
    allowed = {"surface", "kind", "onset_s", "end_s", "magnitude", "ramp_s"}
    unknown = sorted(set(raw) - allowed)
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(unknown)};"
                            f" allowed: {', '.join(sorted(allowed))}")
    for key in ("surface", "kind", "onset_s"):
        if key not in raw:
            raise ScenarioError(f"{where}: missing `{key}`")

    def number(key: str, default: float) -> float:
        if key not in raw:
            return default
        v = raw[key]
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ScenarioError(f"{where}: `{key}` must be a number, got {v!r}")
        return float(v)

    surface, kind = raw["surface"], raw["kind"]
    for key, v in (("surface", surface), ("kind", kind)):
        if not isinstance(v, str):
            raise ScenarioError(f"{where}: `{key}` must be a string, got {v!r}")
    magnitude = number("magnitude", 0.0) if "magnitude" in raw else None
    try:
        return Fault(surface=surface, kind=kind, onset_s=number("onset_s", 0.0),
                     end_s=number("end_s", math.inf), magnitude=magnitude,
                     ramp_s=number("ramp_s", 0.0))
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def scenario_from_dict(data: dict[str, Any], where: str) -> Scenario:
    allowed = {"name", "description", "duration_s", "controller", "fault", "initial_condition",
               "sensors", "sensor_seed", "link"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(unknown)}")
    duration = data.get("duration_s", 30.0)
    if (isinstance(duration, bool) or not isinstance(duration, int | float)
            or not (math.isfinite(duration) and duration > 0)):
        raise ScenarioError(f"{where}: `duration_s` must be a finite number > 0, got"
                            f" {duration!r}")
    ctrl = data.get("controller", {})
    if not isinstance(ctrl, dict) or not all(isinstance(v, dict) for v in ctrl.values()):
        raise ScenarioError(f"{where}: [controller] must hold tables of overrides by section")
    faults = tuple(_fault_from_table(f, f"{where}: fault {i + 1}")
                   for i, f in enumerate(data.get("fault", [])))
    ic = data.get("initial_condition", "reentry")
    if ic not in initial_conditions():
        raise ScenarioError(f"{where}: `initial_condition` must be one of"
                            f" {', '.join(initial_conditions())}, got {ic!r}")
    from x33ftc_ctrl.data.sensorspec import profiles

    sensors = data.get("sensors", "ideal")
    if sensors not in profiles():
        raise ScenarioError(f"{where}: `sensors` must be one of {', '.join(profiles())},"
                            f" got {sensors!r}")
    seed = data.get("sensor_seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**21:
        raise ScenarioError(f"{where}: `sensor_seed` must be an integer in [0, 2^21),"
                            f" got {seed!r}")
    try:
        link = LinkSpec.from_dict(data.get("link", {}), where)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    from x33ftc_ctrl.data.aircraft import load_vehicle

    check_flight(faults, load_vehicle().surfaces, float(duration), where)
    return Scenario(str(data.get("name", where)), str(data.get("description", "")),
                    float(duration), ctrl, faults, ic, sensors, seed, link)


def shipped_scenarios() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("bridge.scenarios").iterdir()
                  if p.name.endswith(".toml"))


def load_scenario(name_or_path: str) -> tuple[Scenario, Path | None]:
    """A shipped scenario by name, or a TOML file by path. A shipped name always means the
    shipped scenario, whatever the working folder holds (a folder ``entry`` never shadows
    scenario ``entry``); a file of that name is given as ``./entry``, or with ``.toml``."""
    path: Path | None = None
    if name_or_path in shipped_scenarios():
        res = resources.files("bridge.scenarios") / f"{name_or_path}.toml"
        text = res.read_text()
        where = name_or_path
    else:
        path = Path(name_or_path)
        if path.is_dir():
            raise ScenarioError(f"scenario {name_or_path!r} is a folder, not a scenario file;"
                                f" shipped: {', '.join(shipped_scenarios())}, or give a"
                                " .toml file")
        if not path.is_file():
            raise ScenarioError(f"unknown scenario {name_or_path!r}; shipped:"
                                f" {', '.join(shipped_scenarios())}, or give a .toml file"
                                " that exists")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"scenario file {path}: cannot be read ({exc})") from None
        where = str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: not valid TOML ({exc})") from None
    return scenario_from_dict(data, where), path
