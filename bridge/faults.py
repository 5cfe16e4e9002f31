"""Fault injection into the flight model, and the scenario files that schedule it.

A scenario (TOML) names its duration, the controller options it needs and a list of faults:

    name = "paper-fault-ftc"
    description = "..."
    duration_s = 30.0
    [controller]            # overrides of the controller configuration, by section
    ftc = { enabled = true }
    [[fault]]
    surface = "rft"         # a surface of aircraft/x33
    kind = "loe"            # loe | stuck | floating | hardover | bias
    onset_s = 10.0
    end_s = 1e9             # optional: the fault clears at end_s
    magnitude = 0.5         # loe: fraction of effectiveness lost (0..1); bias: degrees;
                            # stuck: position in degrees (optional: stuck where it is)
    ramp_s = 0.0            # loe only: the loss grows linearly over ramp_s

Every kind is applied inside JSBSim:

| kind      | JSBSim mechanism                                                              |
|-----------|-------------------------------------------------------------------------------|
| loe       | ``fcs/<s>-effectiveness`` = 1 - magnitude (linear over ramp_s)                |
| stuck     | ``fcs/<s>-actuator/malfunction/fail_stuck`` (holds its position); with a      |
|           | magnitude the surface is first driven to that position at its rate limit, then |
|           | held there                                                                    |
| floating  | ``.../fail_zero``: the actuator input is zeroed, the surface trails to 0 deg  |
|           | (a free-floating surface at zero hinge moment)                                |
| hardover  | ``.../fail_hardover``: the surface runs to the limit in the direction of its  |
|           | command                                                                       |
| bias      | ``fcs/<s>-bias-deg`` = magnitude, added to the command by the summer in front |
|           | of the actuator                                                               |

At end_s the fault is cleared (effectiveness 1, malfunction off, bias 0).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

KINDS = ("loe", "stuck", "floating", "hardover", "bias")
CLASS_OF_KIND = {"loe": "loe", "stuck": "stuck", "floating": "loe", "hardover": "hardover",
                 "bias": "bias"}
"""The class fault isolation should give each kind (x33ftc_ctrl.fdi.CLASS_NAMES): a
floating surface trails at 0 deg and gives no moment, which is a loss with k = 0."""


class ScenarioError(ValueError):
    """A scenario file or fault specification is invalid."""


@dataclass(frozen=True)
class Fault:
    surface: str
    kind: str
    onset_s: float
    end_s: float = math.inf
    magnitude: float | None = None
    ramp_s: float = 0.0

    def __post_init__(self) -> None:
        where = f"fault on {self.surface!r} ({self.kind})"
        if self.kind not in KINDS:
            raise ScenarioError(f"fault kind {self.kind!r} is not one of {', '.join(KINDS)}")
        if not (math.isfinite(self.onset_s) and self.onset_s >= 0.0):
            raise ScenarioError(f"{where}: `onset_s` must be >= 0, got {self.onset_s!r}")
        if not self.end_s > self.onset_s:
            raise ScenarioError(f"{where}: `end_s` must be > onset_s, got {self.end_s!r}")
        if not (math.isfinite(self.ramp_s) and self.ramp_s >= 0.0):
            raise ScenarioError(f"{where}: `ramp_s` must be >= 0, got {self.ramp_s!r}")
        m = self.magnitude
        if m is not None and not math.isfinite(m):
            raise ScenarioError(f"{where}: `magnitude` must be finite, got {m!r}")
        if self.kind == "loe" and (m is None or not 0.0 <= m <= 1.0):
            raise ScenarioError(
                f"{where}: `magnitude` (fraction lost) must be in [0, 1], got {m!r}")
        if self.kind == "bias" and m is None:
            raise ScenarioError(f"{where}: `magnitude` (bias in degrees) is required")
        if self.ramp_s and self.kind != "loe":
            raise ScenarioError(f"{where}: `ramp_s` applies to kind 'loe' only")

    def effectiveness_at(self, t: float) -> float:
        """A loss's effectiveness at ``t`` [s]: 1 - magnitude * r, with the ramp's fraction
        r = (t - onset_s) / ramp_s held to [0, 1] (1 without a ramp). With the magnitude in
        [0, 1] the result lies in [0, 1] by construction, also in floating point (a
        product of two numbers in [0, 1] rounds into [0, 1]), and it never rises as t
        grows. Before the onset r is 0, so a fault switched on a hair early (the injector
        starts faults at onset_s - 1e-9) begins at exactly 1."""
        m = self.magnitude or 0.0
        if self.ramp_s == 0.0:
            return 1.0 - m
        r = min(1.0, max(0.0, (t - self.onset_s) / self.ramp_s))
        return 1.0 - m * r


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    duration_s: float = 30.0
    controller: dict[str, dict[str, Any]] = field(default_factory=dict)
    faults: tuple[Fault, ...] = ()


class FaultablePlant(Protocol):
    def set_effectiveness(self, surface: str, value: float) -> None: ...
    def set_malfunction(self, surface: str, kind: str, on: bool) -> None: ...
    def set_bias(self, surface: str, bias_deg: float) -> None: ...


class FaultInjector:
    """Applies a scenario's faults to the plant as simulation time passes.

    Call :meth:`apply` once per frame before the plant steps. :meth:`command_override`
    gives, per surface, a position that replaces the controller's command (stuck at a
    given position), or None.
    """

    def __init__(self, faults: Sequence[Fault], surfaces: Sequence[str]) -> None:
        for f in faults:
            if f.surface not in surfaces:
                raise ScenarioError(
                    f"fault on unknown surface {f.surface!r}; surfaces are {', '.join(surfaces)}"
                )
        self.faults = list(faults)
        self.surfaces = tuple(surfaces)
        self._active = [False] * len(faults)
        self._cancelled = [False] * len(faults)
        self._override: dict[str, float] = {}
        self.effectiveness = dict.fromkeys(surfaces, 1.0)
        self.events: list[tuple[float, str]] = []

    def _log(self, t: float, msg: str) -> None:
        self.events.append((t, msg))

    def apply(self, plant: FaultablePlant, t: float,
              positions: Callable[[], Sequence[float]]) -> None:
        """Start and clear the faults due at ``t``. ``positions`` reads the surface positions
        [deg]; it is called only when a stuck fault needs them."""
        eps = 1e-9
        for i, f in enumerate(self.faults):
            on = not self._cancelled[i] and f.onset_s - eps <= t < f.end_s - eps
            if on and f.kind == "loe":
                value = f.effectiveness_at(t)
                if value != self.effectiveness[f.surface]:
                    plant.set_effectiveness(f.surface, value)
                    self.effectiveness[f.surface] = value
            if on and not self._active[i]:
                self._active[i] = True
                self._start(plant, f, t, positions)
            elif not on and self._active[i]:
                self._active[i] = False
                self._clear(plant, f, t)
        now = positions() if self._override else ()
        for s, pos in list(self._override.items()):
            k = self.surfaces.index(s)
            stuck = [f for i, f in enumerate(self.faults)
                     if self._active[i] and f.kind == "stuck" and f.surface == s]
            if stuck and abs(now[k] - pos) < 1e-6:
                plant.set_malfunction(s, "fail_stuck", True)

    def inject(self, fault: Fault) -> None:
        """Add a fault at run time (from the ground station); it starts at the next
        :meth:`apply` at or after its onset."""
        if fault.surface not in self.surfaces:
            raise ScenarioError(f"fault on unknown surface {fault.surface!r}")
        self.faults.append(fault)
        self._active.append(False)
        self._cancelled.append(False)

    def clear_surface(self, surface: str, t: float) -> int:
        """Cancel every fault on ``surface`` that has begun by ``t`` (the next :meth:`apply`
        restores the surface); returns how many."""
        n = 0
        for i, f in enumerate(self.faults):
            if f.surface == surface and not self._cancelled[i] and f.onset_s <= t + 1e-9:
                self._cancelled[i] = True
                n += 1
        return n

    def _start(self, plant: FaultablePlant, f: Fault, t: float,
               positions: Callable[[], Sequence[float]]) -> None:
        if f.kind == "loe":
            self._log(t, f"{f.surface}: loss of effectiveness {100 * (f.magnitude or 0):.0f} %"
                      + (f" over {f.ramp_s:g} s" if f.ramp_s else ""))
        elif f.kind == "stuck":
            if f.magnitude is None:
                plant.set_malfunction(f.surface, "fail_stuck", True)
                pos = positions()[self.surfaces.index(f.surface)]
                self._log(t, f"{f.surface}: stuck at {pos:.3f} deg")
            else:
                self._override[f.surface] = f.magnitude
                self._log(t, f"{f.surface}: stuck at {f.magnitude:.3f} deg")
        elif f.kind == "floating":
            plant.set_malfunction(f.surface, "fail_zero", True)
            self._log(t, f"{f.surface}: floating (trails to 0 deg)")
        elif f.kind == "hardover":
            plant.set_malfunction(f.surface, "fail_hardover", True)
            self._log(t, f"{f.surface}: hard-over")
        elif f.kind == "bias":
            plant.set_bias(f.surface, f.magnitude or 0.0)
            self._log(t, f"{f.surface}: bias {f.magnitude:+.3f} deg")

    def _clear(self, plant: FaultablePlant, f: Fault, t: float) -> None:
        if f.kind == "loe":
            plant.set_effectiveness(f.surface, 1.0)
            self.effectiveness[f.surface] = 1.0
        elif f.kind == "stuck":
            plant.set_malfunction(f.surface, "fail_stuck", False)
            self._override.pop(f.surface, None)
        elif f.kind == "floating":
            plant.set_malfunction(f.surface, "fail_zero", False)
        elif f.kind == "hardover":
            plant.set_malfunction(f.surface, "fail_hardover", False)
        elif f.kind == "bias":
            plant.set_bias(f.surface, 0.0)
        self._log(t, f"{f.surface}: {f.kind} cleared")

    def effectiveness_now(self) -> tuple[float, ...]:
        """Each surface's effectiveness, in surface order."""
        return tuple(self.effectiveness.values())  # keys were made in surface order

    def commands(self, delta_deg: Sequence[float]) -> list[float]:
        """The controller's commands with any stuck-at-position override applied."""
        out = list(delta_deg)
        for s, pos in self._override.items():
            out[self.surfaces.index(s)] = pos
        return out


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
    try:
        return Fault(
            surface=str(raw["surface"]), kind=str(raw["kind"]), onset_s=float(raw["onset_s"]),
            end_s=float(raw.get("end_s", math.inf)),
            magnitude=None if raw.get("magnitude") is None else float(raw["magnitude"]),
            ramp_s=float(raw.get("ramp_s", 0.0)),
        )
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ScenarioError):
            raise ScenarioError(f"{where}: {exc}") from None
        raise ScenarioError(f"{where}: {exc}") from None


