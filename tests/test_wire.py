"""The MAVLink codec of the bridge/controller contract, in memory."""

from __future__ import annotations

import contextlib
import math
import random
import socket
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.codec.wire import (
    HIL_SENSOR_FIELDS,
    CommandFrame,
    CrcError,
    Packer,
    StateFrame,
    WireError,
    decode_command,
    decode_state,
    iter_frames,
    measurement,
    parse_command_datagram,
    parse_state_datagram,
    round_trip_command,
    round_trip_state,
)

f32 = st.floats(-1e4, 1e4, allow_nan=False, width=32)
STATE = StateFrame(12_345_678, (0.7, 0.01, 0.02, 0.7), (2500.0, 1.5, 70.0), (0.01, -0.02, 0.003),
                   40000.0, 12486.0, 287.8, 250.3)


@given(st.integers(0, 2**64 - 1), st.tuples(f32, f32, f32, f32), st.tuples(f32, f32, f32),
       st.tuples(f32, f32, f32), st.floats(0, 1e5, width=32), st.floats(0, 1e6, width=32),
       st.floats(0, 1e6, width=32), st.floats(150, 400, width=32))
def test_state_round_trip_is_exact_for_float32_values(t, q, v, w, alt, qbar, p, temp) -> None:
    s = StateFrame(t, q, v, w, alt, qbar, p, temp)
    r = round_trip_state(Packer(1, 200), s)
    assert r.time_usec == t and r.q_nb == q and r.v_body_m_s == v and r.omega_rad_s == w
    assert r.alt_m == alt
    assert r.qbar_pa == pytest.approx(qbar, rel=1e-6, abs=1e-3)
    assert r.temperature_k == pytest.approx(temp, abs=1e-4)


@given(st.lists(st.floats(-1.0, 1.0, width=32), min_size=8, max_size=8),
       st.integers(0, 2**64 - 1))
def test_command_round_trip(controls: list[float], t: int) -> None:
    c = round_trip_command(Packer(1, 1), CommandFrame(t, tuple(controls), 160, 1), 8)
    assert c.time_usec == t and c.controls[:8] == tuple(controls) and c.flags == 1
    assert c.controls[8:] == (0.0,) * 8


def test_bytes_equal_pymavlinks_and_parse_there() -> None:
    frames = Packer(1, 200).state_frames(STATE)
    mv = mavlink.MAVLink(None, srcSystem=1, srcComponent=200)
    odo = mavlink.MAVLink_odometry_message(
        STATE.time_usec, 1, 12, math.nan, math.nan, -STATE.alt_m, list(STATE.q_nb),
        *STATE.v_body_m_s, *STATE.omega_rad_s, [math.nan] + [0.0] * 20, [math.nan] + [0.0] * 20,
        0, 0, 100).pack(mv)
    mv.seq = 1  # pymavlink advances seq in send(), not pack()
    sen = mavlink.MAVLink_hil_sensor_message(
        STATE.time_usec, 0.0, 0.0, 0.0, *STATE.omega_rad_s, 0.0, 0.0, 0.0, STATE.pressure_pa / 100,
        STATE.qbar_pa / 100, math.nan, STATE.temperature_k - 273.15, HIL_SENSOR_FIELDS, 0
    ).pack(mv)
    assert frames == (odo, sen)
    parsed = mavlink.MAVLink(None).parse_buffer(frames[0] + frames[1])
    assert [m.get_type() for m in parsed] == ["ODOMETRY", "HIL_SENSOR"]
    assert parsed[0].vx == 2500.0 and parsed[1].diff_pressure == pytest.approx(124.86)


def test_hypersonic_speed_fits_here_but_not_in_hil_state_quaternion() -> None:
    """The reason for the message set: int16 cm/s overflows at 2500 m/s."""
    with pytest.raises(struct.error):
        mavlink.MAVLink_hil_state_quaternion_message(
            0, [1, 0, 0, 0], 0, 0, 0, 0, 0, 0, 250000, 0, 0, 250000, 250000, 0, 0, 0
        ).pack(mavlink.MAVLink(None))
    s = round_trip_state(Packer(1, 200), STATE)
    assert s.v_body_m_s[0] == 2500.0


