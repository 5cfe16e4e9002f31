"""Lockstep: JSBSim steps only when the bridge holds the command echoing the current
frame's ``time_usec``; there are no wall-clock waits.

The frame is :func:`bridge.flight.frame.fly_frames`'s; this module is its lockstep link
(:class:`Lockstep`). A frame whose command does not arrive within ``--resend-timeout`` is
resent; after ``--max-resends`` resends the run stops with :class:`LinkError` naming the
frame. Commands for older frames (stale) are ignored and counted, never applied. The wait
for the command is the :class:`x33ftc_ctrl.link.wait.Waiter`'s (by default it polls for a
window learnt from the observed waits and blocks when polling stops paying). Frame k's
truth row is built and written after frame k+1's state has gone out, while the controller
computes.

With the link model on (``--link``, :mod:`bridge.flight.link`), each frame sends the state
that the model delivers then (none: the frame waits for nothing, the held command stays),
and applies the newest command the model has let arrive: the controller process sees the
very sequence of states its in-process twin sees.
"""

from __future__ import annotations

import time
from array import array
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from bridge.flight.frame import Frames, Held, StoppedError, fly_frames, reported
from bridge.sitl.truth import truth_row
from x33ftc_ctrl.codec.wire import controls_from_deflections, deflections_from_controls

if TYPE_CHECKING:
    from bridge.sitl.bridge_process import BridgeProcess
    from x33ftc_ctrl.codec.wire import StateFrame

State = tuple[Any, "StateFrame"]
"""A frame's measurement in SITL: the plant's state (the truth) and the state frame sent."""


class LinkError(RuntimeError):
    """The controller stopped answering in lockstep."""


def run_lockstep(b: BridgeProcess, n: int, writer: Any) -> int:
    """Fly ``n`` frames; returns the frames flown."""
    link = Lockstep(b, writer)
    side = Frames[State, Sequence[float]](b.plant, lambda t: b.gcs_faults.apply(b.plant, t),
                                          b.plant.frame, b.injector.commands, link.advance,
                                          b.ratio)
    try:
        return fly_frames(n, side, link, link.record, b.held)
    finally:  # the last frame's row, held back while waiting, is never lost
        link.flush()


class Lockstep:
    """The lockstep link: frame k's state out, then its echo awaited (resent when late);
    through the link model when one is on."""

    def __init__(self, b: BridgeProcess, writer: Any) -> None:
        self.b, self.writer = b, writer
        self.link, self.waiter, self.netem = b.link, b.waiter, b.netem
        self.counters = b.link.counters
        self.tr = b.trace.marks if b.trace is not None else None
        """The cycle trace (--trace; the bridge refuses it with the link model)."""
        self.rows: list[Any] = []
        """What frame k's truth row is made of, until frame k+1's state is out."""
        self.lat = float("nan")
        self.arrived = 0
        self.held = Held[tuple[tuple[float, ...], int]](
            (controls_from_deflections(b.held, b.scale), -1))
        """The command in force, as the next state reports it: its controls and the
        time_usec of the state it answered (-1: none yet)."""
        b.link.sock.setblocking(False)

    def flush(self) -> None:
        while self.rows:
            self.writer.append(truth_row(*self.rows.pop()))

    def begin(self, k: int) -> bool:
        if self.b.stop:
            return False
        if self.tr is not None:
            self.tr.append(time.perf_counter_ns())
        return True

    def exchange(self, k: int, state: State) -> Sequence[float] | None:
        netem = self.netem
        sf = reported(state[1], self.held, k)
        if netem is not None:  # the link model: the state that reaches the controller now
            netem.down.send(k, sf)
            got_sf = netem.down.deliver(k)
            if got_sf is None:  # nothing new reaches it: the held command stays in force
                self.flush()
                self.lat = float("nan")
                return self._up(k, None)
            sf = got_sf
        received = self._round_trip(k, sf)
        if netem is None:
            self.held.took(k, received[1])
            return received[0]
        return self._up(k, received)

    def _round_trip(self, k: int, sf: StateFrame
                    ) -> tuple[tuple[float, ...], tuple[tuple[float, ...], int]]:
        """``sf`` sent, and the command echoing its ``time_usec`` awaited: its deflections
        and its report."""
        b, link, waiter, counters, tr = self.b, self.link, self.waiter, self.counters, self.tr
        ns = time.perf_counter_ns
        t_usec, sent = link.send_state(sf, tr)
        waiter.begin(sent)
        self.flush()  # the previous frame's row, while the controller works
        if tr is not None:
            tr.append(ns())
        cmd = None
        resends = 0
        while cmd is None:
            got = waiter.poll(link.sock)
            if got is None:
                waiter.will_block()
                got = link.recv_wait(b.resend_timeout)
            if got is None:
                if b.stop:
                    raise StoppedError
                resends += 1
                counters["resends"] += 1
                counters["packets_lost"] += 1
                if resends > b.max_resends:
                    raise LinkError(
                        f"no command for frame {k} (t = {b.plant.t_s:.6f} s, time_usec"
                        f" {t_usec}) after {b.max_resends} resends in"
                        f" {b.max_resends * b.resend_timeout:.2f} s")
                t_usec, _ = link.send_state(sf)
                continue
            if tr is not None:
                self.arrived = ns()
            for c in link.commands_in(*got):
                if c.time_usec == t_usec and cmd is None:
                    cmd = c
                elif c.time_usec == t_usec:
                    counters["duplicates"] += 1
                elif c.time_usec < t_usec:
                    counters["stale"] += 1
                else:
                    counters["packets_rejected"] += 1
            if b.stop:
                raise StoppedError
        waiter.end()
        self.lat = (time.perf_counter() - sent) * 1e3
        b.latency_ms.add(self.lat)
        controls = cmd.controls[: len(b.names)]
        return deflections_from_controls(controls, b.scale), (controls, cmd.time_usec)

    def _up(self, k: int, received: tuple[tuple[float, ...], Any] | None
            ) -> tuple[float, ...] | None:
        """Through the link model: the command computed now (if any, with its report) goes
        up; the newest one to have arrived, held until the next."""
        netem, b = self.netem, self.b
        assert netem is not None
        if received is not None:
            netem.up.send(k, received)
        arrived = netem.up.deliver(k)
        if arrived is None:
            return None
        held: tuple[float, ...] = arrived[0]
        b.held, b.held_frame = held, k
        self.held.took(k, arrived[1])
        return held

    def record(self, k: int, state: State, held: Sequence[float],
               applied: Sequence[float]) -> bool:
        b = self.b
        age = 0 if self.netem is None else k - b.held_frame
        self.rows.append((state[0], b.injector.effectiveness_now(), held, applied, False, age,
                          0.0, self.lat))
        if self.tr is not None:
            self.tr += array("q", (self.arrived, time.perf_counter_ns()))
        return True

    def advance(self, ratio: int) -> None:
        t_step = time.perf_counter()
        self.b.plant.advance(ratio)
        self.b.jsbsim_s += time.perf_counter() - t_step
        if self.tr is not None:
            self.tr.append(time.perf_counter_ns())
