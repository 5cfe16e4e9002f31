"""The vehicle data the controller uses, as read from ``aircraft/x33/`` by
:mod:`x33ftc_ctrl.data.aircraft` (the aircraft XML is the single source of vehicle data), and
its fast per-frame lookups:

- the inertia tensor J [slug*ft^2] as JSBSim integrates it, sign of the products included;
- the surfaces in effector order with their position limits [deg], rate limit [deg/s] and
  actuator lag [rad/s];
- the control-effectiveness matrix B [ft*lbf/deg] (rows roll L, pitch M, yaw N; one column
  per surface) at a flight condition, from the per-degree derivative tables
  ``aero/coefficient/C{l,m,n}_per_deg_<surface>`` interpolated exactly as JSBSim does
  (linear in each variable, clamped at the table ends).
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

AXES = ("l", "m", "n")
"""Moment axes in B's row order: roll L, pitch M, yaw N (body axes)."""

class VehicleDataError(ValueError):
    """The aircraft definition is missing, malformed or lacks a required element."""


@dataclass(frozen=True)
class Table:
    """A JSBSim ``<table>``: 1-D (rows only) or 2-D (rows x columns), clamped linear lookup."""

    row_var: str
    col_var: str | None
    rows: tuple[float, ...]
    cols: tuple[float, ...]
    data: tuple[tuple[float, ...], ...]

    def at(self, row: float, col: float = 0.0) -> float:
        i, fr = _bracket(self.rows, row)
        if self.col_var is None:
            if fr == 0.0:
                return self.data[i][0]
            return self.data[i][0] * (1.0 - fr) + self.data[i + 1][0] * fr
        j, fc = _bracket(self.cols, col)
        d0 = self.data[i]
        d1 = self.data[i + 1] if i + 1 < len(self.data) else d0
        c1 = j + 1 if j + 1 < len(self.cols) else j
        top = d0[j] * (1.0 - fc) + d0[c1] * fc
        bot = d1[j] * (1.0 - fc) + d1[c1] * fc
        return top * (1.0 - fr) + bot * fr


def _bracket(breaks: tuple[float, ...], x: float) -> tuple[int, float]:
    """Index of the lower breakpoint and the fraction toward the next one, clamped."""
    if len(breaks) == 1 or x <= breaks[0]:
        return 0, 0.0
    if x >= breaks[-1]:
        return len(breaks) - 2, 1.0
    i = bisect_right(breaks, x) - 1
    return i, (x - breaks[i]) / (breaks[i + 1] - breaks[i])


_DEG_PER_RAD: Final = 57.29577951308232

BASIC_MOMENT_VARIABLES = (
    "aero/qbar-psf",
    "velocities/mach",
    "aero/alpha-rad",
    "aero/alpha-deg",
    "aero/beta-rad",
    "aero/beta-deg",
    "aero/bi2vel",
    "aero/ci2vel",
    "velocities/p-aero-rad_sec",
    "velocities/q-aero-rad_sec",
    "velocities/r-aero-rad_sec",
)
"""Flight-condition properties a clean-configuration moment term may use."""


@dataclass(frozen=True)
class MomentTerm:
    """One ``<function><product>`` axis term: constant * variables * optional table."""

    name: str
    constant: float
    variables: tuple[str, ...]
    table: Table | None
    dispersion: str = ""
    """The plant's dispersion factor in the term (aircraft/x33 ``dispersion/...``; "" none),
    at its nominal value in ``constant``: what the documented uncertainty scales."""


@dataclass(frozen=True)
class Surface:
    """One control surface: its JSBSim actuator and the properties the bridge uses."""

    name: str
    description: str
    min_deg: float
    max_deg: float
    rate_limit_deg_s: float
    lag_rad_s: float

    @property
    def cmd_property(self) -> str:
        return f"fcs/{self.name}-cmd-deg"

    @property
    def pos_property(self) -> str:
        return f"fcs/{self.name}-pos-deg"

    @property
    def effectiveness_property(self) -> str:
        return f"fcs/{self.name}-effectiveness"

    @property
    def bias_property(self) -> str:
        return f"fcs/{self.name}-bias-deg"

    @property
    def actuator(self) -> str:
        return f"fcs/{self.name}-actuator"

    @property
    def max_abs_deg(self) -> float:
        """Largest deflection magnitude, the scale of a normalised (-1..1) command."""
        return max(abs(self.min_deg), abs(self.max_deg))


