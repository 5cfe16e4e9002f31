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

    initial_condition = "entry"   # aircraft/x33/<name>.xml; [profile] and [condition]:
                                  # the command profile and the flight condition drawn per
                                  # run (bridge.campaign.manoeuvre)

    sensors = ["ideal", "navigation"]   # `sensors`, [link] and [sensor_faults]: the sensor
                                  # profiles, the link's delay and the sensor faults
                                  # (bridge.campaign.sensor_axes)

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
import tomllib
from collections.abc import Callable
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from bridge.campaign.axes import (
    PLANT_KINDS,
    Axis,
    CampaignError,
    axis,
    check_keys,
    draw,
    fault_cases,
    fault_kinds,
    fault_surfaces,
    number,
    variants_table,
)
from bridge.campaign.manoeuvre import (
    ManoeuvreError,
    draw_condition,
    draw_profile,
    parse_condition,
    parse_profile,
)
from bridge.campaign.sensor_axes import RIG_KEYS, rig_axes, rig_name, sensor_fault_cases
from bridge.plants.faults import BIAS_LIMIT_DEG, Fault, ScenarioError
from bridge.scenarios import initial_conditions
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.law.controller import check_profile
from x33ftc_ctrl.law.vehicle import Vehicle

MAGNITUDE_KINDS = ("loe", "bias", "stuck")
TOP_KEYS = {"name", "description", "plant", "duration_s", "rate_hz", "physics_ratio", "seed",
            "mode", "count", "variants", "faults", "disturbance", "initial_attitude", "healthy",
            "recovery", "series", "initial_condition", "profile", "condition", *RIG_KEYS}
SECTION_KEYS = {
    "faults": {"surfaces", "kinds", "onset_s", "ramp_s", "magnitude"},
    "disturbance": {"amplitude", "phase_rad"},
    "initial_attitude": {"bank_deg", "aoa_deg", "beta_deg"},
    "healthy": {"runs"},
    "recovery": {"settle_s", "max_error_deg", "divergence_deg"},
    "series": {"failed", "worst", "sample"},
}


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
    initial_condition: str = "reentry"
    command_json: str = ""
    """The run's drawn command profile, a [command] overlay (canonical JSON; "" none)."""
    profile_reversals: int = -1
    """The drawn profile: its bank reversals (-1: no profile), |bank| and ramp rate."""
    profile_bank_deg: float | None = None
    profile_rate_deg_s: float | None = None
    alt0_m: float | None = None
    """The drawn initial altitude and airspeed (None: the initial-condition file's)."""
    vt0_m_s: float | None = None
    base_variant: str = ""
    """The variant of the file ("" : ``variant``); ``variant`` adds the profile and the
    delay when a campaign has several (bridge.campaign.sensor_axes)."""
    sensors: str = "ideal"
    """The sensor profile flown (its noise seed is ``seed``)."""
    link_frames: int = 0
    """The link's delay each way [frames], its jitter and its loss."""
    link_jitter: int = 0
    link_loss: float = 0.0

    def fault(self) -> Fault | None:
        if self.kind == "none":
            return None
        return Fault(self.surface, self.kind, self.onset_s, magnitude=self.magnitude,
                     ramp_s=self.ramp_s)

    def overlay(self) -> dict[str, dict[str, Any]]:
        """The variant's overlay, and over its [command] the run's drawn profile."""
        out: dict[str, dict[str, Any]] = json.loads(self.overlay_json)
        if self.command_json:
            out["command"] = {**out.get("command", {}), **json.loads(self.command_json)}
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
    return sorted(p.name[:-5] for p in resources.files("bridge.campaign.shipped").iterdir()
                  if p.name.endswith(".toml"))


def load_campaign(name_or_path: str, vehicle: Vehicle | None = None,
                  announce: Callable[[int], None] | None = None) -> Campaign:
    """A shipped campaign by name, or a TOML file by path, checked and expanded. A shipped
    name always means the shipped campaign, whatever the working folder holds."""
    if name_or_path in shipped_campaigns():
        res = resources.files("bridge.campaign.shipped") / f"{name_or_path}.toml"
        text, where = res.read_text(), name_or_path
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise CampaignError(f"unknown campaign {name_or_path!r}"
                                f"{' (a folder)' if path.is_dir() else ''}; shipped:"
                                f" {', '.join(shipped_campaigns())}, or give a .toml file"
                                " that exists")
        try:
            text, where = path.read_text(), str(path)
        except (OSError, UnicodeDecodeError) as exc:
            raise CampaignError(f"campaign file {path}: cannot be read ({exc})") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{where}: not valid TOML ({exc})") from None
    return campaign_from_dict(raw, where, vehicle, announce)


MAX_RUNS = 200_000
"""The most runs one campaign may plan: about 6 hours at the 10 runs/s of two workers
(docs/benchmarks.md), and some 0.5 GB of run records; a larger study is several campaigns."""


