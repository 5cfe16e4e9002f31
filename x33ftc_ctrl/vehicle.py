"""Vehicle data read from the JSBSim aircraft definition in ``aircraft/x33/``.

The aircraft XML is the single source of vehicle data. This module parses it (no ``jsbsim``
import) and yields:

- the inertia tensor J [slug*ft^2] as JSBSim integrates it, sign of the products included;
- the surfaces in effector order with their position limits [deg], rate limit [deg/s] and
  actuator lag [rad/s];
- the control-effectiveness matrix B [ft*lbf/deg] (rows roll L, pitch M, yaw N; one column
  per surface) at a flight condition, from the per-degree derivative tables
  ``aero/coefficient/C{l,m,n}_per_deg_<surface>`` interpolated exactly as JSBSim does
  (linear in each variable, clamped at the table ends).

The data is found in the installed package (``x33ftc_ctrl/data/aircraft``, put there when a
wheel is built) or, in a checkout, in ``aircraft/`` at the top of the repository. Setting
``X33FTC_ROOT`` to a directory holding ``aircraft/<name>/<name>.xml`` overrides both.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

AXES = ("l", "m", "n")
"""Moment axes in B's row order: roll L, pitch M, yaw N (body axes)."""

_FT_PER_M = 1.0 / 0.3048
_SLUGFT2_PER_KGM2 = 0.7375621492772656
_LENGTH_TO_FT = {"FT": 1.0, "IN": 1.0 / 12.0, "M": _FT_PER_M}
_AREA_TO_FT2 = {"FT2": 1.0, "M2": _FT_PER_M**2}
_INERTIA_TO_SLUGFT2 = {"SLUG*FT2": 1.0, "KG*M2": _SLUGFT2_PER_KGM2}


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

    def __call__(self, row: float, col: float = 0.0) -> float:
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