def test_measurement_mach_from_temperature() -> None:
    m, t = measurement(StateFrame(10_000_000, (1.0, 0.0, 0.0, 0.0), (2500.0, 0.0, 0.0),
                                  (0.0, 0.0, 0.0), 40000.0, 12486.0, 287.8, 250.35), ())
    assert t == 10.0
    assert m.mach == pytest.approx(2500.0 / math.sqrt(1.4 * 287.05287 * 250.35))
    assert m.mach == pytest.approx(7.88, abs=0.01)  # US76 at 40 km (data sheet)


@pytest.mark.parametrize(
    ("mutate", "pattern"),
    [
        (lambda b: b"", "empty datagram"),
        (lambda b: b"\x00" + b[1:], "not a MAVLink 2 frame start"),
        (lambda b: b[:5], "truncated header"),
        (lambda b: b[:40], "truncated"),
        (lambda b: b[:20] + bytes([b[20] ^ 0xFF]) + b[21:], "bad CRC"),
        (lambda b: b[:2] + b"\x04" + b[3:], "unknown incompat flags"),
    ],
)
def test_malformed_datagrams_raise(mutate, pattern: str) -> None:
    data = Packer(1, 200).state(STATE)
    with pytest.raises(WireError, match=pattern) as exc:
        list(iter_frames(mutate(data)))
    assert isinstance(exc.value, CrcError) == (pattern == "bad CRC")  # counted apart


def test_random_datagrams_never_crash_the_parser() -> None:
    rng = random.Random(3)
    good = Packer(1, 200).state(STATE)
    outcomes = {"ok": 0, "rejected": 0}
    for _ in range(5000):
        n = rng.randrange(0, 400)
        data = bytes(rng.randrange(256) for _ in range(n))
        if rng.random() < 0.5 and good:
            k = rng.randrange(len(good))
            data = good[:k] + data[: rng.randrange(8)] + good[k + 1 :]
        try:
            list(iter_frames(data))
            outcomes["ok"] += 1
        except WireError:  # anything else propagates and fails the test
            outcomes["rejected"] += 1
    assert outcomes["rejected"] > 4000 and outcomes["ok"] + outcomes["rejected"] == 5000


@pytest.mark.parametrize("bad", [math.nan, math.inf, 1.5, -1.01])
def test_command_out_of_range_or_non_finite_is_rejected(bad: float) -> None:
    controls = [0.0] * 8
    controls[3] = bad
    (f,) = iter_frames(Packer(1, 1).command(CommandFrame(1, tuple(controls), 0, 1)))
    with pytest.raises(WireError, match="control 3"):
        decode_command(f.payload, 8)


def _general_state(data: bytes) -> StateFrame | None:
    """What the general path makes of a datagram: the state, or None if it is rejected."""
    try:
        frames = list(iter_frames(data))
        if [f.msgid for f in frames] != [331, 107]:
            return None
        return decode_state(frames[0].payload, frames[1].payload)
    except WireError:
        return None


def _general_command(data: bytes) -> CommandFrame | None:
    try:
        frames = list(iter_frames(data))
        if [f.msgid for f in frames] != [93]:
            return None
        return decode_command(frames[0].payload, 8)
    except WireError:
        return None


def test_fast_paths_accept_what_the_general_path_accepts() -> None:
    data = Packer(1, 200).state(STATE)
    assert parse_state_datagram(data) == _general_state(data) == round_trip_state(
        Packer(1, 200), STATE)
    cmd = Packer(1, 1).command(CommandFrame(7, (0.5, -0.25) + (0.0,) * 14, 160, 1))
    assert parse_command_datagram(cmd, 8) == _general_command(cmd)
    assert parse_command_datagram(cmd, 8).controls[:2] == (0.5, -0.25)


