"""Lockstep: JSBSim steps only when the bridge holds the command echoing the current
frame's ``time_usec``; there are no wall-clock waits.

A frame whose command does not arrive within ``--resend-timeout`` is resent; after
``--max-resends`` resends the run stops with :class:`LinkError` naming the frame. Commands
for older frames (stale) are ignored and counted, never applied. The wait for the command
is the :class:`x33ftc_ctrl.link.wait.Waiter`'s (by default it polls for a window learnt from the
observed waits and blocks when polling stops paying). Frame k's truth row is built and
written after frame k+1's state has gone out, while the controller computes.

With the link model on (``--link``, :mod:`bridge.flight.link`), each frame sends the state
that the model delivers then (none: the frame waits for nothing, the held command stays),
and applies the newest command the model has let arrive: the controller process sees the
very sequence of states its in-process twin sees.
"""

from __future__ import annotations

import time
from array import array
from typing import TYPE_CHECKING, Any

from bridge.sitl.truth import truth_row
from x33ftc_ctrl.codec.wire import deflections_from_controls

if TYPE_CHECKING:
    from bridge.sitl.bridge_process import BridgeProcess


class LinkError(RuntimeError):
    """The controller stopped answering in lockstep."""


def run_lockstep(b: BridgeProcess, n: int, writer: Any) -> int:
    """Fly ``n`` frames; returns the frames flown."""
    rows: list[Any] = []
    try:
        return _loop(b, n, writer, rows)
    finally:  # the last frame's row, held back while waiting, is never lost
        for args in rows:
            writer.append(truth_row(*args))


def _loop(b: BridgeProcess, n: int, writer: Any, rows: list[Any]) -> int:
    """``rows`` holds what frame k's truth row is made of until frame k+1's state is out."""
    link, waiter, clock = b.link, b.waiter, time.perf_counter
    sock, counters = link.sock, link.counters
    netem = b.netem
    tr = b.trace.marks if b.trace is not None else None
    ns = time.perf_counter_ns
    sock.setblocking(False)
    for k in range(n):
        if b.stop:
            return k
        if tr is not None:
            tr.append(ns())
        t = b.plant.t_s
        b.gcs_faults.apply(b.plant, t)
        state, sf = b.plant.frame()
        if netem is not None:  # the link model: the state that reaches the controller now
            netem.down.send(k, sf)
            got_sf = netem.down.deliver(k)
            if got_sf is None:  # nothing new reaches it: the held command stays in force
                while rows:
                    writer.append(truth_row(*rows.pop()))
                _apply(b, k, state, None, rows, float("nan"))
                continue
            sf = got_sf
        t_usec, sent = link.send_state(sf, tr)
        waiter.begin(sent)
        while rows:  # the previous frame's row, while the controller works
            writer.append(truth_row(*rows.pop()))
        if tr is not None:
            tr.append(ns())
        cmd = None
        arrived = 0
        resends = 0
        while cmd is None:
            got = waiter.poll(sock)
            if got is None:
                waiter.will_block()
                got = link.recv_wait(b.resend_timeout)
            if got is None:
                if b.stop:
                    return k
                resends += 1
                counters["resends"] += 1
                counters["packets_lost"] += 1
                if resends > b.max_resends:
                    raise LinkError(
                        f"no command for frame {k} (t = {t:.6f} s, time_usec {t_usec}) after"
                        f" {b.max_resends} resends in"
                        f" {b.max_resends * b.resend_timeout:.2f} s")
                t_usec, _ = link.send_state(sf)
                continue
            if tr is not None:
                arrived = ns()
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
                return k
        waiter.end()
        lat = (time.perf_counter() - sent) * 1e3
        b.latency_ms.add(lat)
        received = deflections_from_controls(cmd.controls[: len(b.names)], b.scale)
        if netem is not None:
            _apply(b, k, state, received, rows, lat)
            continue
        applied = b.injector.commands(received)
        b.plant.set_commands(applied)
        rows.append((state, b.injector.effectiveness_now(), received, applied, False, 0, 0.0,
                     lat))
        if tr is not None:
            tr += array("q", (arrived, ns()))
        t_step = clock()
        b.plant.advance(b.ratio)
        b.jsbsim_s += clock() - t_step
        if tr is not None:
            tr.append(ns())
    return n


def _apply(b: BridgeProcess, k: int, state: Any, received: tuple[float, ...] | None,
           rows: list[Any], lat: float) -> None:
    """Through the link model: the command computed now (if any) goes up, the newest one
    to have arrived is applied (held until the next), and JSBSim steps."""
    netem = b.netem
    assert netem is not None
    if received is not None:
        netem.up.send(k, tuple(received))
    arrived = netem.up.deliver(k)
    if arrived is not None:
        b.held, b.held_frame = arrived, k
    applied = b.injector.commands(b.held)
    b.plant.set_commands(applied)
    rows.append((state, b.injector.effectiveness_now(), b.held, applied, False,
                 k - b.held_frame, 0.0, lat))
    t_step = time.perf_counter()
    b.plant.advance(b.ratio)
    b.jsbsim_s += time.perf_counter() - t_step
