"""N5 (beyond the paper; ``fdo.learn_navigation`` with ``fdo.learn_s`` on a navigation
solution): the navigation and air-data errors that N3 bounds, learned as the model's error
is (x33ftc_ctrl.law.learning).

| symbol | eq. | meaning                                                     | unit   | shape |
|--------|-----|-------------------------------------------------------------|--------|-------|
| eps    | N5  | the errors (d_phi, d_theta, d_psi, d_vN, d_vE, d_vD, e_q)   | mixed  | (7,)  |
| e_bar  | N5  | their bounds: k sigma_j + abs(b_j), b the attitude's bias   | mixed  | (7,)  |
| delta  | N5  | how far each moves over a frame: k sigma_j (r_j + r_j^2)    | mixed  | (7,)  |
| r_j    | N5  | sqrt(2 dt / tau_j), tau_j the process's correlation time    | -      | -     |
| H      | N5  | the model error per unit of each error, per axis            | ft*lbf | (3,7) |
| E      | N5  | Euler-angle errors to the body rotation they make           | -      | (3,3) |
| P      | N5  | body velocity to (alpha, beta): n_a / (V cos beta), n_b / V | s/m    | (2,3) |
| dN     | N5  | L2's share: how far their model error moves over a frame    | ft*lbf | (3,)  |

Each error is a stationary first-order Gauss-Markov process of sigma_j and tau_j (the
attitude's on a constant bias b_j): aircraft/x33/sensors/profiles.toml, the file the
plant's JSBSim components are written from (tools/sensor_profiles.py: the attitude's
tau = 2 sigma^2 / q^2 from the gyros' angle random walk q, the velocity's from the
accelerometers' velocity random walk, the air data's the aiding time). With the walk w and
the first error e0 (e = w + e0 exp(-t/tau)), over a frame dt
    |e_k - e_k-1| <= (dt / tau) (|w| + |e0|) + |the walk's increment|
                  <= k sigma (2 dt / tau + sqrt(2 dt / tau))  = delta_j
(the increment's sigma is sigma sqrt(1 - exp(-2 dt / tau)) <= sigma sqrt(2 dt / tau)), and
the bias does not move. To first order the moment error they put into the observer's
model (the plant at the true angles and q-bar, the model at the measured ones) is -H eps:
    the INS's body velocity C_bn(measured) v_N,measured = v + v x xi + C_bn d_v, with
    xi = E (d_phi, d_theta, d_psi), E = [[1, 0, -sin theta], [0, cos phi, sin phi cos
    theta], [0, -sin phi, cos phi cos theta]];
    (d_alpha, d_beta) = P (v x xi + C_bn d_v);
    H[:, attitude] = D P [v x] E,   H[:, velocity] = D P C_bn,   H[:, q-bar] = M + B delta
with D = (D_a, D_b) the basic moment's slopes in alpha and beta (N3's central secants).
Over a frame -H_k eps_k + H_k-1 eps_k-1 = -(H_k - H_k-1) eps_k - H_k-1 (eps_k - eps_k-1),
so the model error moves by at most |J^-1| dN with
    dN_i = sum_j |H_k,ij - H_k-1,ij| e_bar_j + sum_j |H_k-1,ij| delta_j
which L2 adds to dx; N3 then joins U5's u, the part the observer learns, and leaves
Eq. 7's other terms, which the learned test takes whole (at about twice their size). First
order in the errors (the attitude's products, the tables' curvature, left out as U4's second
order in dJ is). Over a gap of n frames (a lost or late state) the errors move for n frames:
delta_j over n dt is at most n delta_j (delta is concave in dt), which dN takes; H's change
is the measured one across the gap, as L2's other terms are.
"""

from __future__ import annotations

import math

from x33ftc_ctrl.law.vec import Mat3, Vec3, matvec
from x33ftc_ctrl.law.wind import NED

Row7 = tuple[float, float, float, float, float, float, float]
"""One axis of H, or the seven errors' e_bar or delta (fixed: native under mypyc)."""
Gain = tuple[Row7, Row7, Row7]
"""H, a row per axis (roll, pitch, yaw)."""


def no_gain() -> Gain:
    """H where there is none (with a flag beside it: a fixed record stays native; built
    here rather than read from a module constant, which the compiled step would unbox at
    every read)."""
    z = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return (z, z, z)


def frame_change(sigma: float, tau_s: float, k: float, dt: float) -> float:
    """delta_j: the most a Gauss-Markov error of ``sigma`` and ``tau_s`` moves over ``dt``
    (0 for a constant, tau infinite or sigma 0)."""
    if sigma <= 0.0 or not tau_s > 0.0 or math.isinf(tau_s):
        return 0.0
    return k * sigma * (2.0 * dt / tau_s + math.sqrt(2.0 * dt / tau_s))


