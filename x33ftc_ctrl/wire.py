"""The MAVLink 2 contract between the bridge (flight model) and the controller.

Per control frame the bridge sends one UDP datagram with two MAVLink 2 frames, both stamped
with the simulation time ``time_usec`` (uint64, microseconds):

| message (id)        | fields used                                                        |
|---------------------|--------------------------------------------------------------------|
| ODOMETRY (331)      | q (body w.r.t. NED), vx vy vz air-relative velocity in body axes  |
|                     | (child frame BODY_FRD) [m/s], rollspeed pitchspeed yawspeed       |
|                     | [rad/s], z = -altitude [m] (frame LOCAL_NED); x, y NaN (unknown)  |
| HIL_SENSOR (107)    | xgyro ygyro zgyro [rad/s], abs_pressure (static) [hPa],           |
|                     | diff_pressure = dynamic pressure [hPa], temperature (static)      |
|                     | [degC]; fields_updated = gyro | pressures | temperature           |

All are float32, so hypersonic speeds fit (HIL_STATE_QUATERNION and GLOBAL_POSITION_INT
carry velocity as int16 cm/s and would overflow above 327 m/s). Mach is not a MAVLink
field: the controller derives it, as an air-data computer does, from the airspeed and the
static temperature: M = |v| / sqrt(1.4 * 287.05287 * T).

The controller answers with HIL_ACTUATOR_CONTROLS (93): ``time_usec`` echoes the state
frame it answers (this is how lost, duplicated and stale packets are recognised);
``controls[k]`` = delta_k / max(|min_k|, |max_k|) for the surfaces in the aircraft/x33
order (rei lei rft lft rvr lvr reo leo), the other 8 are 0; ``flags`` bit 0 = lockstep.

The three hot-path messages are encoded and decoded here with ``struct`` (the bytes equal
pymavlink's, tested); anything else goes through pymavlink. Malformed input raises
:class:`WireError`, which the receivers count.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator, Sequence
from typing import NamedTuple

from fastcrc import crc16

from x33ftc_ctrl.controller import Measurement
from x33ftc_ctrl.vec import Vec3

MAVLINK2_MAGIC = 0xFD
HEADER = struct.Struct("<BBBBBBBHB")  # magic len incompat compat seq sys comp msgid(lo16, hi8)
SIGNATURE_LEN = 13

ODOMETRY_ID, ODOMETRY_CRC = 331, 91
HIL_SENSOR_ID, HIL_SENSOR_CRC = 107, 108
HIL_ACTUATOR_CONTROLS_ID, HIL_ACTUATOR_CONTROLS_CRC = 93, 47
COMMAND_LONG_ID = 76

_ODOMETRY = struct.Struct("<Q3f4f3f3f21f21fBBBBb")
_HIL_SENSOR = struct.Struct("<Q13fIB")
_HIL_ACTUATOR_CONTROLS = struct.Struct("<QQ16fB")

MAV_FRAME_LOCAL_NED = 1
MAV_FRAME_BODY_FRD = 12
HIL_SENSOR_FIELDS = 0x38 | 0x200 | 0x400 | 0x1000  # gyro, abs and diff pressure, temperature
HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP = 1
MAV_MODE_FLAG_SAFETY_ARMED = 128
MAV_MODE_FLAG_HIL_ENABLED = 32

GAMMA_AIR = 1.4
R_AIR = 287.05287  # J/(kg K), US76
_NAN = math.nan
_NAN_COV = (_NAN,) + (0.0,) * 20


class WireError(ValueError):
    """A datagram that is not a valid MAVLink 2 frame sequence, or a bad field value."""


class CrcError(WireError):
    """A frame whose checksum does not match (corrupted, or another dialect)."""


class StateFrame(NamedTuple):
    """What one state datagram carries (SI units, float32 on the wire)."""

    time_usec: int
    q_nb: tuple[float, float, float, float]
    v_body_m_s: Vec3
    omega_rad_s: Vec3
    alt_m: float
    qbar_pa: float
    pressure_pa: float
    temperature_k: float


class CommandFrame(NamedTuple):
    time_usec: int
    controls: tuple[float, ...]
    """All 16 normalised controls."""
    mode: int
    flags: int


class Frame(NamedTuple):
    msgid: int
    sysid: int
    compid: int
    seq: int
    payload: bytes
    """Zero-padded to the message's full length when it is one of the hot-path messages."""
    raw: bytes
    """The whole MAVLink frame as received (for logging and the pymavlink fallback)."""


