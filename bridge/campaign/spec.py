"""A campaign file (TOML), checked, and the runs it stands for.

    name = "smoke"
    plant = "jsbsim"              # jsbsim | rigid
    duration_s = 8.0
    rate_hz = 250.0               # control rate
    physics_ratio = 4             # physics steps per control frame
    seed = 1                      # every sampled value derives from it
    mode = "grid"                 # grid: the full product | sample: `count` cases
    count = 100                   # sample only: Latin hypercube over the fault axes

    [variants.normal]             # controller variants: configuration overlays by section
    ftc = { enabled = false }
    [variants.paper-ftc]
    ftc = { enabled = true }

    [faults]
    surfaces = "all"              # or a list of aircraft/x33 surfaces
    kinds = ["loe", "stuck", "floating", "hardover", "bias"]   # "none": no fault
    onset_s = [3.0, 5.0]          # a list, or { min = 3.0, max = 6.0, count = 4 }
    ramp_s = [0.0]                # loe only: the loss grows linearly over ramp_s
    [faults.magnitude]            # per kind; a kind without an entry has one case
    loe = [0.25, 0.5, 1.0]        # fraction of effectiveness lost, in (0, 1]
    bias = [2.0, 5.0]             # degrees
    stuck = [-5.0, 5.0]           # position [deg] within the surface's limits
                                  # (no entry: stuck where it is)

    [disturbance]                 # the paper's eta, its phase sampled per run
    amplitude = 1000.0            # ft*lbf
    phase_rad = { min = 0.0, max = 6.283185307179586 }

    [initial_attitude]            # initial [bank, aoa, beta] [deg], sampled per run
    bank_deg = { min = -0.5, max = 0.5 }

    [healthy]
    runs = 20                     # per variant, for the false-alarm rate

    [recovery]                    # recovered: after onset + settle_s every |error| <=
    settle_s = 5.0                # max_error_deg, and the run did not diverge
    max_error_deg = 1.0
    divergence_deg = 30.0         # diverged: |error| beyond this, or a non-finite state

    [series]                      # time series kept (Parquet) for: failed runs, the
    failed = true                 # worst N by max error after onset, N picked by id
    worst = 5
    sample = 3

A value is either a list or, where a range is allowed, ``{min, max, count}``: ``count``
points from min to max in grid mode; in sample mode a range is drawn from uniformly
(disturbance, initial attitude) or by the Latin hypercube (fault axes). Every fault case
runs under every variant, so variants are compared on the same faults. Errors name the
key, the value and what is allowed (:class:`CampaignError`).
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from bridge.plants.faults import KINDS, Fault, ScenarioError
from x33ftc_ctrl.aircraft import load_vehicle
from x33ftc_ctrl.config import Config, ConfigError
from x33ftc_ctrl.vehicle import Vehicle

PLANT_KINDS = {"jsbsim": KINDS, "rigid": ("loe",)}
"""Fault kinds each plant applies (the rigid plant has effectiveness only)."""
MAGNITUDE_KINDS = ("loe", "bias", "stuck")
TOP_KEYS = {"name", "description", "plant", "duration_s", "rate_hz", "physics_ratio", "seed",
            "mode", "count", "variants", "faults", "disturbance", "initial_attitude", "healthy",
            "recovery", "series"}
SECTION_KEYS = {
    "faults": {"surfaces", "kinds", "onset_s", "ramp_s", "magnitude"},
    "disturbance": {"amplitude", "phase_rad"},
    "initial_attitude": {"bank_deg", "aoa_deg", "beta_deg"},
    "healthy": {"runs"},
    "recovery": {"settle_s", "max_error_deg", "divergence_deg"},
    "series": {"failed", "worst", "sample"},
}


class CampaignError(ValueError):
    """A campaign file is invalid (the message names the key, the value, what is allowed)."""


@dataclass(frozen=True)
class RunSpec:
    """Everything one run depends on: plain values only, so it travels to any worker."""

    campaign: str
    plant: str
    duration_s: float
    rate_hz: float
    physics_ratio: int
    variant: str
    overlay_json: str
    """The variant's configuration overlay (canonical JSON)."""
    surface: str
    """'' for a healthy run."""
    kind: str
    """A fault kind, or 'none'."""
    magnitude: float | None
    onset_s: float
    """The fault's onset (0 for a healthy run, whose whole run counts as before onset)."""
    ramp_s: float
    eta_amplitude: float
    eta_phase_rad: float
    gamma0_deg: tuple[float, float, float]
    settle_s: float
    max_error_deg: float
    divergence_deg: float
    seed: int
    healthy: bool
    """One of the healthy runs (its whole run after the arm time counts for false alarms)."""

    def fault(self) -> Fault | None:
        if self.kind == "none":
            return None
        return Fault(self.surface, self.kind, self.onset_s, magnitude=self.magnitude,
                     ramp_s=self.ramp_s)

    def overlay(self) -> dict[str, dict[str, Any]]:
        out: dict[str, dict[str, Any]] = json.loads(self.overlay_json)
        return out

    def run_id(self, versions: dict[str, str]) -> str:
        """A hash of the resolved parameters (seed included) and the code and aircraft
        versions: the same id gives the same result on any engine and any worker count."""
        blob = json.dumps({"run": asdict(self), "versions": versions}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Campaign:
    name: str
    description: str
    raw: dict[str, Any]
    """The file as parsed (recorded in campaign.json; its hash guards a resumed DIR)."""
    runs: tuple[RunSpec, ...]
    series_failed: bool
    series_worst: int
    series_sample: int

    def spec_hash(self) -> str:
        return hashlib.sha256(json.dumps(self.raw, sort_keys=True).encode()).hexdigest()[:16]


# -- reading -----------------------------------------------------------------------------------

def shipped_campaigns() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("bridge.campaigns").iterdir()
                  if p.name.endswith(".toml"))