def test_fast_paths_never_accept_what_the_general_path_rejects() -> None:
    """Random mutations of good datagrams: the fast path either agrees with the general
    path or declines (None), so every rejection is still counted by the general path."""
    rng = random.Random(11)
    good = [(Packer(1, 200).state(STATE), parse_state_datagram, _general_state),
            (Packer(1, 1).command(CommandFrame(9, (0.1,) * 8, 160, 1)),
             lambda d: parse_command_datagram(d, 8), _general_command)]
    declined = 0
    for data, fast, general in good:
        for _ in range(3000):
            b = bytearray(data)
            for _ in range(rng.randrange(1, 4)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            if rng.random() < 0.2:
                b = b[: rng.randrange(len(b))]
            got = fast(bytes(b))
            if got is None:
                declined += 1
            else:
                assert got == general(bytes(b))
    assert declined > 5000


def test_fast_paths_decline_signed_wrong_and_non_finite_frames() -> None:
    s = STATE._replace(omega_rad_s=(0.0, 0.0, math.nan))  # the yaw rate is checked too
    bad = Packer(1, 200).state(s)
    assert parse_state_datagram(bad) is None
    odo, sen = iter_frames(bad)
    with pytest.raises(WireError, match="non-finite"):
        decode_state(odo.payload, sen.payload)
    mv = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    mv.signing.secret_key = bytes(32)
    mv.signing.sign_outgoing = True
    signed = mavlink.MAVLink_hil_actuator_controls_message(
        1, [0.0] * 16, 0, 1).pack(mv)
    assert parse_command_datagram(signed, 8) is None  # the general path checks signatures
    cmd = Packer(1, 1).command(CommandFrame(7, (0.5,) * 8, 160, 1))
    assert parse_command_datagram(cmd + cmd, 8) is None  # two frames: general path
    assert parse_state_datagram(cmd) is None and parse_command_datagram(
        Packer(1, 200).state(STATE), 8) is None
    over = Packer(1, 1).command(CommandFrame(7, (1.5,) * 8, 160, 1))
    assert parse_command_datagram(over, 8) is None


def test_binary_log_round_trips_exactly_and_in_chunks(tmp_path) -> None:
    import csv

    import numpy as np

    from x33ftc_ctrl.codec.binlog import BinaryLog, convert

    rng = np.random.default_rng(5)
    rows = rng.normal(size=(1234, 3)) * [1.0, 1e-7, 1e9]
    log = BinaryLog(tmp_path / "x.csv", ["a", "b", "c"], [1.0, 2.0, 0.5], flush_rows=100)
    for r in rows:
        log.append(r.tolist())
    with pytest.raises(ValueError, match="row of 2 values, expected 3"):
        log.append([1.0, 2.0])
    log.close()
    with (tmp_path / "x.csv").open() as fh:
        got = np.array(list(csv.reader(fh))[1:], dtype=float)
    assert np.array_equal(got, rows * [1.0, 2.0, 0.5])
    assert not (tmp_path / "x.csv.f64").exists()
    # a log left behind by a killed process converts the same way, chunk by chunk
    raw = tmp_path / "y.f64"
    rows.astype("<f8").tofile(raw)
    convert(raw, tmp_path / "y.csv", ["a", "b", "c"], [1.0, 1.0, 1.0], chunk_rows=7)
    with (tmp_path / "y.csv").open() as fh:
        assert np.array_equal(np.array(list(csv.reader(fh))[1:], dtype=float), rows)


def test_histogram_quantiles_within_a_tenth_of_a_percent() -> None:
    import numpy as np

    from bridge.sitl.histogram import Histogram

    rng = np.random.default_rng(2)
    v = np.concatenate([rng.exponential(0.3, 50000), rng.uniform(5, 60, 500)])
    h = Histogram()
    for x in v:
        h.add(float(x))
    h.add(float("nan"))
    assert h.count == len(v) and h.max == v.max()
    for q in (0.5, 0.9, 0.99, 0.999):
        exact = float(np.quantile(v, q, method="inverted_cdf"))
        assert exact <= h.quantile(q) <= exact * 1.0011
    assert Histogram().quantile(0.5) is None


def test_kernel_drops_account_for_every_datagram_of_a_flood() -> None:
    """read + kernel_drops == sent on a socket that overflows (its queue holds few datagrams
    and nobody reads until the flood is over); a socket that never overflowed counts 0."""
    from x33ftc_ctrl.link.udp import kernel_drops, udp_socket

    rx = udp_socket(("127.0.0.1", 0), rcvbuf=4096)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        assert kernel_drops(rx) == 0
        n = 2000
        for _ in range(n):
            tx.sendto(b"\x00" * 200, rx.getsockname())
        rx.setblocking(False)
        read = 0
        with contextlib.suppress(BlockingIOError):
            while True:
                rx.recv(65535)
                read += 1
        dropped = kernel_drops(rx)
        assert 0 < read < n and dropped > 0
        assert read + dropped == n
    finally:
        rx.close()
        tx.close()
    assert kernel_drops(rx) == 0  # closed: nothing to read