def nav_gain(d_a: Vec3, d_b: Vec3, tau: Vec3, aoa: float, beta: float,
             v_body: Vec3, ned: NED) -> tuple[Gain, bool]:
    """(H, True), or (no_gain(), False) at a vertical attitude or no speed: ``d_a``, ``d_b``
    the basic moment's slopes in alpha and beta [ft*lbf/rad], ``tau`` the basic moment and
    the model's B delta summed (M + B delta) [ft*lbf], ``v_body`` the INS's body velocity
    [m/s], ``ned`` NED's north, east and down in body axes (x33ftc_ctrl.law.wind
    .ned_in_body, C_bn's rows)."""
    u, v, w = v_body
    vt = math.sqrt(u * u + v * v + w * w)
    nx, ny, nz, ex, ey, ez, dx, dy, dz = ned
    ct = math.sqrt(dy * dy + dz * dz)
    cb = math.cos(beta)
    if ct < 1e-6 or vt <= 0.0 or cb <= 0.0:
        return no_gain(), False
    sp, cp = dy / ct, dz / ct
    sa, ca, sb = math.sin(aoa), math.cos(aoa), math.sin(beta)
    pa = (-sa / (vt * cb), 0.0, ca / (vt * cb))
    pb = (-ca * sb / vt, cb / vt, -sa * sb / vt)
    # each error's (d_alpha, d_beta) per unit: the Euler errors through v x (E's columns:
    # (1, 0, 0), (0, cos phi, -sin phi), (-sin theta, sin phi cos theta, cos phi cos
    # theta) = d_b), the velocity errors along north, east, down
    a0, b0 = _proj(pa, pb, (0.0, w, -v))
    a1, b1 = _proj(pa, pb, (v * -sp - w * cp, u * sp, u * cp))
    a2, b2 = _proj(pa, pb, (v * dz - w * dy, w * dx - u * dz, u * dy - v * dx))
    a3, b3 = _proj(pa, pb, (nx, ny, nz))
    a4, b4 = _proj(pa, pb, (ex, ey, ez))
    a5, b5 = _proj(pa, pb, (dx, dy, dz))
    c = (a0, b0, a1, b1, a2, b2, a3, b3, a4, b4, a5, b5)
    return (_row(d_a[0], d_b[0], tau[0], c), _row(d_a[1], d_b[1], tau[1], c),
            _row(d_a[2], d_b[2], tau[2], c)), True


def _row(ka: float, kb: float, t: float,
         c: tuple[float, float, float, float, float, float, float, float, float, float,
                  float, float]) -> Row7:
    """One axis' row of H: its slopes on each error's (d_alpha, d_beta), then q-bar's."""
    return (ka * c[0] + kb * c[1], ka * c[2] + kb * c[3], ka * c[4] + kb * c[5],
            ka * c[6] + kb * c[7], ka * c[8] + kb * c[9], ka * c[10] + kb * c[11], t)


def _proj(pa: Vec3, pb: Vec3, x: Vec3) -> tuple[float, float]:
    """(pa . x, pb . x): a body-velocity change's (d_alpha, d_beta)."""
    return (pa[0] * x[0] + pa[1] * x[1] + pa[2] * x[2],
            pb[0] * x[0] + pb[1] * x[1] + pb[2] * x[2])


def nav_change(h: Gain, h_prev: Gain, e_bar: Row7, delta: Row7, abs_jinv: Mat3,
               frames: float = 1.0) -> Vec3:
    """|J^-1| dN [rad/s^2] between two steps' H, ``frames`` frames apart (each error's move
    n delta_j over n frames)."""
    return matvec(abs_jinv, (_moved(h[0], h_prev[0], e_bar, delta, frames),
                             _moved(h[1], h_prev[1], e_bar, delta, frames),
                             _moved(h[2], h_prev[2], e_bar, delta, frames)))


def _moved(a: Row7, b: Row7, e: Row7, d: Row7, n: float) -> float:
    """dN_i = sum_j |a_j - b_j| e_j + |b_j| n d_j over one axis' row (n = 1.0 a frame, the
    same numbers bit for bit as without it)."""
    return (abs(a[0] - b[0]) * e[0] + abs(b[0]) * (n * d[0]) + abs(a[1] - b[1]) * e[1]
            + abs(b[1]) * (n * d[1]) + abs(a[2] - b[2]) * e[2] + abs(b[2]) * (n * d[2])
            + abs(a[3] - b[3]) * e[3] + abs(b[3]) * (n * d[3]) + abs(a[4] - b[4]) * e[4]
            + abs(b[4]) * (n * d[4]) + abs(a[5] - b[5]) * e[5] + abs(b[5]) * (n * d[5])
            + abs(a[6] - b[6]) * e[6] + abs(b[6]) * (n * d[6]))