def scenario_from_dict(data: dict[str, Any], where: str) -> Scenario:
    allowed = {"name", "description", "duration_s", "controller", "fault"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(unknown)}")
    duration = data.get("duration_s", 30.0)
    if isinstance(duration, bool) or not isinstance(duration, int | float) or not duration > 0:
        raise ScenarioError(f"{where}: `duration_s` must be a number > 0, got {duration!r}")
    ctrl = data.get("controller", {})
    if not isinstance(ctrl, dict) or not all(isinstance(v, dict) for v in ctrl.values()):
        raise ScenarioError(f"{where}: [controller] must hold tables of overrides by section")
    faults = tuple(_fault_from_table(f, f"{where}: fault {i + 1}")
                   for i, f in enumerate(data.get("fault", [])))
    return Scenario(str(data.get("name", where)), str(data.get("description", "")),
                    float(duration), ctrl, faults)


def shipped_scenarios() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("bridge.scenarios").iterdir()
                  if p.name.endswith(".toml"))


def load_scenario(name_or_path: str) -> tuple[Scenario, Path | None]:
    """A shipped scenario by name, or a TOML file by path."""
    path: Path | None = Path(name_or_path)
    assert path is not None
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ScenarioError(f"scenario file not found: {path}")
        text = path.read_text()
        where = str(path)
    else:
        res = resources.files("bridge.scenarios") / f"{name_or_path}.toml"
        if not res.is_file():
            raise ScenarioError(f"unknown scenario {name_or_path!r}; shipped:"
                                f" {', '.join(shipped_scenarios())}, or give a .toml path")
        text = res.read_text()
        where = name_or_path
        path = None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: not valid TOML ({exc})") from None
    return scenario_from_dict(data, where), path
