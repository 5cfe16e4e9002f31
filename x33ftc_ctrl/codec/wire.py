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
| ACTUATOR_OUTPUT_    | optional (``--surface-positions``): the measured surface positions|
| STATUS (375)        | [deg], actuator[k] in the aircraft/x33 order, ``active`` bits set |
| HIL_ACTUATOR_       | the command the flight model held over the last frame, as it came |
| CONTROLS (93)       | (before a fault overrides a surface): ``time_usec`` the state it  |
|                     | answered, ``controls`` as received; ``flags`` bit 1 set: it       |
|                     | answered none (the initial hold, the link-loss failsafe's neutral)|
|                     | bits 8-15: the frames it has been in force (1-255)                |

The bridge always sends the last (the controller's observer follows it: a command that came
late, was lost or was delayed is then a command held longer, not a residual); a sender
without it is read as before, as if the controller's own last command were applied. Its
``time_usec`` is the answered state's, so it belongs to the state of its datagram.

ACTUATOR_OUTPUT_STATUS is the one common message that carries per-actuator floats with a
time stamp and an "active" mask; its values have no defined unit, and here they are
positions, as a vehicle's actuator position sensors would give them (HIL_ACTUATOR_CONTROLS
and ACTUATOR_CONTROL_TARGET carry commands, SERVO_OUTPUT_RAW integer PWM).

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
:class:`WireError`, which the receivers count. Each receiver first tries the datagram it
expects (:func:`parse_state_datagram`, :func:`parse_command_datagram`: checked and decoded
in place); whatever those decline goes through :func:`iter_frames`, which says what is
wrong.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator, Sequence
from typing import Any, Final, NamedTuple

from fastcrc import crc16

from x33ftc_ctrl.law.controller import Measurement
from x33ftc_ctrl.law.vec import Vec3, finite

MAVLINK2_MAGIC: Final = 0xFD
# magic len incompat compat seq sys comp msgid(lo16, hi8)
HEADER: Final = struct.Struct("<BBBBBBBHB")
SIGNATURE_LEN: Final = 13

ODOMETRY_ID: Final = 331
ODOMETRY_CRC: Final = 91
HIL_SENSOR_ID: Final = 107
HIL_SENSOR_CRC: Final = 108
HIL_ACTUATOR_CONTROLS_ID: Final = 93
HIL_ACTUATOR_CONTROLS_CRC: Final = 47
ACTUATOR_OUTPUT_STATUS_ID: Final = 375
ACTUATOR_OUTPUT_STATUS_CRC: Final = 251
COMMAND_LONG_ID: Final = 76

_ODOMETRY: Final = struct.Struct("<Q3f4f3f3f21f21fBBBBb")
_HIL_SENSOR: Final = struct.Struct("<Q13fIB")
_HIL_ACTUATOR_CONTROLS: Final = struct.Struct("<QQ16fB")
_ACTUATOR_OUTPUT_STATUS: Final = struct.Struct("<QI32f")
_POS_HEAD: Final = struct.Struct("<QI")
# the leading fields the state uses (time, position, q, velocity, rates; time, 13 floats):
# the rest of both payloads is the same in every frame the bridge sends
_ODOMETRY_HEAD: Final = struct.Struct("<Q3f4f3f3f")
_HIL_SENSOR_HEAD: Final = struct.Struct("<Q13f")
_CRC16: Final = struct.Struct("<H")

MAV_FRAME_LOCAL_NED: Final = 1
MAV_FRAME_BODY_FRD: Final = 12
HELD_UNANSWERED: Final = 2
"""HIL_ACTUATOR_CONTROLS ``flags`` bit 1 from the bridge: the held command answered no state."""
HIL_SENSOR_FIELDS: Final = 0x7 | 0x38 | 0x200 | 0x400 | 0x1000  # acc, gyro, pressures, temperature
HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP: Final = 1
MAV_MODE_FLAG_SAFETY_ARMED: Final = 128
MAV_MODE_FLAG_HIL_ENABLED: Final = 32

