"""A case's history and what is measured on it (the experiment's and the SITL run's
summary figures)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass
class CaseResult:
    name: str
    columns: list[str]
    data: np.ndarray
    summary: dict[str, Any]
    wall_s: float

    def col(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]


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
    }
