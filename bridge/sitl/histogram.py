"""Fixed-memory quantiles for loop statistics (period error, command latency).

Values are counted in log-spaced bins of 0.1 % relative width from 1e-6 to 1e6 (any unit;
the bridge uses milliseconds), so an hour at 1 kHz costs no more memory than a second.
A quantile is the upper edge of its bin: within 0.1 % above the exact value. The maximum
is kept exactly. Values below the range count in the first bin, above it in the last.
"""

from __future__ import annotations

import math
from array import array

_LO, _HI, _STEP = 1e-6, 1e6, 1.001


class Histogram:
    def __init__(self) -> None:
        self._k = 1.0 / math.log(_STEP)
        self._n = int(math.log(_HI / _LO) * self._k) + 2
        self._counts = array("q", bytes(8 * self._n))
        self.count = 0
        self.max: float | None = None

    def add(self, v: float) -> None:
        if v != v:  # NaN: not a measurement
            return
        i = 0 if v <= _LO else min(self._n - 1, int(math.log(v / _LO) * self._k) + 1)
        self._counts[i] += 1
        self.count += 1
        if self.max is None or v > self.max:
            self.max = v

    def quantile(self, q: float) -> float | None:
        """The q-quantile (0 < q <= 1), or None when empty."""
        if self.count == 0:
            return None
        rank = max(1, math.ceil(q * self.count))
        seen = 0
        for i, c in enumerate(self._counts):
            seen += c
            if seen >= rank:
                edge = _LO * _STEP ** i if i else _LO
                return min(edge, self.max) if self.max is not None else edge
        return self.max
