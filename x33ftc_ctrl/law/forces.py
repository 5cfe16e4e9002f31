"""The aerodynamic force of aircraft/x33 for the controller's flight-path terms
(x33ftc_ctrl.law.path) and U6 (x33ftc_ctrl.law.cg): drag, side force and lift in JSBSim's
wind axes, read from the same ``<axis name="DRAG|SIDE|LIFT">`` functions JSBSim flies
(:mod:`x33ftc_ctrl.data.aircraft` parses them, as it parses the moments), tested equal to
JSBSim's ``forces/fw{x,y,z}-aero-lbs``. A frame needing the force at two deflections builds
both from one evaluation of the clean terms and of the surfaces' lift slopes.
"""

from __future__ import annotations

from x33ftc_ctrl.law.moments import BasicMomentModel, Corners
from x33ftc_ctrl.law.vehicle import _DEG_PER_RAD, Vehicle, _bracket


class ForceModel:
    """The aerodynamic force of aircraft/x33 in JSBSim's wind axes, (drag, side, lift) [lbf]:
    the clean configuration's terms plus each surface's lift q S CL_per_deg(Mach, alpha)
    delta (effectiveness 1), the surfaces at ``delta_deg``.

    The clean terms are :class:`BasicMomentModel`'s (with ``forces``); the surfaces' lift
    tables, where they share breakpoints (they do in aircraft/x33), are blended once per
    cell as :class:`EffectivenessLookup` does, otherwise looked up one by one."""

    def __init__(self, vehicle: Vehicle) -> None:
        self._clean = BasicMomentModel(vehicle, forces=True)
        self._lateral = BasicMomentModel(vehicle, forces=True, axes=(1, 2))
        """Without the drag terms (``drag`` False)."""
        area = vehicle.wing_area_ft2
        lifts = [(k, tb) for k, tb in enumerate(vehicle.lift_tables) if tb is not None]
        self._tables = lifts
        self._area = area
        first = lifts[0][1] if lifts else None
        self._shared = first is not None and first.col_var is not None and all(
            tb.rows == first.rows and tb.cols == first.cols and tb.row_var == first.row_var
            and tb.col_var == first.col_var for _, tb in lifts)
        self._rows: tuple[float, ...] = first.rows if first is not None else (0.0,)
        self._cols: tuple[float, ...] = first.cols if first is not None else (0.0,)
        self._cells: list[list[list[Corners]]] = []
        """Per cell, each lifting surface's corners, in the order of ``_surface``."""
        self._surface = [k for k, _ in lifts]
        if self._shared:
            nr, nc = len(self._rows), len(self._cols)
            for i in range(nr):
                i1 = min(i + 1, nr - 1)
                row_cells = []
                for j in range(nc):
                    j1 = min(j + 1, nc - 1)
                    row_cells.append([Corners(area * tb.data[i][j], area * tb.data[i][j1],
                                              area * tb.data[i1][j], area * tb.data[i1][j1])
                                      for _, tb in lifts])
                self._cells.append(row_cells)

    def at(
        self,
        qbar_psf: float,
        mach: float,
        aoa_rad: float,
        beta_rad: float,
        vt_fps: float,
        delta_deg: tuple[float, ...],
        drag: bool = True,
    ) -> tuple[float, float, float]:
        """``drag`` False leaves the drag at 0, unevaluated: it acts along the velocity, so
        the flight-path terms do not need it. The same as :meth:`clean`, :meth:`slopes` and
        :meth:`lift` in turn, which a frame needing the force twice calls itself."""
        d, y, lift = self.clean(qbar_psf, mach, aoa_rad, beta_rad, vt_fps, drag)
        return (d, y, self.lift(lift, self.slopes(qbar_psf, mach, aoa_rad), delta_deg))

    def clean(self, qbar_psf: float, mach: float, aoa_rad: float, beta_rad: float,
              vt_fps: float, drag: bool) -> tuple[float, float, float]:
        """The clean configuration's (drag, side force, lift) [lbf]; the drag 0 without
        ``drag``. The side force and the lift are the same numbers either way."""
        return (self._clean if drag else self._lateral).at(
            qbar_psf, mach, aoa_rad, beta_rad, (0.0, 0.0, 0.0), vt_fps)

    def slopes(self, qbar_psf: float, mach: float, aoa_rad: float) -> tuple[float, ...]:
        """Each lifting surface's lift per degree of deflection [lbf/deg] at this state, in
        the order :meth:`lift` takes them."""
        aoa_deg = aoa_rad * _DEG_PER_RAD
        if self._shared:
            i, fr = _bracket(self._rows, mach)
            j, fc = _bracket(self._cols, aoa_deg)
            g = 1.0 - fr
            w0, w1 = g * (1.0 - fc) * qbar_psf, g * fc * qbar_psf
            w2, w3 = fr * (1.0 - fc) * qbar_psf, fr * fc * qbar_psf
            return tuple([w0 * cr.a + w1 * cr.b + w2 * cr.c + w3 * cr.d
                          for cr in self._cells[i][j]])
        qs = qbar_psf * self._area
        return tuple([qs * tab.at(mach, aoa_deg) for _, tab in self._tables])

    def lift(self, clean_lift: float, slopes: tuple[float, ...],
             delta_deg: tuple[float, ...]) -> float:
        """The lift [lbf]: the clean configuration's plus each surface's slope times its
        deflection, added in the surfaces' order."""
        lift = clean_lift
        for n, k in enumerate(self._surface):
            lift += slopes[n] * delta_deg[k]
        return lift
