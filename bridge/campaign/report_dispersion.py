"""The campaign report's section for dispersed plants (campaigns with ``[dispersions]``):
per variant and dispersion scale, the healthy runs that alarm and the faults detected per
kind; and the smallest detectable loss of effectiveness per surface and scale.

The smallest detectable loss of a surface at a scale is read from the loss runs of the
detection variant, sorted by magnitude from the largest down: the smallest magnitude m such
that at least ``SHARE`` of the runs with a loss of m or more were detected (all of them
together: a larger loss missed now and then is inside that share). "-" when no magnitude
qualifies; the number of runs above m is given with it, since a figure from three runs is
not one from thirty. It is read at the threshold as it runs, beside the false alarms of the
same variant and scale: a smallest loss "at zero false alarms" only where those are 0."""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from typing import Any

Block = tuple[Any, ...]
Rate = Callable[[int, int], str]

SHARE = 0.9
"""The share of runs at and above the smallest detectable loss that are detected."""


def scale_of(r: dict[str, Any]) -> float:
    return float(r.get("disp_scale") or 0.0)


def dispersed(rows: Sequence[dict[str, Any]]) -> bool:
    return any(scale_of(r) > 0.0 for r in rows)


def smallest_detectable(runs: Sequence[dict[str, Any]], share: float = SHARE
                        ) -> tuple[float | None, int]:
    """(m, n): the smallest loss m with at least ``share`` of the ``n`` runs of a loss >= m
    detected; (None, 0) when no magnitude qualifies."""
    ordered = sorted(runs, key=lambda r: -float(r["magnitude"]))
    best: tuple[float | None, int] = (None, 0)
    hit = 0
    for n, r in enumerate(ordered, start=1):
        hit += bool(r["detected"])
        m = float(r["magnitude"])
        last = n == len(ordered) or float(ordered[n]["magnitude"]) != m  # the last of a tie
        if last and hit >= share * n:
            best = (m, n)
    return best


def dispersion_blocks(fault_ok: list[dict[str, Any]], healthy_ok: list[dict[str, Any]],
                      det_base: str, base_of: dict[str, str], rate: Rate) -> list[Block]:
    """``det_base``: the variant of the file the loss table is read on."""
    def base(r: dict[str, Any]) -> str:
        return str(base_of.get(r["variant"], r["variant"]))

    scales = sorted({scale_of(r) for r in [*fault_ok, *healthy_ok]})
    bases = list(dict.fromkeys(base(r) for r in [*healthy_ok, *fault_ok]))
    kinds = list(dict.fromkeys(r["kind"] for r in fault_ok))
    out: list[Block] = [
        ("h2", "Dispersed plants"),
        ("p", "Each case flies one plant drawn from the documented uncertainty"
              " (aircraft/x33/dispersions.toml) at each scale, the same draw at every scale"
              " and under every variant; scale 0 is the nominal plant, the best case."
              " The controller always keeps the nominal model.")]
    rows = []
    for b in bases:
        for s in scales:
            h = [r for r in healthy_ok if base(r) == b and scale_of(r) == s]
            f = [r for r in fault_ok if base(r) == b and scale_of(r) == s]
            cells = [b, f"{s:g}", rate(sum(bool(r["false_alarm"]) for r in h), len(h)),
                     rate(sum(bool(r["false_alarm"]) for r in f), len(f))]
            for k in kinds:
                rk = [r for r in f if r["kind"] == k]
                cells.append(rate(sum(bool(r["detected"]) for r in rk), len(rk)))
            rows.append(cells)
    out.append(("table", ["variant", "scale", "false alarms, healthy",
                          "alarms before the onset", *[f"detected: {k}" for k in kinds]],
                rows))
    out += ramp_blocks([r for r in fault_ok if r["kind"] == "loe"], base, rate)
    loss = [r for r in fault_ok if r["kind"] == "loe" and base(r) == det_base
            and r["magnitude"] is not None]
    if len({r["magnitude"] for r in loss}) < 2:
        return out
    surfaces = list(dict.fromkeys(r["surface"] for r in loss))
    table = []
    for sf in surfaces:
        cells = [sf]
        for s in scales:
            m, n = smallest_detectable([r for r in loss if r["surface"] == sf
                                        and scale_of(r) == s])
            runs = "1 run" if n == 1 else f"{n} runs"
            cells.append("-" if m is None else f"{100.0 * m:.0f} % ({runs})")
        table.append(cells)
    fa = []
    for s in scales:
        h = [r for r in healthy_ok if base(r) == det_base and scale_of(r) == s]
        fa.append(f"{s:g}: {rate(sum(bool(r['false_alarm']) for r in h), len(h))}")
    out += [("p", f"Smallest detectable loss of effectiveness per surface (`{det_base}`): the"
                  f" smallest loss m such that at least {100.0 * SHARE:.0f} % of the runs with"
                  f" a loss of m or more were detected, with the number of those runs. False"
                  f" alarms of healthy runs at each scale: {'; '.join(fa)}."),
            ("table", ["surface", *[f"scale {s:g}" for s in scales]], table)]
    return out


MAX_RAMPS = 8
"""A campaign whose losses take at most this many ramps (a list, not a range) gets the
table of detection against the ramp."""


def ramp_blocks(loss: list[dict[str, Any]], base: Callable[[dict[str, Any]], str],
                rate: Rate) -> list[Block]:
    """Detection and the median delay of the losses per variant and ramp, when the ramps
    are a few values: what a test that learns the model error absorbs of a slow loss."""
    ramps = sorted({float(r.get("ramp_s") or 0.0) for r in loss})
    if not 2 <= len(ramps) <= MAX_RAMPS:
        return []
    rows = []
    for b in dict.fromkeys(base(r) for r in loss):
        for x in ramps:
            rs = [r for r in loss if base(r) == b and float(r.get("ramp_s") or 0.0) == x]
            delays = [float(r["delay_s"]) for r in rs
                      if r["detected"] and r["delay_s"] is not None]
            med = f"{1000.0 * statistics.median(delays):.0f} ms" if delays else "-"
            rows.append([b, f"{x:g} s", rate(sum(bool(r["detected"]) for r in rs), len(rs)),
                         med])
    return [("p", "Losses of effectiveness against the time they take to build up (the"
                  " ramp): the runs detected, and their median delay from the onset."),
            ("table", ["variant", "ramp", "detected", "median delay"], rows)]