GAMMA_AIR: Final = 1.4
R_AIR: Final = 287.05287  # J/(kg K), US76
_NAN: Final = math.nan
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
    surface_pos_deg: tuple[float, ...] = ()
    """The measured surface positions (ACTUATOR_OUTPUT_STATUS), when the bridge sends them."""
    accel_m_s2: Vec3 = (0.0, 0.0, 0.0)
    """The accelerometers' specific force, body axes (HIL_SENSOR xacc yacc zacc)."""
    applied_controls: tuple[float, ...] = ()
    """The normalised command the flight model held over the last frame (HIL_ACTUATOR_CONTROLS
    from the bridge); empty: not sent."""
    applied_usec: int = -1
    """The time of the state that command answered; -1: none (``flags`` bit 1)."""
    applied_frames: int = 1
    """The frames it has been in force (``flags`` bits 8-15, at most 255)."""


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
    ACTUATOR_OUTPUT_STATUS_ID: (ACTUATOR_OUTPUT_STATUS_CRC, _ACTUATOR_OUTPUT_STATUS.size),
}


_EXTRA: Final = [bytes((k,)) for k in range(256)]


def _crc(data: bytes | memoryview, extra: int) -> int:
    """X.25 CRC of a frame (header after the magic byte, and payload), then its CRC_EXTRA."""
    return int(crc16.mcrf4xx(_EXTRA[extra], crc16.mcrf4xx(data, 0xFFFF)))


def _truncated(payload: bytes) -> bytes:
    """MAVLink 2 payload truncation: trailing zero bytes are not sent (at least one is)."""
    n = len(payload)
    while n > 1 and payload[n - 1] == 0:
        n -= 1
    return payload if n == len(payload) else payload[:n]


# Every state frame the bridge sends ends with the same bytes: unknown covariances (NaN
# first element), the frame ids and quality 100 (ODOMETRY); fields_updated and id 0, which
# truncation drops (HIL_SENSOR). They are packed once.
_ODOMETRY_TAIL: Final = _ODOMETRY.pack(0, *(0.0,) * 13, *_NAN_COV, *_NAN_COV, MAV_FRAME_LOCAL_NED,
                                MAV_FRAME_BODY_FRD, 0, 0, 100)[_ODOMETRY_HEAD.size:]
_HIL_SENSOR_TAIL: Final = _truncated(struct.pack("<IB", HIL_SENSOR_FIELDS, 0))


class Packer:
    """MAVLink 2 frame builder for one (system, component), with its own sequence number."""

    def __init__(self, sysid: int, compid: int) -> None:
        self.sysid, self.compid, self.seq = sysid, compid, 0

    def frame(self, msgid: int, crc_extra: int, payload: bytes) -> bytes:
        return self._frame(msgid, crc_extra, _truncated(payload))

    def _frame(self, msgid: int, crc_extra: int, payload: bytes) -> bytes:
        """Header, an already truncated payload, and the CRC."""
        body = HEADER.pack(MAVLINK2_MAGIC, len(payload), 0, 0, self.seq, self.sysid,
                           self.compid, msgid & 0xFFFF, msgid >> 16) + payload
        self.seq = (self.seq + 1) & 0xFF
        return body + _CRC16.pack(_crc(memoryview(body)[1:], crc_extra))

    def state(self, s: StateFrame) -> bytes:
        """The state datagram: ODOMETRY, HIL_SENSOR, then the surface positions and the
        command applied, each when ``s`` has them."""
        a, b = self.state_frames(s)
        out = a + b
        if s.surface_pos_deg:
            out += self.positions(s)
        if s.applied_controls:
            out += self.applied(s)
        return out

    def applied(self, s: StateFrame) -> bytes:
        """HIL_ACTUATOR_CONTROLS with the command ``s`` says was held over the last frame."""
        controls = tuple(s.applied_controls) + (0.0,) * (16 - len(s.applied_controls))
        t = s.applied_usec
        flags = (HELD_UNANSWERED if t < 0 else 0) | min(max(s.applied_frames, 1), 255) << 8
        payload = _HIL_ACTUATOR_CONTROLS.pack(max(t, 0), flags, *controls, 0)
        return self.frame(HIL_ACTUATOR_CONTROLS_ID, HIL_ACTUATOR_CONTROLS_CRC, payload)

    def positions(self, s: StateFrame) -> bytes:
        """ACTUATOR_OUTPUT_STATUS with the surface positions of ``s``."""
        n = len(s.surface_pos_deg)
        pos = tuple(s.surface_pos_deg) + (0.0,) * (32 - n)
        payload = _ACTUATOR_OUTPUT_STATUS.pack(s.time_usec, (1 << n) - 1, *pos)
        return self.frame(ACTUATOR_OUTPUT_STATUS_ID, ACTUATOR_OUTPUT_STATUS_CRC, payload)

    def state_frames(self, s: StateFrame) -> tuple[bytes, bytes]:
        """ODOMETRY and HIL_SENSOR frames of one state."""
        w, x, y, z = s.q_nb
        vx, vy, vz = s.v_body_m_s
        p, q, r = s.omega_rad_s
        odo = _ODOMETRY_HEAD.pack(s.time_usec, _NAN, _NAN, -s.alt_m, w, x, y, z, vx, vy, vz,
                                  p, q, r) + _ODOMETRY_TAIL
        ax, ay, az = s.accel_m_s2
        sen = _HIL_SENSOR_HEAD.pack(s.time_usec, ax, ay, az, p, q, r, 0.0, 0.0, 0.0,
                                    s.pressure_pa / 100.0, s.qbar_pa / 100.0, _NAN,
                                    s.temperature_k - 273.15) + _HIL_SENSOR_TAIL
        return (self._frame(ODOMETRY_ID, ODOMETRY_CRC, odo),
                self._frame(HIL_SENSOR_ID, HIL_SENSOR_CRC, sen))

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
            (crc,) = _CRC16.unpack_from(raw, HEADER.size + ln)
            if crc != _crc(memoryview(raw)[1 : HEADER.size + ln], extra):
                raise CrcError(f"msg {msgid}: bad CRC")
            full = _KNOWN.get(msgid, (0, 0))[1]
            if ln > full > 0:
                raise WireError(f"msg {msgid}: payload of {ln} bytes exceeds {full}")
            payload = payload + bytes(max(0, full - ln))
        yield Frame(msgid, sysid, compid, seq, payload, raw)
        i += total


