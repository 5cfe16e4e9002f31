"""``truth.csv``: one row per frame of what the flight model did (state, commands received
and applied, surface positions, effectiveness, failsafe, timing), written through the
binary log buffer of :mod:`x33ftc_ctrl.codec.binlog`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from bridge.plants.jsbsim import PlantState
from x33ftc_ctrl.codec.binlog import BinaryLog

DEG = 180.0 / math.pi


def truth_log(path: Path, names: Sequence[str]) -> BinaryLog:
    m = len(names)
    cols = (["t_s", "bank_deg", "aoa_deg", "beta_deg", "p_deg_s", "q_deg_s", "r_deg_s",
             "alt_m", "qbar_pa", "mach", "path_angle_deg"]
            + [f"{s}_cmd_received_deg" for s in names]
            + [f"{s}_cmd_applied_deg" for s in names]
            + [f"{s}_pos_deg" for s in names]
            + [f"{s}_effectiveness" for s in names]
            + ["failsafe", "command_age_frames", "period_error_ms", "command_latency_ms"])
    scales = [1.0] + [DEG] * 6 + [1.0] * 3 + [DEG] + [1.0] * (4 * m + 4)
    return BinaryLog(path, cols, scales)


def truth_row(s: PlantState, eff: Sequence[float], received: Sequence[float],
              applied: Sequence[float], failsafe: bool, age: int, perr: float, lat: float
              ) -> list[float]:
    """One truth row: frame state ``s``, effectiveness ``eff`` (surface order)."""
    return [s.t_s, s.bank_rad, s.aoa_rad, s.beta_rad, *s.omega_rad_s, s.alt_m, s.qbar_pa,
            s.mach, s.path_angle_rad, *received, *applied, *s.surface_pos_deg, *eff,
            float(failsafe), float(age), perr, lat]
