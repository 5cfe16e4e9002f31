"""The paper's rigid-body plant (Eq. 3-4), integrated with fixed-step RK4.

    gamma_dot = R2(gamma) omega                                   (Eq. 3, reentry)
    J omega_dot = -omega x J omega + B (I - F) delta + eta(omega, t)   (Eq. 4)

J and B come from the vehicle data API (B at a fixed flight condition, as in the paper);
eta is the paper's disturbance (see :func:`paper_eta`); delta is held constant over each
step (zero-order hold). Actuator limits (position clip and rate limit from aircraft/x33)
are on by default and can be switched off to match the paper's unlimited model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from x33ftc_ctrl.law.allocation import BMatrix, torque
from x33ftc_ctrl.law.kinematics import R2
from x33ftc_ctrl.law.vec import Vec3, add, as_mat3, cross, inv3, matvec, scale, sub
from x33ftc_ctrl.law.vehicle import Vehicle


def paper_eta(omega: Sequence[float], t_s: float, amplitude: float = 1.0e3,
              phase_rad: float = 0.0) -> Vec3:
    """eta(omega, d) = 1e3 sin(omega) + 1e3 sin(t), element-wise (paper, Section 4) [ft*lbf].

    ``phase_rad`` shifts the sin(t) term (0 reproduces the paper); |eta_i| <= 2 amplitude.
    """
    s = amplitude * math.sin(t_s + phase_rad)
    return (amplitude * math.sin(omega[0]) + s, amplitude * math.sin(omega[1]) + s,
            amplitude * math.sin(omega[2]) + s)


class RigidBodyPlant:
    """State: gamma = [bank, aoa, beta] [rad], omega [rad/s], applied deflections [deg]."""

    def __init__(
        self,
        vehicle: Vehicle,
        B: BMatrix,
        gamma0: Sequence[float] = (0.0, 0.0, 0.0),
        omega0: Sequence[float] = (0.0, 0.0, 0.0),
        physics_hz: float = 1000.0,
        actuator_limits: bool = True,
        eta_amplitude: float = 1.0e3,
        eta_phase_rad: float = 0.0,
    ) -> None:
        if not (math.isfinite(physics_hz) and physics_hz > 0.0):
            raise ValueError(f"`physics_hz` must be a finite number > 0, got {physics_hz!r}")
        self.vehicle = vehicle
        self._J = as_mat3(vehicle.inertia_slugft2.tolist())
        self._Jinv = inv3(self._J)
        self._B = B
        self.dt_s = 1.0 / physics_hz
        self.physics_hz = physics_hz
        self.actuator_limits = actuator_limits
        self._lo = [s.min_deg for s in vehicle.surfaces]
        self._hi = [s.max_deg for s in vehicle.surfaces]
        self._rate = [s.rate_limit_deg_s for s in vehicle.surfaces]
        self.eta_amplitude = eta_amplitude
        self.eta_phase_rad = eta_phase_rad
        self.t_s = 0.0
        self.gamma: Vec3 = (float(gamma0[0]), float(gamma0[1]), float(gamma0[2]))
        self.omega: Vec3 = (float(omega0[0]), float(omega0[1]), float(omega0[2]))
        m = len(vehicle.surfaces)
        self._cmd = [0.0] * m
        self.delta_deg = [0.0] * m
        self.effectiveness = [1.0] * m

    def set_commands(self, deg: Sequence[float]) -> None:
        if len(deg) != len(self._cmd) or not all(map(math.isfinite, deg)):
            raise ValueError(f"expected {len(self._cmd)} finite surface commands, got {deg!r}")
        self._cmd = list(deg)

    def set_effectiveness(self, surface: str, value: float) -> None:
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise ValueError(f"effectiveness of {surface!r} must be in [0, 1], got {value!r}")
        self.effectiveness[self.vehicle.surface_index(surface)] = value

    def _actuate(self) -> None:
        if not self.actuator_limits:
            self.delta_deg = list(self._cmd)
            return
        out = []
        for d, c, lo, hi, r in zip(self.delta_deg, self._cmd, self._lo, self._hi, self._rate,
                                   strict=True):
            step = r * self.dt_s
            c = min(max(c, lo), hi)
            out.append(d + min(max(c - d, -step), step))
        self.delta_deg = out

    def _f(self, t: float, gamma: Vec3, omega: Vec3, u: Vec3) -> tuple[Vec3, Vec3]:
        gdot = matvec(R2(gamma), omega)
        eta = paper_eta(omega, t, self.eta_amplitude, self.eta_phase_rad)
        wdot = matvec(self._Jinv, add(sub(u, cross(omega, matvec(self._J, omega))), eta))
        return gdot, wdot

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self._actuate()
            eff = tuple([d * e for d, e in zip(self.delta_deg, self.effectiveness, strict=True)])
            u = torque(self._B, eff)  # B (I - F) delta, held over the step
            h, t, g, w = self.dt_s, self.t_s, self.gamma, self.omega
            k1g, k1w = self._f(t, g, w, u)
            k2g, k2w = self._f(t + h / 2, add(g, scale(h / 2, k1g)), add(w, scale(h / 2, k1w)), u)
            k3g, k3w = self._f(t + h / 2, add(g, scale(h / 2, k2g)), add(w, scale(h / 2, k2w)), u)
            k4g, k4w = self._f(t + h, add(g, scale(h, k3g)), add(w, scale(h, k3w)), u)
            self.gamma = add(g, scale(h / 6, add(add(k1g, scale(2, k2g)), add(scale(2, k3g), k4g))))
            self.omega = add(w, scale(h / 6, add(add(k1w, scale(2, k2w)), add(scale(2, k3w), k4w))))
            self.t_s = t + h
