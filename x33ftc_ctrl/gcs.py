"""The controller as a vehicle to a MAVLink ground station (QGroundControl, MAVProxy).

One vehicle: system ``sysid`` (``--sysid``), component 1, on its own UDP socket (bound to
loopback unless told otherwise), sending to ``--gcs HOST[:PORT]`` (default port 14550) and
answering each request at its source address. Ground-station work never runs ahead of a
control frame: the node drains at most a few datagrams at a time and checks the flight-model
link between them, and telemetry is packed into one datagram per tick after the frame's
command has gone out.

Telemetry (rates on the wall clock; ``--telemetry-hz`` sets the fast group's default, and
MAV_CMD_SET_MESSAGE_INTERVAL each message's; NAMED_VALUE_INT and NAMED_VALUE_FLOAT are one
stream each):

- 1 Hz: HEARTBEAT (MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_GENERIC; SAFETY_ARMED while frames
  flow; state STANDBY before the first frame, ACTIVE, CRITICAL when the flight-model link
  is lost); SYS_STATUS (health bits below; ``load`` = controller step time / frame period
  [per mille]; ``drop_rate_comm`` = flight-model frames lost [c%]; ``errors_comm`` =
  ground-station datagrams rejected; ``errors_count1..4`` = flight-model datagrams
  rejected, unsigned / badly signed / replayed commands, bad values, datagrams the kernel
  dropped in a flood on the ground-station and flight-model sockets); NAMED_VALUE_INT for
  :data:`COUNTERS` and :data:`LINK_COUNTERS`.
- fast: ATTITUDE and ATTITUDE_QUATERNION (body w.r.t. NED, body rates); VFR_HUD (airspeed
  = groundspeed = |v| as floats, heading, altitude); LOCAL_POSITION_NED (z = -altitude,
  body-axis velocity) and ALTITUDE, all float fields (no overflow at 2500 m/s);
  ACTUATOR_OUTPUT_STATUS (the 8 surface commands in deg, aircraft/x33 order);
  SERVO_OUTPUT_RAW (the same as PWM, 1500 + 500 delta / max(|min|, |max|) us);
  NAMED_VALUE_FLOAT ``fdo_res_p/q/r`` (residual) and ``fdo_thr_p/q/r`` (threshold)
  [rad/s], ``fdo_alarm`` and ``ftc_on`` (0/1), ``fdo_td`` (detection time [s], -1 before).
- on events: STATUSTEXT for fault detection (CRITICAL), FTC engagement, flight-model link
  lost and restored, fault injected or refused, parameter refused.

SYS_STATUS health: 3D_GYRO, ABSOLUTE_PRESSURE, DIFFERENTIAL_PRESSURE healthy while state
frames arrive; ATTITUDE_STABILIZATION healthy until the FDO alarms; MOTOR_OUTPUTS healthy
while no surface is limited; ANGULAR_RATE_CONTROL healthy while frames arrive; LOGGING
present when the node logs.

Requests: PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET (the gains and FDO settings of
:data:`PARAMS`, REAL32; an out-of-range or non-finite set is refused with a STATUSTEXT and
the current value echoed); MISSION_REQUEST_LIST (MISSION_COUNT 0); COMMAND_LONG
MAV_CMD_REQUEST_MESSAGE for AUTOPILOT_VERSION (also MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES)
or any streamed message (sent once; TEMPORARILY_REJECTED for a frame's message before the
first frame); MAV_CMD_SET_MESSAGE_INTERVAL for a streamed message (param2: interval [us]
>= 1000, -1 off, 0 the default; HEARTBEAT stays at 1 Hz, DENIED);
MAV_CMD_GET_MESSAGE_INTERVAL (answered with MESSAGE_INTERVAL: -1 off, 0 not streamed);
MAV_CMD_INJECT_FAILURE (see :func:`parse_inject_failure`), forwarded to the flight model
and acknowledged only by its answer. Other commands: COMMAND_ACK UNSUPPORTED.

Signing (``--signing-passphrase-file``): key = SHA-256 of the passphrase (MAVProxy's
``signing key``). Outgoing frames are signed; an incoming message that changes state must
carry a valid signature with a timestamp newer than the last one of its stream (link id,
system, component); a new stream may start at most 60 s in the past. Read-only requests
(HEARTBEAT, PARAM_REQUEST_*, MISSION_REQUEST_LIST) may be unsigned.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import math
import socket
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.config import Config, ConfigError
from x33ftc_ctrl.controller import StepLog
from x33ftc_ctrl.kinematics import quat_to_euler
from x33ftc_ctrl.udp import kernel_drops
from x33ftc_ctrl.wire import (
    MAV_MODE_FLAG_HIL_ENABLED,
    MAV_MODE_FLAG_SAFETY_ARMED,
    CrcError,
    StateFrame,
    WireError,
    iter_frames,
)

COMP_AUTOPILOT = 1
DEFAULT_GCS_PORT = 14550

# -- parameters ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ParamSpec:
    name: str
    """MAVLink param_id (<= 16 characters)."""
    section: str
    key: str
    index: int | None = None
    """Element of a 3-vector setting."""
    boolean: bool = False
    doc: str = ""


PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec("DSC_K1", "controller", "k1", doc="first surface gain [1/s]"),
    ParamSpec("DSC_K2", "controller", "k2", doc="second surface gain [ft*lbf s/rad]"),
    ParamSpec("DSC_EPS2", "controller", "eps2", doc="filter time constant of Eq. 17 [s]"),
    ParamSpec("DSC_C1", "controller", "c1", doc="adaptation gain of Eq. 21"),
    ParamSpec("DSC_RHO1", "controller", "rho1", doc="boundary layer of Eq. 33 [rad/s]"),
    ParamSpec("DSC_ETA_BAR_P", "controller", "eta_bar", 0, doc="uncertainty bound, roll [ft*lbf]"),
    ParamSpec("DSC_ETA_BAR_Q", "controller", "eta_bar", 1, doc="uncertainty bound, pitch"),
    ParamSpec("DSC_ETA_BAR_R", "controller", "eta_bar", 2, doc="uncertainty bound, yaw"),
    ParamSpec("FDO_LAMBDA_P", "fdo", "lambda_obs", 0, doc="observer pole, roll [1/s]"),
    ParamSpec("FDO_LAMBDA_Q", "fdo", "lambda_obs", 1, doc="observer pole, pitch [1/s]"),
    ParamSpec("FDO_LAMBDA_R", "fdo", "lambda_obs", 2, doc="observer pole, yaw [1/s]"),
    ParamSpec("FDO_ARM_TIME", "fdo", "arm_time_s", doc="T0 of Eq. 8 [s]"),
    ParamSpec("FTC_ENABLE", "ftc", "enabled", boolean=True, doc="engage delta_C at Td (0/1)"),
    ParamSpec("FTC_LAMBDA", "ftc", "lambda_ftc", doc="lambda of Eq. 34"),
    ParamSpec("FTC_RHO2", "controller", "rho2", doc="boundary layer of Eq. 34 [rad/s]"),
    ParamSpec("FTC_LOE_BOUND", "ftc", "loe_bound", doc="design bound on the LOE fraction"),
    ParamSpec("REF_BANK_DEG", "reference", "bank_deg", doc="commanded bank [deg]"),
    ParamSpec("REF_AOA_DEG", "reference", "aoa_deg", doc="commanded angle of attack [deg]"),
    ParamSpec("REF_BETA_DEG", "reference", "beta_deg", doc="commanded sideslip [deg]"),
)
PARAM_INDEX = {p.name: i for i, p in enumerate(PARAMS)}


def param_get(cfg: Config, p: ParamSpec) -> float:
    v = getattr(getattr(cfg, p.section), p.key)
    if p.index is not None:
        v = v[p.index]
    return float(v)


def param_set(cfg: Config, p: ParamSpec, value: float) -> Config:
    """``cfg`` with the parameter set; :class:`ConfigError` naming the parameter when the
    value is out of range or not finite. A value equal to the current one in float32 keeps
    the current double (a ground station echoes what it was sent)."""
    if not math.isfinite(value):
        raise ConfigError(f"{p.name}: value must be finite, got {value!r}")
    current = param_get(cfg, p)
    if _f32(current) == _f32(value):
        return cfg
    new: Any
    if p.boolean:
        if value not in (0.0, 1.0):
            raise ConfigError(f"{p.name}: must be 0 or 1, got {value!r}")
        new = bool(value)
    elif p.index is not None:
        vec = list(getattr(getattr(cfg, p.section), p.key))
        vec[p.index] = value
        new = vec
    else:
        new = value
    try:
        return cfg.with_overrides(**{p.section: {p.key: new}})
    except ConfigError as exc:
        raise ConfigError(f"{p.name}: {exc}") from None


def _f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


# -- fault injection -----------------------------------------------------------------------

FAILURE_UNIT_SYSTEM_SERVO = 102
FAILURE_TYPES = {0: "ok", 1: "off", 2: "stuck", 4: "wrong"}
"""FAILURE_TYPE values served: OK (clear), OFF (total loss of effectiveness), STUCK (held
where it is), WRONG (param4 = fraction of effectiveness lost, 0 < f <= 1; an extension)."""


class FailureRefusedError(ValueError):
    def __init__(self, result: int, reason: str) -> None:
        super().__init__(reason)
        self.result = result


@dataclass(frozen=True)
class FailureRequest:
    action: str
    """'clear', 'loe' or 'stuck'."""
    surfaces: tuple[str, ...]
    magnitude: float | None
    """loe: fraction of effectiveness lost."""

    def describe(self) -> str:
        """Short (fits a STATUSTEXT): 'rft LOE 50%', 'all stuck', 'lei cleared'."""
        what = {"clear": "cleared", "stuck": "stuck",
                "loe": f"LOE {100 * (self.magnitude or 0):.0f}%"}[self.action]
        who = self.surfaces[0] if len(self.surfaces) == 1 else "all"
        return f"{who} {what}"


def parse_inject_failure(params: tuple[float, ...], surfaces: tuple[str, ...]
                         ) -> FailureRequest:
    """MAV_CMD_INJECT_FAILURE params (1 unit, 2 type, 3 instance, 4 lost fraction) as a
    request on the flight model; :class:`FailureRefusedError` with the MAV_RESULT and the reason
    otherwise. Instance 1..8 is a surface in the aircraft/x33 order, 0 all."""
    unit, ftype, inst, frac = params[0], params[1], params[2], params[3]
    if unit != FAILURE_UNIT_SYSTEM_SERVO:
        raise FailureRefusedError(mavlink.MAV_RESULT_UNSUPPORTED,
                             f"INJECT_FAILURE: unit {unit:g} unsupported (only SERVO 102)")
    if ftype not in FAILURE_TYPES:
        raise FailureRefusedError(mavlink.MAV_RESULT_UNSUPPORTED,
                             f"INJECT_FAILURE: type {ftype:g} unsupported (OK 0, OFF 1,"
                             " STUCK 2, WRONG 4)")
    if not (math.isfinite(inst) and inst == int(inst) and 0 <= inst <= len(surfaces)):
        raise FailureRefusedError(mavlink.MAV_RESULT_DENIED,
                             f"INJECT_FAILURE: instance {inst!r} not in 0..{len(surfaces)}")
    targets = surfaces if inst == 0 else (surfaces[int(inst) - 1],)
    kind = FAILURE_TYPES[int(ftype)]
    if kind == "ok":
        return FailureRequest("clear", targets, None)
    if kind == "off":
        return FailureRequest("loe", targets, 1.0)
    if kind == "stuck":
        return FailureRequest("stuck", targets, None)
    if not (math.isfinite(frac) and 0.0 < frac <= 1.0):
        raise FailureRefusedError(mavlink.MAV_RESULT_DENIED,
                             f"INJECT_FAILURE WRONG: param4 (fraction lost) must be in (0, 1],"
                             f" got {frac!r}")
    return FailureRequest("loe", targets, frac)


# -- signing -------------------------------------------------------------------------------

SIGNING_EPOCH = 1420070400  # 2015-01-01, the MAVLink signing epoch
READ_ONLY = frozenset({
    mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_LIST,
    mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_READ, mavlink.MAVLINK_MSG_ID_MISSION_REQUEST_LIST,
})


def key_from_passphrase(passphrase: str) -> bytes:
    """MAVProxy's ``signing key``: SHA-256 of the passphrase."""
    return hashlib.sha256(passphrase.encode("utf-8")).digest()


