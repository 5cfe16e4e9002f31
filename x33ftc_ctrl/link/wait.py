"""How a lockstep process waits for its peer's next datagram (both processes use it).

In lockstep each process sends, then waits for the other's answer: the bridge for the
command (the controller's step, ~0.1 ms), the controller for the next state (the bridge's
JSBSim steps, ~0.2 ms). Four strategies (``--wait``):

- ``poll``: try the non-blocking socket until ``--spin-us`` after the send, then block. A
  spinning CPU takes the answer sooner than a halted one wakes: the fastest on a quiet
  machine. On shared cores the spinner takes the CPU its peer needs to compute the answer;
  measured on 2 cores with 2 busy processes beside it, lockstep fell to 7 % of its quiet
  rate (docs/benchmarks.md, "Lockstep wait strategies").
- ``block``: block in ``select`` at once; the kernel wakes the process when the answer
  comes. Slower when quiet (a wake-up per datagram), unharmed by load.
- ``yield``: ``poll``, calling ``sched_yield`` between tries.
- ``adaptive`` (the default): ``poll`` with a window learnt from the observed waits, which
  falls back to ``block`` when polling stops paying, and tries polling again later.

The adaptive rule, evaluated every ``EPOCH`` waits (each wait is timed from the send to the
answer's arrival; "polled" if the answer came within the poll window):

=====  ==========================================================================
 A1    window = clamp(WINDOW_GAIN * p90(waits of the epoch), WINDOW_MIN_S, spin cap)
 A2    polling -> blocking when more than FALL_THROUGH of the epoch's waits outlasted
       the window (the peer did not get the CPU in time: the spinner holds it; the
       epoch ends early when that many have), or when the epoch's mean wait exceeds
       the last blocking epoch's mean
 A3    blocking -> polling (one probe epoch) after ``hold`` blocking epochs; a failed
       probe doubles ``hold`` (HOLD_MIN .. HOLD_MAX epochs), a kept one resets it
=====  ==========================================================================

Nothing here changes what is computed, only when: lockstep results are the same whatever
the strategy (tests/test_sitl.py).
"""

from __future__ import annotations

import os
import socket
import time
from typing import Any

STRATEGIES = ("adaptive", "poll", "block", "yield")
EPOCH = 128
WINDOW_GAIN = 2.0
WINDOW_MIN_S = 50e-6
FALL_THROUGH = 0.25
HOLD_MIN, HOLD_MAX = 4, 64


def wait_arg(text: str) -> str:
    """``--wait`` (both processes), checked."""
    if text not in STRATEGIES:
        raise ValueError(f"--wait must be one of {', '.join(STRATEGIES)}; got {text!r}")
    return text


class Waiter:
    """``begin()`` at a send; ``poll(sock)`` polls until the window after that send closes
    (at least one try); if it got nothing the caller calls ``will_block()`` and blocks
    itself; ``end()`` when the answer is in (a wait is recorded once per ``begin``)."""

    def __init__(self, strategy: str, spin_s: float) -> None:
        self.strategy = wait_arg(strategy)
        self.cap_s = float(spin_s)
        self.window_s = 0.0 if strategy == "block" else self.cap_s
        self.polling = self.window_s > 0.0
        self._yield = strategy == "yield"
        self._start = 0.0
        self._open = False
        self._blocked = False
        self._waits: list[float] = []
        self._fell = 0
        self._hold = HOLD_MIN
        self._blocked_for = 0
        self._block_mean = float("inf")
        self.epochs = {"poll": 0, "block": 0}
        self.switches = 0
        self.waits = 0
        self.polled = 0
        self.wait_s_sum = 0.0

    def begin(self, at: float | None = None) -> None:
        """A send at ``at`` (``time.perf_counter``; default now): the wait starts."""
        self._start = time.perf_counter() if at is None else at
        self._open, self._blocked = True, False

    def will_block(self) -> None:
        self._blocked = True

    def poll(self, sock: socket.socket) -> tuple[bytes, Any] | None:
        """A datagram, polling until the window closes; None when it closed first."""
        end = self._start + self.window
        clock, yield_ = time.perf_counter, self._yield
        while True:
            try:
                return sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                if clock() >= end:
                    return None
                if yield_:
                    os.sched_yield()

    def end(self) -> None:
        """The answer is in (polled, unless ``will_block`` came first)."""
        if not self._open:
            return
        w = time.perf_counter() - self._start
        polled = not self._blocked
        self._open = False
        self.waits += 1
        self.wait_s_sum += w
        self.polled += polled
        self._waits.append(w)
        self._fell += not polled
        # an epoch ends after EPOCH waits, or as soon as polling has visibly failed (A2):
        # on a loaded machine a failing poll costs a whole window per wait
        if len(self._waits) >= EPOCH or (self.polling and self._fell > FALL_THROUGH * EPOCH):
            self._epoch()

    def _epoch(self) -> None:
        waits = sorted(self._waits)
        mean = sum(waits) / len(waits)
        fell = self._fell / len(waits)
        self._waits.clear()
        self._fell = 0
        self.epochs["poll" if self.polling else "block"] += 1
        if self.strategy != "adaptive":
            return
        if self.polling:
            if fell > FALL_THROUGH or mean > self._block_mean:  # A2
                self.polling = False
                self.switches += 1
                self._blocked_for = 0
                self._hold = min(HOLD_MAX, self._hold * 2)
            else:
                self._hold = HOLD_MIN
            p90 = waits[int(0.9 * (len(waits) - 1))]
            self.window_s = min(self.cap_s, max(WINDOW_MIN_S, WINDOW_GAIN * p90))  # A1
            return
        self._block_mean = mean
        self._blocked_for += 1
        if self._blocked_for >= self._hold and self.cap_s > 0.0:  # A3: probe
            self.polling = True
            self.switches += 1

    @property
    def mean_wait_s(self) -> float:
        """The mean wait so far [s] (0 before the first)."""
        return self.wait_s_sum / max(1, self.waits)

    @property
    def window(self) -> float:
        """The poll window now [s] (0 while blocking)."""
        return self.window_s if self.polling else 0.0

    def record(self) -> dict[str, Any]:
        """For loop.json / the controller's counters."""
        n = max(1, self.waits)
        total = max(1, self.epochs["poll"] + self.epochs["block"])
        return {"strategy": self.strategy, "spin_cap_us": round(self.cap_s * 1e6, 1),
                "window_us": round(self.window * 1e6, 1),
                "polling_fraction": round(self.epochs["poll"] / total, 4),
                "switches": self.switches, "waits": self.waits,
                "answered_in_poll": round(self.polled / n, 4),
                "wait_us_mean": round(self.mean_wait_s * 1e6, 2)}
