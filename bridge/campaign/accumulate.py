"""A campaign run's figures, accumulated frame by frame (no per-frame history is kept).

| symbol | meaning |
|---|---|
| t_f | fault onset [s]; a healthy run has none, its whole run after T0 is "before onset" |
| T0 | the FDO's arm time (Eq. 8) |
| e_i | attitude error z1 = γ − γd per axis (bank, α, β) [deg] |
| ρ(t) | max_i \\|ω̃_i\\| / threshold_i: the residual against the adaptive threshold (Eq. 7) |
| s | threshold scale: the FDO would alarm at ρ > s |

- detection: Td (the controller's alarm, Eq. 8), delay Td − t_f, false alarm = an alarm
  before t_f (any alarm on a healthy run);
- ROC without re-simulating: ``peak_ratio_before`` = max ρ over T0 < t < t_f (a false
  alarm at every scale s below it), and for each s in :data:`SCALES` the first t ≥ t_f
  (and t > T0, as the FDO) with ρ > s (``cross_s_<s>``, as a delay after t_f). Exact
  where the control does not depend on the alarm (δ_N-only variants); under δ_F the
  compensation changes ρ after Td;
- tracking after t_f: RMS and max \\|e_i\\|, the final e_i, the fraction of frames with a
  surface limited, the peak \\|deflection\\| (the plant's surface positions, whole run);
- ``recovered``: max \\|e_i\\| over t ≥ t_f + settle_s is <= max_error_deg on every axis,
  and the run did not diverge;
- ``diverged``: \\|e_i\\| > divergence_deg or a non-finite state; the run stops there;
- isolation (x33ftc_ctrl.fdi): ``isolated_surface`` the first surface named alone ("" if
  none), ``isolation_right`` whether it is the failed one (None on healthy runs and
  without an isolation), ``isolation_s`` its time after t_f, ``isolated_class`` the class
  given to it at the last frame naming it alone (``x33ftc_ctrl.fdi.CLASS_NAMES``; "" if
  none), ``isolated_wrong_frames`` the frames naming any other surface (on a healthy run:
  any surface).
"""

from __future__ import annotations

import math
from typing import Any

from bridge.plants.faults import FaultInjector
from x33ftc_ctrl.fdi import CLASS_NAMES
from x33ftc_ctrl.steplog import StepLog

SCALES = (0.5, 0.75, 1.0, 1.5, 2.0)
DEG = 180.0 / math.pi


def scale_key(s: float) -> str:
    return f"cross_s_{s:g}".replace(".", "_")


def _ratio(r: float, thr: float) -> float:
    """|residual| / threshold (a zero threshold, before the filter of Eq. 7 has grown: any
    residual is beyond it)."""
    a = abs(r)
    if thr > 0.0:
        return a / thr
    return math.inf if a > 0.0 else 0.0