def load_key(path: str | Path) -> bytes:
    p = Path(path)
    try:
        text = p.read_text().strip()
    except OSError as exc:
        raise ValueError(f"--signing-passphrase-file {p}: {exc.strerror}") from None
    if not text:
        raise ValueError(f"--signing-passphrase-file {p}: the passphrase is empty")
    return key_from_passphrase(text)


def signing_timestamp(now: float) -> int:
    """MAVLink signing time: 10 us units since 2015-01-01."""
    return int((max(now, SIGNING_EPOCH) - SIGNING_EPOCH) * 100_000)


class Verifier:
    """Checks incoming signatures: key, then per-stream timestamps (replay)."""

    def __init__(self, key: bytes, clock: Callable[[], float] = time.time) -> None:
        self.key, self.clock = key, clock
        self.streams: dict[tuple[int, int, int], int] = {}

    def check(self, raw: bytes, sysid: int, compid: int) -> str | None:
        """None if accepted, else 'unsigned', 'bad_signature' or 'replay'."""
        if len(raw) < 13 + 12 or not raw[2] & 1:
            return "unsigned"
        link_id = raw[-13]
        ts = int.from_bytes(raw[-12:-6], "little")
        if hashlib.sha256(self.key + raw[:-6]).digest()[:6] != raw[-6:]:
            return "bad_signature"
        stream = (link_id, sysid, compid)
        last = self.streams.get(stream)
        if last is not None:
            if ts <= last:
                return "replay"
        elif ts + 6_000_000 < signing_timestamp(self.clock()):
            return "replay"  # a new stream more than a minute old
        self.streams[stream] = ts
        return None


