"""Benchmark: the controller step and the in-process paper experiment on JSBSim.

- ``controller_step_us_median``: median microseconds of one ``Controller.step`` (FDO + DSC +
  FTC + allocation) over the measurements of a 30 s fault_ftc run on JSBSim, replayed;
  target <= 25 us here.
- ``controller_step_us_median_wls``: the same with ``allocation = "wls"``;
- ``controller_step_us_median_reconfig``: the reconfiguring controller (``reconfigure``,
  the WLS allocation, isolation on) over the same frames: from the isolation at ~10.3 s
  on it holds the surface and reallocates; target <= 35 us. ``_after_isolation`` is the
  median over those frames alone;
- ``uncertainty_terms_us``: what the documented uncertainty's share of the threshold
  (``fdo.uncertainty = "documented"``, x33ftc_ctrl.law.fdo U1-U6) adds to a step, paired
  on the same frames; target <= 2 us;
- ``navigation_terms_us``: what the navigation and air-data share of the threshold
  (N3, ``fdo.noise = "bound"`` against ``"gyros"``, on the mems profile's figures) adds to
  a step, paired on the same frames;
- ``wind_terms_us``: what the wind's share of the navigation angles' error (N4,
  ``fdo.wind = "documented"`` against ``"none"``, x33ftc_ctrl.law.wind) adds to a step under
  the documented bound on the mems profile's figures, paired on the same frames;
  ``wind_learned_terms_us`` the same with the model error learned (``learn_s = 2``), where
  the wind's share is learned too (its gain G and L2's dW);
- ``navigation_learned_terms_us``: what learning N3's errors (N5, ``fdo.learn_navigation``,
  x33ftc_ctrl.law.navlearn: its gain H and L2's dN) adds to a learned step on the mems
  profile's figures, paired on the same frames;
- ``learning_terms_us``: what learning the model error (``fdo.learn_s = 2``,
  x33ftc_ctrl.law.learning L1-L5) adds to a step under the documented bound, paired on
  the same frames, both without the compensation (so that an earlier Td changes no path);
- ``manoeuvre_terms_us``: what the actuator model, the flight-path terms and the command
  filter add to the step: the default controller against the paper's form of each
  (``fdo.actuators = "command"``, ``kinematics = "R2"``, ``command.filter = "none"``):
  both step each recorded frame in turn, and the key is the median of the per-frame
  differences (paired, so that both see the machine of that moment); target <= 3 us;
- ``integral_terms_us``: what the first surface's integral (I1, ``controller.integral_ki``,
  x33ftc_ctrl.law.dsc) adds to a step on the mems profile's figures, paired on the same
  frames against the same controller with ``integral_ki = 0``;
- ``paired_null_us``: the same pairing of two identical default controllers, which
  should read 0: what the pairing itself can put into the figures above;
- ``experiment_jsbsim_real_time_factor``: simulated seconds / wall seconds of the three
  cases of the paper experiment on JSBSim (250 Hz control, 1 kHz physics, CSV kept in
  memory, no figures); target >= 30.

Prints one JSON object on the last line.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _calibration import calibration_us

import x33ftc_ctrl
from bridge.experiments.paper import run_case
from bridge.flight.spec import CASES, paper_flight
from bridge.plants.adapters import JSBSimAdapter
from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.data.config import Config
from x33ftc_ctrl.law.controller import Controller, Measurement


def record(seconds: float = 30.0) -> list[tuple[Measurement, float]]:
    spec = paper_flight()
    plant = JSBSimAdapter(1000.0, spec)
    ctrl = Controller(Config().with_overrides(ftc={"enabled": True}))
    out = []
    for _ in range(round(seconds * 250)):
        t = plant.t_s
        if t >= 10.0 - 1e-9:
            plant.set_effectiveness("rft", 0.5)
        m = plant.measurement()
        out.append((m, t))
        plant.set_commands(ctrl.step(m, t).delta_deg)
        plant.advance(4)
    return out


def step_times_us(make: Callable[[], Controller], frames: list[tuple[Measurement, float]],
                  repeats: int) -> list[float]:
    """Microseconds of each ``Controller.step`` over ``frames``, a fresh controller from
    ``make`` for each of ``repeats`` replays."""
    samples = []
    for _ in range(repeats):
        step = make().step
        for m, t in frames:
            t0 = time.perf_counter_ns()
            step(m, t)
            samples.append((time.perf_counter_ns() - t0) / 1000.0)
    return samples


def paired_us(make_a: Callable[[], Controller], make_b: Callable[[], Controller],
              frames: list[tuple[Measurement, float]], repeats: int
              ) -> tuple[list[float], list[float]]:
    """Two controllers stepping each frame in turn: the first's microseconds per step, and
    the second's minus the first's, frame by frame.

    Which of the two steps first alternates from frame to frame. With a fixed order the
    second step of each frame ran 0.6-1.3 us faster than the first (two identical
    controllers, four replays), and the documented bound's terms read -0.25 to 0.40 us
    one way round and 1.4 to 2.5 us the other. Alternated, the identical pair reads within
    0.06 us of 0 (``paired_null_us``) and the bound's terms 0.88-1.05 us. Each controller
    then steps half its frames first (right after its own previous step) and half second
    (after the other's), so an order effect common to both cancels; one that depends on a
    controller's own working set would not, and the null pair cannot show it. The first
    controller's times (``controller_step_us_median_paper_form``) mix both positions."""
    ns = time.perf_counter_ns
    a_us, diff = [], []
    for r in range(repeats):
        a, b = make_a().step, make_b().step
        for k, (m, t) in enumerate(frames):
            if (k + r) % 2 == 0:
                t0 = ns()
                a(m, t)
                t1 = ns()
                b(m, t)
                t2 = ns()
                ta, tb = t1 - t0, t2 - t1
            else:
                t0 = ns()
                b(m, t)
                t1 = ns()
                a(m, t)
                t2 = ns()
                tb, ta = t1 - t0, t2 - t1
            a_us.append(ta / 1000.0)
            diff.append((tb - ta) / 1000.0)
    return a_us, diff


def main() -> dict[str, float]:
    cal0 = calibration_us()
    frames = record()
    samples = step_times_us(Controller, frames, 3)
    med = statistics.median(samples)
    wls_cfg = Config().with_overrides(controller={"allocation": "wls"})
    wls = step_times_us(lambda: Controller(wls_cfg), frames, 3)
    rec_cfg = Config().with_overrides(controller={"allocation": "wls", "reconfigure": True},
                                      ftc={"enabled": False})
    rec = step_times_us(lambda: Controller(rec_cfg), frames, 3)
    after = [x for j, x in enumerate(rec) if frames[j % len(frames)][1] >= 10.5]
    paper_form = Config().with_overrides(controller={"kinematics": "R2"},
                                         fdo={"actuators": "command"},
                                         command={"filter": "none"})
    plain, diff = paired_us(lambda: Controller(paper_form), Controller, frames, 3)
    terms = statistics.median(diff)
    documented = Config().with_overrides(fdo={"uncertainty": "documented"})
    _, udiff = paired_us(Controller, lambda: Controller(documented), frames, 3)
    # without the compensation, so that both take the same path after Td whatever N3 does
    # to the detection
    gyros = Config().with_overrides(fdo={"sensors": "mems", "noise": "gyros"},
                                    ftc={"enabled": False})
    nav = Config().with_overrides(fdo={"sensors": "mems", "noise": "bound"},
                                  ftc={"enabled": False})
    _, ndiff = paired_us(lambda: Controller(gyros), lambda: Controller(nav), frames, 3)
    calm, windy = ({"sensors": "mems", "noise": "bound", "uncertainty": "documented",
                    "wind": w} for w in ("none", "documented"))
    _, wdiff = paired_us(lambda: Controller(Config().with_overrides(
        fdo=calm, ftc={"enabled": False})), lambda: Controller(Config().with_overrides(
            fdo=windy, ftc={"enabled": False})), frames, 3)
    lcalm, lwindy = ({**calm, "learn_s": 2.0}, {**windy, "learn_s": 2.0})
    _, wldiff = paired_us(lambda: Controller(Config().with_overrides(
        fdo=lcalm, ftc={"enabled": False})), lambda: Controller(Config().with_overrides(
            fdo=lwindy, ftc={"enabled": False})), frames, 3)
    _, nldiff = paired_us(lambda: Controller(Config().with_overrides(
        fdo={**lwindy, "learn_navigation": False}, ftc={"enabled": False})),
        lambda: Controller(Config().with_overrides(fdo=lwindy, ftc={"enabled": False})),
        frames, 3)
    plain_doc = Config().with_overrides(fdo={"uncertainty": "documented"},
                                        ftc={"enabled": False})
    learned = Config().with_overrides(fdo={"uncertainty": "documented", "learn_s": 2.0},
                                      ftc={"enabled": False})
    _, ldiff = paired_us(lambda: Controller(plain_doc), lambda: Controller(learned), frames, 3)
    noisy = {"sensors": "mems"}
    _, idiff = paired_us(lambda: Controller(Config().with_overrides(
        fdo=noisy, controller={"integral_ki": 0.0}, ftc={"enabled": False})),
        lambda: Controller(Config().with_overrides(fdo=noisy, ftc={"enabled": False})),
        frames, 3)
    _, null = paired_us(Controller, Controller, frames, 3)
    vehicle = load_vehicle()
    spec = paper_flight()
    wall0 = time.perf_counter()
    for name, fault, ftc in CASES:
        run_case("jsbsim", Config(), spec, name, fault, ftc, vehicle)
    wall = time.perf_counter() - wall0
    cal1 = calibration_us()
    cal = (cal0 + cal1) / 2
    rtf = len(CASES) * spec.duration_s / wall
    result = {
        "controller_step_us_median": round(med, 2),
        "controller_step_us_p90": round(statistics.quantiles(samples, n=10)[-1], 2),
        "controller_step_us_median_wls": round(statistics.median(wls), 2),
        "controller_step_us_median_reconfig": round(statistics.median(rec), 2),
        "controller_step_us_median_reconfig_after_isolation": round(statistics.median(after),
                                                                    2),
        "controller_steps_timed": len(samples),
        "controller_step_us_median_paper_form": round(statistics.median(plain), 2),
        "manoeuvre_terms_us": round(terms, 2),
        "uncertainty_terms_us": round(statistics.median(udiff), 2),
        "navigation_terms_us": round(statistics.median(ndiff), 2),
        "wind_terms_us": round(statistics.median(wdiff), 2),
        "wind_learned_terms_us": round(statistics.median(wldiff), 2),
        "navigation_learned_terms_us": round(statistics.median(nldiff), 2),
        "integral_terms_us": round(statistics.median(idiff), 2),
        "learning_terms_us": round(statistics.median(ldiff), 2),
        "paired_null_us": round(statistics.median(null), 3),
        "experiment_jsbsim_real_time_factor": round(rtf, 2),
        "experiment_jsbsim_wall_s": round(wall, 3),
        "calibration_us": round(cal, 3),
        "controller_step_over_calibration": round(med / cal, 3),
        "controller_step_reconfig_over_calibration": round(statistics.median(rec) / cal, 3),
        "controller_compiled": bool(x33ftc_ctrl.COMPILED),
    }
    print(f"controller step: median {med:.1f} us; in-process JSBSim experiment: real-time"
          f" factor {rtf:.1f} ({wall:.2f} s for {len(CASES) * spec.duration_s:g} s simulated)")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
