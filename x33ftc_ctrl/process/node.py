"""``x33ftc-ctrl``: the controller as a process, speaking MAVLink 2 over UDP.

It binds ``--listen HOST:PORT`` (loopback by default; port 0 picks a free port, printed on
the first line of stdout as ``x33ftc-ctrl listening on HOST:PORT``), receives state frames
(ODOMETRY + HIL_SENSOR, see :mod:`x33ftc_ctrl.codec.wire`), runs one controller step per new
frame and answers HIL_ACTUATOR_CONTROLS to the sender, echoing the frame's ``time_usec``.

- A frame it has already answered (the bridge resends after a loss) is answered again from
  the cache: the controller never steps twice on one frame. Older frames are stale and
  ignored. Malformed datagrams are counted and ignored.
- COMMAND_LONG MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN (param1 = 2) from the bridge ends it.
  SIGINT or SIGTERM end it too, after sending that same command to the bridge so that both
  stop. The log (CSV, one row per step) is complete and flushed on exit, and a JSON line of
  counters is printed to stdout.
- ``--spin-us N`` polls the socket for up to N microseconds after each answer before
  blocking: in lockstep the next frame follows within ~0.2 ms, and a spinning CPU takes it
  sooner than a halted one wakes (the orchestrator sets it for lockstep runs). ``--wait``
  says how (:mod:`x33ftc_ctrl.link.wait`; by default a window learnt from the observed waits,
  falling back to blocking when polling stops paying).
- ``--gcs HOST[:PORT]`` makes it a vehicle to a ground station (system ``--sysid``,
  component 1) on a second socket (``--gcs-bind``, loopback by default): telemetry,
  parameters, fault injection, signing; see :mod:`x33ftc_ctrl.process.gcs`. A fault injection is
  forwarded to the flight model as COMMAND_LONG MAV_CMD_INJECT_FAILURE and acknowledged to
  the ground station with the flight model's COMMAND_ACK.
- Once the flight model is known (its first datagram), datagrams from other addresses on
  the flight-model socket are counted (``wrong_source``) and ignored.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import select
import socket
import sys
import time
from array import array
from pathlib import Path
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.codec.binlog import BinaryLog
from x33ftc_ctrl.codec.wire import (
    ACTUATOR_OUTPUT_STATUS_ID,
    COMMAND_LONG_ID,
    HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP,
    HIL_ACTUATOR_CONTROLS_ID,
    HIL_SENSOR_ID,
    MAV_MODE_FLAG_HIL_ENABLED,
    MAV_MODE_FLAG_SAFETY_ARMED,
    ODOMETRY_ID,
    CommandFrame,
    Packer,
    StateFrame,
    WireError,
    controls_from_deflections,
    decode_state,
    iter_frames,
    measurement,
    parse_state_datagram,
)
from x33ftc_ctrl.data.config import load_config
from x33ftc_ctrl.law.controller import Controller, ControllerError
from x33ftc_ctrl.law.steplog import log_columns, log_scales, log_values
from x33ftc_ctrl.link.cycletrace import CONTROLLER_MARKS, CycleTrace
from x33ftc_ctrl.link.mavcmd import (
    COMMAND_ACK_ID,
    COMP_AUTOPILOT,
    COMP_BRIDGE,
    failure_command,
    is_shutdown,
    packed,
    parse_frames,
    shutdown_command,
)
from x33ftc_ctrl.link.udp import kernel_drops, udp_socket
from x33ftc_ctrl.link.wait import STRATEGIES, Waiter
from x33ftc_ctrl.process.common import (
    SPIN_ARG,
    SYSID_ARG,
    Parser,
    nice_arg,
    parse_gcs,
    parse_hostport,
    positive_arg,
    rt_priority_arg,
    run_process,
    set_niceness,
    set_rt_priority,
    spin_seconds,
)
from x33ftc_ctrl.process.gcs import (
    DEFAULT_GCS_PORT,
    PARAMS,
    FailureRequest,
    GroundStation,
    load_key,
    param_get,
)

GCS_BATCH = 8
"""Ground-station datagrams handled between two looks at the flight-model link."""


class ControllerNode:
    def __init__(self, args: argparse.Namespace) -> None:
        self.cfg = load_config(args.config)
        self.ctrl = Controller(self.cfg)
        surfaces = self.ctrl.vehicle.surfaces
        self.scale = [s.max_abs_deg for s in surfaces]
        host, port = parse_hostport(args.listen, "--listen")
        self.sock = udp_socket((host, port))
        self.addr = self.sock.getsockname()
        self.packer = Packer(args.sysid, COMP_AUTOPILOT)
        self.mav = mavlink.MAVLink(None, srcSystem=args.sysid, srcComponent=COMP_AUTOPILOT)
        self.sysid = int(args.sysid)
        if not 1 <= self.sysid <= 255:
            raise ValueError(f"--sysid must be in 1..255, got {args.sysid!r}")
        self.log_path = Path(args.log) if args.log else None
        self.link_timeout = float(args.link_timeout)
        if not self.link_timeout > 0:
            raise ValueError(f"--link-timeout must be > 0, got {args.link_timeout!r}")
        self.spin_s = spin_seconds(args.spin_us)
        self.waiter = Waiter(args.wait, self.spin_s)
        self.trace = CycleTrace(args.trace, CONTROLLER_MARKS) if args.trace else None
        self.stats = {"frames": 0, "resent": 0, "stale": 0, "rejected": 0, "datagrams": 0,
                      "wrong_source": 0, "lost": 0, "kernel_dropped": 0, "datagrams_sent": 0}
        """Flight-model link: frames answered, answered again from the cache, stale, rejected;
        datagrams read (any source), from a wrong source, dropped by the kernel before they
        were read, and sent; frames lost (gaps in the sequence)."""
        self.gcs: GroundStation | None = None
        self.gcs_sock: socket.socket | None = None
        if args.gcs:
            key = load_key(args.signing_passphrase_file) if args.signing_passphrase_file else None
            gcs_addr = parse_gcs(args.gcs)
            self.gcs_sock = udp_socket(parse_hostport(args.gcs_bind, "--gcs-bind"))
            self.gcs = GroundStation(
                self.gcs_sock, gcs_addr, self.sysid, lambda: self.ctrl.config,
                self.ctrl.reconfigure, self.forward_failure, self.ctrl.vehicle.surface_names,
                tuple(self.scale), float(args.telemetry_hz), key, bool(args.log), self.stats,
                link_drops=self.link_drops,
                allow_unsigned_reads=bool(args.signing_allow_unsigned_reads))
        elif args.signing_passphrase_file:
            raise ValueError("--signing-passphrase-file needs --gcs (signing protects the"
                             " ground-station link)")
        if args.signing_allow_unsigned_reads and not args.signing_passphrase_file:
            raise ValueError("--signing-allow-unsigned-reads needs --signing-passphrase-file"
                             " (without signing every message is let in)")
        self.stop = False
        self.bridge_addr: tuple[str, int] | None = None
        self.last_time: int | None = None
        self.last_reply = b""
        self.pending: dict[int, dict[int, bytes]] = {}
        self.log: BinaryLog | None = None
        self._last_frame_wall = 0.0
        self._step_s = 0.0
        self._arrived_ns = 0

    def send(self, data: bytes, addr: tuple[str, int]) -> None:
        """Everything the node sends to the flight model goes here (and is counted)."""
        self.sock.sendto(data, addr)
        self.stats["datagrams_sent"] += 1

    def link_drops(self) -> int:
        """The flight-model socket's kernel drop count, read now (also kept in stats)."""
        n = self.stats["kernel_dropped"] = kernel_drops(self.sock)
        return n

    def forward_failure(self, req: FailureRequest) -> bool:
        """Send a ground station's failure request to the flight model (its COMMAND_ACK
        comes back on the flight-model link)."""
        if self.bridge_addr is None:
            return False
        self.send(packed(self.packer, self.mav,
                         failure_command(req, self.ctrl.vehicle.surface_names)),
                  self.bridge_addr)
        return True

    def handle(self, data: bytes, src: tuple[str, int]) -> bool:
        """Process one datagram; returns False when told to shut down."""
        self.stats["datagrams"] += 1
        if self.bridge_addr is not None and src != self.bridge_addr:
            self.stats["wrong_source"] += 1
            return True
        state = parse_state_datagram(data)
        if state is not None and (self.last_time is None or state.time_usec > self.last_time):
            # the usual datagram: one whole, new state frame
            self.bridge_addr = src
            self.step(state, src)
            if self.pending:
                self._drop_answered()
            return True
        try:
            frames = list(iter_frames(data))
        except WireError:
            self.stats["rejected"] += 1
            return True
        applied = None  # the command applied, which belongs to this datagram's state
        odo_usec = -1
        for f in frames:
            if f.msgid == HIL_ACTUATOR_CONTROLS_ID:
                applied = f.payload
                continue
            if f.msgid == ODOMETRY_ID:
                odo_usec = int.from_bytes(f.payload[:8], "little")
            if f.msgid == COMMAND_LONG_ID:
                if is_shutdown(f.raw):
                    return False
                self.stats["rejected"] += 1
                continue
            if f.msgid == COMMAND_ACK_ID:
                self.failure_ack(f.raw)
                continue
            if f.msgid not in (ODOMETRY_ID, HIL_SENSOR_ID, ACTUATOR_OUTPUT_STATUS_ID):
                self.stats["rejected"] += 1
                continue
            t_usec = int.from_bytes(f.payload[:8], "little")
            if self.last_time is not None and t_usec < self.last_time:
                self.stats["stale"] += 1
                continue
            if len(self.pending) >= 64 and t_usec not in self.pending:
                self.stats["rejected"] += 1  # a flood of half frames: keep memory bounded
                continue
            self.pending.setdefault(t_usec, {})[f.msgid] = f.payload
        if applied is not None and odo_usec in self.pending:
            self.pending[odo_usec][HIL_ACTUATOR_CONTROLS_ID] = applied
        for t_usec in sorted(self.pending):
            parts = self.pending[t_usec]
            if ODOMETRY_ID not in parts or HIL_SENSOR_ID not in parts or (
                    self.ctrl.config.fdo.position_monitor
                    and ACTUATOR_OUTPUT_STATUS_ID not in parts):
                continue
            del self.pending[t_usec]
            self.bridge_addr = src
            if t_usec == self.last_time:
                self.stats["resent"] += 1
                self.send(self.last_reply, src)
                continue
            try:
                state = decode_state(parts[ODOMETRY_ID], parts[HIL_SENSOR_ID],
                                     parts.get(ACTUATOR_OUTPUT_STATUS_ID),
                                     parts.get(HIL_ACTUATOR_CONTROLS_ID))
            except WireError:
                self.stats["rejected"] += 1
                continue
            self.step(state, src)
        self._drop_answered()
        return True

    def _drop_answered(self) -> None:
        """Drop incomplete frames older than the newest answered one."""
        if self.last_time is not None:
            for t in [t for t in self.pending if t <= self.last_time]:
                del self.pending[t]

    def failure_ack(self, raw: bytes) -> None:
        msgs = parse_frames(raw)
        if msgs is None:
            self.stats["rejected"] += 1
            return
        for m in msgs:
            if m.get_type() == "COMMAND_ACK" and m.command == mavlink.MAV_CMD_INJECT_FAILURE:
                if self.gcs is not None:
                    self.gcs.failure_answered(m.result, m.result_param2 / 1000.0)
            else:
                self.stats["rejected"] += 1

    def step(self, state: StateFrame, src: tuple[str, int]) -> None:
        tr = self.trace.marks if self.trace is not None else None
        meas, t_s = measurement(state, self.scale)
        t0 = time.perf_counter()
        try:
            t_dec = time.perf_counter_ns() if tr is not None else 0
            log = self.ctrl.step(meas, t_s)
        except ControllerError:
            self.stats["rejected"] += 1
            return
        if tr is not None:
            tr += array("q", (self._arrived_ns, t_dec))
        self._step_s = time.perf_counter() - t0
        if tr is not None:
            tr.append(time.perf_counter_ns())
        if self.last_time is not None:
            rate = self.ctrl.config.controller.rate_hz
            gap = round((state.time_usec - self.last_time) * 1e-6 * rate)
            if gap > 1:
                self.stats["lost"] += gap - 1
        reply = self.packer.command(tuple.__new__(CommandFrame, (
            state.time_usec, controls_from_deflections(log.delta_deg, self.scale),
            MAV_MODE_FLAG_SAFETY_ARMED | MAV_MODE_FLAG_HIL_ENABLED,
            HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP)))
        if tr is not None:
            tr.append(time.perf_counter_ns())
        self.send(reply, src)
        self.waiter.begin()
        if tr is not None:
            tr.append(time.perf_counter_ns())
        self.last_time, self.last_reply = state.time_usec, reply
        self.stats["frames"] += 1
        if self.log is not None:
            self.log.append(log_values(log))
        if tr is not None:
            tr.append(time.perf_counter_ns())
        self._last_frame_wall = time.monotonic()
        if self.gcs is not None:
            self.gcs.step_load = self._step_s * self.ctrl.config.controller.rate_hz
            self.gcs.set_link_lost(False, self.link_timeout)
            self.gcs.update(log, state)

    def run(self) -> int:
        print(f"x33ftc-ctrl listening on {self.addr[0]}:{self.addr[1]}", flush=True)
        names = self.ctrl.vehicle.surface_names
        if self.log_path:
            self.log = BinaryLog(self.log_path, log_columns(names), log_scales(names))
        told_to_stop = False
        gc.freeze()  # start-up objects out of the collector's way: shorter pauses in the loop
        sock, gcs, waiter = self.sock, self.gcs, self.waiter
        sock.setblocking(False)
        clock = time.perf_counter
        watch = [sock] if self.gcs_sock is None else [sock, self.gcs_sock]
        next_gcs = 0.0
        tr = self.trace.marks if self.trace is not None else None
        try:
            while not self.stop:
                # the flight model first: wait for its next datagram as --wait says (in
                # lockstep it is due soon after each answer, and a busy CPU wakes faster
                # than a halted one), then take ground-station input a few at a time
                got = waiter.poll(sock)
                if got is not None:
                    waiter.end()
                    if tr is not None:
                        self._arrived_ns = time.perf_counter_ns()
                    if not self.handle(*got):
                        told_to_stop = True
                        break
                    # in lockstep the next frame is always due: look at the ground
                    # station every millisecond between frames, so it is never starved
                    if gcs is not None and clock() >= next_gcs:
                        next_gcs = clock() + 0.001
                        gcs.poll(GCS_BATCH)
                    continue
                if gcs is not None:
                    if gcs.poll(GCS_BATCH):
                        continue
                    if (self._last_frame_wall and not gcs.link_lost
                            and time.monotonic() - self._last_frame_wall > self.link_timeout):
                        gcs.set_link_lost(True, self.link_timeout)
                    gcs.update(None)
                waiter.will_block()
                select.select(watch, [], [], 0.05 if gcs is not None else 0.2)
        finally:
            if not told_to_stop and self.bridge_addr is not None:
                with contextlib.suppress(OSError):  # tell the bridge, so that both stop
                    bye = packed(self.packer, self.mav, shutdown_command(1, COMP_BRIDGE))
                    self.send(bye, self.bridge_addr)
            if self.log is not None:
                self.log.close()
            if self.trace is not None:
                self.trace.close()
            self.link_drops()
            self.sock.close()
            out: dict[str, Any] = {"controller": {**self.stats, "wait": self.waiter.record()}}
            if self.gcs is not None and self.gcs_sock is not None:
                self.gcs.count_drops()
                out["gcs"] = self.gcs.counters
                out["params"] = {p.name: param_get(self.ctrl.config, p) for p in PARAMS}
                self.gcs_sock.close()
            print(json.dumps(out), flush=True)
        return 0


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="x33ftc-ctrl", description=__doc__.split("\n")[0])
    ap.add_argument("--listen", default="127.0.0.1:14581",
                    help="UDP address to bind (default 127.0.0.1:14581; port 0 = any free)")
    ap.add_argument("--config", help="controller configuration (TOML)")
    ap.add_argument("--log", help="write the per-step controller log (CSV) here")
    ap.add_argument("--gcs", help="be a vehicle to a ground station at HOST[:PORT] (port"
                    f" {DEFAULT_GCS_PORT} if omitted): telemetry, parameters, commands")
    ap.add_argument("--gcs-bind", default="127.0.0.1:0",
                    help="local address of the ground-station socket (default 127.0.0.1:0)")
    ap.add_argument("--telemetry-hz", type=positive_arg, default=10.0,
                    help="rate of the fast telemetry group [Hz] (default 10)")
    ap.add_argument("--signing-passphrase-file",
                    help="MAVLink 2 signing on the ground-station link, key = SHA-256 of the"
                         " passphrase in this file; every unsigned message is then refused but"
                         " RADIO_STATUS")
    ap.add_argument("--signing-allow-unsigned-reads", action="store_true",
                    help="with signing: also let in unsigned HEARTBEAT, PARAM_REQUEST_LIST/READ"
                         " and MISSION_REQUEST_LIST (anyone on the link can read the"
                         " parameters; off by default)")
    ap.add_argument("--link-timeout", type=positive_arg, default=0.5,
                    help="report the flight-model link lost after this many seconds without"
                         " a state frame (default 0.5)")
    ap.add_argument("--sysid", type=SYSID_ARG, default=1, help="MAVLink system id (default 1)")
    ap.add_argument("--nice", type=nice_arg,
                    help="run at this niceness where the system allows it (root or"
                         " CAP_SYS_NICE); default: unchanged")
    ap.add_argument("--rt-priority", type=rt_priority_arg, default=0,
                    help="run under SCHED_FIFO at this priority where the system allows it"
                         " (real time; default 0: the fair scheduler)")
    ap.add_argument("--spin-us", type=SPIN_ARG, default=0.0,
                    help="after each answer, poll for the next frame for up to this long"
                         " before blocking (lockstep: faster hand-over, costs CPU; the"
                         " adaptive window's cap; default 0: block)")
    ap.add_argument("--wait", choices=STRATEGIES, default="adaptive",
                    help="how to wait for the next frame (see x33ftc_ctrl.link.wait; default"
                         " adaptive)")
    ap.add_argument("--trace", help="lockstep: write when each frame reached each point of"
                    " its step here (x33ftc_ctrl.link.cycletrace)")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def schedule(node: ControllerNode) -> None:
        if args.nice is not None:
            node.stats["nice"] = set_niceness(args.nice)
        if args.rt_priority:
            node.stats["rt_priority"] = set_rt_priority(args.rt_priority)

    return run_process("x33ftc-ctrl", lambda: ControllerNode(args), schedule)


if __name__ == "__main__":
    sys.exit(main())