# -- the ground-station link ---------------------------------------------------------------

COUNTERS = ("rx_dgram", "rx_ok", "rx_bad", "rx_crc", "rx_unknown", "rx_target", "rx_value",
            "rx_nosig", "rx_badsig", "rx_replay", "rx_dropped")
"""Ground-station input counters (NAMED_VALUE_INT names): datagrams received; messages
accepted; malformed or truncated datagrams; bad CRC; unknown message id; wrong target
system; non-finite or out-of-range values; unsigned, badly signed and replayed
state-changing messages (signing on); datagrams the kernel dropped before they were read."""


LINK_COUNTERS = (("ln_frames", "frames"), ("ln_lost", "lost"), ("ln_rej", "rejected"),
                 ("ln_source", "wrong_source"), ("ln_stale", "stale"), ("ln_resent", "resent"),
                 ("ln_dropped", "kernel_dropped"))
"""Flight-model link counters (NAMED_VALUE_INT name, node counter): state frames answered,
frames lost (gaps in the frame sequence), datagrams rejected (malformed, bad CRC, unknown,
non-finite), datagrams from an address other than the flight model's, stale frames,
frames answered again from the cache, datagrams the kernel dropped before they were read."""


SLOW_STREAMS = (mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_SYS_STATUS,
                mavlink.MAVLINK_MSG_ID_NAMED_VALUE_INT)
