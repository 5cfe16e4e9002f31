"""Real time: frame k starts at t0 + k * period (absolute deadlines: no accumulated drift).

The latest valid command is held (zero-order hold). Late frames count as deadline misses.
The bridge blocks in ``select`` until ``--spin-us`` before each deadline, then polls: a
busy CPU starts the frame on time, a halted one may wake a millisecond late. If no valid
command arrives for ``--link-timeout`` seconds the link-loss failsafe engages: every
surface is commanded to 0 deg (neutral), until commands return.

With the link model (:mod:`bridge.flight.link`) each frame sends the state the model
delivers then, and a command the controller sends is applied at the frame the model lets
it arrive; the latency in loop.json (``command_latency_ms_*``) then runs from the making of
the state to the frame its command is applied, the model's delays and the network's own.
"""

from __future__ import annotations

import select
import time
from typing import TYPE_CHECKING, Any

from bridge.sitl.truth import truth_row
from x33ftc_ctrl.codec.wire import deflections_from_controls

if TYPE_CHECKING:
    from bridge.sitl.bridge_process import BridgeProcess
    from x33ftc_ctrl.codec.wire import StateFrame


def _send(b: BridgeProcess, sf: StateFrame, k: int, sent_at: dict[int, tuple[int, float]],
          t_usec: int) -> tuple[int, float]:
    """Frame ``k``'s state to the controller, through the link model when there is one
    (then the state it delivers now, if any, timed from when it was made). Returns the
    newest time_usec sent and when."""
    now = time.perf_counter()
    if b.netem is not None:
        b.netem.down.send(k, (sf, now))
        got = b.netem.down.deliver(k)
        if got is None:
            return t_usec, now
        sf, made = got
        t, _ = b.link.send_state(sf)
        sent_at[t] = (k, made)
        return t, made
    t, sent = b.link.send_state(sf)
    sent_at[t] = (k, sent)
    return t, sent


def run_realtime(b: BridgeProcess, n: int, writer: Any) -> int:
    """Fly ``n`` frames against the wall clock; returns the frames flown."""
    link = b.link
    sock, counters = link.sock, link.counters
    sock.setblocking(False)
    held = [0.0] * len(b.names)
    neutral = [0.0] * len(b.names)
    sent_at: dict[int, tuple[int, float]] = {}
    last_cmd_wall = time.perf_counter()
    last_cmd_frame = -1
    newest_echo = -1
    failsafe = False
    netem = b.netem
    frame_now = [0]
    state, sf = b.plant.frame()
    # may be answered before frame 0
    t_usec, sent = _send(b, sf, 0, sent_at, t_usec=-1)
    t0 = time.perf_counter() + 2 * b.period
    held_box = [held]
    last_latency_ms = [float("nan")]

    def drain(now: float) -> None:
        """Take every waiting datagram; keep the newest valid command."""
        nonlocal newest_echo, last_cmd_wall, last_cmd_frame
        while True:
            try:
                got = sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue  # ICMP port unreachable from an earlier send: not a datagram
            for c in link.commands_in(*got):
                info = sent_at.pop(c.time_usec, None)
                if info is None or c.time_usec <= newest_echo:
                    counters["stale" if c.time_usec <= newest_echo else
                             "packets_rejected"] += 1
                    continue
                newest_echo = c.time_usec
                frame_k, sent = info
                cmd = list(deflections_from_controls(c.controls[: len(b.names)], b.scale))
                if netem is not None:  # up the link model: applied when it arrives
                    netem.up.send(frame_now[0], (cmd, sent, frame_k))
                    continue
                last_latency_ms[0] = (now - sent) * 1e3
                b.latency_ms.add(last_latency_ms[0])
                held_box[0] = cmd
                last_cmd_wall, last_cmd_frame = now, frame_k

    spin = max(b.spin_s, 0.0002)
    if b.rt_priority > 0:
        # under SCHED_FIFO a poll that never ends (a window as long as the period) would
        # run into the kernel's RT throttling: 50 ms stalls each second, measured at 1 kHz
        # with the 2 ms default; half the period leaves the core idle half the time
        spin = min(spin, 0.5 * b.period)
    for k in range(n):
        if b.stop:
            return k
        deadline = t0 + k * b.period
        while True:  # wait for the deadline, taking commands as they arrive
            now = time.perf_counter()
            wait = deadline - now
            if wait <= 0:
                break
            if wait > spin + 0.0001:  # block until spin before it; then poll
                ready, _, _ = select.select([sock], [], [], wait - spin)
                if ready:
                    drain(time.perf_counter())
        start = time.perf_counter()
        perr = (start - deadline) * 1e3
        b.period_err_ms.add(perr)
        frame_now[0] = k
        drain(start)
        if netem is not None and (arr := netem.up.deliver(k)) is not None:
            cmd, sent, frame_k = arr  # latency: from the state made to its command used
            last_latency_ms[0] = (start - sent) * 1e3
            b.latency_ms.add(last_latency_ms[0])
            held_box[0] = cmd
            last_cmd_wall, last_cmd_frame = start, frame_k
        held = held_box[0]
        lat = last_latency_ms[0]
        # states older than the newest echo can no longer be answered usefully: lost
        for tu in [tu for tu in sent_at if tu < newest_echo]:
            del sent_at[tu]
            counters["packets_lost"] += 1
        was = failsafe
        failsafe = start - last_cmd_wall > b.link_timeout
        if failsafe != was:
            b.events.append({"t_s": b.plant.t_s, "event": (
                f"link-loss failsafe engaged: no command for {b.link_timeout:g} s,"
                " surfaces to neutral (0 deg)" if failsafe else "link restored")})
        received = held
        t = b.plant.t_s
        b.gcs_faults.apply(b.plant, t)
        applied = b.injector.commands(neutral if failsafe else held)
        b.plant.set_commands(applied)
        writer.append(truth_row(state, b.injector.effectiveness_now(), received, applied,
                                failsafe, k - last_cmd_frame - 1, perr, lat))
        b.plant.advance(b.ratio)
        state, sf = b.plant.frame()
        t_usec, sent = _send(b, sf, k + 1, sent_at, t_usec)
        if len(sent_at) > 1000:  # never answered: lost
            oldest = min(sent_at)
            del sent_at[oldest]
            counters["packets_lost"] += 1
        if time.perf_counter() > deadline + b.period:
            b.deadline_misses += 1
    b.loop_end = time.perf_counter()
    # the controller answers the state after the last frame too: wait for that answer
    # (at most --link-timeout), so that nothing it sent is in flight when the socket
    # closes; a state still unanswered then is lost
    end = time.perf_counter() + b.link_timeout
    while t_usec in sent_at and not b.stop:
        wait = end - time.perf_counter()
        if wait <= 0:
            break
        ready, _, _ = select.select([sock], [], [], wait)
        if ready:
            drain(time.perf_counter())
    counters["packets_lost"] += len(sent_at)
    return n
