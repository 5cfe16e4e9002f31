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
  ``fdi_k_<surface>`` (the isolation's estimated effectiveness, x33ftc_ctrl.law.fdi) and
  ``fdi_iso`` (the isolated surface's index in aircraft/x33 order; -1 none, -2 ambiguous)
  and ``fdi_set`` (the candidate surfaces as bits, bit i surface i: the isolated one or the
  ambiguous set).
- STATUSTEXT on events: fault detection (CRITICAL), FTC engagement, each surface isolated
  (``FDI: rft stuck at 6.6 deg (conf 0.97)``, once per surface; an ambiguous isolation
  once), the reconfiguration engaged (``RECONF: probing the ambiguous surfaces`` when it
  first probes an ambiguous set of like columns, ``RECONF: surface held, others
  reallocated`` once a surface is held), flight-model link lost and restored.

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

from x33ftc_ctrl.codec.wire import StateFrame
from x33ftc_ctrl.law.fdi import ISOLATED_AMBIGUOUS
from x33ftc_ctrl.law.steplog import StepLog
from x33ftc_ctrl.process.gcs.messages import COUNTERS, LINK_COUNTERS, Messages, fdi_text
from x33ftc_ctrl.process.gcs.outbox import Outbox

__all__ = ["COUNTERS", "LINK_COUNTERS", "Telemetry", "fdi_text"]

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


class Telemetry(Messages):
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
        self._probe_said = False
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
        if log.reconfigured and iso >= 0 and not self._reconf_said:
            self._reconf_said = True
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"RECONF: surface held, others reallocated t={log.t_s:.2f}")
        elif (log.reconfigured and iso == ISOLATED_AMBIGUOUS and not self._reconf_said
              and not self._probe_said):
            self._probe_said = True
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"RECONF: probing the ambiguous surfaces t={log.t_s:.2f}")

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
