"""Telemetry to a ground station: one stream per message, each with its own rate.

Rates run on the wall clock; every ``time_boot_ms`` carries the simulation time. Defaults:
HEARTBEAT, SYS_STATUS and NAMED_VALUE_INT at 1 Hz; the frame's messages at
``--telemetry-hz`` once frames flow. A ground station changes a rate with
MAV_CMD_SET_MESSAGE_INTERVAL (param2: interval [us] >= 1000, -1 off, 0 the default;
HEARTBEAT stays at 1 Hz), reads it with MAV_CMD_GET_MESSAGE_INTERVAL (-1 off, 0 not
streamed) and asks for one message now with MAV_CMD_REQUEST_MESSAGE.

REQUEST_DATA_STREAM (deprecated, but what MAVProxy's ``set streamrate``, ground stations
for ArduPilot and many scripts send) sets the rate of a group of streams, grouped as
ArduPilot groups its messages (:data:`DATA_STREAM_GROUPS`); ALL sets every group. Rate 0,
or start_stop = 0, stops the group; a rate over 1000 Hz is held at 1000 Hz.

Content (NAMED_VALUE_INT and NAMED_VALUE_FLOAT are one stream each):

- HEARTBEAT: MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_GENERIC; SAFETY_ARMED while frames flow;
  STANDBY before the first frame, ACTIVE, CRITICAL when the flight-model link is lost.
- SYS_STATUS: health below; ``load`` = controller step time / frame period [per mille];
  ``drop_rate_comm`` = flight-model frames lost [c%]; ``errors_comm`` = ground-station
  datagrams rejected; ``errors_count1..4`` = flight-model datagrams rejected, unsigned /
  badly signed / replayed messages, bad values, datagrams the kernel dropped on the
  ground-station and flight-model sockets.
- NAMED_VALUE_INT: the ground-station input counters and :data:`LINK_COUNTERS`.
- SCALED_PRESSURE: static pressure and dynamic pressure [hPa], static temperature [cdegC].
- ATTITUDE, ATTITUDE_QUATERNION (body w.r.t. NED, body rates); VFR_HUD (airspeed =
  groundspeed = |v| as floats, heading, altitude); LOCAL_POSITION_NED (z = -altitude,
  body-axis velocity) and ALTITUDE, all float fields (no overflow at 2500 m/s);
  ACTUATOR_OUTPUT_STATUS (the 8 surface commands in deg, aircraft/x33 order);
  SERVO_OUTPUT_RAW (the same as PWM, 1500 + 500 delta / max(|min|, |max|) us);
  NAMED_VALUE_FLOAT ``fdo_res_p/q/r`` (residual) and ``fdo_thr_p/q/r`` (threshold)
  [rad/s], ``fdo_alarm`` and ``ftc_on`` (0/1), ``fdo_td`` (detection time [s], -1 before),
  ``fdi_k_<surface>`` (the isolation's estimated effectiveness, x33ftc_ctrl.fdi) and
  ``fdi_iso`` (the isolated surface's index in aircraft/x33 order; -1 none, -2 ambiguous).
- STATUSTEXT on events: fault detection (CRITICAL), FTC engagement, each surface isolated
  (``FDI: rft stuck at 6.6 deg (conf 0.97)``, once per surface; an ambiguous isolation
  once), the reconfiguration engaged, flight-model link lost and restored.

SYS_STATUS health: 3D_GYRO, ABSOLUTE_PRESSURE, DIFFERENTIAL_PRESSURE and
ANGULAR_RATE_CONTROL healthy while state frames arrive; ATTITUDE_STABILIZATION healthy
until the FDO alarms; MOTOR_OUTPUTS healthy while no surface is limited; LOGGING present
when the node logs. A sensor that is not present has no error, so its health bit is set
(MAVLink: 0 = error). Reporting it 0 made MAVProxy announce "fence breach" on connecting:
its fence module starts from healthy and reads GEOFENCE's health bit even when no fence
is present.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.controller import StepLog
from x33ftc_ctrl.fdi import CLASS_NAMES, ISOLATED_AMBIGUOUS
from x33ftc_ctrl.gcs.outbox import Outbox
from x33ftc_ctrl.kinematics import quat_to_euler
from x33ftc_ctrl.wire import MAV_MODE_FLAG_HIL_ENABLED, MAV_MODE_FLAG_SAFETY_ARMED, StateFrame

COUNTERS = ("rx_dgram", "rx_ok", "rx_bad", "rx_crc", "rx_unknown", "rx_target", "rx_value",
            "rx_nosig", "rx_badsig", "rx_replay", "rx_dropped")
"""Ground-station input counters (NAMED_VALUE_INT names): datagrams received; messages
accepted; malformed or truncated datagrams; bad CRC; unknown message id; wrong target
system; non-finite or out-of-range values; unsigned, badly signed and replayed
messages (signing on); datagrams the kernel dropped before they were read."""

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
                mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT,
                mavlink.MAVLINK_MSG_ID_SCALED_PRESSURE)
"""Streamed at ``--telemetry-hz`` by default, once frames flow."""
DATA_STREAM_GROUPS: dict[int, tuple[int, ...]] = {
    mavlink.MAV_DATA_STREAM_RAW_SENSORS: (mavlink.MAVLINK_MSG_ID_SCALED_PRESSURE,),
    mavlink.MAV_DATA_STREAM_EXTENDED_STATUS: (mavlink.MAVLINK_MSG_ID_SYS_STATUS,),
    mavlink.MAV_DATA_STREAM_RC_CHANNELS: (mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW,),
    mavlink.MAV_DATA_STREAM_RAW_CONTROLLER: (mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS,),
    mavlink.MAV_DATA_STREAM_POSITION: (mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
                                       mavlink.MAVLINK_MSG_ID_ALTITUDE),
    mavlink.MAV_DATA_STREAM_EXTRA1: (mavlink.MAVLINK_MSG_ID_ATTITUDE,
                                     mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
                                     mavlink.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT),
    mavlink.MAV_DATA_STREAM_EXTRA2: (mavlink.MAVLINK_MSG_ID_VFR_HUD,),
    mavlink.MAV_DATA_STREAM_EXTRA3: (mavlink.MAVLINK_MSG_ID_NAMED_VALUE_INT,),
}
"""REQUEST_DATA_STREAM groups, after ArduPilot's (RAW_SENSORS: RAW_IMU, SCALED_PRESSURE;
EXTENDED_STATUS: SYS_STATUS; RC_CHANNELS: SERVO_OUTPUT_RAW; RAW_CONTROLLER: servo outputs;
POSITION: the position messages; EXTRA1: ATTITUDE and the controller's internals, as
PID_TUNING there (here the FDO's NAMED_VALUE_FLOAT); EXTRA2: VFR_HUD; EXTRA3: status
reports (here the counters' NAMED_VALUE_INT)). HEARTBEAT is in none: it stays at 1 Hz.
MAV_DATA_STREAM_ALL is every group."""
MAX_STREAM_HZ = 1000
MIN_INTERVAL_US = 1000
"""The shortest interval MAV_CMD_SET_MESSAGE_INTERVAL accepts (1 kHz, as --telemetry-hz)."""


def fdi_text(log: StepLog, surfaces: tuple[str, ...]) -> str:
    """The STATUSTEXT of an isolation (at most 50 characters)."""
    i = log.fdi_isolated
    if i < 0 or i >= len(surfaces):
        return f"FDI: ambiguous at t={log.t_s:.2f} s (columns alike)"
    name, cls, conf = surfaces[i], CLASS_NAMES[log.fdi_class], log.fdi_confidence
    if cls in ("stuck", "hardover"):
        what = f"{'hard-over' if cls == 'hardover' else 'stuck'} at {log.fdi_offset_deg:.1f} deg"
    elif cls == "bias":
        what = f"bias {log.fdi_offset_deg:+.1f} deg"
    else:
        what = f"loss, k {log.fdi_k[i]:.2f}"
    return f"FDI: {name} {what} (conf {conf:.2f})"


class Telemetry:
    """The streams, their intervals, and the frame they are built from.

    ``counters`` are the ground-station input counters and ``link_stats`` the node's
    flight-model link counters (its live dict), both read when sent; ``count_drops``
    refreshes their kernel drop counts first."""

    def __init__(self, out: Outbox, scale_deg: tuple[float, ...], telemetry_hz: float,
                 logging: bool, counters: dict[str, int], link_stats: dict[str, int],
                 count_drops: Callable[[], None], clock: Callable[[], float],
                 surfaces: tuple[str, ...] = ()) -> None:
        if not 0.0 < telemetry_hz <= 1000.0:
            raise ValueError(f"--telemetry-hz must be in (0, 1000], got {telemetry_hz!r}")
        self.out, self.scale, self.logging = out, scale_deg, logging
        self.counters, self.link_stats, self.count_drops = counters, link_stats, count_drops
        self.clock = clock
        self.surfaces = surfaces
        self._fdi_names = tuple(f"fdi_k_{n}" for n in surfaces)
        self._fdi_said: set[int] = set()
        """Isolated surfaces announced (STATUSTEXT once each; -2: ambiguous)."""
        self._reconf_said = False
        self._drops_read = False
        """The kernel drop counts were read for this batch of messages."""
        fast = 1.0 / telemetry_hz
        self.default_interval: dict[int, float] = {
            **dict.fromkeys(SLOW_STREAMS, 1.0), **dict.fromkeys(FAST_STREAMS, fast)}
        self.interval: dict[int, float | None] = dict(self.default_interval)
        """Seconds between two sends of each streamed message id (None: disabled)."""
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
            (mavlink.MAVLINK_MSG_ID_SCALED_PRESSURE, self._scaled_pressure),
        )
        self.builder_by_id = dict(self._builders)
        self.last: tuple[StepLog, StateFrame] | None = None
        """The newest frame: the controller's terms and the state they came from."""
        self.detection_time_s: float | None = None
        """Td: the time of the first frame with the alarm up (the alarm latches at Td)."""
        self.running = False
        self.link_lost = False
        self.step_load = 0.0
        self._ftc_sent = False

    # -- frames and events -------------------------------------------------------------------
    def frame(self, log: StepLog, state: StateFrame) -> None:
        """A new frame (only referenced; messages are built when due), and its events."""
        self.last, self.running = (log, state), True
        if log.alarm and self.detection_time_s is None:
            self.detection_time_s = log.t_s
            self.out.statustext(mavlink.MAV_SEVERITY_CRITICAL,
                                f"FDO: fault detected at t={log.t_s:.3f} s")
        if log.ftc_engaged and not self._ftc_sent:
            self._ftc_sent = True
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"FTC: compensation engaged at t={log.t_s:.3f} s")
        iso = log.fdi_isolated
        if iso not in self._fdi_said and (iso >= 0 or iso == ISOLATED_AMBIGUOUS):
            self._fdi_said.add(iso)
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING, fdi_text(log, self.surfaces))
        if log.reconfigured and not self._reconf_said:
            self._reconf_said = True
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"RECONF: surface held, others reallocated t={log.t_s:.2f}")

    def set_link_lost(self, lost: bool, timeout_s: float) -> None:
        if lost == self.link_lost:
            return
        self.link_lost = lost
        if lost:
            self.out.statustext(mavlink.MAV_SEVERITY_CRITICAL,
                                f"flight-model link lost: no state for {timeout_s:g} s")
        else:
            self.out.statustext(mavlink.MAV_SEVERITY_NOTICE, "flight-model link restored")

    def send_due(self, now: float) -> None:
        """Build every stream that is due (a frame's streams wait for the first frame). A
        stream's next time counts from when it was due, so its rate is kept."""
        if now < self._next_due:
            return
        self._drops_read = False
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

    # -- rate commands -----------------------------------------------------------------------
    def request_message(self, msg: Any, mid: int) -> None:
        """MAV_CMD_REQUEST_MESSAGE for a streamed message: sent once, now (a frame's message
        only once frames flow)."""
        if mid in FAST_STREAMS and self.last is None:
            self.out.ack(msg, mavlink.MAV_RESULT_TEMPORARILY_REJECTED)
        else:
            self.out.ack(msg, mavlink.MAV_RESULT_ACCEPTED)
            self._drops_read = False
            self.builder_by_id[mid]()

    def set_interval(self, msg: Any, mid: int | None, us: float) -> None:
        """MAV_CMD_SET_MESSAGE_INTERVAL: param1 message id, param2 interval [us] (-1 off,
        0 the default); the new interval starts with a send at the next frame."""
        S = mavlink
        if mid is None or mid not in self.interval:
            self.out.ack(msg, S.MAV_RESULT_UNSUPPORTED)
            self.out.statustext(S.MAV_SEVERITY_WARNING, f"message {msg.param1:g} is not streamed")
            return
        if mid == S.MAVLINK_MSG_ID_HEARTBEAT:  # a ground station's link check: keep it
            self.out.ack(msg, S.MAV_RESULT_DENIED)
            self.out.statustext(S.MAV_SEVERITY_WARNING, "HEARTBEAT stays at 1 Hz")
            return
        if us == -1:
            iv: float | None = None
        elif us == 0:
            iv = self.default_interval[mid]
        elif math.isfinite(us) and us >= MIN_INTERVAL_US:
            iv = us * 1e-6
        else:
            self.counters["rx_value"] += 1
            self.out.ack(msg, S.MAV_RESULT_DENIED)
            self.out.statustext(S.MAV_SEVERITY_WARNING,
                                f"interval {us:g} us refused: -1, 0 or >= {MIN_INTERVAL_US}")
            return
        self._set(mid, iv)
        self.out.ack(msg, S.MAV_RESULT_ACCEPTED)

    def _set(self, mid: int, iv: float | None) -> None:
        self.interval[mid] = iv
        self._due[mid] = self._next_due = self.clock()

    def request_data_stream(self, msg: Any) -> None:
        """REQUEST_DATA_STREAM: a group's streams at ``req_message_rate`` [Hz]; rate 0 or
        start_stop 0 stops them (no answer: the message has none)."""
        S = mavlink
        sid = msg.req_stream_id
        if sid == S.MAV_DATA_STREAM_ALL:
            mids = tuple(m for g in DATA_STREAM_GROUPS.values() for m in g)
        elif sid in DATA_STREAM_GROUPS:
            mids = DATA_STREAM_GROUPS[sid]
        else:
            self.counters["rx_value"] += 1
            self.out.statustext(S.MAV_SEVERITY_WARNING, f"data stream {sid} unknown")
            return
        hz = msg.req_message_rate if msg.start_stop else 0
        if hz > MAX_STREAM_HZ:
            self.out.statustext(S.MAV_SEVERITY_WARNING,
                                f"data stream rate {hz} Hz held at {MAX_STREAM_HZ} Hz")
            hz = MAX_STREAM_HZ
        for mid in mids:
            self._set(mid, 1.0 / hz if hz > 0 else None)

    def get_interval(self, msg: Any, mid: int | None) -> None:
        """MAV_CMD_GET_MESSAGE_INTERVAL, answered with MESSAGE_INTERVAL: -1 disabled, 0 not
        available, else the interval [us]."""
        iv = self.interval.get(mid, 0.0) if mid is not None else 0.0
        self.out.ack(msg, mavlink.MAV_RESULT_ACCEPTED)
        self.out.queue(mavlink.MAVLink_message_interval_message(
            mid if mid is not None else 0, -1 if iv is None else round(iv * 1e6)))

    # -- the messages ------------------------------------------------------------------------
    def _heartbeat(self) -> None:
        armed = self.running and not self.link_lost
        state = (mavlink.MAV_STATE_STANDBY if not self.running else
                 mavlink.MAV_STATE_CRITICAL if self.link_lost else mavlink.MAV_STATE_ACTIVE)
        self.out.queue(mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_GENERIC,
            (MAV_MODE_FLAG_SAFETY_ARMED if armed else 0) | MAV_MODE_FLAG_HIL_ENABLED, 0, state, 3))

    def _fresh_drops(self) -> None:
        """Read the kernel drop counts once per batch (SYS_STATUS and NAMED_VALUE_INT are
        usually due together)."""
        if not self._drops_read:
            self._drops_read = True
            self.count_drops()

    def _sys_status(self) -> None:
        S = mavlink
        self._fresh_drops()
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
        health |= ~present & ~S.MAV_SYS_STATUS_EXTENSION_USED & 0xFFFFFFFF  # no error
        c, ls = self.counters, self.link_stats
        frames = ls.get("frames", 0)
        lost = ls.get("lost", 0)
        drop = round(10000 * lost / max(1, lost + frames))
        rejected = sum(c[k] for k in ("rx_bad", "rx_crc", "rx_unknown", "rx_target",
                                      "rx_value", "rx_nosig", "rx_badsig", "rx_replay"))
        self.out.queue(S.MAVLink_sys_status_message(
            present, present, health, min(1000, int(self.step_load * 1000)), 65535, -1, -1,
            min(drop, 10000), _u16(rejected), _u16(ls.get("rejected", 0)),
            _u16(c["rx_nosig"] + c["rx_badsig"] + c["rx_replay"]), _u16(c["rx_value"]),
            _u16(c["rx_dropped"] + ls.get("kernel_dropped", 0))))

    def _named_ints(self) -> None:
        self._fresh_drops()
        ms, c, ls = self._boot_ms(), self.counters, self.link_stats
        for name in COUNTERS:
            self.out.queue(mavlink.MAVLink_named_value_int_message(ms, name.encode(),
                                                                   _i32(c[name])))
        for name, key in LINK_COUNTERS:
            self.out.queue(mavlink.MAVLink_named_value_int_message(ms, name.encode(),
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
        self.out.queue(mavlink.MAVLink_attitude_message(self._boot_ms(), roll, pitch, yaw,
                                                        p, q, r))

    def _attitude_quaternion(self) -> None:
        st = self._frame()[1]
        w, x, y, z = st.q_nb
        p, q, r = st.omega_rad_s
        self.out.queue(mavlink.MAVLink_attitude_quaternion_message(self._boot_ms(), w, x, y, z,
                                                                   p, q, r))

    def _vfr_hud(self) -> None:
        st = self._frame()[1]
        vx, vy, vz = st.v_body_m_s
        vt = math.sqrt(vx * vx + vy * vy + vz * vz)
        yaw = quat_to_euler(st.q_nb)[2]
        self.out.queue(mavlink.MAVLink_vfr_hud_message(vt, vt, int(math.degrees(yaw)) % 360, 0,
                                                       st.alt_m, 0.0))

    def _local_position(self) -> None:
        st = self._frame()[1]
        vx, vy, vz = st.v_body_m_s
        self.out.queue(mavlink.MAVLink_local_position_ned_message(self._boot_ms(), 0.0, 0.0,
                                                                  -st.alt_m, vx, vy, vz))

    def _altitude(self) -> None:
        log, st = self._frame()
        alt = st.alt_m
        self.out.queue(mavlink.MAVLink_altitude_message(int(log.t_s * 1e6), alt, alt, alt, alt,
                                                        math.nan, math.nan))

    def _actuator_outputs(self) -> None:
        log = self._frame()[0]
        delta = log.delta_deg
        m = len(delta)
        self.out.queue(mavlink.MAVLink_actuator_output_status_message(
            int(log.t_s * 1e6), m, [*delta, *([0.0] * (32 - m))]))

    def _servo_outputs(self) -> None:
        log = self._frame()[0]
        pwm = [max(1000, min(2000, round(1500 + 500 * d / s)))
               for d, s in zip(log.delta_deg, self.scale, strict=True)]
        pwm += [0] * (16 - len(pwm))
        self.out.queue(mavlink.MAVLink_servo_output_raw_message(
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
            self.out.queue(mavlink.MAVLink_named_value_float_message(ms, name.encode(), v))
        for name, k in zip(self._fdi_names, log.fdi_k, strict=False):
            self.out.queue(mavlink.MAVLink_named_value_float_message(ms, name.encode(), k))
        self.out.queue(mavlink.MAVLink_named_value_float_message(
            ms, b"fdi_iso", float(log.fdi_isolated)))

    def _scaled_pressure(self) -> None:
        st = self._frame()[1]
        temp_cdeg = max(-32768, min(32767, round((st.temperature_k - 273.15) * 100)))
        self.out.queue(mavlink.MAVLink_scaled_pressure_message(
            self._boot_ms(), st.pressure_pa / 100.0, st.qbar_pa / 100.0, temp_cdeg))

    def _boot_ms(self) -> int:
        """time_boot_ms of every message: the simulation time (one clock for the GCS)."""
        return 0 if self.last is None else int(self.last[0].t_s * 1000) & 0xFFFFFFFF


def _u16(n: int) -> int:
    return min(int(n), 65535)


def _i32(n: int) -> int:
    return min(int(n), 2**31 - 1)
