"""The bridge's end of the UDP link to the controller, and the MAVLink log of it.

:class:`ControllerLink` owns the socket: it sends the state datagram (ODOMETRY +
HIL_SENSOR, :mod:`x33ftc_ctrl.codec.wire`) and the bridge's own messages, and reads what comes
back. Only the controller's address is heard; from it, valid HIL_ACTUATOR_CONTROLS are
returned, MAV_CMD_INJECT_FAILURE requests are queued for the next frame, and a shutdown
command stops the run. Everything else is counted (``counters``, loop.json's keys; see
docs/sitl.md) and never applied. Every frame sent and received goes to ``traffic.tlog``
(:class:`TLog`).
"""

from __future__ import annotations

import select
import socket
import struct
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, BinaryIO

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.codec.wire import (
    COMMAND_LONG_ID,
    HIL_ACTUATOR_CONTROLS_ID,
    Packer,
    StateFrame,
    WireError,
    decode_command,
    iter_frames,
    parse_command_datagram,
)
from x33ftc_ctrl.link.mavcmd import COMP_BRIDGE, command_long, is_shutdown, packed
from x33ftc_ctrl.link.udp import kernel_drops, udp_socket
from x33ftc_ctrl.process.common import parse_hostport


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


COUNTERS = ("packets_lost", "packets_rejected", "stale", "resends", "duplicates",
            "wrong_source", "faults_injected", "faults_refused", "datagrams", "datagrams_sent",
            "kernel_dropped")
"""packets_* ... faults_*: see loop.json in docs/sitl.md; datagrams read (any source), sent
to the controller, and dropped by the kernel before they were read."""


class ControllerLink:
    """``listen`` and ``ctrl`` are HOST:PORT (the bridge's own address and the
    controller's); ``surfaces`` the number of surface commands in a HIL_ACTUATOR_CONTROLS;
    ``on_shutdown`` is called when the controller sends the shutdown command. Call
    :meth:`open_log` before the first datagram."""

    def __init__(self, listen: str, ctrl: str, surfaces: int,
                 on_shutdown: Callable[[], None]) -> None:
        host_c, port_c = parse_hostport(ctrl, "--ctrl")
        try:
            self.ctrl_addr = socket.getaddrinfo(host_c, port_c, socket.AF_INET,
                                                socket.SOCK_DGRAM)[0][4][:2]
        except socket.gaierror as exc:
            raise ValueError(f"--ctrl {ctrl}: {exc.strerror}") from None
        host, port = parse_hostport(listen, "--listen")
        self.sock = udp_socket((host, port))
        self.surfaces = surfaces
        self.on_shutdown = on_shutdown
        self.packer = Packer(1, COMP_BRIDGE)
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=COMP_BRIDGE)
        self.injections: list[Any] = []
        """MAV_CMD_INJECT_FAILURE requests (COMMAND_LONG) waiting for the next frame."""
        self.counters = dict.fromkeys(COUNTERS, 0)
        self.tlog: Any = None

    def open_log(self, path: Path) -> None:
        self.tlog = TLog(path)

    # -- receiving -----------------------------------------------------------------------
    def commands_in(self, data: bytes, src: Any) -> list[Any]:
        """Valid HIL_ACTUATOR_CONTROLS in a datagram; counts the rest (malformed datagrams
        are counted and not logged as MAVLink)."""
        self.counters["datagrams"] += 1
        if src[:2] != self.ctrl_addr:
            self.counters["wrong_source"] += 1
            return []
        cmd = parse_command_datagram(data, self.surfaces)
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
                    out.append(decode_command(f.payload, self.surfaces))
                except WireError:
                    self.counters["packets_rejected"] += 1
            elif f.msgid == COMMAND_LONG_ID and is_shutdown(f.raw):
                self.on_shutdown()
            elif f.msgid == COMMAND_LONG_ID and (
                    req := command_long(f.raw, mavlink.MAV_CMD_INJECT_FAILURE)) is not None:
                self.injections.append(req)
            else:
                self.counters["packets_rejected"] += 1
        return out

    def recv_wait(self, timeout_s: float) -> tuple[bytes, Any] | None:
        """Block for up to ``timeout_s`` for a datagram on the non-blocking socket."""
        ready, _, _ = select.select([self.sock], [], [], timeout_s)
        if not ready:
            return None
        try:
            return self.sock.recvfrom(65535)
        except (BlockingIOError, InterruptedError):
            return None

    # -- sending -------------------------------------------------------------------------
    def send(self, data: bytes) -> None:
        self.sock.sendto(data, self.ctrl_addr)
        self.counters["datagrams_sent"] += 1

    def send_state(self, sf: StateFrame, marks: Any = None) -> tuple[int, float]:
        """Send a frame's state; ``marks``: the cycle trace (encoded, sent). Returns its
        ``time_usec`` and when it went out (``perf_counter``)."""
        frames: tuple[bytes, ...] = self.packer.state_frames(sf)
        if sf.surface_pos_deg:
            frames = (*frames, self.packer.positions(sf))
        if sf.applied_controls:
            frames = (*frames, self.packer.applied(sf))
        data = b"".join(frames)
        if marks is not None:
            marks.append(time.perf_counter_ns())
        self.send(data)
        if marks is not None:
            marks.append(time.perf_counter_ns())
        t = time.perf_counter()
        self.tlog.write_frames(frames)
        return sf.time_usec, t

    def send_message(self, msg: Any) -> None:
        """One of the bridge's own messages (acknowledgements, the shutdown command)."""
        data = packed(self.packer, self.mav, msg)
        self.send(data)
        self.tlog.write_frames([data])

    def close(self) -> None:
        if self.tlog is not None:
            self.tlog.close()
        self.counters["kernel_dropped"] = kernel_drops(self.sock)
        self.sock.close()