_DEG_PER_RAD = 57.29577951308232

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
                out[a, k] = tabs[a](mach, aoa_deg)
        return out

    def control_effectiveness(self, qbar_psf: float, mach: float, aoa_deg: float) -> FloatArray:
        """B [ft*lbf/deg], shape (3, m), at dynamic pressure ``qbar_psf``, Mach and alpha.

        Column k is the body moment (L, M, N) of surface k per degree of deflection at
        effectiveness 1; this is the B of the paper's u = B*delta.
        """
        ref = np.array([self.span_ft, self.chord_ft, self.span_ft]) * self.wing_area_ft2
        return self.coefficients_per_deg(mach, aoa_deg) * (qbar_psf * ref)[:, None]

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
        body rates). Computed by :class:`BasicMomentModel`, built once per vehicle.
        """
        hit = _MODEL_CACHE.get(id(self))
        if hit is None or hit[0] is not self:
            hit = _MODEL_CACHE[id(self)] = (self, BasicMomentModel(self))
        return hit[1](qbar_psf, mach, aoa_rad, beta_rad, omega_rad_s, vt_fps)


class EffectivenessLookup:
    """Fast B [ft*lbf/deg] as three row tuples, for the control loop.

    Same numbers as :meth:`Vehicle.control_effectiveness` (tested): for every table cell the
    four corner values of all 3 x m entries are precomputed (scaled by S and the reference
    length), so a lookup is one bilinear blend per entry in plain Python.
    Needs all derivative tables to share breakpoints (they do in aircraft/x33).
    """

    def __init__(self, vehicle: Vehicle) -> None:
        stack = _stacked(vehicle)
        if stack is None:
            raise VehicleDataError(
                "derivative tables do not share Mach/alpha breakpoints; use"
                " Vehicle.control_effectiveness"
            )
        rows, cols, data = stack
        ref = np.array([vehicle.span_ft, vehicle.chord_ft, vehicle.span_ft])
        d = (data * (ref * vehicle.wing_area_ft2)[:, None, None, None]).tolist()
        self._m = len(vehicle.surfaces)
        self._rows, self._cols = rows, cols
        nr, nc = len(rows), len(cols)
        self._cells: list[list[list[tuple[float, float, float, float]]]] = []
        for i in range(nr):
            i1 = min(i + 1, nr - 1)
            row_cells = []
            for j in range(nc):
                j1 = min(j + 1, nc - 1)
                row_cells.append([
                    (d[a][k][i][j], d[a][k][i][j1], d[a][k][i1][j], d[a][k][i1][j1])
                    for a in range(3) for k in range(self._m)
                ])
            self._cells.append(row_cells)

    def __call__(self, qbar_psf: float, mach: float, aoa_deg: float) -> tuple[
        tuple[float, ...], tuple[float, ...], tuple[float, ...]
    ]:
        i, fr = _bracket(self._rows, mach)
        j, fc = _bracket(self._cols, aoa_deg)
        g = 1.0 - fr
        w0, w1 = g * (1.0 - fc) * qbar_psf, g * fc * qbar_psf
        w2, w3 = fr * (1.0 - fc) * qbar_psf, fr * fc * qbar_psf
        flat = [w0 * a + w1 * b + w2 * c + w3 * e for a, b, c, e in self._cells[i][j]]
        m = self._m
        return (tuple(flat[:m]), tuple(flat[m : 2 * m]), tuple(flat[2 * m :]))


class BasicMomentModel:
    """Fast :meth:`Vehicle.basic_moment` for the control loop (same terms, same numbers)."""

    def __init__(self, vehicle: Vehicle) -> None:
        index = {name: n for n, name in enumerate(BASIC_MOMENT_VARIABLES)}
        self._span, self._chord = vehicle.span_ft, vehicle.chord_ft
        self._terms: list[tuple[int, float, tuple[int, ...], Table | None, int, int]] = []
        for axis, terms in enumerate(vehicle.basic_terms):
            for t in terms:
                tab = t.table
                r = index[tab.row_var] if tab is not None else -1
                c = index[tab.col_var] if tab is not None and tab.col_var else -1
                self._terms.append(
                    (axis, t.constant, tuple(index[v] for v in t.variables), tab, r, c)
                )

    def __call__(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        omega_rad_s: tuple[float, float, float],
        vt_fps: float,
    ) -> tuple[float, float, float]:
        env = (
            qbar_psf, mach, aoa_rad, aoa_rad * _DEG_PER_RAD, beta_rad, beta_rad * _DEG_PER_RAD,
            self._span / (2.0 * vt_fps), self._chord / (2.0 * vt_fps),
            omega_rad_s[0], omega_rad_s[1], omega_rad_s[2],
        )
        out = [0.0, 0.0, 0.0]
        for axis, const, idx, tab, r, c in self._terms:
            v = const
            for k in idx:
                v *= env[k]
            if tab is not None:
                v *= tab(env[r], env[c] if c >= 0 else 0.0)
            out[axis] += v
        return (out[0], out[1], out[2])


def default_root() -> Path:
    """Directory holding ``aircraft/`` (JSBSim's root): env override, package data, checkout."""
    env = os.environ.get("X33FTC_ROOT")
    if env:
        return Path(env)
    here = Path(__file__).resolve().parent
    packaged = here / "data"
    if (packaged / "aircraft").is_dir():
        return packaged
    return here.parent


def aircraft_file(root: Path | None = None, name: str = "x33") -> Path:
    """Path of ``<root>/aircraft/<name>/<name>.xml``; a clear error when it is missing."""
    base = Path(root) if root is not None else default_root()
    path = base / "aircraft" / name / f"{name}.xml"
    if not path.is_file():
        raise VehicleDataError(
            f"aircraft definition not found: {path} (root {base}, aircraft {name!r}); "
            "set X33FTC_ROOT or pass the directory that holds aircraft/"
        )
    return path


def _req(parent: ET.Element, tag: str, where: str) -> ET.Element:
    el = parent.find(tag)
    if el is None:
        raise VehicleDataError(f"{where}: missing <{tag}>")
    return el


def _num(el: ET.Element, where: str, units: dict[str, float] | None = None) -> float:
    text = (el.text or "").strip()
    try:
        value = float(text)
    except ValueError:
        raise VehicleDataError(f"{where}: <{el.tag}> is not a number: {text!r}") from None
    if units is None:
        return value
    unit = el.get("unit", next(iter(units)))
    if unit not in units:
        raise VehicleDataError(f"{where}: <{el.tag}> unit {unit!r} not one of {sorted(units)}")
    return value * units[unit]


def _parse_table(el: ET.Element, where: str) -> Table:
    ivars = el.findall("independentVar")
    data_el = _req(el, "tableData", where)
    lines = [ln.split() for ln in (data_el.text or "").strip().splitlines() if ln.strip()]
    try:
        if len(ivars) == 1:
            pairs = [(float(a), float(b)) for a, b in lines]
            return Table(
                row_var=(ivars[0].text or "").strip(),
                col_var=None,
                rows=tuple(p[0] for p in pairs),
                cols=(),
                data=tuple((p[1],) for p in pairs),
            )
        if len(ivars) == 2:
            by_lookup = {v.get("lookup", "row"): (v.text or "").strip() for v in ivars}
            cols = tuple(float(x) for x in lines[0])
            rows = tuple(float(ln[0]) for ln in lines[1:])
            data = tuple(tuple(float(x) for x in ln[1:]) for ln in lines[1:])
            if any(len(r) != len(cols) for r in data):
                raise VehicleDataError(f"{where}: ragged tableData")
            return Table(by_lookup["row"], by_lookup["column"], rows, cols, data)
    except (ValueError, KeyError) as exc:
        raise VehicleDataError(f"{where}: malformed table ({exc})") from None
    raise VehicleDataError(f"{where}: only 1-D and 2-D tables are supported")


def _inertia(mb: ET.Element) -> FloatArray:
    where = "mass_balance"
    moments = {
        k: _num(_req(mb, k, where), where, _INERTIA_TO_SLUGFT2) for k in ("ixx", "iyy", "izz")
    }
    products = {}
    for k in ("ixy", "ixz", "iyz"):
        el = mb.find(k)
        products[k] = 0.0 if el is None else _num(el, where, _INERTIA_TO_SLUGFT2)
    # JSBSim: with negated_crossproduct_inertia="true" (its default) the entered products
    # go into the tensor as they are; with "false" they are negated.
    negated = mb.get("negated_crossproduct_inertia", "true").strip().lower() == "true"
    s = 1.0 if negated else -1.0
    ixy, ixz, iyz = (s * products[k] for k in ("ixy", "ixz", "iyz"))
    return np.array(
        [
            [moments["ixx"], ixy, ixz],
            [ixy, moments["iyy"], iyz],
            [ixz, iyz, moments["izz"]],
        ]
    )


# Per-vehicle derived data, keyed by id() and holding the vehicle itself (so the id cannot
# be reused by another vehicle while the entry lives, and a hit is checked by identity).
_MODEL_CACHE: dict[int, tuple[Vehicle, BasicMomentModel]] = {}
_Stack = tuple[tuple[float, ...], tuple[float, ...], FloatArray]
_STACK_CACHE: dict[int, tuple[Vehicle, _Stack | None]] = {}


def _stacked(v: Vehicle) -> _Stack | None:
    """All derivative tables as one (3, m, rows, cols) array when they share breakpoints."""
    key = id(v)
    hit = _STACK_CACHE.get(key)
    if hit is None or hit[0] is not v:
        first = v.derivative_tables[0][0]
        same = all(
            t.rows == first.rows and t.cols == first.cols and t.col_var == first.col_var
            and t.row_var == first.row_var and t.col_var is not None
            for tabs in v.derivative_tables for t in tabs
        )
        if same:
            data = np.array([[t.data for t in (tabs[a] for tabs in v.derivative_tables)]
                             for a in range(3)])
            hit = _STACK_CACHE[key] = (v, (first.rows, first.cols, data))
        else:
            hit = _STACK_CACHE[key] = (v, None)
    return hit[1]


def _basic_terms(
    aero: ET.Element, surfaces: tuple[Surface, ...], metrics: dict[str, float]
) -> tuple[tuple[MomentTerm, ...], tuple[MomentTerm, ...], tuple[MomentTerm, ...]]:
    surface_props = {s.pos_property for s in surfaces} | {s.cmd_property for s in surfaces}
    out: list[tuple[MomentTerm, ...]] = []
    for axis in ("ROLL", "PITCH", "YAW"):
        ax = next((a for a in aero.findall("axis") if a.get("name") == axis), None)
        if ax is None:
            raise VehicleDataError(f"aerodynamics: missing <axis name=\"{axis}\">")
        terms: list[MomentTerm] = []
        for fn in ax.findall("function"):
            name = fn.get("name", "?")
            prod = fn.find("product")
            if prod is None:
                raise VehicleDataError(f"{axis} term {name}: only <product> terms are supported")
            props = [(p.text or "").strip() for p in prod.findall("property")]
            if surface_props.intersection(props):
                continue  # a control-surface term: part of B, not of the basic moment
            const = 1.0
            variables: list[str] = []
            for p in props:
                if p in metrics:
                    const *= metrics[p]
                elif p in BASIC_MOMENT_VARIABLES:
                    variables.append(p)
                else:
                    raise VehicleDataError(
                        f"{axis} term {name}: property {p!r} is not a flight-condition variable"
                        f" the controller can evaluate ({', '.join(BASIC_MOMENT_VARIABLES)})"
                    )
            for val in prod.findall("value"):
                const *= _num(val, f"{axis} term {name}")
            tables = prod.findall("table")
            if len(tables) > 1:
                raise VehicleDataError(f"{axis} term {name}: at most one table is supported")
            table = _parse_table(tables[0], name) if tables else None
            if table is not None:
                for var in (table.row_var, table.col_var):
                    if var is not None and var not in BASIC_MOMENT_VARIABLES:
                        raise VehicleDataError(f"{axis} term {name}: table variable {var!r}"
                                               " is not a flight-condition variable")
            other = [c.tag for c in prod if c.tag not in ("property", "value", "table")]
            if other:
                raise VehicleDataError(f"{axis} term {name}: unsupported element(s) {other}")
            terms.append(MomentTerm(name, const, tuple(variables), table))
        out.append(tuple(terms))
    return (out[0], out[1], out[2])


def _surfaces(root_el: ET.Element) -> tuple[Surface, ...]:
    fcs = _req(root_el, "flight_control", "fdm_config")
    out: list[Surface] = []
    for act in fcs.iter("actuator"):
        full = act.get("name", "")
        if not (full.startswith("fcs/") and full.endswith("-actuator")):
            raise VehicleDataError(f"actuator name {full!r} is not of the form fcs/<s>-actuator")
        name = full[len("fcs/") : -len("-actuator")]
        where = f"actuator {full}"
        inp = (_req(act, "input", where).text or "").strip()
        outp = (_req(act, "output", where).text or "").strip()
        if inp not in (f"fcs/{name}-cmd-deg", f"fcs/{name}-cmd-biased-deg") or (
            outp != f"fcs/{name}-pos-deg"
        ):
            raise VehicleDataError(
                f"{where}: input must be fcs/{name}-cmd-deg (or its biased sum"
                f" fcs/{name}-cmd-biased-deg), output fcs/{name}-pos-deg"
            )
        clip = _req(act, "clipto", where)
        lo = _num(_req(clip, "min", where), where)
        hi = _num(_req(clip, "max", where), where)
        if not lo < 0.0 < hi:
            raise VehicleDataError(f"{where}: clipto must bracket 0, got [{lo}, {hi}]")
        rate = _num(_req(act, "rate_limit", where), where)
        lag_el = act.find("lag")
        lag = 0.0 if lag_el is None else _num(lag_el, where)
        desc = (act.findtext("description") or name).strip()
        out.append(Surface(name, desc, lo, hi, rate, lag))
    if not out:
        raise VehicleDataError("flight_control: no actuators found")
    return tuple(out)


def _derivative_tables(
    aero: ET.Element, surfaces: tuple[Surface, ...]
) -> tuple[tuple[Table, Table, Table], ...]:
    funcs = {f.get("name", ""): f for f in aero.findall("function")}
    result: list[tuple[Table, Table, Table]] = []
    for s in surfaces:
        tabs: list[Table] = []
        for ax in AXES:
            key = f"aero/coefficient/C{ax}_per_deg_{s.name}"
            if key not in funcs:
                raise VehicleDataError(f"aerodynamics: missing function {key}")
            tabs.append(_parse_table(_req(funcs[key], "table", key), key))
        result.append((tabs[0], tabs[1], tabs[2]))
    return tuple(result)


def load_vehicle(root: Path | None = None, name: str = "x33") -> Vehicle:
    """Parse ``<root>/aircraft/<name>/<name>.xml`` into :class:`Vehicle`."""
    path = aircraft_file(root, name)
    try:
        tree = ET.parse(path)
    except ET.ParseError as exc:
        raise VehicleDataError(f"{path}: not well-formed XML ({exc})") from None
    top = tree.getroot()
    metrics = _req(top, "metrics", "fdm_config")
    mb = _req(top, "mass_balance", "fdm_config")
    surfaces = _surfaces(top)
    weight_el = _req(mb, "emptywt", "mass_balance")
    area = _num(_req(metrics, "wingarea", "metrics"), "metrics", _AREA_TO_FT2)
    span = _num(_req(metrics, "wingspan", "metrics"), "metrics", _LENGTH_TO_FT)
    chord = _num(_req(metrics, "chord", "metrics"), "metrics", _LENGTH_TO_FT)
    aero = _req(top, "aerodynamics", "fdm_config")
    metric_props = {"metrics/Sw-sqft": area, "metrics/bw-ft": span, "metrics/cbarw-ft": chord}
    return Vehicle(
        name=name,
        root=path.parent.parent.parent,
        inertia_slugft2=_inertia(mb),
        mass_lb=_num(weight_el, "mass_balance", {"LBS": 1.0, "KG": 2.2046226218}),
        wing_area_ft2=area,
        span_ft=span,
        chord_ft=chord,
        surfaces=surfaces,
        derivative_tables=_derivative_tables(aero, surfaces),
        basic_terms=_basic_terms(aero, surfaces, metric_props),
    )


def qbar_psf_from_pa(qbar_pa: float) -> float:
    """Dynamic pressure Pa -> lbf/ft^2."""
    return qbar_pa * 0.3048**2 / 4.4482216152605

