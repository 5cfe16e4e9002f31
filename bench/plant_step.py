"""Benchmark: microseconds per JSBSim physics step, including a command write and a state read.

Prints a few human-readable lines, then one JSON object on the last line
(key ``plant_step_us_median``; target <= 20 us here).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _calibration import calibration_us

from bridge.plants.jsbsim import JSBSimPlant


def main(batches: int = 30, steps_per_batch: int = 1000) -> dict[str, float]:
    cal = calibration_us()
    plant = JSBSimPlant(physics_hz=1000.0)
    cmds = [1.0, -1.0, 2.0, 2.0, 0.5, 0.5, -1.0, 1.0]
    per_step_us: list[float] = []
    bare_us: list[float] = []
    for _ in range(batches):
        t0 = time.perf_counter()
        for _ in range(steps_per_batch):
            plant.set_commands(cmds)
            plant.step()
            plant.state()
        t1 = time.perf_counter()
        for _ in range(steps_per_batch):
            plant.step()
        t2 = time.perf_counter()
        per_step_us.append((t1 - t0) / steps_per_batch * 1e6)
        bare_us.append((t2 - t1) / steps_per_batch * 1e6)
    result = {
        "plant_step_us_median": round(statistics.median(per_step_us), 2),
        "plant_step_us_p90": round(statistics.quantiles(per_step_us, n=10)[-1], 2),
        "jsbsim_run_only_us_median": round(statistics.median(bare_us), 2),
        "steps": batches * steps_per_batch,
        "simulated_s": round(plant.t_s, 3),
        "calibration_us": cal,
    }
    result["plant_step_over_calibration"] = round(result["plant_step_us_median"] / cal, 3)
    print(f"physics step + command write + state read: {result['plant_step_us_median']} us"
          f" (JSBSim run alone {result['jsbsim_run_only_us_median']} us)")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
