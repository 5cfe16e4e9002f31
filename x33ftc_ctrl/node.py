"""``x33ftc-ctrl``: the controller as a process, speaking MAVLink 2 over UDP.

It binds ``--listen HOST:PORT`` (loopback by default; port 0 picks a free port, printed on
the first line of stdout as ``x33ftc-ctrl listening on HOST:PORT``), receives state frames
(ODOMETRY + HIL_SENSOR, see :mod:`x33ftc_ctrl.wire`), runs one controller step per new
frame and answers HIL_ACTUATOR_CONTROLS to the sender, echoing the frame's ``time_usec``.

- A frame it has already answered (the bridge resends after a loss) is answered again from
  the cache: the controller never steps twice on one frame. Older frames are stale and
  ignored. Malformed datagrams are counted and ignored.
- COMMAND_LONG MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN (param1 = 2) from the bridge ends it.
  SIGINT or SIGTERM end it too, after sending that same command to the bridge so that both
  stop. The log (CSV, one row per step) is complete and flushed on exit, and a JSON line of
  counters is printed to stdout.
- ``--spin-us N`` polls the socket for N microseconds after each datagram before blocking:
  in lockstep the next frame follows within ~0.1 ms, and a spinning CPU takes it sooner
  than a halted one wakes (the orchestrator sets it for lockstep runs).
- ``--gcs HOST:PORT`` sends HEARTBEAT (1 Hz), ATTITUDE, VFR_HUD and LOCAL_POSITION_NED
  (10 Hz, float fields) to a ground station, as system ``--sysid`` component 1.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import math
import select
import signal
import socket
import sys
import time
from pathlib import Path
from types import FrameType
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.binlog import BinaryLog
from x33ftc_ctrl.config import ConfigError, load_config
from x33ftc_ctrl.controller import Controller, StepLog, log_columns, log_scales, log_values
from x33ftc_ctrl.kinematics import quat_to_euler
from x33ftc_ctrl.wire import (
    COMMAND_LONG_ID,
    HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP,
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
)

MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN = 246
SHUTDOWN_PARAM1 = 2.0
COMP_AUTOPILOT = 1
COMP_BRIDGE = 200
"""The bridge's MAVLink component id (a simulator; no standard id exists)."""


def parse_hostport(text: str, what: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host:
        raise ValueError(f"{what} must be HOST:PORT, got {text!r}")
    try:
        p = int(port)
    except ValueError:
        raise ValueError(f"{what}: port must be an integer, got {port!r}") from None
    if not 0 <= p <= 65535:
        raise ValueError(f"{what}: port must be in [0, 65535], got {p}")
    return host, p


def shutdown_frame(mav: mavlink.MAVLink, target_system: int, target_component: int) -> bytes:
    msg = mavlink.MAVLink_command_long_message(
        target_system, target_component, MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 0, SHUTDOWN_PARAM1,
        0, 0, 0, 0, 0, 0)
    return bytes(msg.pack(mav))


def is_shutdown(raw: bytes) -> bool:
    try:
        msgs = mavlink.MAVLink(None).parse_buffer(raw)
    except mavlink.MAVError:
        return False
    return any(m.get_type() == "COMMAND_LONG" and m.command == MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN
               and m.param1 == SHUTDOWN_PARAM1 for m in msgs or [])


class GroundStationLink:
    """Minimal telemetry to a ground station (float fields only: no overflow at 2500 m/s)."""

    def __init__(self, sock: socket.socket, addr: tuple[str, int], sysid: int) -> None:
        self.sock, self.addr = sock, addr
        self.mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=COMP_AUTOPILOT)
        self._next_hb = 0.0
        self._next_tm = 0.0
        self.t0 = time.monotonic()

    def _send(self, msg: Any) -> None:
        try:
            self.sock.sendto(msg.pack(self.mav), self.addr)
            self.mav.seq = (self.mav.seq + 1) % 256
        except OSError:
            pass

    def update(self, log: StepLog, alt_m: float, vt: float, q: tuple[float, ...]) -> None:
        now = time.monotonic()
        if now >= self._next_hb:
            self._next_hb = now + 1.0
            self._send(mavlink.MAVLink_heartbeat_message(
                mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_GENERIC,
                MAV_MODE_FLAG_SAFETY_ARMED | MAV_MODE_FLAG_HIL_ENABLED, 0,
                mavlink.MAV_STATE_ACTIVE, 3))
        if now >= self._next_tm:
            self._next_tm = now + 0.1
            ms = int(log.t_s * 1000) & 0xFFFFFFFF
            r, p, y = quat_to_euler(q)
            w = log.omega
            self._send(mavlink.MAVLink_attitude_message(ms, r, p, y, w[0], w[1], w[2]))
            self._send(mavlink.MAVLink_vfr_hud_message(vt, vt, int(math.degrees(y)) % 360, 0,
                                                       alt_m, 0.0))
            self._send(mavlink.MAVLink_local_position_ned_message(ms, 0.0, 0.0, -alt_m,
                                                                  vt, 0.0, 0.0))