_KNOWN = {
    ODOMETRY_ID: (ODOMETRY_CRC, _ODOMETRY.size),
    HIL_SENSOR_ID: (HIL_SENSOR_CRC, _HIL_SENSOR.size),
    HIL_ACTUATOR_CONTROLS_ID: (HIL_ACTUATOR_CONTROLS_CRC, _HIL_ACTUATOR_CONTROLS.size),
}


def _crc(data: bytes, extra: int) -> int:
    return int(crc16.mcrf4xx(data + bytes((extra,)), 0xFFFF))


class Packer:
    """MAVLink 2 frame builder for one (system, component), with its own sequence number."""

    def __init__(self, sysid: int, compid: int) -> None:
        self.sysid, self.compid, self.seq = sysid, compid, 0

    def frame(self, msgid: int, crc_extra: int, payload: bytes) -> bytes:
        n = len(payload)
        while n > 1 and payload[n - 1] == 0:  # MAVLink 2 payload truncation
            n -= 1
        body = HEADER.pack(MAVLINK2_MAGIC, n, 0, 0, self.seq, self.sysid, self.compid,
                           msgid & 0xFFFF, msgid >> 16) + payload[:n]
        self.seq = (self.seq + 1) & 0xFF
        return body + struct.pack("<H", _crc(body[1:], crc_extra))

    def state(self, s: StateFrame) -> bytes:
        """The two-frame state datagram."""
        a, b = self.state_frames(s)
        return a + b

    def state_frames(self, s: StateFrame) -> tuple[bytes, bytes]:
        """ODOMETRY and HIL_SENSOR frames of one state."""
        w, x, y, z = s.q_nb
        vx, vy, vz = s.v_body_m_s
        p, q, r = s.omega_rad_s
        odo = _ODOMETRY.pack(s.time_usec, _NAN, _NAN, -s.alt_m, w, x, y, z, vx, vy, vz, p, q, r,
                             *_NAN_COV, *_NAN_COV, MAV_FRAME_LOCAL_NED, MAV_FRAME_BODY_FRD, 0,
                             0, 100)
        sen = _HIL_SENSOR.pack(s.time_usec, 0.0, 0.0, 0.0, p, q, r, 0.0, 0.0, 0.0,
                               s.pressure_pa / 100.0, s.qbar_pa / 100.0, _NAN,
                               s.temperature_k - 273.15, HIL_SENSOR_FIELDS, 0)
        return (self.frame(ODOMETRY_ID, ODOMETRY_CRC, odo),
                self.frame(HIL_SENSOR_ID, HIL_SENSOR_CRC, sen))

    def command(self, c: CommandFrame) -> bytes:
        controls = tuple(c.controls) + (0.0,) * (16 - len(c.controls))
        payload = _HIL_ACTUATOR_CONTROLS.pack(c.time_usec, c.flags, *controls, c.mode)
        return self.frame(HIL_ACTUATOR_CONTROLS_ID, HIL_ACTUATOR_CONTROLS_CRC, payload)


