"""``x33-bridge``: JSBSim (X-33), the simulation clock and fault injection, as a process.

Each control frame it sends the state datagram (ODOMETRY + HIL_SENSOR, see
:mod:`x33ftc_ctrl.wire`) to the controller and applies the HIL_ACTUATOR_CONTROLS it gets
back. Two timing modes:

- ``lockstep``: JSBSim steps only when the bridge holds the command echoing the current
  frame's ``time_usec``; there are no wall-clock waits. A frame whose command does not
  arrive within ``--resend-timeout`` is resent; after ``--max-resends`` resends the run stops
  with an error naming the frame. Commands for older frames (stale) are ignored and
  counted, never applied. The bridge waits for the command as ``--wait`` says (by default
  it polls for a window learnt from the observed waits, capped at ``--spin-us``, and blocks
  when polling stops paying: see :mod:`x33ftc_ctrl.wait`), and writes each frame's truth
  row while the controller computes the next one.
- ``realtime``: frame k starts at t0 + k * period (absolute deadlines: no accumulated
  drift); the latest valid command is held (zero-order hold). Late frames count as deadline
  misses. The bridge blocks in ``select`` until ``--spin-us`` before each deadline, then
  polls: a busy CPU starts the frame on time, a halted one may wake a millisecond late. If
  no valid command arrives for ``--link-timeout`` seconds the link-loss failsafe
  engages: every surface is commanded to 0 deg (neutral), until commands return.

Where the system allows it (root or CAP_SYS_NICE) the bridge runs at niceness ``--nice``
(-10 by default), and in real time under SCHED_FIFO at ``--rt-priority`` (10 by default):
on a busy machine an ordinary process wakes too late for its deadlines, and a lockstep
pair at niceness 0 beside two busy processes ran at 0.36-0.6 of its quiet rate against
0.8 at -10 (docs/benchmarks.md, "Lockstep and real time on a loaded machine").

Outputs in ``--out``: ``truth.csv`` (one row per frame: state, commands received and
applied, surface positions, effectiveness, failsafe, timing), ``traffic.tlog`` (every
MAVLink frame sent and received, readable by pymavlink's mavlogdump.py), ``events.json``
(fault injections, failsafe transitions) and ``loop.json`` (loop statistics). SIGINT or
SIGTERM stop the run; everything written up to then is flushed.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import select
import socket
import struct
import sys
import time
from array import array
from collections.abc import Sequence
from pathlib import Path
from typing import Any, BinaryIO

from pymavlink.dialects.v20 import common as mavlink

from bridge.experiment import ExperimentSpec, JSBSimAdapter, state_frame
from bridge.faults import Fault, FaultInjector, ScenarioError, load_scenario
from bridge.histogram import Histogram
from bridge.plant import PlantState
from x33ftc_ctrl.binlog import BinaryLog
from x33ftc_ctrl.cycletrace import BRIDGE_MARKS, CycleTrace
from x33ftc_ctrl.gcs import FailureRefusedError, parse_inject_failure
from x33ftc_ctrl.node import (
    COMP_AUTOPILOT,
    COMP_BRIDGE,
    command_long,
    ignore_stop_signals,
    is_shutdown,
    nice_arg,
    packed,
    parse_hostport,
    rt_priority_arg,
    set_niceness,
    set_rt_priority,
    shutdown_command,
    spin_seconds,
    stop_on_signals,
)
from x33ftc_ctrl.udp import kernel_drops, udp_socket
from x33ftc_ctrl.wait import STRATEGIES, Waiter, wait_arg
from x33ftc_ctrl.wire import (
    COMMAND_LONG_ID,
    HIL_ACTUATOR_CONTROLS_ID,
    Packer,
    WireError,
    decode_command,
    deflections_from_controls,
    iter_frames,
    parse_command_datagram,
)

DEG = 180.0 / math.pi


class LinkError(RuntimeError):
    """The controller stopped answering in lockstep."""


class TLog:
    """MAVLink telemetry log: each frame preceded by a big-endian uint64 of wall time [us]."""

    def __init__(self, path: Path) -> None:
        self.fh: BinaryIO = path.open("wb")

    def write_frames(self, frames: Sequence[bytes]) -> None:
        stamp = struct.pack(">Q", int(time.time() * 1e6))
        for raw in frames:
            self.fh.write(stamp)
            self.fh.write(raw)

    def close(self) -> None:
        self.fh.close()


class Bridge:
    def __init__(self, args: argparse.Namespace) -> None:
        self.scenario, _ = load_scenario(args.scenario)
        self.mode = args.mode
        self.rate_hz = float(args.rate)
        self.period = 1.0 / self.rate_hz
        self.ratio = int(args.physics_ratio)
        if self.ratio < 1 or not self.rate_hz > 0:
            raise ValueError("--rate must be > 0 and --physics-ratio an integer >= 1")
        self.duration = float(args.duration or self.scenario.duration_s)
        self.plant = JSBSimAdapter(self.rate_hz * self.ratio, _spec(args))
        self.vehicle = self.plant.vehicle
        self.names = self.vehicle.surface_names
        self.scale = [s.max_abs_deg for s in self.vehicle.surfaces]
        self.injector = FaultInjector(self.scenario.faults, self.names)
        host_c, port_c = parse_hostport(args.ctrl, "--ctrl")
        try:
            self.ctrl_addr = socket.getaddrinfo(host_c, port_c, socket.AF_INET,
                                                socket.SOCK_DGRAM)[0][4][:2]
        except socket.gaierror as exc:
            raise ValueError(f"--ctrl {args.ctrl}: {exc.strerror}") from None
        self.injections: list[Any] = []
        host, port = parse_hostport(args.listen, "--listen")
        self.sock = udp_socket((host, port))
        self.packer = Packer(1, COMP_BRIDGE)
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=COMP_BRIDGE)
        self.resend_timeout = float(args.resend_timeout)
        self.max_resends = int(args.max_resends)
        self.link_timeout = float(args.link_timeout)
        self.spin_s = spin_seconds(args.spin_us)
        self.waiter = Waiter(wait_arg(args.wait), self.spin_s)
        self.trace = CycleTrace(args.trace, BRIDGE_MARKS) if args.trace else None
        if self.trace is not None and self.mode != "lockstep":
            raise ValueError("--trace is for lockstep runs")
        self._jsbsim_s = 0.0
        """Lockstep: the time spent in JSBSim's steps (loop.json's cycle split)."""
        self.out = Path(args.out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.stop = False
        self.stopped_by_peer = False
        self.counters = {"packets_lost": 0, "packets_rejected": 0, "stale": 0, "resends": 0,
                         "duplicates": 0, "wrong_source": 0, "faults_injected": 0,
                         "faults_refused": 0, "datagrams": 0, "datagrams_sent": 0,
                         "kernel_dropped": 0}
        """packets_* ... faults_*: see loop.json in docs/sitl.md; datagrams read (any source),
        sent to the controller, and dropped by the kernel before they were read."""
        self.period_err_ms = Histogram()
        self.latency_ms = Histogram()
        self._last_latency_ms = math.nan
        self.deadline_misses = 0
        self.nice = os.getpriority(os.PRIO_PROCESS, 0)
        """The niceness the loop runs at (loop.json)."""
        self.rt_priority = 0
        """Its SCHED_FIFO priority, 0 under the fair scheduler (loop.json)."""
        self._loop_end = 0.0
        """When the realtime loop's last frame ended (before the wait for its last answer)."""
        self.events: list[dict[str, Any]] = []

    # -- receiving -----------------------------------------------------------------------
    def _commands_in(self, data: bytes, src: Any) -> list[Any]:
        """Valid HIL_ACTUATOR_CONTROLS in a datagram; counts the rest (malformed datagrams
        are counted and not logged as MAVLink). Only the controller's address is heard; its
        MAV_CMD_INJECT_FAILURE requests are queued for the next frame."""
        self.counters["datagrams"] += 1
        if src[:2] != self.ctrl_addr:
            self.counters["wrong_source"] += 1
            return []
        cmd = parse_command_datagram(data, len(self.names))
        if cmd is not None:  # the usual datagram: one valid command
            self.tlog.write_frames((data,))
            return [cmd]
        try:
            frames = list(iter_frames(data))
        except WireError:
            self.counters["packets_rejected"] += 1
            return []
        self.tlog.write_frames([f.raw for f in frames])
        out = []
        for f in frames:
            if f.msgid == HIL_ACTUATOR_CONTROLS_ID:
                try:
                    out.append(decode_command(f.payload, len(self.names)))
                except WireError:
                    self.counters["packets_rejected"] += 1
            elif f.msgid == COMMAND_LONG_ID and is_shutdown(f.raw):
                self.stopped_by_peer = True
                self.stop = True
            elif f.msgid == COMMAND_LONG_ID and (
                    req := command_long(f.raw, mavlink.MAV_CMD_INJECT_FAILURE)) is not None:
                self.injections.append(req)
            else:
                self.counters["packets_rejected"] += 1
        return out

    def _take_injections(self, t: float) -> list[tuple[Any, int]]:
        """Turn the queued INJECT_FAILURE requests into faults starting now (applied by the
        frame's ``injector.apply``); returns (request, MAV_RESULT) to acknowledge after it."""
        out: list[tuple[Any, int]] = []
        for msg in self.injections:
            params = (msg.param1, msg.param2, msg.param3, msg.param4)
            try:
                req = parse_inject_failure(params, self.names)
            except FailureRefusedError as exc:
                self.counters["faults_refused"] += 1
                self.events.append({"t_s": t, "event": f"ground station: refused: {exc}"})
                out.append((msg, exc.result))
                continue
            for surf in req.surfaces:
                if req.action == "clear":
                    self.injector.clear_surface(surf, t)
                else:
                    self.injector.inject(Fault(surf, req.action, onset_s=t,
                                               magnitude=req.magnitude))
            self.counters["faults_injected"] += 1
            self.events.append({"t_s": t, "event": f"ground station: {req.describe()}"})
            out.append((msg, mavlink.MAV_RESULT_ACCEPTED))
        self.injections = []
        return out

    def _apply_faults(self, t: float) -> None:
        """At a frame boundary: ground-station requests become faults, the injector applies
        every fault to JSBSim, and only then are the requests acknowledged."""
        acks = self._take_injections(t) if self.injections else []
        self.injector.apply(self.plant, t, self.plant.applied_deg)
        if acks:
            self._ack_injections(acks, t)

    def _ack_injections(self, acks: list[tuple[Any, int]], t: float) -> None:
        for msg, result in acks:
            ack = mavlink.MAVLink_command_ack_message(
                mavlink.MAV_CMD_INJECT_FAILURE, result, 0, round(t * 1000),
                msg.get_srcSystem(), msg.get_srcComponent())
            data = packed(self.packer, self.mav, ack)
            self._send(data)
            self.tlog.write_frames([data])

    def _send(self, data: bytes) -> None:
        self.sock.sendto(data, self.ctrl_addr)
        self.counters["datagrams_sent"] += 1

    def _send_state(self, marks: array[int] | None = None) -> tuple[int, float]:
        """Send the frame's state; ``marks``: the cycle trace (encoded, sent)."""
        sf = state_frame(self._state)
        frames = self.packer.state_frames(sf)
        data = frames[0] + frames[1]
        if marks is not None:
            marks.append(time.perf_counter_ns())
        self._send(data)
        if marks is not None:
            marks.append(time.perf_counter_ns())
        t = time.perf_counter()
        self.tlog.write_frames(frames)
        return sf.time_usec, t

    # -- the loop ------------------------------------------------------------------------
    def run(self) -> int:
        m = len(self.names)
        cols = (["t_s", "bank_deg", "aoa_deg", "beta_deg", "p_deg_s", "q_deg_s", "r_deg_s",
                 "alt_m", "qbar_pa", "mach"]
                + [f"{s}_cmd_received_deg" for s in self.names]
                + [f"{s}_cmd_applied_deg" for s in self.names]
                + [f"{s}_pos_deg" for s in self.names]
                + [f"{s}_effectiveness" for s in self.names]
                + ["failsafe", "command_age_frames", "period_error_ms", "command_latency_ms"])
        scales = [1.0] + [DEG] * 6 + [1.0] * (3 + 4 * m + 4)
        self.tlog = TLog(self.out / "traffic.tlog")
        writer = BinaryLog(self.out / "truth.csv", cols, scales)
        n = round(self.duration * self.rate_hz)
        gc.freeze()  # start-up objects out of the collector's way: shorter pauses in the loop
        wall0 = time.perf_counter()
        rc = 0
        frames = 0
        try:
            if self.mode == "lockstep":
                frames = self._lockstep(n, writer)
            else:
                frames = self._realtime(n, writer)
        except LinkError as exc:
            print(f"x33-bridge: {exc}", file=sys.stderr)
            rc = 3
        finally:
            wall = (self._loop_end or time.perf_counter()) - wall0
            if not self.stopped_by_peer:
                try:
                    data = packed(self.packer, self.mav, shutdown_command(1, COMP_AUTOPILOT))
                    self._send(data)
                    self.tlog.write_frames([data])
                except OSError:
                    pass
            writer.close()
            self.tlog.close()
            if self.trace is not None:
                self.trace.close()
            self.counters["kernel_dropped"] = kernel_drops(self.sock)
            self.sock.close()
            sim = frames * self.period
            loop = {
                "mode": self.mode,
                "control_rate_hz": self.rate_hz,
                "physics_rate_hz": self.rate_hz * self.ratio,
                "control_cycles": frames,
                "wall_s": round(wall, 4),
                "simulated_s": round(sim, 6),
                "real_time_factor": round(sim / wall, 4) if wall > 0 else None,
                "deadline_misses": self.deadline_misses if self.mode == "realtime" else 0,
                "period_error_ms_p50": _r(self.period_err_ms.quantile(0.50)),
                "period_error_ms_p99": _r(self.period_err_ms.quantile(0.99)),
                "period_error_ms_max": _r(self.period_err_ms.max),
                "command_latency_ms_p50": _r(self.latency_ms.quantile(0.50)),
                "command_latency_ms_p99": _r(self.latency_ms.quantile(0.99)),
                **self.counters,
                "completed": frames == n,
                "nice": self.nice,
                "rt_priority": self.rt_priority,
                "wait": {**self.waiter.record(), **self._cycle_split(frames, wall)},
                "stopped_by": ("controller" if self.stopped_by_peer else
                               "signal" if self.stop else "error" if rc else "end"),
            }
            (self.out / "loop.json").write_text(json.dumps(loop, indent=2) + "\n")
            events = [{"t_s": t, "event": e} for t, e in self.injector.events] + self.events
            (self.out / "events.json").write_text(json.dumps(events, indent=2) + "\n")
        return rc

    def _cycle_split(self, frames: int, wall: float) -> dict[str, Any]:
        """Lockstep: the mean cycle, split into JSBSim's steps, the wait for the command
        (from the send: the controller's work and both transports) and the rest (the
        bridge's own encoding, decoding, logging and system calls)."""
        if self.mode != "lockstep" or frames == 0:
            return {}
        cycle, jsb = wall / frames * 1e6, self._jsbsim_s / frames * 1e6
        wait = self.waiter.mean_wait_s * 1e6
        return {"cycle_us_mean": round(cycle, 2), "jsbsim_us_mean": round(jsb, 2),
                "bridge_other_us_mean": round(cycle - jsb - wait, 2)}

    @staticmethod
    def _row(s: PlantState, eff: Sequence[float], received: Sequence[float],
             applied: Sequence[float], failsafe: bool, age: int, perr: float, lat: float
             ) -> list[float]:
        """One truth row: frame state ``s``, effectiveness ``eff`` (surface order)."""
        return [s.t_s, s.bank_rad, s.aoa_rad, s.beta_rad, *s.omega_rad_s, s.alt_m, s.qbar_pa,
                s.mach, *received, *applied, *s.surface_pos_deg, *eff,
                float(failsafe), float(age), perr, lat]

    def _recv_wait(self) -> tuple[bytes, Any] | None:
        """Block for up to ``--resend-timeout`` for a datagram on the non-blocking socket."""
        ready, _, _ = select.select([self.sock], [], [], self.resend_timeout)
        if not ready:
            return None
        try:
            return self.sock.recvfrom(65535)
        except (BlockingIOError, InterruptedError):
            return None

    def _lockstep(self, n: int, writer: Any) -> int:
        rows: list[Any] = []
        try:
            return self._lockstep_loop(n, writer, rows)
        finally:  # the last frame's row, held back while waiting, is never lost
            for args in rows:
                writer.append(self._row(*args))

    def _lockstep_loop(self, n: int, writer: Any, rows: list[Any]) -> int:
        """Frame k's truth row is built and written after frame k+1's state has gone out
        (off the critical path: while the controller computes); ``rows`` holds what it is
        made of until then."""
        sock, waiter, clock = self.sock, self.waiter, time.perf_counter
        tr = self.trace.marks if self.trace is not None else None
        ns = time.perf_counter_ns
        sock.setblocking(False)
        for k in range(n):
            if self.stop:
                return k
            if tr is not None:
                tr.append(ns())
            t = self.plant.t_s
            self._apply_faults(t)
            self._state = self.plant.plant.state()
            t_usec, sent = self._send_state(tr)
            waiter.begin(sent)
            while rows:  # the previous frame's row, while the controller works
                writer.append(self._row(*rows.pop()))
            if tr is not None:
                tr.append(ns())
            cmd = None
            arrived = 0
            resends = 0
            while cmd is None:
                got = waiter.poll(sock)
                if got is None:
                    waiter.will_block()
                    got = self._recv_wait()
                if got is None:
                    if self.stop:
                        return k
                    resends += 1
                    self.counters["resends"] += 1
                    self.counters["packets_lost"] += 1
                    if resends > self.max_resends:
                        raise LinkError(
                            f"no command for frame {k} (t = {t:.6f} s, time_usec {t_usec}) after"
                            f" {self.max_resends} resends in"
                            f" {self.max_resends * self.resend_timeout:.2f} s")
                    t_usec, _ = self._send_state()
                    continue
                if tr is not None:
                    arrived = ns()
                for c in self._commands_in(*got):
                    if c.time_usec == t_usec and cmd is None:
                        cmd = c
                    elif c.time_usec == t_usec:
                        self.counters["duplicates"] += 1
                    elif c.time_usec < t_usec:
                        self.counters["stale"] += 1
                    else:
                        self.counters["packets_rejected"] += 1
                if self.stop:
                    return k
            waiter.end()
            lat = (time.perf_counter() - sent) * 1e3
            self.latency_ms.add(lat)
            received = deflections_from_controls(cmd.controls[: len(self.names)], self.scale)
            applied = self.injector.commands(received)
            self.plant.set_commands(applied)
            rows.append((self._state, self.injector.effectiveness_now(), received,
                         applied, False, 0, 0.0, lat))
            if tr is not None:
                tr += array("q", (arrived, ns()))
            t_step = clock()
            self.plant.advance(self.ratio)
            self._jsbsim_s += clock() - t_step
            if tr is not None:
                tr.append(ns())
        return n

    def _realtime(self, n: int, writer: Any) -> int:
        sock = self.sock
        sock.setblocking(False)
        held = [0.0] * len(self.names)
        neutral = [0.0] * len(self.names)
        sent_at: dict[int, tuple[int, float]] = {}
        last_cmd_wall = time.perf_counter()
        last_cmd_frame = -1
        newest_echo = -1
        failsafe = False
        self._state = self.plant.plant.state()
        t_usec, sent = self._send_state()  # the controller may answer before frame 0
        sent_at[t_usec] = (0, sent)
        t0 = time.perf_counter() + 2 * self.period
        held_box = [held]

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
                for c in self._commands_in(*got):
                    info = sent_at.pop(c.time_usec, None)
                    if info is None or c.time_usec <= newest_echo:
                        self.counters["stale" if c.time_usec <= newest_echo else
                                      "packets_rejected"] += 1
                        continue
                    newest_echo = c.time_usec
                    frame_k, sent = info
                    self._last_latency_ms = (now - sent) * 1e3
                    self.latency_ms.add(self._last_latency_ms)
                    held_box[0] = list(deflections_from_controls(
                        c.controls[: len(self.names)], self.scale))
                    last_cmd_wall, last_cmd_frame = now, frame_k

        spin = max(self.spin_s, 0.0002)
        if self.rt_priority > 0:
            # under SCHED_FIFO a poll that never ends (a window as long as the period) would
            # run into the kernel's RT throttling: 50 ms stalls each second, measured at 1 kHz
            # with the 2 ms default; half the period leaves the core idle half the time
            spin = min(spin, 0.5 * self.period)
        for k in range(n):
            if self.stop:
                return k
            deadline = t0 + k * self.period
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
            self.period_err_ms.add(perr)
            drain(start)
            held = held_box[0]
            lat = self._last_latency_ms
            # states older than the newest echo can no longer be answered usefully: lost
            for tu in [tu for tu in sent_at if tu < newest_echo]:
                del sent_at[tu]
                self.counters["packets_lost"] += 1
            was = failsafe
            failsafe = start - last_cmd_wall > self.link_timeout
            if failsafe != was:
                self.events.append({"t_s": self.plant.t_s, "event": (
                    f"link-loss failsafe engaged: no command for {self.link_timeout:g} s,"
                    " surfaces to neutral (0 deg)" if failsafe else "link restored")})
            received = held
            t = self.plant.t_s
            self._apply_faults(t)
            applied = self.injector.commands(neutral if failsafe else held)
            self.plant.set_commands(applied)
            writer.append(self._row(self._state, self.injector.effectiveness_now(),
                                    received, applied, failsafe, k - last_cmd_frame - 1,
                                    perr, lat))
            self.plant.advance(self.ratio)
            self._state = self.plant.plant.state()
            t_usec, sent = self._send_state()
            sent_at[t_usec] = (k + 1, sent)
            if len(sent_at) > 1000:  # never answered: lost
                oldest = min(sent_at)
                del sent_at[oldest]
                self.counters["packets_lost"] += 1
            if time.perf_counter() > deadline + self.period:
                self.deadline_misses += 1
        self._loop_end = time.perf_counter()
        # the controller answers the state after the last frame too: wait for that answer
        # (at most --link-timeout), so that nothing it sent is in flight when the socket
        # closes; a state still unanswered then is lost
        end = time.perf_counter() + self.link_timeout
        while t_usec in sent_at and not self.stop:
            wait = end - time.perf_counter()
            if wait <= 0:
                break
            ready, _, _ = select.select([sock], [], [], wait)
            if ready:
                drain(time.perf_counter())
        self.counters["packets_lost"] += len(sent_at)
        return n