def decode_state(odo: bytes, sensor: bytes, positions: bytes | None = None,
                 applied: bytes | None = None) -> StateFrame:
    """The state from full-length (zero-padded) ODOMETRY and HIL_SENSOR payloads,
    ACTUATOR_OUTPUT_STATUS's when the bridge sends the surface positions, and the
    HIL_ACTUATOR_CONTROLS of the command applied when it sends that."""
    s = _state(_ODOMETRY_HEAD.unpack_from(odo), _HIL_SENSOR_HEAD.unpack_from(sensor))
    if positions is not None:
        s = s._replace(surface_pos_deg=_positions(positions, 0, len(positions), s.time_usec))
    if applied is not None:
        s = _with_applied(s, applied, 0, len(applied))
    return s


def _with_applied(s: StateFrame, d: bytes, i: int, ln: int) -> StateFrame:
    """``s`` with the command applied of the HIL_ACTUATOR_CONTROLS payload at ``d[i:i+ln]``."""
    full = d[i:i + ln] + bytes(max(0, _HIL_ACTUATOR_CONTROLS.size - ln))
    c = decode_command(full, 16)
    return s._replace(applied_controls=c.controls,
                      applied_usec=-1 if c.flags & HELD_UNANSWERED else c.time_usec,
                      applied_frames=max(c.flags >> 8 & 0xFF, 1))


def _positions(d: bytes, i: int, ln: int, t: int) -> tuple[float, ...]:
    """The active actuator values of the ACTUATOR_OUTPUT_STATUS payload at ``d[i:i+ln]``
    (trailing zeros truncated)."""
    full = d[i:i + ln] + bytes(max(0, _ACTUATOR_OUTPUT_STATUS.size - ln))
    v = _ACTUATOR_OUTPUT_STATUS.unpack(full)
    if v[0] != t:
        raise WireError(f"ACTUATOR_OUTPUT_STATUS time {v[0]} and the state's {t} differ")
    active: int = v[1]
    n = 0
    while n < 32 and active >> n & 1:
        n += 1
    if active != (1 << n) - 1:
        raise WireError(f"ACTUATOR_OUTPUT_STATUS active mask 0x{active:x} is not the first"
                        " n actuators")
    out = tuple(v[2:2 + n])
    for x in out:
        if not finite(x):
            raise WireError(f"non-finite surface position at time_usec {t}")
    return out


