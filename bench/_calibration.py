"""A fixed pure-Python workload, timed in the same run as a benchmark.

This machine's speed varies by several times from minute to minute (shared cores), so every
benchmark also prints ``calibration_us`` (the median time of this workload) and its own
figures divided by it: compare those ratios between runs, not the raw microseconds.
"""

from __future__ import annotations

import math
import statistics
import time


def _work() -> float:
    acc = 0.0
    for i in range(200):
        x = i * 0.001
        acc += math.sin(x) * x + (x * x) / (1.0 + x)
    return acc


def calibration_us(repeats: int = 200) -> float:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _work()
        samples.append((time.perf_counter() - t0) * 1e6)
    return round(statistics.median(samples), 3)
