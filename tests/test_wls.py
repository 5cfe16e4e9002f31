"""The WLS allocator against a reference solver (scipy's bounded least squares) on random
problems, its bounds, pinned surfaces, and its limit: the pseudo-inverse."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.law.allocation import pseudo_inverse_apply
from x33ftc_ctrl.law.vehicle import qbar_psf_from_pa
from x33ftc_ctrl.law.wls import WlsError, wls_allocate


def _problem(rng: np.random.Generator, m: int = 8) -> dict:
    B = rng.normal(0.0, 1.0, (3, m)) * rng.uniform(1e2, 1e4, (3, 1))
    lo = -rng.uniform(0.0, 30.0, m)
    hi = rng.uniform(0.0, 30.0, m)
    pinned = rng.random(m) < 0.1
    pos = rng.uniform(lo, hi)
    lo = np.where(pinned, pos, lo)
    hi = np.where(pinned, pos, hi)
    # a torque that often needs more than the limits give
    u = B @ rng.uniform(-40.0, 40.0, m) * rng.uniform(0.1, 1.5)
    return {"B": B, "u": u, "lo": lo, "hi": hi, "gamma": 10.0 ** rng.uniform(-6, -1),
            "k": rng.uniform(0.2, 1.0, m), "w_u": rng.uniform(0.5, 2.0, 3),
            "w_d": rng.uniform(0.5, 2.0, m), "d_pref": rng.uniform(-5.0, 5.0, m)}


def _ls(p: dict) -> tuple[np.ndarray, np.ndarray]:
    """The same problem as one least-squares system A d ~ b."""
    Bk = np.diag(p["w_u"]) @ p["B"] @ np.diag(p["k"])
    s = np.max(np.abs(Bk))
    g = math.sqrt(p["gamma"])
    A = np.vstack([Bk / s, g * np.diag(p["w_d"])])
    b = np.concatenate([p["w_u"] * p["u"] / s, g * p["w_d"] * p["d_pref"]])
    return A, b


def _call(p: dict, **kw: object):  # type: ignore[no-untyped-def]
    t = tuple
    return wls_allocate((t(p["B"][0]), t(p["B"][1]), t(p["B"][2])), t(p["u"]), t(p["lo"]),
                        t(p["hi"]), p["gamma"], k=t(p["k"]), w_u=t(p["w_u"]),
                        w_d=t(p["w_d"]), d_pref=t(p["d_pref"]), **kw)


def test_matches_bounded_least_squares_on_1000_random_problems() -> None:
    rng = np.random.default_rng(20261216)
    saturated = 0
    for _ in range(1000):
        p = _problem(rng)
        res = _call(p)
        d = np.array(res.delta_deg)
        A, b = _ls(p)
        free = p["lo"] < p["hi"]  # lsq_linear needs lo < hi: pinned ones are constants
        b_ref = b - A[:, ~free] @ p["lo"][~free]
        ref = lsq_linear(A[:, free], b_ref, bounds=(p["lo"][free], p["hi"][free]),
                         method="bvls", tol=1e-14, lsmr_tol=None)
        f = float(np.sum((A @ d - b) ** 2))
        f_ref = float(np.sum((A[:, free] @ ref.x - b_ref) ** 2))
        assert f <= f_ref * (1 + 1e-9) + 1e-15, (f, f_ref)
        assert np.all(d >= p["lo"]) and np.all(d <= p["hi"])  # every bound holds
        assert np.all(d[~free] == p["lo"][~free])  # a pinned surface stays where it is
        saturated += res.saturated
    assert saturated > 300  # the test reaches the limits often


def test_the_warm_start_gives_the_same_optimum() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        p = _problem(rng)
        cold = _call(p)
        q = {**p, "u": p["u"] * rng.uniform(0.9, 1.1)}
        warm = _call(q, start=cold.delta_deg, active=cold.active)
        again = _call(q)
        A, b = _ls(q)
        fw = np.sum((A @ np.array(warm.delta_deg) - b) ** 2)
        fc = np.sum((A @ np.array(again.delta_deg) - b) ** 2)
        assert fw == pytest.approx(fc, rel=1e-9, abs=1e-15)


def test_with_nothing_limited_and_gamma_to_zero_it_is_the_pseudo_inverse() -> None:
    """The deflection term's bias is O(gamma): the distance to B^T (B B^T)^-1 u falls a
    hundredfold per hundredfold smaller gamma, to 1e-6 of the deflections at 1e-8 (below
    that the normal equations' rounding takes over)."""
    v = load_vehicle()
    B = v.control_effectiveness(qbar_psf_from_pa(12486.0), 8.0, 4.0).tolist()
    Bt = (tuple(B[0]), tuple(B[1]), tuple(B[2]))
    u = (2.0e3, -5.0e3, 1.0e3)
    pinv = np.array(pseudo_inverse_apply(Bt, u))
    big = (1e6,) * 8
    errs = []
    for gamma in (1e-4, 1e-6, 1e-8):
        res = wls_allocate(Bt, u, tuple(-x for x in big), big, gamma)
        assert not res.saturated and res.iterations == 1
        errs.append(float(np.max(np.abs(np.array(res.delta_deg) - pinv)) / np.max(np.abs(pinv))))
    assert errs[0] > 50 * errs[1] > 2500 * errs[2] and errs[2] < 1e-6
    assert np.allclose(np.array(B) @ np.array(res.delta_deg), u, rtol=1e-6)


def test_bad_input_is_refused_by_name() -> None:
    B = ((1.0, 2.0), (0.5, 1.0), (0.0, 1.0))
    with pytest.raises(WlsError, match="gamma must be finite and > 0"):
        wls_allocate(B, (1.0, 0.0, 0.0), (-1.0, -1.0), (1.0, 1.0), 0.0)
    with pytest.raises(WlsError, match="u or w_u is not finite"):
        wls_allocate(B, (math.nan, 0.0, 0.0), (-1.0, -1.0), (1.0, 1.0), 1e-3)
    with pytest.raises(WlsError, match=r"lo 2\.0 > hi 1\.0"):
        wls_allocate(B, (1.0, 0.0, 0.0), (-1.0, 2.0), (1.0, 1.0), 1e-3)
    with pytest.raises(WlsError, match="need 2 entries, got 3"):
        wls_allocate(B, (1.0, 0.0, 0.0), (-1.0, -1.0), (1.0, 1.0), 1e-3, k=(1.0, 1.0, 1.0))
    with pytest.raises(WlsError, match="surface 1: k nan"):
        wls_allocate(B, (1.0, 0.0, 0.0), (-1.0, -1.0), (1.0, 1.0), 1e-3, k=(1.0, math.nan))


def test_under_saturation_it_does_better_than_clipping_the_pseudo_inverse() -> None:
    """The clipped pseudo-inverse is a feasible point, so the optimum is never worse; on
    saturated problems it is mostly much better in torque."""
    from x33ftc_ctrl.law.allocation import allocate

    rng = np.random.default_rng(11)
    better = 0
    for _ in range(300):
        p = {**_problem(rng), "k": np.ones(8), "w_u": np.ones(3), "w_d": np.ones(8),
             "d_pref": np.zeros(8), "gamma": 1e-6}
        lo, hi = tuple(p["lo"]), tuple(p["hi"])
        B = (tuple(p["B"][0]), tuple(p["B"][1]), tuple(p["B"][2]))
        clip = allocate(B, tuple(p["u"]), lo, hi)
        res = _call(p)
        A, b = _ls(p)
        f_clip = np.sum((A @ np.array(clip.delta_deg) - b) ** 2)
        f_wls = np.sum((A @ np.array(res.delta_deg) - b) ** 2)
        assert f_wls <= f_clip * (1 + 1e-12)
        better += bool(clip.saturated and f_wls < 0.5 * f_clip)
    assert better > 100


# a frame of the paper case under WLS at gamma = 1e-8 (JSBSim, the start's rate-limited
# step: every surface at a bound of its one-frame rate window); before, freeing the left
# outboard elevon and meeting its bound again cycled to "no optimum after 100 iterations"
_CYCLED = {
    "B": ((-1812.5307323676286, 1812.5307323676286, -1023.8828503203446, 1023.8828503203446,
          360.6056457646113, 360.6056457646113, -1978.5693949135803, 1978.5693949135803),
          (-1396.8412813717155, -1396.8412813717155, -2237.223049426855, -2237.223049426855,
          0.0, 0.0, -885.7916617900833, -885.7916617900833),
          (844.0045407127392, -844.0045407127392, 193.70523833097792, -193.70523833097792,
          -655.6602480918388, -655.6602480918388, 677.9649133762072, -677.9649133762072)),
    "u": (41777.19338392111, -68740.38082265186, 7501.879578619695),
    "lo": (0.9599999999999997, 11.040000000000008, 5.520000000000004, 5.520000000000004,
          1.8593003468382376, 1.8593003468382376, -2.110455996954519, 9.778785063539628),
    "hi": (1.4399999999999997, 11.520000000000008, 5.760000000000004, 5.760000000000004,
          2.339300346838238, 2.339300346838238, -1.630455996954519, 10.258785063539628),
    "w_u": (1.80347204437984e-06, 8.795469277865586e-07, 7.262944746421547e-07),
    "start": (1.1999999999999997, 11.280000000000008, 5.640000000000004, 5.640000000000004,
             2.0993003468382376, 2.0993003468382376, -1.870455996954519, 10.018785063539628),
    "active": (1, 1, 1, 1, -1, -1, 1, -1),
}


def test_a_bound_whose_multiplier_is_rounding_does_not_cycle() -> None:
    """The frame above at gamma = 1e-8 ends, at the bounded least-squares optimum within
    that gamma's rounding (1e-5 of the objective); and 300
    random problems of the flight's kind, narrow rate windows around a warm start and its
    active set at gamma 1e-6 (the configuration's floor) to 1e-4, every one at scipy's
    optimum. (Below 1e-6 the normal equations' rounding leaves some of these problems up
    to 1e-4 of the objective off the optimum.)"""
    c = _CYCLED
    res = wls_allocate(c["B"], c["u"], c["lo"], c["hi"], 1e-8, w_u=c["w_u"],
                       start=c["start"], active=c["active"])
    rng = np.random.default_rng(20261221)
    problems = [{"B": np.array(c["B"]), "u": np.array(c["u"]), "lo": np.array(c["lo"]),
                 "hi": np.array(c["hi"]), "gamma": 1e-8, "k": np.ones(8),
                 "w_u": np.array(c["w_u"]), "w_d": np.ones(8), "d_pref": np.zeros(8),
                 "res": res, "rel": 1e-5}]
    for _ in range(300):
        p = _problem(rng)
        mid = rng.uniform(-20.0, 20.0, 8)
        p["lo"], p["hi"] = mid - 0.24, mid + 0.24
        p["gamma"] = 10.0 ** rng.uniform(-6, -4)
        p["k"], p["w_d"], p["d_pref"] = np.ones(8), np.ones(8), np.zeros(8)
        start = tuple(rng.uniform(p["lo"], p["hi"]))
        active = tuple(int(a) for a in rng.integers(-1, 2, 8))
        p["res"] = _call(p, start=start, active=active)
        problems.append(p)
    for p in problems:
        d = np.array(p["res"].delta_deg)
        A, b = _ls(p)
        ref = lsq_linear(A, b, bounds=(p["lo"], p["hi"]), method="bvls", tol=1e-14,
                         lsmr_tol=None)
        f = float(np.sum((A @ d - b) ** 2))
        f_ref = float(np.sum((A @ ref.x - b) ** 2))
        assert f <= f_ref * (1 + p.get("rel", 1e-9)) + 1e-13, (f, f_ref)
        assert np.all(d >= p["lo"]) and np.all(d <= p["hi"])
