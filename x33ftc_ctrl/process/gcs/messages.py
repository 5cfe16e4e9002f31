"""The ground-station messages the vehicle builds, one method each (mixed into
:class:`~x33ftc_ctrl.process.gcs.telemetry.Telemetry`, which says when each is sent), their
counters, and the wording of the isolation's STATUSTEXT."""

from __future__ import annotations

import math
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.codec.wire import MAV_MODE_FLAG_HIL_ENABLED, MAV_MODE_FLAG_SAFETY_ARMED, StateFrame
from x33ftc_ctrl.law.fdi import CLASS_NAMES
from x33ftc_ctrl.law.kinematics import quat_to_euler
from x33ftc_ctrl.law.steplog import StepLog, surfaces_of
from x33ftc_ctrl.process.gcs.outbox import Outbox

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

def fdi_text(log: StepLog, surfaces: tuple[str, ...]) -> str:
    """The STATUSTEXT of an isolation (at most 50 characters)."""
    i = log.fdi_isolated
    if i < 0 or i >= len(surfaces):
        names = surfaces_of(log.fdi_set, surfaces)
        which = "/".join(names) + " " if len(names) <= 4 else f"{len(names)} surfaces "
        return f"FDI: ambiguous {which}at t={log.t_s:.2f} s"
    name, cls, conf = surfaces[i], CLASS_NAMES[log.fdi_class], log.fdi_confidence
    if cls in ("stuck", "hardover"):
        what = f"{'hard-over' if cls == 'hardover' else 'stuck'} at {log.fdi_offset_deg:.1f} deg"
    elif cls == "bias":
        what = f"bias {log.fdi_offset_deg:+.1f} deg"
    else:
        what = f"loss, k {log.fdi_k[i]:.2f}"
    return f"FDI: {name} {what} (conf {conf:.2f})"


class Messages:
    """The builders; what they read is set by :class:`Telemetry`."""

    out: Outbox
    scale: tuple[float, ...]
    logging: bool
    counters: dict[str, int]
    link_stats: dict[str, int]
    count_drops: Callable[[], None]
    last: tuple[StepLog, StateFrame] | None
    running: bool
    link_lost: bool
    step_load: float
    detection_time_s: float | None
    _drops_read: bool
    _fdi_names: tuple[str, ...]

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
        self.out.queue(mavlink.MAVLink_named_value_float_message(
            ms, b"fdi_set", float(log.fdi_set)))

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