"""Streamed at 1 Hz by default."""
FAST_STREAMS = (mavlink.MAVLINK_MSG_ID_ATTITUDE, mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
                mavlink.MAVLINK_MSG_ID_VFR_HUD, mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
                mavlink.MAVLINK_MSG_ID_ALTITUDE, mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS,
                mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT)
"""Streamed at ``--telemetry-hz`` by default, once frames flow."""
MIN_INTERVAL_US = 1000
"""The shortest interval MAV_CMD_SET_MESSAGE_INTERVAL accepts (1 kHz, as --telemetry-hz)."""


class GroundStation:
    """The ground-station side of the controller node (no control law here).

    ``on_param`` applies a validated configuration and returns None, or raises
    :class:`ConfigError`; ``on_failure`` forwards a :class:`FailureRequest` to the flight
    model and returns False when it cannot (the request is then DENIED).
    """

    def __init__(self, sock: socket.socket, gcs_addr: tuple[str, int], sysid: int,
                 config: Callable[[], Config], on_param: Callable[[Config], None],
                 on_failure: Callable[[FailureRequest], bool], surfaces: tuple[str, ...],
                 scale_deg: tuple[float, ...], telemetry_hz: float = 10.0,
                 key: bytes | None = None, logging: bool = False,
                 link_stats: dict[str, int] | None = None,
                 clock: Callable[[], float] = time.monotonic,
                 link_drops: Callable[[], int] | None = None) -> None:
        if not 0.0 < telemetry_hz <= 1000.0:
            raise ValueError(f"--telemetry-hz must be in (0, 1000], got {telemetry_hz!r}")
        self.sock, self.gcs_addr, self.sysid = sock, gcs_addr, sysid
        self.config, self.on_param, self.on_failure = config, on_param, on_failure
        self.surfaces, self.scale = surfaces, scale_deg
        self.fast_period = 1.0 / telemetry_hz
        self.clock = clock
        self.logging = logging
        self.tx = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=COMP_AUTOPILOT)
        self.rx = mavlink.MAVLink(None)
        self.verifier: Verifier | None = None
        if key is not None:
            self.tx.signing.secret_key = key
            self.tx.signing.sign_outgoing = True
            self.tx.signing.link_id = 0
            self.tx.signing.timestamp = signing_timestamp(time.time())
            self.verifier = Verifier(key)
        self.counters = dict.fromkeys(COUNTERS, 0)
        self._crc_extra = {k: v.crc_extra for k, v in mavlink.mavlink_map.items()}
        self.default_interval: dict[int, float] = {
            **dict.fromkeys(SLOW_STREAMS, 1.0), **dict.fromkeys(FAST_STREAMS, self.fast_period)}
        self.interval: dict[int, float | None] = dict(self.default_interval)
        """Seconds between two sends of each streamed message id (None: disabled), set by
        MAV_CMD_SET_MESSAGE_INTERVAL."""
        self._due = dict.fromkeys(self.interval, 0.0)
        self._next_due = 0.0
        self._builders: tuple[tuple[int, Callable[[], None]], ...] = (
            (mavlink.MAVLINK_MSG_ID_HEARTBEAT, self._heartbeat),
            (mavlink.MAVLINK_MSG_ID_SYS_STATUS, self._sys_status),
            (mavlink.MAVLINK_MSG_ID_NAMED_VALUE_INT, self._named_ints),
            (mavlink.MAVLINK_MSG_ID_ATTITUDE, self._attitude),
            (mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION, self._attitude_quaternion),
            (mavlink.MAVLINK_MSG_ID_VFR_HUD, self._vfr_hud),
            (mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, self._local_position),
            (mavlink.MAVLINK_MSG_ID_ALTITUDE, self._altitude),
            (mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS, self._actuator_outputs),
            (mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, self._servo_outputs),
            (mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT, self._named_floats),
        )
        self._builder_by_id = dict(self._builders)
        self._out: list[bytes] = []
        self.last: tuple[StepLog, StateFrame] | None = None
        """The newest frame: the controller's terms and the state they came from."""
        self.detection_time_s: float | None = None
        """Td: the time of the first frame with the alarm up (the alarm latches at Td)."""
        self.running = False
        self.link_lost = False
        self.step_load = 0.0
        self.link_stats: dict[str, int] = link_stats if link_stats is not None else {}
        """The node's flight-model link counters (its live dict, read when sent)."""
        self._ftc_sent = False
        self.pending_failure: tuple[float, tuple[str, int], FailureRequest, Any] | None = None
        """(since, requester, request, its COMMAND_LONG) while the flight model decides."""
        self.link_drops = link_drops
        """Reads the flight-model socket's kernel drop count (into ``link_stats``)."""
        sock.setblocking(False)

    # -- output ----------------------------------------------------------------------------
    def _queue(self, msg: Any) -> None:
        self._out.append(msg.pack(self.tx))
        self.tx.seq = (self.tx.seq + 1) & 0xFF  # pymavlink advances it only in send()

    def _flush(self, addr: tuple[str, int] | None = None) -> None:
        if not self._out:
            return
        data, self._out = b"".join(self._out), []
        with contextlib.suppress(OSError):  # nobody listening: telemetry is best effort
            self.sock.sendto(data, addr or self.gcs_addr)

    def statustext(self, severity: int, text: str) -> None:
        self._queue(mavlink.MAVLink_statustext_message(severity, text[:50].encode()))
        self._flush()

    # -- telemetry ---------------------------------------------------------------------------
    def update(self, log: StepLog | None = None, state: StateFrame | None = None) -> None:
        """After a frame (or on idle without one): events, then telemetry that is due. The
        frame is only referenced here; messages are built when they are due."""
        now = self.clock()
        if log is not None and state is not None:
            self.last, self.running = (log, state), True
            if log.alarm and self.detection_time_s is None:
                self.detection_time_s = log.t_s
                self.statustext(mavlink.MAV_SEVERITY_CRITICAL,
                                f"FDO: fault detected at t={log.t_s:.3f} s")
            if log.ftc_engaged and not self._ftc_sent:
                self._ftc_sent = True
                self.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"FTC: compensation engaged at t={log.t_s:.3f} s")
        self._check_failure_timeout(now)
        if now >= self._next_due:
            self._send_due(now)
        self._flush()

    def _send_due(self, now: float) -> None:
        """Build every stream that is due (a frame's streams wait for the first frame). A
        stream's next time counts from when it was due, so its rate is kept."""
        nxt = math.inf
        for mid, build in self._builders:
            iv = self.interval[mid]
            if iv is None:
                continue
            due = self._due[mid]
            if now >= due and (self.last is not None or mid not in FAST_STREAMS):
                build()
                due = self._due[mid] = max(due + iv, now)
            nxt = min(nxt, due)
        self._next_due = nxt

    def set_link_lost(self, lost: bool, timeout_s: float) -> None:
        if lost == self.link_lost:
            return
        self.link_lost = lost
        if lost:
            self.statustext(mavlink.MAV_SEVERITY_CRITICAL,
                            f"flight-model link lost: no state for {timeout_s:g} s")
        else:
            self.statustext(mavlink.MAV_SEVERITY_NOTICE, "flight-model link restored")

    def _heartbeat(self) -> None:
        armed = self.running and not self.link_lost
        state = (mavlink.MAV_STATE_STANDBY if not self.running else
                 mavlink.MAV_STATE_CRITICAL if self.link_lost else mavlink.MAV_STATE_ACTIVE)
        self._queue(mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_GENERIC,
            (MAV_MODE_FLAG_SAFETY_ARMED if armed else 0) | MAV_MODE_FLAG_HIL_ENABLED, 0, state, 3))

    def count_drops(self) -> None:
        """Read both sockets' kernel drop counts now (rx_dropped, the link's kernel_dropped)."""
        self.counters["rx_dropped"] = kernel_drops(self.sock)
        if self.link_drops is not None:
            self.link_drops()

    def _sys_status(self) -> None:
        S = mavlink
        self.count_drops()
        armed = self.running and not self.link_lost
        sensors = (S.MAV_SYS_STATUS_SENSOR_3D_GYRO | S.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
                   | S.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE)
        control = (S.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
                   | S.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
                   | S.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS)
        present = sensors | control | (S.MAV_SYS_STATUS_LOGGING if self.logging else 0)
        log = self.last[0] if self.last is not None else None
        health = 0
        if armed:
            health |= sensors | S.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
            if log is not None and not log.alarm:
                health |= S.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
            if log is not None and not log.saturated:
                health |= S.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        if self.logging:
            health |= S.MAV_SYS_STATUS_LOGGING
        c, ls = self.counters, self.link_stats
        frames = ls.get("frames", 0)
        lost = ls.get("lost", 0)
        drop = round(10000 * lost / max(1, lost + frames))
        rejected = sum(c[k] for k in ("rx_bad", "rx_crc", "rx_unknown", "rx_target",
                                      "rx_value", "rx_nosig", "rx_badsig", "rx_replay"))
        self._queue(S.MAVLink_sys_status_message(
            present, present, health, min(1000, int(self.step_load * 1000)), 65535, -1, -1,
            min(drop, 10000), _u16(rejected), _u16(ls.get("rejected", 0)),
            _u16(c["rx_nosig"] + c["rx_badsig"] + c["rx_replay"]), _u16(c["rx_value"]),
            _u16(c["rx_dropped"] + ls.get("kernel_dropped", 0))))

    def _named_ints(self) -> None:
        self.count_drops()
        ms, c, ls = self._boot_ms(), self.counters, self.link_stats
        for name in COUNTERS:
            self._queue(mavlink.MAVLink_named_value_int_message(ms, name.encode(), _i32(c[name])))
        for name, key in LINK_COUNTERS:
            self._queue(mavlink.MAVLink_named_value_int_message(ms, name.encode(),
                                                                _i32(ls.get(key, 0))))

    def _frame(self) -> tuple[StepLog, StateFrame]:
        """The newest frame, for the frame's streams (their callers check there is one)."""
        if self.last is None:
            raise RuntimeError("a frame's telemetry before the first frame")
        return self.last

    def _attitude(self) -> None:
        st = self._frame()[1]
        roll, pitch, yaw = quat_to_euler(st.q_nb)
        p, q, r = st.omega_rad_s
        self._queue(mavlink.MAVLink_attitude_message(self._boot_ms(), roll, pitch, yaw, p, q, r))

    def _attitude_quaternion(self) -> None:
        st = self._frame()[1]
        w, x, y, z = st.q_nb
        p, q, r = st.omega_rad_s
        self._queue(mavlink.MAVLink_attitude_quaternion_message(self._boot_ms(), w, x, y, z,
                                                                p, q, r))

    def _vfr_hud(self) -> None:
        st = self._frame()[1]
        vx, vy, vz = st.v_body_m_s
        vt = math.sqrt(vx * vx + vy * vy + vz * vz)
        yaw = quat_to_euler(st.q_nb)[2]
        self._queue(mavlink.MAVLink_vfr_hud_message(vt, vt, int(math.degrees(yaw)) % 360, 0,
                                                    st.alt_m, 0.0))

    def _local_position(self) -> None:
        st = self._frame()[1]
        vx, vy, vz = st.v_body_m_s
        self._queue(mavlink.MAVLink_local_position_ned_message(self._boot_ms(), 0.0, 0.0,
                                                               -st.alt_m, vx, vy, vz))

    def _altitude(self) -> None:
        log, st = self._frame()
        alt = st.alt_m
        self._queue(mavlink.MAVLink_altitude_message(int(log.t_s * 1e6), alt, alt, alt, alt,
                                                     math.nan, math.nan))

    def _actuator_outputs(self) -> None:
        log = self._frame()[0]
        delta = log.delta_deg
        m = len(delta)
        self._queue(mavlink.MAVLink_actuator_output_status_message(
            int(log.t_s * 1e6), m, [*delta, *([0.0] * (32 - m))]))

    def _servo_outputs(self) -> None:
        log = self._frame()[0]
        pwm = [max(1000, min(2000, round(1500 + 500 * d / s)))
               for d, s in zip(log.delta_deg, self.scale, strict=True)]
        pwm += [0] * (16 - len(pwm))
        self._queue(mavlink.MAVLink_servo_output_raw_message(
            int(log.t_s * 1e6) & 0xFFFFFFFF, 0, *pwm))

    def _named_floats(self) -> None:
        log = self._frame()[0]
        ms = self._boot_ms()
        res, thr = log.residual, log.threshold
        td = self.detection_time_s
        vals = (("fdo_res_p", res[0]), ("fdo_res_q", res[1]), ("fdo_res_r", res[2]),
                ("fdo_thr_p", thr[0]), ("fdo_thr_q", thr[1]), ("fdo_thr_r", thr[2]),
                ("fdo_alarm", float(log.alarm)), ("ftc_on", float(log.ftc_engaged)),
                ("fdo_td", -1.0 if td is None else td))
        for name, v in vals:
            self._queue(mavlink.MAVLink_named_value_float_message(ms, name.encode(), v))

    def _boot_ms(self) -> int:
        """time_boot_ms of every message: the simulation time (one clock for the GCS)."""
        return 0 if self.last is None else int(self.last[0].t_s * 1000) & 0xFFFFFFFF

    # -- input -------------------------------------------------------------------------------
    def poll(self, budget: int) -> int:
        """Handle up to ``budget`` waiting datagrams; returns how many were read."""
        n = 0
        while n < budget:
            try:
                data, src = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break  # e.g. ICMP port unreachable reported on a UDP socket
            n += 1
            self.handle(data, src)
        return n

    def handle(self, data: bytes, src: tuple[str, int]) -> None:
        c = self.counters
        c["rx_dgram"] += 1
        try:
            frames = list(iter_frames(data, self._crc_extra))
        except CrcError:
            c["rx_crc"] += 1
            return
        except WireError:
            c["rx_bad"] += 1
            return
        for f in frames:
            if f.msgid not in mavlink.mavlink_map:
                c["rx_unknown"] += 1
                continue
            if self.verifier is not None and f.msgid not in READ_ONLY:
                why = self.verifier.check(f.raw, f.sysid, f.compid)
                if why is not None:
                    c[{"unsigned": "rx_nosig", "bad_signature": "rx_badsig",
                       "replay": "rx_replay"}[why]] += 1
                    continue
            try:
                msg = self.rx.decode(bytearray(f.raw))
            except (mavlink.MAVError, struct.error, ValueError, IndexError):
                c["rx_bad"] += 1
                continue
            ts = getattr(msg, "target_system", None)
            if ts is not None and ts not in (0, self.sysid):
                c["rx_target"] += 1
                continue
            tc = getattr(msg, "target_component", None)
            if tc is not None and tc not in (0, COMP_AUTOPILOT):
                c["rx_target"] += 1
                continue
            c["rx_ok"] += 1
            self._dispatch(msg, src)
        self._flush(src)

    def _dispatch(self, msg: Any, src: tuple[str, int]) -> None:
        t = msg.get_type()
        if t == "PARAM_REQUEST_LIST":
            cfg = self.config()
            for i in range(len(PARAMS)):
                self._param_value(cfg, i)
                if len(self._out) >= 8:
                    self._flush(src)
        elif t == "PARAM_REQUEST_READ":
            idx = msg.param_index
            if idx < 0:
                idx = PARAM_INDEX.get(_name(msg.param_id), -1)
            if 0 <= idx < len(PARAMS):
                self._param_value(self.config(), idx)
            else:
                self.counters["rx_value"] += 1
        elif t == "PARAM_SET":
            self._param_set(msg)
        elif t == "MISSION_REQUEST_LIST":
            self._queue(mavlink.MAVLink_mission_count_message(
                msg.get_srcSystem(), msg.get_srcComponent(), 0, msg.mission_type))
        elif t == "COMMAND_LONG":
            self._command(msg, src)

    def _param_value(self, cfg: Config, i: int) -> None:
        p = PARAMS[i]
        self._queue(mavlink.MAVLink_param_value_message(
            p.name.encode(), param_get(cfg, p), mavlink.MAV_PARAM_TYPE_REAL32, len(PARAMS), i))

    def _param_set(self, msg: Any) -> None:
        name = _name(msg.param_id)
        i = PARAM_INDEX.get(name)
        if i is None:
            self.counters["rx_value"] += 1
            self.statustext(mavlink.MAV_SEVERITY_WARNING, f"PARAM_SET: unknown {name}"[:50])
            return
        cfg = self.config()
        try:
            new = param_set(cfg, PARAMS[i], float(msg.param_value))
            if new is not cfg:
                self.on_param(new)
                cfg = new
        except ConfigError as exc:
            self.counters["rx_value"] += 1
            reason = str(exc).split("` ", 1)[-1].split(", got")[0]
            self.statustext(mavlink.MAV_SEVERITY_WARNING,
                            f"{name}={float(msg.param_value):g} refused: {reason}"[:50])
        self._param_value(cfg, i)

    def _ack(self, msg: Any, result: int) -> None:
        self._queue(mavlink.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))

    def _command(self, msg: Any, src: tuple[str, int]) -> None:
        S = mavlink
        cmd = msg.command
        params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6,
                  msg.param7)
        mid = _message_id(params[0])
        if cmd == S.MAV_CMD_REQUEST_MESSAGE and mid in self._builder_by_id:
            # a streamed message, once, now (a frame's message only once frames flow)
            if mid in FAST_STREAMS and self.last is None:
                self._ack(msg, S.MAV_RESULT_TEMPORARILY_REJECTED)
            else:
                self._ack(msg, S.MAV_RESULT_ACCEPTED)
                self._builder_by_id[mid]()
        elif cmd in (S.MAV_CMD_REQUEST_MESSAGE, S.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES):
            if cmd == S.MAV_CMD_REQUEST_MESSAGE and params[0] != S.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
                self._ack(msg, S.MAV_RESULT_UNSUPPORTED)
                return
            self._ack(msg, S.MAV_RESULT_ACCEPTED)
            self._queue(S.MAVLink_autopilot_version_message(
                S.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | S.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
                _flight_sw_version(), 0, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                0, 0, 0x33F7C000 + self.sysid))
        elif cmd == S.MAV_CMD_INJECT_FAILURE:
            self._inject(msg, params, src)
        elif cmd == S.MAV_CMD_SET_MESSAGE_INTERVAL:
            self._set_interval(msg, params)
        elif cmd == S.MAV_CMD_GET_MESSAGE_INTERVAL:
            iv = self.interval.get(mid, 0.0) if mid is not None else 0.0
            self._ack(msg, S.MAV_RESULT_ACCEPTED)
            # MESSAGE_INTERVAL: -1 disabled, 0 not available, else the interval [us]
            self._queue(S.MAVLink_message_interval_message(
                mid if mid is not None else 0, -1 if iv is None else round(iv * 1e6)))
        else:
            self._ack(msg, S.MAV_RESULT_UNSUPPORTED)

    def _set_interval(self, msg: Any, params: tuple[float, ...]) -> None:
        """MAV_CMD_SET_MESSAGE_INTERVAL: param1 message id, param2 interval [us] (-1 off,
        0 the default); the new interval starts with a send at the next frame."""
        S = mavlink
        mid = _message_id(params[0])
        us = params[1]
        if mid is None or mid not in self.interval:
            self._ack(msg, S.MAV_RESULT_UNSUPPORTED)
            self.statustext(S.MAV_SEVERITY_WARNING, f"message {params[0]:g} is not streamed")
            return
        if mid == S.MAVLINK_MSG_ID_HEARTBEAT:  # a ground station's link check: keep it
            self._ack(msg, S.MAV_RESULT_DENIED)
            self.statustext(S.MAV_SEVERITY_WARNING, "HEARTBEAT stays at 1 Hz")
            return
        if us == -1:
            iv: float | None = None
        elif us == 0:
            iv = self.default_interval[mid]
        elif math.isfinite(us) and us >= MIN_INTERVAL_US:
            iv = us * 1e-6
        else:
            self.counters["rx_value"] += 1
            self._ack(msg, S.MAV_RESULT_DENIED)
            self.statustext(S.MAV_SEVERITY_WARNING,
                            f"interval {us:g} us refused: -1, 0 or >= {MIN_INTERVAL_US}")
            return
        self.interval[mid] = iv
        self._due[mid] = self._next_due = self.clock()
        self._ack(msg, S.MAV_RESULT_ACCEPTED)

    def _inject(self, msg: Any, params: tuple[float, ...], src: tuple[str, int]) -> None:
        S = mavlink
        if self.pending_failure is not None:
            self._ack(msg, S.MAV_RESULT_TEMPORARILY_REJECTED)
            self.statustext(S.MAV_SEVERITY_WARNING, "INJECT_FAILURE: one already pending")
            return
        try:
            req = parse_inject_failure(params, self.surfaces)
        except FailureRefusedError as exc:
            if exc.result == S.MAV_RESULT_DENIED:
                self.counters["rx_value"] += 1
            self._ack(msg, exc.result)
            self.statustext(S.MAV_SEVERITY_WARNING, str(exc))
            return
        if not self.on_failure(req):
            self._ack(msg, S.MAV_RESULT_DENIED)
            self.statustext(S.MAV_SEVERITY_WARNING, "INJECT_FAILURE: no flight model link")
            return
        self.pending_failure = (self.clock(), src, req, msg)

    FAILURE_TIMEOUT_S = 2.0

    def failure_answered(self, result: int, t_s: float | None) -> None:
        """The flight model's COMMAND_ACK for the forwarded INJECT_FAILURE."""
        if self.pending_failure is None:
            return
        _, src, req, msg = self.pending_failure
        self.pending_failure = None
        self._ack(msg, result)
        self._flush(src)
        if result == mavlink.MAV_RESULT_ACCEPTED:
            when = f" t={t_s:.3f}" if t_s is not None else ""
            self.statustext(mavlink.MAV_SEVERITY_WARNING,
                            f"fault injected{when}: {req.describe()}"[:50])
        else:
            self.statustext(mavlink.MAV_SEVERITY_WARNING, "INJECT_FAILURE: flight model refused")

    def _check_failure_timeout(self, now: float) -> None:
        pf = self.pending_failure
        if pf is not None and now - pf[0] > self.FAILURE_TIMEOUT_S:
            _, src, _, msg = pf
            self.pending_failure = None
            self._ack(msg, mavlink.MAV_RESULT_DENIED)
            self._flush(src)
            self.statustext(mavlink.MAV_SEVERITY_WARNING,
                            "INJECT_FAILURE: flight model did not confirm")


def _flight_sw_version() -> int:
    """AUTOPILOT_VERSION.flight_sw_version from the installed package's version
    (major << 24 | minor << 16 | patch << 8 | 255 = release); 0 when it is unknown."""
    try:
        parts = importlib.metadata.version("x33ftc").split(".")[:3]
        major, minor, patch = (int("".join(ch for ch in x if ch.isdigit()) or 0)
                               for x in (*parts, "0", "0")[:3])
    except (importlib.metadata.PackageNotFoundError, ValueError):
        return 0
    return (major & 0xFF) << 24 | (minor & 0xFF) << 16 | (patch & 0xFF) << 8 | 255


def _message_id(p: float) -> int | None:
    """A message id given as a COMMAND_LONG float parameter, or None if it is not one."""
    if not (math.isfinite(p) and p == int(p) and 0 <= p < 1 << 24):
        return None
    return int(p)


def _name(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return str(raw).split("\x00", 1)[0]


def _u16(n: int) -> int:
    return min(int(n), 65535)


def _i32(n: int) -> int:
    return min(int(n), 2**31 - 1)