def iter_frames(datagram: bytes, crc_extras: dict[int, int] | None = None) -> Iterator[Frame]:
    """The MAVLink 2 frames in one datagram. CRCs of the hot-path messages are checked here;
    other message ids are yielded unchecked (``crc_extras`` may add theirs)."""
    i, n = 0, len(datagram)
    if n == 0:
        raise WireError("empty datagram")
    while i < n:
        if datagram[i] != MAVLINK2_MAGIC:
            raise WireError(f"byte {i}: not a MAVLink 2 frame start (0x{datagram[i]:02x})")
        if n - i < HEADER.size + 2:
            raise WireError(f"byte {i}: truncated header ({n - i} bytes)")
        _, ln, incompat, _compat, seq, sysid, compid, lo, hi = HEADER.unpack_from(datagram, i)
        msgid = lo | (hi << 16)
        total = HEADER.size + ln + 2 + (SIGNATURE_LEN if incompat & 1 else 0)
        if incompat & ~1:
            raise WireError(f"msg {msgid}: unknown incompat flags 0x{incompat:02x}")
        if n - i < total:
            raise WireError(f"msg {msgid}: truncated ({n - i} of {total} bytes)")
        raw = datagram[i : i + total]
        extra = _KNOWN.get(msgid, (None, 0))[0]
        if extra is None and crc_extras is not None:
            extra = crc_extras.get(msgid)
        payload = raw[HEADER.size : HEADER.size + ln]
        if extra is not None:
            (crc,) = struct.unpack_from("<H", raw, HEADER.size + ln)
            if crc != _crc(raw[1 : HEADER.size + ln], extra):
                raise CrcError(f"msg {msgid}: bad CRC")
            full = _KNOWN.get(msgid, (0, 0))[1]
            if ln > full > 0:
                raise WireError(f"msg {msgid}: payload of {ln} bytes exceeds {full}")
            payload = payload + bytes(max(0, full - ln))
        yield Frame(msgid, sysid, compid, seq, payload, raw)
        i += total


def decode_state(odo: bytes, sensor: bytes) -> StateFrame:
    o = _ODOMETRY.unpack(odo)
    s = _HIL_SENSOR.unpack(sensor)
    if o[0] != s[0]:
        raise WireError(f"ODOMETRY time {o[0]} and HIL_SENSOR time {s[0]} differ")
    vals = (*o[3:13], s[10], s[11], s[13])
    if not all(map(math.isfinite, vals)):
        raise WireError(f"non-finite state field at time_usec {o[0]}")
    return StateFrame(
        o[0], (o[4], o[5], o[6], o[7]), (o[8], o[9], o[10]), (o[11], o[12], o[13]), -o[3],
        s[11] * 100.0, s[10] * 100.0, s[13] + 273.15,
    )


def decode_command(payload: bytes, n_surfaces: int) -> CommandFrame:
    v = _HIL_ACTUATOR_CONTROLS.unpack(payload)
    controls = v[2:18]
    for k, c in enumerate(controls[:n_surfaces]):
        if not (math.isfinite(c) and -1.0 <= c <= 1.0):
            raise WireError(f"control {k} = {c!r} at time_usec {v[0]} is outside [-1, 1]")
    return CommandFrame(v[0], tuple(controls), v[18], v[1])


def time_usec(t_s: float) -> int:
    """Simulation time on the wire: 64-bit microseconds."""
    return round(t_s * 1e6)


def measurement(s: StateFrame) -> tuple[Measurement, float]:
    """The controller's measurement and time from a decoded state frame."""
    vx, vy, vz = s.v_body_m_s
    a = math.sqrt(GAMMA_AIR * R_AIR * s.temperature_k)
    mach = math.sqrt(vx * vx + vy * vy + vz * vz) / a
    return Measurement(s.q_nb, s.v_body_m_s, s.omega_rad_s, s.qbar_pa, mach), s.time_usec * 1e-6


def controls_from_deflections(delta_deg: Sequence[float], scale_deg: Sequence[float]
                              ) -> tuple[float, ...]:
    return tuple(d / s for d, s in zip(delta_deg, scale_deg, strict=True))


def deflections_from_controls(controls: Sequence[float], scale_deg: Sequence[float]
                              ) -> tuple[float, ...]:
    return tuple(c * s for c, s in zip(controls, scale_deg, strict=False))


def round_trip_state(packer: Packer, s: StateFrame) -> StateFrame:
    """Encode and decode in memory: what the controller sees of ``s`` over the wire."""
    frames = list(iter_frames(packer.state(s)))
    return decode_state(frames[0].payload, frames[1].payload)


def round_trip_command(packer: Packer, c: CommandFrame, n_surfaces: int) -> CommandFrame:
    (f,) = iter_frames(packer.command(c))
    return decode_command(f.payload, n_surfaces)