def load_campaign(name_or_path: str, vehicle: Vehicle | None = None) -> Campaign:
    """A shipped campaign by name, or a TOML file by path, checked and expanded."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise CampaignError(f"campaign file not found: {path}")
        text, where = path.read_text(), str(path)
    else:
        res = resources.files("bridge.campaigns") / f"{name_or_path}.toml"
        if not res.is_file():
            raise CampaignError(f"unknown campaign {name_or_path!r}; shipped:"
                                f" {', '.join(shipped_campaigns())}, or give a .toml path")
        text, where = res.read_text(), name_or_path
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{where}: not valid TOML ({exc})") from None
    return campaign_from_dict(raw, where, vehicle)


def campaign_from_dict(raw: dict[str, Any], where: str,
                       vehicle: Vehicle | None = None) -> Campaign:
    v = vehicle or load_vehicle()
    _keys(raw, TOP_KEYS, where)
    for sec, keys in SECTION_KEYS.items():
        if sec in raw:
            if not isinstance(raw[sec], dict):
                raise CampaignError(f"{where}: [{sec}] must be a table, got {raw[sec]!r}")
            _keys(raw[sec], keys, f"{where}: [{sec}]")
    name = str(raw.get("name", Path(where).stem))
    plant = raw.get("plant", "jsbsim")
    if plant not in PLANT_KINDS:
        raise CampaignError(f"{where}: `plant` = {plant!r}; allowed: jsbsim, rigid")
    duration = _number(raw, "duration_s", 30.0, where, lo=0.0, lo_open=True)
    rate = _number(raw, "rate_hz", 250.0, where, lo=0.0, lo_open=True, hi=10000.0)
    ratio = raw.get("physics_ratio", 4)
    if isinstance(ratio, bool) or not isinstance(ratio, int) or ratio < 1:
        raise CampaignError(f"{where}: `physics_ratio` = {ratio!r}; allowed: an integer >= 1")
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CampaignError(f"{where}: `seed` = {seed!r}; allowed: an integer >= 0")
    mode = raw.get("mode", "grid")
    if mode not in ("grid", "sample"):
        raise CampaignError(f"{where}: `mode` = {mode!r}; allowed: grid, sample")
    count = raw.get("count")
    if mode == "sample":
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise CampaignError(f"{where}: `count` = {count!r}; allowed: an integer >= 1"
                                " (mode = \"sample\" needs it)")
    elif count is not None:
        raise CampaignError(f"{where}: `count` applies to mode = \"sample\" only")
    variants = _variants(raw.get("variants", {"normal": {"ftc": {"enabled": False}}}), where)

    fsec = raw.get("faults", {})
    surfaces = _surfaces(fsec.get("surfaces", "all"), v, f"{where}: [faults] surfaces")
    kinds = _kinds(fsec.get("kinds", ["loe"]), plant, f"{where}: [faults] kinds")
    onsets = _axis(fsec.get("onset_s", [10.0]), mode, f"{where}: [faults] onset_s",
                   lo=0.0, hi=duration, hi_open=True)
    ramps = _axis(fsec.get("ramp_s", [0.0]), mode, f"{where}: [faults] ramp_s", lo=0.0)
    mags_raw = fsec.get("magnitude", {})
    if not isinstance(mags_raw, dict):
        raise CampaignError(f"{where}: [faults.magnitude] must be a table by kind")
    _keys(mags_raw, set(MAGNITUDE_KINDS), f"{where}: [faults.magnitude]")
    mags: dict[str, Axis] = {}
    for kind, spec in mags_raw.items():
        w = f"{where}: [faults.magnitude] {kind}"
        if kind == "loe":
            mags[kind] = _axis(spec, mode, w, lo=0.0, hi=1.0, lo_open=True)
        elif kind == "bias":
            mags[kind] = _axis(spec, mode, w, lo=-30.0, hi=30.0)
        else:
            lim = min(min(abs(s.min_deg), abs(s.max_deg)) for s in v.surfaces
                      if s.name in surfaces)
            mags[kind] = _axis(spec, mode, w, lo=-lim, hi=lim)
    if "loe" in kinds and "loe" not in mags:
        raise CampaignError(f"{where}: [faults.magnitude] loe is required when kinds has"
                            " \"loe\" (the fraction lost)")
    if "bias" in kinds and "bias" not in mags:
        raise CampaignError(f"{where}: [faults.magnitude] bias is required when kinds has"
                            " \"bias\" (degrees)")

    dsec = raw.get("disturbance", {})
    amplitude = _number(dsec, "amplitude", 1.0e3, f"{where}: [disturbance]", lo=0.0)
    phase = _draw(dsec.get("phase_rad", 0.0), f"{where}: [disturbance] phase_rad")
    asec = raw.get("initial_attitude", {})
    attitude = [_draw(asec.get(k, 0.0), f"{where}: [initial_attitude] {k}", lim=20.0)
                for k in ("bank_deg", "aoa_deg", "beta_deg")]
    hsec = raw.get("healthy", {})
    healthy_runs = hsec.get("runs", 0)
    if isinstance(healthy_runs, bool) or not isinstance(healthy_runs, int) or healthy_runs < 0:
        raise CampaignError(f"{where}: [healthy] runs = {healthy_runs!r}; allowed: an integer"
                            " >= 0")
    rsec = raw.get("recovery", {})
    settle = _number(rsec, "settle_s", 5.0, f"{where}: [recovery]", lo=0.0)
    max_err = _number(rsec, "max_error_deg", 1.0, f"{where}: [recovery]", lo=0.0, lo_open=True)
    diverge = _number(rsec, "divergence_deg", 30.0, f"{where}: [recovery]", lo=max_err,
                      lo_open=True)
    ssec = raw.get("series", {})
    failed = ssec.get("failed", True)
    if not isinstance(failed, bool):
        raise CampaignError(f"{where}: [series] failed = {failed!r}; allowed: true, false")
    worst, sample = (ssec.get(k, 0) for k in ("worst", "sample"))
    for k, val in (("worst", worst), ("sample", sample)):
        if isinstance(val, bool) or not isinstance(val, int) or val < 0:
            raise CampaignError(f"{where}: [series] {k} = {val!r}; allowed: an integer >= 0")

    faults = _fault_cases(mode, count, surfaces, kinds, onsets, ramps, mags, seed)
    if not faults and healthy_runs == 0:
        raise CampaignError(f"{where}: the campaign has no run (no fault case and"
                            " [healthy] runs = 0)")
    common = {"campaign": name, "plant": plant, "duration_s": duration, "rate_hz": rate,
              "physics_ratio": ratio, "eta_amplitude": amplitude, "settle_s": settle,
              "max_error_deg": max_err, "divergence_deg": diverge}
    rng = np.random.default_rng([seed, 1])
    runs: list[RunSpec] = []
    cases = [(f, False) for f in faults] + [(None, True)] * healthy_runs
    for i, (case, healthy) in enumerate(cases):
        eta_phase = phase.sample(rng)
        g0 = (attitude[0].sample(rng), attitude[1].sample(rng), attitude[2].sample(rng))
        run_seed = int(np.random.default_rng([seed, 2, i]).integers(2**31))
        for vname, overlay in variants.items():
            if case is None:
                surf, kind, mag, onset, ramp = "", "none", None, 0.0, 0.0
            else:
                surf, kind, mag, onset, ramp = case
            runs.append(RunSpec(
                **common, variant=vname, overlay_json=json.dumps(overlay, sort_keys=True),
                surface=surf, kind=kind, magnitude=mag, onset_s=onset, ramp_s=ramp,
                eta_phase_rad=eta_phase, gamma0_deg=g0, seed=run_seed, healthy=healthy))
    # every variant must be a valid configuration at this rate
    for vname, overlay in variants.items():
        try:
            Config().with_overrides(controller={"rate_hz": rate}).with_overrides(**overlay)
        except ConfigError as exc:
            raise CampaignError(f"{where}: [variants.{vname}]: {exc}") from None
    for r in runs:
        try:
            r.fault()
        except ScenarioError as exc:
            raise CampaignError(f"{where}: [faults]: {exc}") from None
    return Campaign(name, str(raw.get("description", "")), raw, tuple(runs), failed,
                    int(worst), int(sample))


# -- axes --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Axis:
    """A fault axis: its grid values, and in sample mode the interval it is drawn from
    (None: pick among the values)."""

    values: tuple[float, ...]
    interval: tuple[float, float] | None = None

    def at(self, u: float) -> float:
        """The value at quantile ``u`` in [0, 1) (sample mode)."""
        if self.interval is not None:
            lo, hi = self.interval
            return lo + u * (hi - lo)
        return self.values[min(int(u * len(self.values)), len(self.values) - 1)]


@dataclass(frozen=True)
class Draw:
    """A value sampled per run: fixed, or uniform in [lo, hi]."""

    lo: float
    hi: float

    def sample(self, rng: np.random.Generator) -> float:
        return self.lo if self.lo == self.hi else float(rng.uniform(self.lo, self.hi))


def _keys(table: dict[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise CampaignError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed:"
                            f" {', '.join(sorted(allowed))}")


def _is_num(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _number(table: dict[str, Any], key: str, default: float, where: str, lo: float = -math.inf,
            hi: float = math.inf, lo_open: bool = False) -> float:
    x = table.get(key, default)
    ok = _is_num(x) and (x > lo if lo_open else x >= lo) and x <= hi
    if not ok:
        lo_s = f"> {lo:g}" if lo_open else f">= {lo:g}"
        rng = lo_s if hi == math.inf else f"{lo_s} and <= {hi:g}"
        raise CampaignError(f"{where}: `{key}` = {x!r}; allowed: a number {rng}")
    return float(x)


def _check_range(x: float, where: str, lo: float, hi: float, lo_open: bool,
                 hi_open: bool) -> None:
    bad = x < lo or x > hi or (lo_open and x == lo) or (hi_open and x == hi)
    if bad:
        left, right = ("(" if lo_open else "["), (")" if hi_open else "]")
        raise CampaignError(f"{where}: {x!r} is out of range; allowed: {left}{lo:g}, {hi:g}"
                            f"{right}")


def _axis(spec: Any, mode: str, where: str, lo: float = -math.inf, hi: float = math.inf,
          lo_open: bool = False, hi_open: bool = False) -> Axis:
    if isinstance(spec, list):
        if not spec:
            raise CampaignError(f"{where}: the axis is empty; give at least one value")
        for x in spec:
            if not _is_num(x):
                raise CampaignError(f"{where}: {x!r} is not a finite number")
            _check_range(float(x), where, lo, hi, lo_open, hi_open)
        return Axis(tuple(float(x) for x in spec))
    if isinstance(spec, dict):
        _keys(spec, {"min", "max", "count"}, where)
        a: Any = spec.get("min")
        b: Any = spec.get("max")
        n: Any = spec.get("count")
        if not (_is_num(a) and _is_num(b) and a <= b):
            raise CampaignError(f"{where}: a range needs numbers min <= max, got {spec!r}")
        _check_range(float(a), where, lo, hi, lo_open, hi_open)
        _check_range(float(b), where, lo, hi, lo_open, hi_open)
        if mode == "grid":
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise CampaignError(f"{where}: `count` = {n!r}; allowed: an integer >= 1 (a"
                                    " range in grid mode)")
            return Axis(tuple(float(x) for x in np.linspace(a, b, n)))
        return Axis((float(a),), (float(a), float(b)))
    if _is_num(spec):
        _check_range(float(spec), where, lo, hi, lo_open, hi_open)
        return Axis((float(spec),))
    raise CampaignError(f"{where}: {spec!r}; allowed: a list of numbers or"
                        " {min, max, count}")


def _draw(spec: Any, where: str, lim: float = math.inf) -> Draw:
    if _is_num(spec):
        _check_range(float(spec), where, -lim, lim, False, False)
        return Draw(float(spec), float(spec))
    if isinstance(spec, dict):
        _keys(spec, {"min", "max"}, where)
        a: Any = spec.get("min")
        b: Any = spec.get("max")
        if _is_num(a) and _is_num(b) and a <= b:
            _check_range(float(a), where, -lim, lim, False, False)
            _check_range(float(b), where, -lim, lim, False, False)
            return Draw(float(a), float(b))
    raise CampaignError(f"{where}: {spec!r}; allowed: a number or {{min, max}} (min <= max)")


def _surfaces(spec: Any, v: Vehicle, where: str) -> tuple[str, ...]:
    names = v.surface_names
    if spec == "all":
        return names
    if not isinstance(spec, list) or not spec:
        raise CampaignError(f"{where}: {spec!r}; allowed: \"all\" or a non-empty list of"
                            f" {', '.join(names)}")
    for s in spec:
        if s not in names:
            raise CampaignError(f"{where}: unknown surface {s!r}; surfaces are"
                                f" {', '.join(names)}")
    return tuple(spec)


def _kinds(spec: Any, plant: str, where: str) -> tuple[str, ...]:
    allowed = (*PLANT_KINDS[plant], "none")
    if not isinstance(spec, list) or not spec:
        raise CampaignError(f"{where}: {spec!r}; allowed: a non-empty list of"
                            f" {', '.join(allowed)}")
    for k in spec:
        if k not in allowed:
            raise CampaignError(f"{where}: {k!r} is not a fault kind the {plant} plant has;"
                                f" allowed: {', '.join(allowed)}")
    return tuple(spec)


FaultCase = tuple[str, str, float | None, float, float]
"""(surface, kind, magnitude, onset_s, ramp_s)."""


def _fault_cases(mode: str, count: int | None, surfaces: tuple[str, ...],
                 kinds: tuple[str, ...], onsets: Axis, ramps: Axis, mags: dict[str, Axis],
                 seed: int) -> list[FaultCase]:
    def one(surf: str, kind: str, mag: float | None, onset: float, ramp: float) -> FaultCase:
        if kind == "none":
            return ("", "none", None, onset, 0.0)
        return (surf, kind, mag, onset, ramp if kind == "loe" else 0.0)

    if mode == "grid":
        out: list[FaultCase] = []
        for kind in kinds:
            ks: tuple[str, ...] = ("",) if kind == "none" else surfaces
            mvals: tuple[float | None, ...] = mags[kind].values if kind in mags else (None,)
            rvals = ramps.values if kind == "loe" else (0.0,)
            for surf in ks:
                for mag in mvals:
                    for onset in onsets.values:
                        for ramp in rvals:
                            out.append(one(surf, kind, mag, onset, ramp))
        return out
    # sample: Latin hypercube over (surface, kind, magnitude, onset, ramp), seeded
    from scipy.stats import qmc

    assert count is not None
    u = qmc.LatinHypercube(d=5, seed=np.random.default_rng([seed, 0])).random(count)
    out = []
    for row in u:
        surf = surfaces[min(int(row[0] * len(surfaces)), len(surfaces) - 1)]
        kind = kinds[min(int(row[1] * len(kinds)), len(kinds) - 1)]
        mag = mags[kind].at(float(row[2])) if kind in mags else None
        out.append(one(surf, kind, mag, onsets.at(float(row[3])), ramps.at(float(row[4]))))
    return out


def _variants(spec: Any, where: str) -> dict[str, dict[str, dict[str, Any]]]:
    if not isinstance(spec, dict) or not spec:
        raise CampaignError(f"{where}: [variants] must name at least one variant, each a"
                            " table of configuration overlays by section")
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name, overlay in spec.items():
        if not isinstance(overlay, dict) or not all(isinstance(x, dict)
                                                    for x in overlay.values()):
            raise CampaignError(f"{where}: [variants.{name}] must hold tables of overrides"
                                " by section, e.g. ftc = {{ enabled = true }}")
        out[str(name)] = overlay
    return out
