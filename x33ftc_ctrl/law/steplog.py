"""The controller's per-frame log: :class:`StepLog`, every term of one frame, and its
flattening into columns (names with units, scale factors, values) for the CSV and the
binary logs.

| field group          | unit                  | columns                         |
|----------------------|-----------------------|---------------------------------|
| attitude, rates, DSC | rad, rad/s (logged in | gamma, gamma_d, omega, x2d,     |
|                      | deg and deg/s)        | alpha2, z1, z2                  |
| torques              | ft*lbf                | eta_hat, u_N, u_C, u, M_aero    |
| deflections          | deg                   | delta, delta_unlimited          |
| FDO                  | rad/s                 | residual, threshold             |
| FDI                  | -, deg                | fdi_* (x33ftc_ctrl.law.fdi)     |
| learned test (L5)    | rad/s                 | learned_residual, _threshold    |
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple

from x33ftc_ctrl.law.vec import Vec3

_DEG: Final = 180.0 / math.pi


class StepLog(NamedTuple):
    """Every term of one frame (rad, rad/s, ft*lbf, deg)."""

    t_s: float
    gamma: Vec3
    gamma_d: Vec3
    omega: Vec3
    x2d: Vec3
    alpha2: Vec3
    z1: Vec3
    z2: Vec3
    eta_hat: Vec3
    u_N: Vec3
    u_C: Vec3
    u: Vec3
    M_aero: Vec3
    delta_deg: tuple[float, ...]
    """Commanded after limiting."""
    delta_unlimited_deg: tuple[float, ...]
    saturated: bool
    residual: Vec3
    threshold: Vec3
    exceeded: bool
    alarm: bool
    ftc_engaged: bool
    fdi_isolated: int
    """The isolated surface's index; -1 none, -2 ambiguous (x33ftc_ctrl.law.fdi)."""
    fdi_set: int
    """The candidate surfaces as bits (bit i: surface i in aircraft/x33 order): the
    isolated one alone, or the ambiguous set; 0 for none."""
    fdi_class: int
    """x33ftc_ctrl.law.fdi.CLASS_NAMES index of the isolated surface's fault."""
    fdi_k: tuple[float, ...]
    """Estimated effectiveness per surface."""
    fdi_offset_deg: float
    fdi_shift_deg: float
    fdi_confidence: float
    fdi_fit: float
    fdi_t_iso_s: float
    """When a surface was first isolated alone; -1 before (a number, so that logs compare
    exactly)."""
    reconfigured: bool
    """The reconfiguring allocation is in use (controller.reconfigure: after isolation, or
    while an ambiguous set of like columns is probed)."""
    learned_residual: Vec3
    """L5's residual, omega_tilde less the learned error (x33ftc_ctrl.law.learning); 0 with
    ``fdo.learn_s`` = 0."""
    learned_threshold: Vec3
    """L5's threshold; 0 with ``fdo.learn_s`` = 0."""


_DEG_TERMS = ("gamma", "gamma_d", "omega", "x2d", "alpha2", "z1", "z2")


def surface_bits(surfaces: tuple[int, ...]) -> int:
    """Surface indices as bits (``fdi_set``)."""
    out = 0
    for i in surfaces:
        out |= 1 << i
    return out


def surfaces_of(bits: int, names: tuple[str, ...]) -> list[str]:
    """The names of the surfaces set in ``bits``, in aircraft/x33 order."""
    return [n for i, n in enumerate(names) if bits >> i & 1]


def log_columns(surfaces: tuple[str, ...]) -> list[str]:
    """Column names of the controller log, one row per :class:`StepLog` (units in names)."""
    att = ("bank", "aoa", "beta")

    def v3(base: str, unit: str) -> list[str]:
        return [f"{base}_{a}_{unit}" for a in ("x", "y", "z")]

    cols = ["t_s"]
    cols += [f"{a}_deg" for a in att] + [f"{a}_cmd_deg" for a in att]
    cols += [f"{a}_deg_s" for a in ("p", "q", "r")]
    cols += v3("x2d", "deg_s") + v3("alpha2", "deg_s") + [f"z1_{a}_deg" for a in att]
    cols += v3("z2", "deg_s") + v3("eta_hat", "ftlbf")
    cols += v3("u_n", "ftlbf") + v3("u_c", "ftlbf") + v3("u", "ftlbf") + v3("m_aero", "ftlbf")
    cols += [f"{s}_cmd_deg" for s in surfaces] + [f"{s}_unlimited_deg" for s in surfaces]
    cols += ["saturated", *v3("residual", "rad_s"), *v3("threshold", "rad_s")]
    cols += ["exceeded", "alarm", "ftc_engaged", "fdi_isolated", "fdi_set", "fdi_class"]
    cols += [f"fdi_k_{s}" for s in surfaces]
    cols += ["fdi_offset_deg", "fdi_shift_deg", "fdi_confidence", "fdi_fit", "fdi_t_iso_s",
             "reconfigured"]
    cols += v3("learned_residual", "rad_s") + v3("learned_threshold", "rad_s")
    return cols


def log_scales(surfaces: tuple[str, ...]) -> list[float]:
    """Per column of :func:`log_columns`: the factor from :func:`log_values` to the column's
    unit (radians to degrees for the attitude and rate terms)."""
    out: list[float] = []
    for name, value in zip(StepLog._fields, _field_sizes(len(surfaces)), strict=True):
        out += [_DEG if name in _DEG_TERMS else 1.0] * value
    return out


def _field_sizes(m: int) -> list[int]:
    sizes = {"delta_deg": m, "delta_unlimited_deg": m, "fdi_k": m}
    scalars = {"t_s", "saturated", "exceeded", "alarm", "ftc_engaged", "fdi_isolated",
               "fdi_set", "fdi_class", "fdi_offset_deg", "fdi_shift_deg", "fdi_confidence",
               "fdi_fit", "fdi_t_iso_s", "reconfigured"}
    return [1 if f in scalars else sizes.get(f, 3) for f in StepLog._fields]


def log_values(log: StepLog) -> list[float]:
    """The StepLog flattened in :func:`log_columns` order, raw units (radians)."""
    row: list[float] = []
    ext = row.extend
    for value in log:
        if isinstance(value, tuple):
            ext(value)
        else:
            row.append(float(value))
    return row