def _check_size(planned: int, n_cases: int, healthy: int, per_case: int,
                where: str) -> None:
    if planned > MAX_RUNS:
        raise CampaignError(
            f"{where}: the campaign plans {planned:,} runs ({n_cases:,} fault cases and"
            f" {healthy:,} healthy runs, each under {per_case:,} variant and rig"
            f" combinations); allowed: at most {MAX_RUNS:,} in one campaign (shrink an axis,"
            " use mode = \"sample\" with a `count`, or split the study)")


def campaign_from_dict(raw: dict[str, Any], where: str,
                       vehicle: Vehicle | None = None,
                       announce: Callable[[int], None] | None = None) -> Campaign:
    """The campaign ``raw`` describes, checked and expanded into its runs. ``announce`` is
    told the number of runs planned before any is built (and a size past :data:`MAX_RUNS`
    is refused before anything is built)."""
    v = vehicle or load_vehicle()
    check_keys(raw, TOP_KEYS, where)
    for sec, keys in SECTION_KEYS.items():
        if sec in raw:
            if not isinstance(raw[sec], dict):
                raise CampaignError(f"{where}: [{sec}] must be a table, got {raw[sec]!r}")
            check_keys(raw[sec], keys, f"{where}: [{sec}]")
    name = str(raw.get("name", Path(where).stem))
    plant = raw.get("plant", "jsbsim")
    if plant not in PLANT_KINDS:
        raise CampaignError(f"{where}: `plant` = {plant!r}; allowed: jsbsim, rigid")
    duration = number(raw, "duration_s", 30.0, where, lo=0.0, lo_open=True)
    rate = number(raw, "rate_hz", 250.0, where, lo=0.0, lo_open=True, hi=10000.0)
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
    variants = variants_table(raw.get("variants", {"normal": {"ftc": {"enabled": False}}}), where)

    fsec = raw.get("faults", {})
    surfaces = fault_surfaces(fsec.get("surfaces", "all"), v, f"{where}: [faults] surfaces")
    kinds = fault_kinds(fsec.get("kinds", ["loe"]), plant, f"{where}: [faults] kinds")
    onsets = axis(fsec.get("onset_s", [10.0]), mode, f"{where}: [faults] onset_s",
                   lo=0.0, hi=duration, hi_open=True)
    ramps = axis(fsec.get("ramp_s", [0.0]), mode, f"{where}: [faults] ramp_s", lo=0.0)
    mags_raw = fsec.get("magnitude", {})
    if not isinstance(mags_raw, dict):
        raise CampaignError(f"{where}: [faults.magnitude] must be a table by kind")
    check_keys(mags_raw, set(MAGNITUDE_KINDS), f"{where}: [faults.magnitude]")
    mags: dict[str, Axis] = {}
    for kind, spec in mags_raw.items():
        w = f"{where}: [faults.magnitude] {kind}"
        if kind == "loe":
            mags[kind] = axis(spec, mode, w, lo=0.0, hi=1.0, lo_open=True)
        elif kind == "bias":
            mags[kind] = axis(spec, mode, w, lo=-BIAS_LIMIT_DEG, hi=BIAS_LIMIT_DEG)
        else:
            lim = min(min(abs(s.min_deg), abs(s.max_deg)) for s in v.surfaces
                      if s.name in surfaces)
            mags[kind] = axis(spec, mode, w, lo=-lim, hi=lim)
    if "loe" in kinds and "loe" not in mags:
        raise CampaignError(f"{where}: [faults.magnitude] loe is required when kinds has"
                            " \"loe\" (the fraction lost)")
    if "bias" in kinds and "bias" not in mags:
        raise CampaignError(f"{where}: [faults.magnitude] bias is required when kinds has"
                            " \"bias\" (degrees)")

    dsec = raw.get("disturbance", {})
    amplitude = number(dsec, "amplitude", 1.0e3, f"{where}: [disturbance]", lo=0.0)
    phase = draw(dsec.get("phase_rad", 0.0), f"{where}: [disturbance] phase_rad")
    asec = raw.get("initial_attitude", {})
    attitude = [draw(asec.get(k, 0.0), f"{where}: [initial_attitude] {k}", lim=20.0)
                for k in ("bank_deg", "aoa_deg", "beta_deg")]
    hsec = raw.get("healthy", {})
    healthy_runs = hsec.get("runs", 0)
    if isinstance(healthy_runs, bool) or not isinstance(healthy_runs, int) or healthy_runs < 0:
        raise CampaignError(f"{where}: [healthy] runs = {healthy_runs!r}; allowed: an integer"
                            " >= 0")
    rsec = raw.get("recovery", {})
    settle = number(rsec, "settle_s", 5.0, f"{where}: [recovery]", lo=0.0)
    max_err = number(rsec, "max_error_deg", 1.0, f"{where}: [recovery]", lo=0.0, lo_open=True)
    diverge = number(rsec, "divergence_deg", 30.0, f"{where}: [recovery]", lo=max_err,
                      lo_open=True)
    ssec = raw.get("series", {})
    failed = ssec.get("failed", True)
    if not isinstance(failed, bool):
        raise CampaignError(f"{where}: [series] failed = {failed!r}; allowed: true, false")
    worst, sample = (ssec.get(k, 0) for k in ("worst", "sample"))
    for k, val in (("worst", worst), ("sample", sample)):
        if isinstance(val, bool) or not isinstance(val, int) or val < 0:
            raise CampaignError(f"{where}: [series] {k} = {val!r}; allowed: an integer >= 0")

    ic = raw.get("initial_condition", "reentry")
    if ic not in initial_conditions():
        raise CampaignError(f"{where}: `initial_condition` = {ic!r}; allowed:"
                            f" {', '.join(initial_conditions())}")
    try:
        prof = parse_profile(raw.get("profile"), where)
        cond = parse_condition(raw.get("condition"), where)
    except ManoeuvreError as exc:
        raise CampaignError(str(exc)) from None
    if plant != "jsbsim" and (prof is not None or cond is not None or ic != "reentry"):
        raise CampaignError(f"{where}: [profile], [condition] and `initial_condition` need"
                            " plant = \"jsbsim\" (the rigid plant has one frozen flight point)")

    rigs, jitter, loss = rig_axes(raw, plant, where)
    if mode == "grid":
        n_faults = sum((1 if k == "none" else len(surfaces))
                       * (len(mags[k].values) if k in mags else 1)
                       * len(onsets.values) * (len(ramps.values) if k == "loe" else 1)
                       for k in kinds)
    else:
        n_faults = int(count or 0)
    per_case = len(variants) * len(rigs)
    _check_size((n_faults + healthy_runs) * per_case, n_faults, healthy_runs, per_case, where)
    sensor_cases = sensor_fault_cases(raw.get("sensor_faults"), mode, duration, plant, where)
    planned = (n_faults + len(sensor_cases) + healthy_runs) * per_case
    _check_size(planned, n_faults + len(sensor_cases), healthy_runs, per_case, where)
    if announce is not None:
        announce(planned)
    faults = fault_cases(mode, count, surfaces, kinds, onsets, ramps, mags, seed)
    faults += sensor_cases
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
        mrng = np.random.default_rng([seed, 3, i])
        drawn = draw_profile(prof, mrng, duration) if prof is not None else None
        alt0, vt0 = draw_condition(cond, mrng)
        extra: dict[str, Any] = {"initial_condition": ic, "alt0_m": alt0, "vt0_m_s": vt0}
        if drawn is not None:
            extra.update(command_json=json.dumps(drawn.command, sort_keys=True),
                         profile_reversals=drawn.reversals, profile_bank_deg=drawn.bank_deg,
                         profile_rate_deg_s=drawn.rate_deg_s)
        for vname, overlay in variants.items():
            if case is None:
                surf, kind, mag, onset, ramp = "", "none", None, 0.0, 0.0
            else:
                surf, kind, mag, onset, ramp = case
            for rig in rigs:
                runs.append(RunSpec(
                    **common, variant=rig_name(vname, rig, rigs),
                    overlay_json=json.dumps(overlay, sort_keys=True),
                    surface=surf, kind=kind, magnitude=mag, onset_s=onset, ramp_s=ramp,
                    eta_phase_rad=eta_phase, gamma0_deg=g0, seed=run_seed, healthy=healthy,
                    **extra, base_variant=vname, sensors=rig[0], link_frames=rig[1],
                    link_jitter=jitter, link_loss=loss))
    # every variant must be a valid configuration at this rate
    for vname, overlay in variants.items():
        try:
            Config().with_overrides(controller={"rate_hz": rate}).with_overrides(**overlay)
        except ConfigError as exc:
            raise CampaignError(f"{where}: [variants.{vname}]: {exc}") from None
    checked: set[tuple[str, str]] = set()
    for r in runs:
        try:
            r.fault()
        except ScenarioError as exc:
            raise CampaignError(f"{where}: [faults]: {exc}") from None
        if r.command_json and (r.variant, r.command_json) not in checked:
            checked.add((r.variant, r.command_json))
            try:  # every drawn profile is a profile the controller takes
                cfg = Config().with_overrides(controller={"rate_hz": rate}).with_overrides(
                    **r.overlay())
                check_profile(cfg, v)
            except ConfigError as exc:
                raise CampaignError(f"{where}: [profile] (drawn for variant {r.variant}):"
                                    f" {exc}") from None
    return Campaign(name, str(raw.get("description", "")), raw, tuple(runs), failed,
                    int(worst), int(sample))


__all__ = ["PLANT_KINDS", "Campaign", "CampaignError", "RunSpec", "campaign_from_dict",
           "load_campaign", "shipped_campaigns"]