@dataclass(frozen=True)
class Vehicle:
    """Vehicle data of one aircraft definition (see the module docstring)."""

    name: str
    root: Path
    inertia_slugft2: FloatArray
    mass_lb: float
    wing_area_ft2: float
    span_ft: float
    chord_ft: float
    surfaces: tuple[Surface, ...]
    derivative_tables: tuple[tuple[Table, Table, Table], ...]
    """Per surface (effector order), the (Cl, Cm, Cn) per-degree tables."""
    basic_terms: tuple[tuple[MomentTerm, ...], tuple[MomentTerm, ...], tuple[MomentTerm, ...]]
    """Per axis (L, M, N), the clean-configuration moment terms (no surface)."""
    force_terms: tuple[tuple[MomentTerm, ...], tuple[MomentTerm, ...], tuple[MomentTerm, ...]]
    """Drag, side force and lift of the clean configuration [lbf], JSBSim's wind axes."""
    lift_tables: tuple[Table | None, ...]
    """Per surface (effector order), its lift coefficient per degree (None: no lift term)."""

    @property
    def surface_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.surfaces)

    @property
    def min_deg(self) -> FloatArray:
        return np.array([s.min_deg for s in self.surfaces])

    @property
    def max_deg(self) -> FloatArray:
        return np.array([s.max_deg for s in self.surfaces])

    def surface_index(self, name: str) -> int:
        """Index of surface ``name`` in the effector order; a clear error when unknown."""
        try:
            return self.surface_names.index(name)
        except ValueError:
            raise VehicleDataError(
                f"unknown surface {name!r}; surfaces are {', '.join(self.surface_names)}"
            ) from None

    def coefficients_per_deg(self, mach: float, aoa_deg: float) -> FloatArray:
        """Moment coefficients per degree, shape (3, m): rows Cl, Cm, Cn (the reference
        lookup; :class:`EffectivenessLookup` is the control loop's fast twin, tested equal)."""
        out = np.empty((3, len(self.surfaces)))
        for k, tabs in enumerate(self.derivative_tables):
            for a in range(3):
                out[a, k] = tabs[a].at(mach, aoa_deg)
        return out

    def control_effectiveness(self, qbar_psf: float, mach: float, aoa_deg: float) -> FloatArray:
        """B [ft*lbf/deg], shape (3, m), at dynamic pressure ``qbar_psf``, Mach and alpha.

        Column k is the body moment (L, M, N) of surface k per degree of deflection at
        effectiveness 1; this is the B of the paper's u = B*delta.
        """
        ref = np.array([self.span_ft, self.chord_ft, self.span_ft]) * self.wing_area_ft2
        per_axis: FloatArray = (qbar_psf * ref)[:, None]
        out: FloatArray = self.coefficients_per_deg(mach, aoa_deg) * per_axis
        return out

    def basic_moment(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
    ) -> tuple[float, float, float]:
        """Clean-configuration aerodynamic moment (L, M, N) [ft*lbf], surfaces at zero.

        The sum of the ROLL, PITCH and YAW axis functions of the aircraft file that involve no
        control surface, evaluated at this flight condition with no wind (aerodynamic rates =
        body rates). Computed by :class:`x33ftc_ctrl.law.moments.BasicMomentModel`, built
        once per vehicle.
        """
        from x33ftc_ctrl.law.moments import basic_model

        return basic_model(self).at(qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps)


def qbar_psf_from_pa(qbar_pa: float) -> float:
    """Dynamic pressure Pa -> lbf/ft^2."""
    return qbar_pa * 0.3048**2 / 4.4482216152605