def _state(o: tuple[Any, ...], s: tuple[Any, ...]) -> StateFrame:
    """From the leading ODOMETRY and HIL_SENSOR fields (the two ``_HEAD`` structs)."""
    t: int = o[0]
    z: float = o[3]
    qw: float = o[4]
    qx: float = o[5]
    qy: float = o[6]
    qz: float = o[7]
    vx: float = o[8]
    vy: float = o[9]
    vz: float = o[10]
    p: float = o[11]
    q: float = o[12]
    r: float = o[13]
    ax: float = s[1]
    ay: float = s[2]
    az: float = s[3]
    p_abs: float = s[10]
    p_diff: float = s[11]
    temp: float = s[13]
    if t != s[0]:
        raise WireError(f"ODOMETRY time {t} and HIL_SENSOR time {s[0]} differ")
    # float32 values: the sum of these 14 cannot overflow a double, so it is finite exactly
    # when all of them are
    total = (z + qw + qx + qy + qz + vx + vy + vz + p + q + r + p_abs + p_diff + temp
             + ax + ay + az)
    if not finite(total):
        raise WireError(f"non-finite state field at time_usec {t}")
    return tuple.__new__(StateFrame, (t, (qw, qx, qy, qz), (vx, vy, vz), (p, q, r), -z,
                                      p_diff * 100.0, p_abs * 100.0, temp + 273.15, (),
                                      (ax, ay, az), (), -1, 1))


def decode_command(payload: bytes, n_surfaces: int) -> CommandFrame:
    v = _HIL_ACTUATOR_CONTROLS.unpack(payload)
    controls: tuple[float, ...] = v[2:18]
    for k in range(min(n_surfaces, 16)):
        c: float = controls[k]
        if not (finite(c) and -1.0 <= c <= 1.0):
            raise WireError(f"control {k} = {c!r} at time_usec {v[0]} is outside [-1, 1]")
    return tuple.__new__(CommandFrame, (v[0], controls, v[18], v[1]))


def _head_ok(d: bytes, i: int, msgid: int, crc_extra: int, full: int) -> int:
    """Length of the payload of the unsigned frame ``msgid`` at ``d[i]`` if its header and
    CRC check out and the payload holds at least ``full`` bytes' worth of the fields read;
    else -1."""
    n = len(d)
    if n < i + HEADER.size + 2 or d[i] != MAVLINK2_MAGIC or d[i + 2] != 0:
        return -1
    if d[i + 7] | (d[i + 8] << 8) | (d[i + 9] << 16) != msgid:
        return -1
    ln = d[i + 1]
    end = i + HEADER.size + ln
    if ln < full or n < end + 2:
        return -1
    if d[end] | (d[end + 1] << 8) != _crc(memoryview(d)[i + 1 : end], crc_extra):
        return -1
    return ln


def parse_state_datagram(d: bytes) -> StateFrame | None:
    """The fast path for the expected state datagram: exactly one ODOMETRY and one
    HIL_SENSOR, then at most the surface positions and the command applied, in that order,
    unsigned, checksums good, one time, finite fields. Anything else gives None, and the
    caller takes the general path (:func:`iter_frames`, which says what is wrong)."""
    ln = _head_ok(d, 0, ODOMETRY_ID, ODOMETRY_CRC, _ODOMETRY_HEAD.size)
    if ln < 0:
        return None
    i = HEADER.size + ln + 2
    ln2 = _head_ok(d, i, HIL_SENSOR_ID, HIL_SENSOR_CRC, _HIL_SENSOR_HEAD.size)
    if ln2 < 0 or ln2 > _HIL_SENSOR.size or ln > _ODOMETRY.size:
        return None
    j = i + HEADER.size + ln2 + 2
    ln3 = ln4 = -1
    n = len(d)
    if n != j and n >= j + 10 and d[j + 7] == ACTUATOR_OUTPUT_STATUS_ID & 0xFF:
        ln3 = _head_ok(d, j, ACTUATOR_OUTPUT_STATUS_ID, ACTUATOR_OUTPUT_STATUS_CRC,
                       _POS_HEAD.size)
        if ln3 < 0 or ln3 > _ACTUATOR_OUTPUT_STATUS.size:
            return None
        k = j + HEADER.size + ln3 + 2
    else:
        k = j
    if n != k:  # the command applied, or something the general path must judge
        ln4 = _head_ok(d, k, HIL_ACTUATOR_CONTROLS_ID, HIL_ACTUATOR_CONTROLS_CRC, 8)
        if (ln4 < 0 or ln4 > _HIL_ACTUATOR_CONTROLS.size
                or n != k + HEADER.size + ln4 + 2):
            return None
    try:
        s = _state(_ODOMETRY_HEAD.unpack_from(d, HEADER.size),
                   _HIL_SENSOR_HEAD.unpack_from(d, i + HEADER.size))
        if ln3 >= 0:
            s = s._replace(surface_pos_deg=_positions(d, j + HEADER.size, ln3, s.time_usec))
        if ln4 >= 0:
            s = _with_applied(s, d, k + HEADER.size, ln4)
        return s
    except WireError:
        return None


