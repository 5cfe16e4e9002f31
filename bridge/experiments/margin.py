"""``x33-sitl experiment delay-margin``: the largest link delay each controller holds.

For each controller (delta_N, the paper's delta_F, the reconfiguring one with WLS from
the start and with the pseudo-inverse until it holds a surface) the healthy paper case
(30 s, the paper's disturbance, the reentry condition, ideal sensors unless ``--sensors``;
with ``--fault`` the paper's fault, the right body flap losing 50 % at 10 s) is flown in
process through the link model of :mod:`bridge.flight.link` with the same delay each way,
d whole frames, no jitter or loss. The run holds at d when nothing diverges, the true
attitude stays within ``max_error_deg`` (1 deg) of the command on every axis after
``settle_s`` (5 s), and, with the default criterion ``"actuators"``, the loop has not
settled into a limit cycle on the rate limits: over the flight's last ``steady_s``
(10 s; from ``settle_s`` in a shorter flight) the commanded surfaces move at their rate
limit in fewer than ``max_at_limit`` (1 %) of the surface-frames, the bound the
actuator figures use. Near its linear margin a loop oscillates with growing amplitude until the rate
limits clip it: the oscillation then stays bounded, often under 1 deg, with the surfaces
slewing at their limits most of the time, a loop no engineer would call stable; the
criterion ``"attitude"`` (the error alone, the form before) counts those delays as held.
The margin is the largest d that holds, found by bisection between 0 and ``max_frames``
(each d's run is deterministic, and the error grows with d over the range searched; the
table lists every d flown, so a non-monotone case would show). Written to
``margin.json`` and printed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

from bridge.experiments.loop import build_case, fly
from bridge.files import write_json
from bridge.flight.link import LinkSpec
from bridge.flight.record import Flight, Sensors
from bridge.flight.run_metrics import RunMetrics
from bridge.flight.spec import PAPER_FAULT
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.controller import NonFiniteMeasurementError
from x33ftc_ctrl.law.kinematics import KinematicsSingularError

CONTROLLERS: dict[str, tuple[dict[str, dict[str, Any]], bool]] = {
    "delta_N": ({}, False),
    "delta_F": ({}, True),
    "reconfiguring": ({"controller": {"reconfigure": True, "allocation": "wls"},
                       "ftc": {"enabled": False}}, False),
    "reconfiguring_pinv": ({"controller": {"reconfigure": True}, "ftc": {"enabled": False}},
                           False),
}
"""``reconfiguring``: WLS from the first frame; ``reconfiguring_pinv``: the pseudo-inverse
until a surface is held, then WLS (``controller.reconfigure`` with the default allocation).
Both without the paper's compensation, as the faults experiment and the campaigns fly the
reconfiguring controller (with it, after the paper's fault, WLS from the start holds 16
frames, 17 under the error bound alone)."""


CRITERIA = ("actuators", "attitude")
"""How a delay is held: ``actuators`` (the default) the error bound and no limit cycle on
the rate limits; ``attitude`` the error bound alone."""


class Flown(NamedTuple):
    error_deg: float
    """The largest true |error| after ``settle_s`` (inf on divergence)."""
    alarm_s: float | None
    at_limit: float
    """The fraction of surface-frames commanded at the rate limit over the last
    ``steady_s`` (1 on divergence)."""


def worst_error(cfg: Config, ftc: bool, frames: int, duration_s: float, sensors: str,
                settle_s: float = 5.0, fault: bool = False, steady_s: float = 10.0
                ) -> Flown:
    """One case flown with a delay of ``frames`` each way; ``fault``: with the paper's
    fault."""
    vehicle = load_vehicle()
    spec = Flight(duration_s=duration_s, sensors=Sensors(sensors),
                  link=LinkSpec(down_frames=frames, up_frames=frames),
                  faults=(PAPER_FAULT,) if fault else ())
    ccfg, ctrl, plant, inj = build_case(cfg, spec, vehicle, ftc)
    m = RunMetrics(0.0, ccfg.fdo.arm_time_s, settle_s, 1.0, 90.0, vehicle.surface_names,
                   truth=True,
                   rate_limits_deg_s=[s.rate_limit_deg_s for s in vehicle.surfaces],
                   activity_from_s=max(settle_s, duration_s - steady_s))
    n = round(duration_s * ccfg.controller.rate_hz)
    try:
        fly(ctrl, plant, inj, n, spec.physics_ratio, [m], link=spec.link)
    except (NonFiniteMeasurementError, KinematicsSingularError):
        return Flown(float("inf"), ctrl.detection_time_s, 1.0)
    if m.diverged:
        return Flown(float("inf"), ctrl.detection_time_s, 1.0)
    at_limit = m.row(ctrl.detection_time_s)["cmd_at_rate_limit"]
    return Flown(max(m.settled_peak), ctrl.detection_time_s,
                 1.0 if at_limit is None else float(at_limit))


def delay_margin(base: Config, out: Path, duration_s: float = 30.0, sensors: str = "ideal",
                 max_frames: int = 64, max_error_deg: float = 1.0, fault: bool = False,
                 criterion: str = "actuators", max_at_limit: float = 0.01,
                 steady_s: float = 10.0) -> dict[str, Any]:
    if criterion not in CRITERIA:
        raise ValueError(f"delay-margin: criterion {criterion!r} is not one of"
                         f" {', '.join(CRITERIA)}")
    rate = base.controller.rate_hz
    result: dict[str, Any] = {"rate_hz": rate, "duration_s": duration_s, "sensors": sensors,
                              "max_error_deg": max_error_deg, "fault": fault,
                              "criterion": criterion, "max_at_limit": max_at_limit,
                              "steady_s": steady_s, "controllers": {}}
    for name, (over, ftc) in CONTROLLERS.items():
        cfg = base.with_overrides(**over)
        flown: dict[int, Flown] = {}

        def holds(d: int, cfg: Config = cfg, ftc: bool = ftc,
                  flown: dict[int, Flown] = flown) -> bool:
            if d not in flown:
                flown[d] = worst_error(cfg, ftc, d, duration_s, sensors, fault=fault,
                                       steady_s=steady_s)
            f = flown[d]
            return f.error_deg <= max_error_deg and (
                criterion == "attitude" or f.at_limit < max_at_limit)

        lo, hi = 0, max_frames
        if not holds(lo):
            margin = None
        elif holds(hi):
            margin = hi
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if holds(mid):
                    lo = mid
                else:
                    hi = mid
            margin = lo
        result["controllers"][name] = {
            "margin_frames": margin,
            "margin_ms": None if margin is None else round(1e3 * margin / rate, 3),
            "flown": [{"frames": d, "ms": round(1e3 * d / rate, 3),
                       "max_error_deg": None if f.error_deg == float("inf")
                       else round(f.error_deg, 4),
                       "at_rate_limit": round(f.at_limit, 6),
                       "alarm_s": f.alarm_s} for d, f in sorted(flown.items())],
        }
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "margin.json", result)
    return result


def table(result: dict[str, Any]) -> str:
    case = "the paper's fault" if result.get("fault") else "healthy paper case"
    rule = f"error within {result['max_error_deg']:g} deg after 5 s"
    if result.get("criterion", "attitude") == "actuators":
        rule += (f", surfaces at their rate limit in under {100 * result['max_at_limit']:g} %"
                 f" of the last {result['steady_s']:g} s")
    lines = [f"delay margin, {case}, {result['sensors']} sensors, the same delay"
             f" each way ({rule}):"]
    for name, c in result["controllers"].items():
        flown = ", ".join(
            f"{f['frames']}: "
            + ("diverged" if f['max_error_deg'] is None
               else f"{f['max_error_deg']} deg, {100 * f.get('at_rate_limit', 0.0):.1f} %")
            for f in c["flown"])
        lines.append(f"  {name:18s} {c['margin_frames']} frames = {c['margin_ms']} ms one way"
                     f"   (frames: max error, at rate limit -- {flown})")
    return "\n".join(lines)