class ControllerNode:
    def __init__(self, args: argparse.Namespace) -> None:
        self.cfg = load_config(args.config)
        self.ctrl = Controller(self.cfg)
        surfaces = self.ctrl.vehicle.surfaces
        self.scale = [s.max_abs_deg for s in surfaces]
        host, port = parse_hostport(args.listen, "--listen")
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((host, port))
        self.addr = self.sock.getsockname()
        self.packer = Packer(args.sysid, COMP_AUTOPILOT)
        self.mav = mavlink.MAVLink(None, srcSystem=args.sysid, srcComponent=COMP_AUTOPILOT)
        self.gcs = (GroundStationLink(self.sock, parse_hostport(args.gcs, "--gcs"), args.sysid)
                    if args.gcs else None)
        self.log_path = Path(args.log) if args.log else None
        self.spin_s = float(args.spin_us) * 1e-6
        if not 0.0 <= self.spin_s <= 0.1:
            raise ValueError(f"--spin-us must be in [0, 100000], got {args.spin_us!r}")
        self.stop = False
        self.bridge_addr: tuple[str, int] | None = None
        self.last_time: int | None = None
        self.last_reply = b""
        self.pending: dict[int, dict[int, bytes]] = {}
        self.log: BinaryLog | None = None
        self.stats = {"frames": 0, "resent": 0, "stale": 0, "rejected": 0, "datagrams": 0}

    def handle(self, data: bytes, src: tuple[str, int]) -> bool:
        """Process one datagram; returns False when told to shut down."""
        self.stats["datagrams"] += 1
        try:
            frames = list(iter_frames(data))
        except WireError:
            self.stats["rejected"] += 1
            return True
        for f in frames:
            if f.msgid == COMMAND_LONG_ID:
                if is_shutdown(f.raw):
                    return False
                continue
            if f.msgid not in (ODOMETRY_ID, HIL_SENSOR_ID):
                self.stats["rejected"] += 1
                continue
            t_usec = int.from_bytes(f.payload[:8], "little")
            if self.last_time is not None and t_usec < self.last_time:
                self.stats["stale"] += 1
                continue
            self.pending.setdefault(t_usec, {})[f.msgid] = f.payload
        for t_usec in sorted(self.pending):
            parts = self.pending[t_usec]
            if len(parts) < 2:
                continue
            del self.pending[t_usec]
            self.bridge_addr = src
            if t_usec == self.last_time:
                self.stats["resent"] += 1
                self.sock.sendto(self.last_reply, src)
                continue
            try:
                state = decode_state(parts[ODOMETRY_ID], parts[HIL_SENSOR_ID])
            except WireError:
                self.stats["rejected"] += 1
                continue
            self.step(state, src)
        # drop incomplete frames older than the newest answered one
        if self.last_time is not None:
            for t in [t for t in self.pending if t <= self.last_time]:
                del self.pending[t]
        return True

    def step(self, state: StateFrame, src: tuple[str, int]) -> None:
        meas, t_s = measurement(state)
        log = self.ctrl.step(meas, t_s)
        reply = self.packer.command(CommandFrame(
            state.time_usec, controls_from_deflections(log.delta_deg, self.scale),
            MAV_MODE_FLAG_SAFETY_ARMED | MAV_MODE_FLAG_HIL_ENABLED,
            HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP))
        self.sock.sendto(reply, src)
        self.last_time, self.last_reply = state.time_usec, reply
        self.stats["frames"] += 1
        if self.log is not None:
            self.log.append(log_values(log))
        if self.gcs is not None:
            vx, vy, vz = state.v_body_m_s
            self.gcs.update(log, state.alt_m, math.sqrt(vx * vx + vy * vy + vz * vz),
                            state.q_nb)

    def run(self) -> int:
        print(f"x33ftc-ctrl listening on {self.addr[0]}:{self.addr[1]}", flush=True)
        names = self.ctrl.vehicle.surface_names
        if self.log_path:
            self.log = BinaryLog(self.log_path, log_columns(names), log_scales(names))
        told_to_stop = False
        gc.freeze()  # start-up objects out of the collector's way: shorter pauses in the loop
        sock, spin = self.sock, self.spin_s
        sock.setblocking(False)
        clock = time.perf_counter
        try:
            while not self.stop:
                # poll for up to spin_s after each datagram (the next one is due soon in
                # lockstep: a busy CPU wakes faster than a halted one), then block
                got = None
                if spin > 0.0:
                    end = clock() + spin
                    while got is None and clock() < end:
                        with contextlib.suppress(BlockingIOError, InterruptedError):
                            got = sock.recvfrom(65535)
                if got is None:
                    ready, _, _ = select.select([sock], [], [], 0.2)
                    if not ready:
                        continue
                    try:
                        got = sock.recvfrom(65535)
                    except (BlockingIOError, InterruptedError):
                        continue
                if not self.handle(*got):
                    told_to_stop = True
                    break
        finally:
            if not told_to_stop and self.bridge_addr is not None:
                with contextlib.suppress(OSError):  # tell the bridge, so that both stop
                    self.sock.sendto(shutdown_frame(self.mav, 1, COMP_BRIDGE), self.bridge_addr)
            if self.log is not None:
                self.log.close()
            self.sock.close()
            print(json.dumps({"controller": self.stats}), flush=True)
        return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="x33ftc-ctrl", description=__doc__.split("\n")[0])
    ap.add_argument("--listen", default="127.0.0.1:14581",
                    help="UDP address to bind (default 127.0.0.1:14581; port 0 = any free)")
    ap.add_argument("--config", help="controller configuration (TOML)")
    ap.add_argument("--log", help="write the per-step controller log (CSV) here")
    ap.add_argument("--gcs", help="send telemetry to a ground station at HOST:PORT")
    ap.add_argument("--sysid", type=int, default=1, help="MAVLink system id (default 1)")
    ap.add_argument("--spin-us", type=float, default=0.0,
                    help="after each datagram, poll for the next one for this long before"
                         " blocking (lockstep: faster hand-over, costs CPU; default 0)")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        node = ControllerNode(args)
    except (ConfigError, ValueError, OSError) as exc:
        print(f"x33ftc-ctrl: {exc}", file=sys.stderr)
        return 2

    def on_signal(signum: int, frame: FrameType | None) -> None:
        node.stop = True

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    return node.run()


if __name__ == "__main__":
    sys.exit(main())
