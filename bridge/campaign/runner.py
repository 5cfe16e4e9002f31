"""One campaign run, where a worker runs it: it builds its own JSBSim (or rigid plant) and
its own compiled controller from the plain :class:`RunSpec`, flies the same closed loop as
``experiment`` (:func:`bridge.experiments.loop.fly`) and returns one plain row.

A run that raises is returned as status ``error`` with its message; a run past its
timeout (checked every 250 frames: cooperative, so it works on every engine) as
``timeout``. Neither is retried: the same id gives the same result, so a retry would only
repeat it. A worker that dies is the driver's business (see :mod:`bridge.campaign.driver`).
"""

from __future__ import annotations

import gc
import math
import os
import time
import traceback
from typing import Any

import numpy as np

from bridge.campaign.plan import RunSpec
from bridge.experiments.loop import History, build_case, columns, fly
from bridge.flight.run_metrics import RunMetrics
from bridge.plants.faults import FaultInjector
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.controller import NonFiniteMeasurementError
from x33ftc_ctrl.law.kinematics import KinematicsSingularError
from x33ftc_ctrl.law.steplog import StepLog
from x33ftc_ctrl.law.vehicle import Vehicle

_VEHICLE: list[Vehicle] = []


class RunTimeoutError(RuntimeError):
    pass


class _Deadline:
    """Raises :class:`RunTimeoutError` once the run's wall time passes ``limit_s``."""

    def __init__(self, limit_s: float | None) -> None:
        self.end = math.inf if limit_s is None else time.perf_counter() + limit_s
        self.limit = limit_s

    def frame(self, k: int, log: StepLog, plant: Any, injector: FaultInjector) -> bool:
        if k % 250 == 249 and time.perf_counter() > self.end:
            raise RunTimeoutError(f"run took longer than --run-timeout {self.limit:g} s"
                                  f" (stopped at t = {log.t_s:.3f} s)")
        return True


def worker_name() -> str:
    """The Dask worker's address, or the pool process."""
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pool-{os.getpid()}"


def preload() -> Vehicle:
    """The vehicle data, loaded once per worker process (every run uses it)."""
    if not _VEHICLE:
        _VEHICLE.append(load_vehicle())
    return _VEHICLE[0]


def warm() -> None:
    """Run on every Dask worker when the driver connects (returns nothing to send back):
    the vehicle loaded, and everything the worker holds so far moved out of the cyclic
    collector's way (``gc.freeze``), as the SITL processes do."""
    preload()
    gc.collect()
    gc.freeze()


def fly_run(r: RunSpec, timeout_s: float | None = None, history: bool = False
            ) -> tuple[dict[str, Any], np.ndarray | None, list[str]]:
    """Fly ``r``: its metrics row (status included), and with ``history`` the per-frame
    table in the experiment's columns."""
    vehicle = preload()
    flight = r.flight
    fault = flight.fault
    ccfg, ctrl, plant, injector = build_case(Config(), flight, vehicle)
    onset = None if fault is None else fault.onset_s
    names = vehicle.surface_names
    metrics = RunMetrics(onset, ccfg.fdo.arm_time_s, r.settle_s, r.max_error_deg,
                         r.divergence_deg, names,
                         names.index(fault.surface) if fault is not None
                         and fault.surface in names else -1,
                         truth=flight.sensors.profile != "ideal",
                         rate_limits_deg_s=[s.rate_limit_deg_s for s in vehicle.surfaces])
    hist = History(fault.surface if fault is not None else names[0]) if history else None
    observers: list[Any] = [metrics, _Deadline(timeout_s)]
    if hist is not None:
        observers.append(hist)
    n = round(flight.duration_s * ccfg.controller.rate_hz)
    try:
        fly(ctrl, plant, injector, n, flight.physics_ratio, observers, link=flight.link)
    except (NonFiniteMeasurementError, KinematicsSingularError) as exc:
        metrics.diverged, metrics.diverged_why = True, str(exc)
    row = metrics.row(ctrl.detection_time_s)
    table = hist.table(vehicle.surface_names) if hist is not None else None
    return row, table, columns(vehicle.surface_names)


def execute(r: RunSpec, run_id: str, timeout_s: float | None) -> dict[str, Any]:
    """The worker's entry point: one row, whatever happens inside the run."""
    t0 = time.perf_counter()
    row: dict[str, Any] = {"run_id": run_id}
    try:
        metrics, _, _ = fly_run(r, timeout_s)
        row.update(metrics, status="ok", error="")
    except RunTimeoutError as exc:
        row.update(status="timeout", error=str(exc))
    except Exception as exc:  # a run that raises is recorded, not fatal
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" ({tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
        row.update(status="error", error=f"{type(exc).__name__}: {exc}{where}")
    row["wall_s"] = time.perf_counter() - t0
    row["worker"] = worker_name()
    return row
