"""A run's figures, in one place: accumulated frame by frame in a campaign's run
(:class:`RunMetrics`; no per-frame history is kept), and from a case's whole history
after an experiment's or a SITL run's flight (:func:`summarise`; a test checks the two
against each other).

| symbol | meaning |
|---|---|
| t_f | fault onset [s]; a healthy run has none, its whole run after T0 is "before onset" |
| T0 | the FDO's arm time (Eq. 8) |
| e_i | attitude error z1 = γ − γd per axis (bank, α, β) [deg] |
| ρ(t) | max_i \\|ω̃_i\\| / threshold_i: the residual against the adaptive threshold (Eq. 7); |
| | with ``fdo.learn_s`` the larger of that and L5's (x33ftc_ctrl.law.learning) |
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
- isolation (x33ftc_ctrl.law.fdi): ``isolated_surface`` the first surface named alone ("" if
  none), ``isolation_right`` whether it is the failed one (None on healthy runs and
  without an isolation), ``isolation_s`` its time after t_f, ``isolated_class`` the class
  given to it at the last frame naming it alone (``x33ftc_ctrl.law.fdi.CLASS_NAMES``; "" if
  none), ``isolated_wrong_frames`` the frames naming any other surface (on a healthy run:
  any surface);
- on a sensor profile other than ``ideal`` every error e_i is the true attitude's (the
  plant's) against the command, not the controller's z1, which holds its measurement
  errors;
- actuator activity, over the whole run from :data:`RUN_FROM_S` on (healthy runs too; from
  ``activity_from_s`` where given), of
  the commanded deflections (the controller's, before any fault): the command rate
  |delta_k - delta_k-1| / dt of each surface, its RMS for the busiest surface
  (``cmd_rate_rms_deg_s``), the fraction of surface-frames moving at the surface's rate
  limit (``cmd_at_rate_limit``, within 1 %), and the commanded travel, every surface's
  sum of |delta_k - delta_k-1| per second (``cmd_travel_deg_s``);
- the control law's own tracking, over the whole run from :data:`RUN_FROM_S` on: RMS of
  its z1, its measured attitude against the command (``law_rms_err_<axis>_deg``; on
  ``ideal`` the same as ``run_rms_err_<axis>_deg``), what the law achieves on what it
  measures, apart from the navigation solution's own error;
- manoeuvres, over the whole run from :data:`RUN_FROM_S` on (healthy runs too): RMS and max
  \\|e_i\\| (``run_rms_err_<axis>_deg``, ``run_max_err_<axis>_deg``), the max \\|e_β\\| while
  the bank command moves faster than :data:`REVERSAL_RATE_DEG_S` (``max_beta_reversal_deg``;
  None when it never does), and the flight condition flown: Mach at the first frame, its
  least and greatest, the least altitude.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from bridge.plants.faults import FaultInjector
from x33ftc_ctrl.law.fdi import CLASS_NAMES
from x33ftc_ctrl.law.steplog import StepLog

SCALES = (0.5, 0.75, 1.0, 1.5, 2.0)
DEG = 180.0 / math.pi
RUN_FROM_S = 5.0
"""Whole-run tracking figures leave out the first seconds (the step to the first command)."""
REVERSAL_RATE_DEG_S = 0.5
"""A frame belongs to a bank manoeuvre while the bank command moves faster than this."""


def scale_key(s: float) -> str:
    return f"cross_s_{s:g}".replace(".", "_")


def false_alarm_rates(healthy: list[dict[str, Any]]) -> list[float]:
    """Per threshold scale of :data:`SCALES`, the fraction of ``healthy`` rows whose peak
    ratio before the onset exceeds it (a ROC curve's abscissae)."""
    return [sum((r["peak_ratio_before"] or 0.0) > s for r in healthy) / max(1, len(healthy))
            for s in SCALES]


def detection_rates(det: list[dict[str, Any]]) -> list[float]:
    """Per threshold scale, the fraction of fault rows crossing it after the onset."""
    return [sum(r[scale_key(s)] is not None for r in det) / max(1, len(det)) for s in SCALES]


def _ratio(r: float, thr: float) -> float:
    """|residual| / threshold (a zero threshold, before the filter of Eq. 7 has grown: any
    residual is beyond it)."""
    a = abs(r)
    if thr > 0.0:
        return a / thr
    return math.inf if a > 0.0 else 0.0


def _accumulate(sq: list[float], peak: list[float], e0: float, e1: float, e2: float,
                a0: float, a1: float, a2: float) -> None:
    """Squared errors summed and the peak |error| per axis (``a`` = |e|)."""
    sq[0] += e0 * e0
    sq[1] += e1 * e1
    sq[2] += e2 * e2
    _raise(peak, a0, a1, a2)


def _raise(peak: list[float], a0: float, a1: float, a2: float) -> None:
    """Each axis' peak raised to ``a`` where ``a`` is greater (max(peak, a) exactly)."""
    if a0 > peak[0]:
        peak[0] = a0
    if a1 > peak[1]:
        peak[1] = a1
    if a2 > peak[2]:
        peak[2] = a2


class RunMetrics:
    """A frame observer (see :func:`bridge.experiments.loop.fly`) for one campaign run."""

    def __init__(self, onset_s: float | None, arm_time_s: float, settle_s: float,
                 max_error_deg: float, divergence_deg: float,
                 surfaces: tuple[str, ...] = (), failed: int = -1, truth: bool = False,
                 rate_limits_deg_s: Sequence[float] = (),
                 activity_from_s: float = RUN_FROM_S) -> None:
        self.onset = onset_s
        self.truth = truth
        """Errors from the plant's true attitude (sensor profiles: the controller's own
        z1 holds its measurement errors) rather than the controller's z1."""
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
        self.run_n = 0
        self.run_sq = [0.0, 0.0, 0.0]
        self.law_sq = [0.0, 0.0, 0.0]
        self.run_peak = [0.0, 0.0, 0.0]
        self.beta_rev: float | None = None
        self.bank_cmd_prev = math.nan
        self.t_prev = math.nan
        self.mach0 = math.nan
        self.mach_lo, self.mach_hi, self.alt_lo = math.inf, -math.inf, math.inf
        self.limits = [0.99 * x for x in rate_limits_deg_s]
        """Each surface's rate limit (less 1 %) [deg/s]; none: no time-at-limit figure."""
        self.cmd_prev: Sequence[float] = ()
        self.rate_sq = [0.0] * len(surfaces)
        self.at_limit = 0
        self.travel = 0.0
        self.act_n = 0
        self.act_t0 = math.nan
        self.act_from = activity_from_s
        """The actuator-activity figures count from here [s] (:data:`RUN_FROM_S`; the delay
        margin takes its flight's last seconds)."""

    def frame(self, k: int, log: StepLog, plant: Any, injector: FaultInjector) -> bool:
        # every frame of every run: comparisons written out (a builtin min/max call costs
        # more than the test), each the builtin's choice exactly (the first of equals)
        t = log.t_s
        self.frames += 1
        self.t_last = t
        z = z1 = log.z1
        if self.truth:
            a, g = plant.true_attitude(), log.gamma_d
            z = (a[0] - g[0], a[1] - g[1], a[2] - g[2])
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
        _, mach, alt, _ = plant.condition()
        if self.frames == 1:
            self.mach0 = mach
        if mach < self.mach_lo:
            self.mach_lo = mach
        if mach > self.mach_hi:
            self.mach_hi = mach
        if alt < self.alt_lo:
            self.alt_lo = alt
        bank_cmd = log.gamma_d[0]
        dt = t - self.t_prev
        a0, a1, a2 = abs(e0), abs(e1), abs(e2)
        if dt > 0.0 and abs(bank_cmd - self.bank_cmd_prev) * DEG > REVERSAL_RATE_DEG_S * dt:
            rev = self.beta_rev
            self.beta_rev = a2 if rev is None or a2 > rev else rev
        self.bank_cmd_prev, self.t_prev = bank_cmd, t
        if t >= RUN_FROM_S - 1e-9:
            self.run_n += 1
            _accumulate(self.run_sq, self.run_peak, e0, e1, e2, a0, a1, a2)
            ls = self.law_sq
            ls[0] += (z1[0] * DEG) ** 2
            ls[1] += (z1[1] * DEG) ** 2
            ls[2] += (z1[2] * DEG) ** 2
        if dt > 0.0 and t >= self.act_from - 1e-9:
            self._activity(log.delta_deg, dt, t)
        pk = self.peak_deflection
        for x in plant.applied_deg():
            if abs(x) > pk:
                pk = abs(x)
        self.peak_deflection = pk
        res, thr = log.residual, log.threshold
        rho = _ratio(res[0], thr[0])
        r = _ratio(res[1], thr[1])
        if r > rho:
            rho = r
        r = _ratio(res[2], thr[2])
        if r > rho:
            rho = r
        lthr = log.learned_threshold
        if lthr[0] > 0.0:  # the learned test (L5) is the other way to alarm
            lres = log.learned_residual
            for i in range(3):
                r = _ratio(lres[i], lthr[i])
                if r > rho:
                    rho = r
        onset = self.onset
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
            _accumulate(self.sq, self.peak, e0, e1, e2, a0, a1, a2)
            if t >= self.settle_at - 1e-9:
                _raise(self.settled_peak, a0, a1, a2)
        if not (e0 - e0 == 0.0 and e1 - e1 == 0.0 and e2 - e2 == 0.0) or (
                a0 > self.divergence or a1 > self.divergence or a2 > self.divergence):
            worst = max(a0, a1, a2)
            self.diverged = True
            self.diverged_why = (f"|error| {worst:.3g} deg > {self.divergence:g} deg at"
                                 f" t = {t:.3f} s")
            return False
        return True

    def _activity(self, cmd: Sequence[float], dt: float, t: float) -> None:
        """One frame's command rates (a frame whose log repeats, dt = 0, is none)."""
        prev = self.cmd_prev
        self.cmd_prev = cmd
        if not prev:
            self.act_t0 = t
            return
        self.act_n += 1
        sq, lim = self.rate_sq, self.limits
        for j in range(len(sq)):
            d = abs(cmd[j] - prev[j])
            self.travel += d
            r = d / dt
            sq[j] += r * r
            if lim and r >= lim[j]:
                self.at_limit += 1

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
        n = self.run_n
        for i, ax in enumerate(("bank", "aoa", "beta")):
            out[f"run_rms_err_{ax}_deg"] = math.sqrt(self.run_sq[i] / n) if n else None
            out[f"run_max_err_{ax}_deg"] = self.run_peak[i] if n else None
            out[f"law_rms_err_{ax}_deg"] = math.sqrt(self.law_sq[i] / n) if n else None
        out["max_beta_reversal_deg"] = self.beta_rev
        na, span = self.act_n, self.t_last - self.act_t0
        out["cmd_rate_rms_deg_s"] = (math.sqrt(max(self.rate_sq) / na)
                                     if na and self.rate_sq else None)
        out["cmd_at_rate_limit"] = (self.at_limit / (na * len(self.limits))
                                    if na and self.limits else None)
        out["cmd_travel_deg_s"] = self.travel / span if na and span > 0.0 else None
        out["mach0"] = self.mach0
        out["mach_min"] = self.mach_lo if self.frames else None
        out["mach_max"] = self.mach_hi if self.frames else None
        out["alt_min_m"] = self.alt_lo if self.frames else None
        return out


def summarise(res_cols: list[str], data: np.ndarray, fault: object | None,
              onset_s: float, arm_time_s: float, detection_time_s: float | None,
              surfaces: Sequence[str]) -> dict[str, Any]:
    """The case's figures from its history (``res_cols`` name the columns of ``data``):
    detection time and delay, false alarms between the arm time and the onset (``fault``
    is any fault description, or None for a healthy case), the error after the onset
    (RMS, max, final), peak deflection and the saturated fraction."""
    c = {n: i for i, n in enumerate(res_cols)}
    t = data[:, c["t_s"]]
    after = t >= onset_s - 1e-9
    z1 = data[:, [c["z1_bank_deg"], c["z1_aoa_deg"], c["z1_beta_deg"]]]
    exc = data[:, c["exceeded"]] > 0.5
    edges = exc & ~np.concatenate(([False], exc[:-1]))
    window = (t > arm_time_s) & ((t < onset_s - 1e-9) if fault is not None else True)
    pos = data[:, [c[f"{s}_pos_deg"] for s in surfaces]]
    has_after = bool(np.any(after))
    # actuator activity from RUN_FROM_S on, one sample per controller step
    keep = t >= RUN_FROM_S - 1e-9
    keep &= np.concatenate(([True], np.diff(t) > 0.0))
    tc = t[keep]
    cmd = data[keep][:, [c[f"{s}_cmd_deg"] for s in surfaces]]
    rate = np.abs(np.diff(cmd, axis=0)) / np.diff(tc)[:, None] if len(tc) > 1 else None
    return {
        "detection_time_s": detection_time_s,
        "detection_delay_s": (None if detection_time_s is None or fault is None
                              else round(detection_time_s - onset_s, 6)),
        "false_alarms_before_fault": int(np.count_nonzero(edges & window)),
        "rms_error_deg_after_fault": (np.sqrt(np.mean(z1[after] ** 2, axis=0)).tolist()
                                      if has_after else None),
        "max_abs_error_deg_after_fault": (np.max(np.abs(z1[after]), axis=0).tolist()
                                          if has_after else None),
        "final_error_deg": z1[-1].tolist(),
        "peak_deflection_deg": float(np.max(np.abs(pos))),
        "saturated_fraction": float(np.mean(data[:, c["saturated"]] > 0.5)),
        "cmd_rate_rms_deg_s": (float(np.sqrt(np.mean(rate ** 2, axis=0)).max())
                               if rate is not None else None),
        "cmd_travel_deg_s": (float(np.sum(np.abs(np.diff(cmd, axis=0))) / (tc[-1] - tc[0]))
                             if rate is not None else None),
    }