class RunMetrics:
    """A frame observer (see :func:`bridge.experiments.loop.fly`) for one campaign run."""

    def __init__(self, onset_s: float | None, arm_time_s: float, settle_s: float,
                 max_error_deg: float, divergence_deg: float,
                 surfaces: tuple[str, ...] = (), failed: int = -1) -> None:
        self.onset = onset_s
        self.surfaces, self.failed = surfaces, failed
        """Surface names (aircraft/x33 order) and the failed one's index (-1: healthy)."""
        self.iso_first = -1
        self.iso_t = math.nan
        self.iso_wrong = 0
        self.iso_class = -1
        self.arm = arm_time_s
        self.settle_at = math.inf if onset_s is None else onset_s + settle_s
        self.max_error, self.divergence = max_error_deg, divergence_deg
        self.frames = 0
        self.after = 0
        self.sq = [0.0, 0.0, 0.0]
        self.peak = [0.0, 0.0, 0.0]
        self.settled_peak = [0.0, 0.0, 0.0]
        self.final = [math.nan, math.nan, math.nan]
        self.saturated = 0
        self.peak_deflection = 0.0
        self.peak_ratio_before = 0.0
        self.cross: list[float | None] = [None] * len(SCALES)
        self.alarm_t: float | None = None
        self.diverged = False
        self.diverged_why = ""
        self.t_last = math.nan

    def frame(self, k: int, log: StepLog, plant: Any, injector: FaultInjector) -> bool:
        t = log.t_s
        self.frames += 1
        self.t_last = t
        z = log.z1
        e0, e1, e2 = z[0] * DEG, z[1] * DEG, z[2] * DEG
        self.final = [e0, e1, e2]
        if log.alarm and self.alarm_t is None:
            self.alarm_t = t
        if log.saturated:
            self.saturated += 1
        iso = log.fdi_isolated
        if iso >= 0:
            if self.iso_first < 0:
                self.iso_first, self.iso_t = iso, t
            if iso == self.iso_first:
                self.iso_class = log.fdi_class
            if iso != self.failed:
                self.iso_wrong += 1
        pk = max(map(abs, plant.applied_deg()))
        if pk > self.peak_deflection:
            self.peak_deflection = pk
        res, thr = log.residual, log.threshold
        rho = max(_ratio(res[0], thr[0]), _ratio(res[1], thr[1]), _ratio(res[2], thr[2]))
        onset = self.onset
        a0, a1, a2 = abs(e0), abs(e1), abs(e2)
        if onset is None or t < onset - 1e-9:
            if t > self.arm and rho > self.peak_ratio_before:
                self.peak_ratio_before = rho
        else:
            if t > self.arm and rho > 0.5:  # as the FDO: no alarm before T0
                cross = self.cross
                for i, s in enumerate(SCALES):
                    if cross[i] is None and rho > s:
                        cross[i] = t
            self.after += 1
            sq, peak = self.sq, self.peak
            sq[0] += e0 * e0
            sq[1] += e1 * e1
            sq[2] += e2 * e2
            peak[0], peak[1], peak[2] = max(peak[0], a0), max(peak[1], a1), max(peak[2], a2)
            if t >= self.settle_at - 1e-9:
                sp = self.settled_peak
                sp[0], sp[1], sp[2] = max(sp[0], a0), max(sp[1], a1), max(sp[2], a2)
        worst = max(a0, a1, a2)
        if not (math.isfinite(e0) and math.isfinite(e1) and math.isfinite(e2)) or (
                worst > self.divergence):
            self.diverged = True
            self.diverged_why = (f"|error| {worst:.3g} deg > {self.divergence:g} deg at"
                                 f" t = {t:.3f} s")
            return False
        return True

    def row(self, detection_time_s: float | None) -> dict[str, Any]:
        onset = self.onset
        td = detection_time_s
        after = self.after
        rms = [math.sqrt(x / after) if after else None for x in self.sq]
        peak = self.peak if after else [None, None, None]
        false_alarm = td is not None and (onset is None or td < onset - 1e-9)
        detected = td is not None and onset is not None and td >= onset - 1e-9
        settled = self.t_last >= self.settle_at - 1e-9
        recovered = (onset is not None and not self.diverged and settled
                     and max(self.settled_peak) <= self.max_error)
        out: dict[str, Any] = {
            "frames": self.frames,
            "detected": detected,
            "td_s": td,
            "delay_s": td - onset if td is not None and onset is not None and detected else None,
            "false_alarm": false_alarm,
            "peak_ratio_before": self.peak_ratio_before,
        }
        for s, c in zip(SCALES, self.cross, strict=True):
            out[scale_key(s)] = c - onset if c is not None and onset is not None else None
        for i, ax in enumerate(("bank", "aoa", "beta")):
            out[f"rms_err_{ax}_deg"] = rms[i]
            out[f"max_err_{ax}_deg"] = peak[i]
            out[f"final_err_{ax}_deg"] = self.final[i]
        out["saturated_fraction"] = self.saturated / self.frames if self.frames else None
        out["peak_deflection_deg"] = self.peak_deflection
        out["recovered"] = recovered
        out["diverged"] = self.diverged
        out["diverged_why"] = self.diverged_why
        first = self.iso_first
        out["isolated_surface"] = self.surfaces[first] if first >= 0 else ""
        out["isolation_right"] = (first == self.failed) if first >= 0 and self.failed >= 0 \
            else None
        out["isolation_s"] = (self.iso_t - onset if first >= 0 and onset is not None
                              else None)
        out["isolated_class"] = CLASS_NAMES[self.iso_class] if self.iso_class >= 0 else ""
        out["isolated_wrong_frames"] = self.iso_wrong
        return out