def _r(x: float | None) -> float | None:
    return None if x is None else round(x, 4)


def _spec(args: argparse.Namespace) -> ExperimentSpec:
    """The flight-model settings the bridge takes from its arguments (disturbance)."""
    return ExperimentSpec(duration_s=1.0, eta_amplitude=float(args.eta_amplitude))


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="x33-bridge", description=__doc__.split("\n")[0])
    ap.add_argument("--ctrl", default="127.0.0.1:14581", help="controller address HOST:PORT")
    ap.add_argument("--listen", default="127.0.0.1:0", help="UDP address to bind")
    ap.add_argument("--scenario", default="paper-fault-ftc", help="scenario name or TOML file")
    ap.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--rate", type=float, default=250.0, help="control rate [Hz]")
    ap.add_argument("--physics-ratio", type=int, default=4, help="physics steps per frame")
    ap.add_argument("--duration", type=float, help="seconds (default: the scenario's)")
    ap.add_argument("--eta-amplitude", type=float, default=1.0e3,
                    help="amplitude of the paper's disturbance [ft*lbf] (0 = off)")
    ap.add_argument("--resend-timeout", type=float, default=0.05,
                    help="lockstep: resend a frame after this many seconds without answer")
    ap.add_argument("--max-resends", type=int, default=40,
                    help="lockstep: give up after this many resends of one frame")
    ap.add_argument("--spin-us", type=float, default=2000.0,
                    help="poll instead of blocking for up to N microseconds of each wait:"
                         " after the state is sent (lockstep; the adaptive window's cap),"
                         " before each deadline (realtime; at least 200). Default 2000")
    ap.add_argument("--wait", choices=STRATEGIES, default="adaptive",
                    help="lockstep: how to wait for the command (see x33ftc_ctrl.wait;"
                         " default adaptive)")
    ap.add_argument("--trace", help="lockstep: write when each frame reached each point of"
                    " the cycle here (x33ftc_ctrl.cycletrace)")
    ap.add_argument("--link-timeout", type=float, default=0.2,
                    help="realtime: failsafe after this many seconds without a command")
    ap.add_argument("--rt-priority", type=rt_priority_arg, default=10,
                    help="realtime: run under SCHED_FIFO at this priority where the system"
                         " allows it (default 10; 0: the fair scheduler, at --nice)")
    ap.add_argument("--nice", type=nice_arg,
                    help="run at this niceness where the system allows it (root or"
                         " CAP_SYS_NICE); default -10")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        bridge = Bridge(args)
    except (ScenarioError, ValueError, OSError) as exc:
        print(f"x33-bridge: {exc}", file=sys.stderr)
        return 2

    stop_on_signals(bridge)
    bridge.nice = set_niceness(-10 if args.nice is None else args.nice)
    if args.mode == "realtime":
        bridge.rt_priority = set_rt_priority(args.rt_priority)
    rc = bridge.run()
    ignore_stop_signals()
    return rc


if __name__ == "__main__":
    sys.exit(main())