def parse_command_datagram(d: bytes, n_surfaces: int) -> CommandFrame | None:
    """The fast path for the expected command datagram: exactly one full-length, unsigned
    HIL_ACTUATOR_CONTROLS with a good checksum and controls in [-1, 1]; else None (the
    caller takes the general path)."""
    size = _HIL_ACTUATOR_CONTROLS.size
    if len(d) != HEADER.size + size + 2:
        return None
    if _head_ok(d, 0, HIL_ACTUATOR_CONTROLS_ID, HIL_ACTUATOR_CONTROLS_CRC, size) < 0:
        return None
    try:
        return decode_command(d[HEADER.size : HEADER.size + size], n_surfaces)
    except WireError:
        return None


def time_usec(t_s: float) -> int:
    """Simulation time on the wire: 64-bit microseconds."""
    return round(t_s * 1e6)


def air_data_mach(v_body_m_s: Sequence[float], temperature_k: float) -> float:
    """Mach from the airspeed and the static temperature, as an air-data computer."""
    vx, vy, vz = v_body_m_s[0], v_body_m_s[1], v_body_m_s[2]
    return math.sqrt(vx * vx + vy * vy + vz * vz) / math.sqrt(GAMMA_AIR * R_AIR * temperature_k)


def measurement(s: StateFrame, scale_deg: Sequence[float]) -> tuple[Measurement, float]:
    """The controller's measurement and time from a decoded state frame (``scale_deg``: the
    surfaces' control scale, for the command applied)."""
    mach = air_data_mach(s.v_body_m_s, s.temperature_k)
    ap: tuple[float, ...] = ()
    t_ap = math.nan
    if s.applied_controls:
        ap = deflections_from_controls(s.applied_controls, scale_deg)
        if s.applied_usec >= 0:
            t_ap = s.applied_usec * 1e-6
    return (tuple.__new__(Measurement, (s.q_nb, s.v_body_m_s, s.omega_rad_s, s.qbar_pa, mach,
                                        s.alt_m, s.surface_pos_deg, ap, t_ap,
                                        s.applied_frames)),
            s.time_usec * 1e-6)


def controls_from_deflections(delta_deg: Sequence[float], scale_deg: Sequence[float]
                              ) -> tuple[float, ...]:
    n = len(delta_deg)
    if len(scale_deg) != n:
        raise ValueError(f"{n} deflections for {len(scale_deg)} surfaces")
    return tuple([delta_deg[i] / scale_deg[i] for i in range(n)])


def deflections_from_controls(controls: Sequence[float], scale_deg: Sequence[float]
                              ) -> tuple[float, ...]:
    return tuple([controls[i] * scale_deg[i] for i in range(min(len(controls), len(scale_deg)))])


def round_trip_state(packer: Packer, s: StateFrame) -> StateFrame:
    """Encode and decode in memory: what the controller sees of ``s`` over the wire."""
    by = {f.msgid: f.payload for f in iter_frames(packer.state(s))}
    return decode_state(by[ODOMETRY_ID], by[HIL_SENSOR_ID], by.get(ACTUATOR_OUTPUT_STATUS_ID),
                        by.get(HIL_ACTUATOR_CONTROLS_ID))


def round_trip_command(packer: Packer, c: CommandFrame, n_surfaces: int) -> CommandFrame:
    (f,) = iter_frames(packer.command(c))
    return decode_command(f.payload, n_surfaces)
