"""MAVProxy as the ground station of a realtime SITL run (installed headless by make):
it detects the vehicle, gets the parameters, changes a gain, injects a fault that JSBSim
applies, and shows the FDO alarm; with signing, it is refused without the key."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.test_gcs import ROOT, free_port, read_columns
from x33ftc_ctrl.process.gcs import PARAMS

MAVPROXY = shutil.which("mavproxy.py", path=str(Path(sys.executable).parent))
MAVLOGDUMP = shutil.which("mavlogdump.py", path=str(Path(sys.executable).parent))
pytestmark = pytest.mark.skipif(MAVPROXY is None, reason="MAVProxy not installed (make does)")


class MavProxy:
    """MAVProxy reading commands from a pipe (its console), output collected."""

    def __init__(self, port: int, workdir: Path) -> None:
        workdir.mkdir(parents=True, exist_ok=True)
        self.tlog = workdir / "mavproxy.tlog"
        assert MAVPROXY is not None
        self.proc = subprocess.Popen(
            [sys.executable, MAVPROXY, f"--master=udpin:127.0.0.1:{port}", "--logfile",
             str(self.tlog), "--cmd", "set flushlogs 1; set param_ftp 0"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True, cwd=workdir, bufsize=1)
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for ln in self.proc.stdout:
            self.lines.append(ln.rstrip())

    def send(self, cmd: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(cmd + "\n")
        self.proc.stdin.flush()

    def wait_for(self, text: str, timeout: float = 15.0, after: int = 0) -> str | None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for ln in self.lines[after:]:
                if text in ln:
                    return ln
            time.sleep(0.05)
        return None

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=30)


def _sitl(out: Path, port: int, duration: float, extra: list[str] | None = None
          ) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "bridge.cli", "run", "--scenario", "paper-healthy", "--mode",
         "realtime", "--out", str(out), "--gcs", f"127.0.0.1:{port}", "--duration",
         str(duration), "--no-figures", *(extra or [])],
        stdout=subprocess.DEVNULL, cwd=ROOT)


def test_mavproxy_monitors_tunes_and_injects_a_fault(tmp_path: Path) -> None:
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 16.0)
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for(f"Received {len(PARAMS)} parameters") is not None, mp.lines[-20:]
        assert mp.wait_for("ARMED") is not None
        n = len(mp.lines)
        mp.send("param show DSC_K1")
        assert mp.wait_for("DSC_K1           1.0", after=n) is not None
        mp.send("param set DSC_K1 1.5")
        mp.send("param set REF_BANK_DEG 3")

        def echoed(ms: list[Any]) -> bool:  # the vehicle's PARAM_VALUE answers to both sets
            got = {m.param_id: m.param_value for m in ms if m.get_type() == "PARAM_VALUE"}
            return got.get("DSC_K1") == 1.5 and got.get("REF_BANK_DEG") == 3.0

        assert echoed(_wait_tlog(mp.tlog, echoed, timeout=60))
        n = len(mp.lines)
        mp.send("param show DSC_K1")
        assert mp.wait_for("DSC_K1           1.5", after=n) is not None, mp.lines[n:]
        n = len(mp.lines)
        mp.send("long SET_MESSAGE_INTERVAL 30 20000")  # ATTITUDE at 50 Hz
        assert mp.wait_for("SET_MESSAGE_INTERVAL: ACCEPTED", after=n) is not None, mp.lines[n:]
        n = len(mp.lines)
        mp.send("link")  # MAVProxy counts losses by sequence number
        stats = mp.wait_for("% loss", after=n)
        assert stats is not None and " 0 lost, 0.0% loss" in stats, stats  # 99.6 % when
        # every telemetry frame carried sequence number 0
        # past the initial step to the commanded attitude, in the vehicle's time
        msgs = _wait_tlog(mp.tlog, lambda ms: _sim_s(ms) >= 4.0, timeout=60)
        assert _sim_s(msgs) >= 4.0
        n = len(mp.lines)
        mp.send("long INJECT_FAILURE 102 4 3 0.5 0 0 0")
        assert mp.wait_for("INJECT_FAILURE: ACCEPTED", after=n) is not None, mp.lines[n:]
        injected = mp.wait_for("AP: fault injected", after=n)
        assert injected is not None and "rft LOE 50%" in injected
        alarm = mp.wait_for("AP: FDO: fault detected", after=n, timeout=10)
        assert alarm is not None, mp.lines[n:]
        assert run.wait(timeout=60) == 0
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    assert not any("fence breach" in ln for ln in mp.lines), mp.lines
    out = tmp_path / "run"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["final_params"]["DSC_K1"] == 1.5  # the controller runs with the new gain
    bank_cmd = read_columns(out / "controller.csv")["bank_cmd_deg"]
    # through the command filter: the new target (3 deg) reached without overshoot
    assert bank_cmd[-1] == pytest.approx(3.0, abs=1e-3) and np.all(bank_cmd <= 3.0 + 1e-6)
    truth = read_columns(out / "truth.csv")
    eff, t = truth["rft_effectiveness"], truth["t_s"]
    t_inj = float(injected.split("t=")[1].split(":")[0])
    assert np.all(eff[t < t_inj - 1e-9] == 1.0) and np.all(eff[t >= t_inj - 1e-9] == 0.5)
    # MAVProxy's own telemetry log, read by pymavlink's mavlogdump
    assert MAVLOGDUMP is not None
    dump = subprocess.run([sys.executable, MAVLOGDUMP, "--types",
                           "STATUSTEXT,ATTITUDE,NAMED_VALUE_FLOAT", str(mp.tlog)],
                          capture_output=True, text=True, timeout=120, check=True).stdout
    assert "FDO: fault detected" in dump and "fault injected" in dump
    assert "ATTITUDE {" in dump and "fdo_res_q" in dump


def _tlog(path: Path) -> list[Any]:
    """MAVProxy's telemetry log so far, each message with ``_timestamp`` (its arrival)."""
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path))
    out = []
    while (m := log.recv_match()) is not None:
        out.append(m)
    log.close()
    return out


def _wait_tlog(path: Path, enough: Any, timeout: float = 30.0) -> list[Any]:
    """Read the log until ``enough(messages)`` holds (or the timeout passes)."""
    end = time.monotonic() + timeout
    msgs = _tlog(path)
    while not enough(msgs) and time.monotonic() < end:
        time.sleep(0.2)
        msgs = _tlog(path)
    return msgs


def test_mavproxy_set_streamrate(tmp_path: Path) -> None:
    """MAVProxy's `set streamrate` (REQUEST_DATA_STREAM ALL): 20 raises ATTITUDE to 20 Hz,
    0 stops every group but HEARTBEAT; and connecting announces no fence breach."""
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 60.0)
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for("ARMED") is not None
        t20 = time.time()
        mp.send("set streamrate 20")

        def beats(msgs: list[Any], t: float) -> list[int]:  # the vehicle's, by log order
            return [i for i, m in enumerate(msgs) if m.get_type() == "HEARTBEAT"
                    and m.get_srcSystem() == 1 and m._timestamp > t + 0.5]

        msgs = _wait_tlog(mp.tlog, lambda ms: len(beats(ms, t20)) >= 4)
        hb = beats(msgs, t20)
        assert len(hb) >= 4
        # 20 Hz of the vehicle's clock, which sends the streams: about 60 ATTITUDE between
        # its first and fourth HEARTBEAT (1 Hz, the same clock), counted in the log's order.
        # Not their spacing in simulation time (time_boot_ms): a machine too slow for real
        # time slips the simulation behind the wall clock and the spacing shrinks with it (a
        # median of 36 ms at a real-time factor of 0.73, 50 ms at 1)
        n_att = sum(m.get_type() == "ATTITUDE" for m in msgs[hb[0]:hb[3]])
        assert 48 <= n_att <= 72, n_att
        t0 = time.time()
        mp.send("set streamrate 0")

        def heartbeats_after(msgs: list[Any], t: float) -> list[float]:
            return [m._timestamp for m in msgs if m.get_type() == "HEARTBEAT"
                    and m.get_srcSystem() == 1 and m._timestamp > t]

        streamed = {"ATTITUDE", "ATTITUDE_QUATERNION", "SYS_STATUS", "VFR_HUD", "ALTITUDE",
                    "LOCAL_POSITION_NED", "ACTUATOR_OUTPUT_STATUS", "SERVO_OUTPUT_RAW",
                    "NAMED_VALUE_FLOAT", "NAMED_VALUE_INT", "SCALED_PRESSURE"}

        def vehicle_types(msgs: list[Any], a: float, b: float) -> set[str]:
            return {m.get_type() for m in msgs if a < m._timestamp <= b
                    and (m.get_srcSystem(), m.get_srcComponent()) == (1, 1)}

        def stopped_at(msgs: list[Any]) -> int | None:
            """The first heartbeat after the request from which one whole heartbeat
            interval held no stream, once two more intervals have been logged after it
            (the request is handled when it arrives, however late a busy machine makes
            that; what follows must stay quiet)."""
            hb = heartbeats_after(msgs, t0)
            for k in range(len(hb) - 1):
                if not vehicle_types(msgs, hb[k], hb[k + 1]) & streamed:
                    return k if len(hb) >= k + 4 else None
            return None

        msgs = _wait_tlog(mp.tlog, lambda ms: stopped_at(ms) is not None, timeout=120)
        k = stopped_at(msgs)
        assert k is not None, "the streams never stopped"
        hb = heartbeats_after(msgs, t0)
        # HEARTBEAT stays at 1 Hz, and no stream of any group comes back (MAVProxy's own
        # requests and their answers may still pass)
        late = vehicle_types(msgs, hb[k], hb[k + 3])
        assert "HEARTBEAT" in late and not late & streamed, late
        run.send_signal(signal.SIGINT)
        assert run.wait(timeout=60) == 130  # interrupted, and says so
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    assert not any("fence breach" in ln for ln in mp.lines), mp.lines


def test_mavproxy_needs_the_signing_key(tmp_path: Path) -> None:
    """Signing on: a keyless MAVProxy sees the vehicle (its heartbeat and telemetry) but gets
    no parameters, and its requests are counted as unsigned; with a wrong key they are
    counted as badly signed; with the key the parameters come, and a set is applied."""
    from pymavlink import mavutil

    passphrase = "reentry-at-mach-8"  # MAVProxy takes the passphrase as one word
    pf = tmp_path / "passphrase"
    pf.write_text(passphrase + "\n")
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 30.0, ["--signing-passphrase-file", str(pf)])
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for("ARMED") is not None  # telemetry reaches a keyless station
        mp.send("param fetch")  # no key: refused (MAVProxy also fetched on connecting)
        mp.send("signing key a-wrong-guess")
        # a wrong key: a state-changing command, refused as badly signed (the vehicle
        # handles it before anything sent after it on the same path)
        mp.send("long SET_MESSAGE_INTERVAL 30 -1")
        keyed_at = time.time()
        mp.send(f"signing key {passphrase}")
        n = len(mp.lines)
        mp.send("param fetch")
        assert mp.wait_for(f"Received {len(PARAMS)} parameters", after=n) is not None, \
            mp.lines[n:]
        mp.send("param set DSC_K2 3000000")  # with the key: accepted (final_params below)
        n = len(mp.lines)
        mp.send("param show DSC_K2")
        end = time.monotonic() + 20
        while mp.wait_for("DSC_K2           3000000.0", after=n, timeout=1) is None and \
                time.monotonic() < end:
            n = len(mp.lines)
            mp.send("param show DSC_K2")
        run.send_signal(signal.SIGINT)  # done: stop the run here
        assert run.wait(timeout=60) == 130  # interrupted, and says so
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["final_params"]["DSC_K2"] == 3.0e6
    stats = summary["gcs_stats"]
    # at least the keyless `param fetch` (MAVProxy's heartbeats and its fetch on
    # connecting count too, as many as a busy machine let it send)
    assert stats["rx_nosig"] >= 1 and stats["rx_badsig"] >= 1
    # MAVProxy's log: the vehicle was heard all along, and no parameter came before the
    # key was set (the keyless fetches, sent earlier on the same path, got nothing)
    log = mavutil.mavlink_connection(str(mp.tlog))
    got: list[tuple[str, float]] = []
    while (m := log.recv_match()) is not None:
        got.append((m.get_type(), m._timestamp))
    params = [t for kind, t in got if kind == "PARAM_VALUE"]
    assert len(params) >= len(PARAMS) and min(params) > keyed_at
    assert any(k == "HEARTBEAT" and t < keyed_at for k, t in got)
    assert any(k == "ATTITUDE" and t < keyed_at for k, t in got)


def _sim_s(msgs: list[Any]) -> float:
    """The vehicle's simulation time [s]: its last ATTITUDE's time_boot_ms."""
    att = [m for m in msgs if m.get_type() == "ATTITUDE" and m.get_srcSystem() == 1]
    return att[-1].time_boot_ms / 1000.0 if att else -1.0


def _param_steps(mp: MavProxy, steps: list[tuple[str, float, float]], t_first: float
                 ) -> list[float]:
    """Set each (name, value, hold) from MAVProxy once the vehicle's simulation time has
    passed ``t_first``, then the previous step's echo (PARAM_VALUE) by its hold; wait out the
    last hold. Returns the vehicle's time at each set."""
    sent: list[float] = []
    t_next = t_first
    for name, value, hold in steps:
        msgs = _wait_tlog(mp.tlog, lambda ms, t=t_next: _sim_s(ms) >= t, timeout=120)
        assert _sim_s(msgs) >= t_next, "the vehicle's time did not advance"
        sent.append(_sim_s(msgs))
        wall = time.time()

        def echoed(ms: list[Any], n: str = name, v: float = value, w: float = wall) -> bool:
            return any(m.get_type() == "PARAM_VALUE" and m.param_id == n
                       and abs(m.param_value - v) < 1e-4 and m._timestamp >= w for m in ms)

        # the parameter protocol's own rule: a PARAM_SET not answered by its PARAM_VALUE is
        # sent again (UDP; on a loaded machine one was lost and never echoed in 60 s)
        for _ in range(6):
            mp.send(f"param set {name} {value}")
            msgs = _wait_tlog(mp.tlog, echoed, timeout=10)
            if echoed(msgs):
                break
        assert echoed(msgs), f"{name} = {value} not echoed"
        t_next = _sim_s(msgs) + hold
    _wait_tlog(mp.tlog, lambda ms: _sim_s(ms) >= t_next, timeout=120)
    return sent


def test_mavproxy_bank_and_aoa_steps_raise_no_alarm_and_are_tracked(tmp_path: Path) -> None:
    """A real-time healthy run commanded from MAVProxy: REF_BANK_DEG 2 -> 2.5 -> 10 -> -10 and
    REF_AOA_DEG 4 -> 6. Each is set once the vehicle's simulation time (its ATTITUDE, read
    from MAVProxy's log) has passed the previous step's echo (PARAM_VALUE) by that step's
    hold time. No FDO alarm follows, and once the filtered command is within 0.05 deg of a
    target and 2 s more have passed, the attitude stays within 0.1 deg of it until the next
    step of that axis, save for 2 s after a frame whose command was 5 frames old or more
    (the controller descheduled on a loaded machine: the plant held its command 20 ms or
    longer, which no control law answers; such frames are counted, and at least 250 frames
    of every window remain). A stall of the bridge itself holds no command: its
    schedule slips (loop.json)."""
    steps = [("REF_BANK_DEG", 2.5, 8.0), ("REF_BANK_DEG", 10.0, 10.0),
             ("REF_BANK_DEG", -10.0, 14.0), ("REF_AOA_DEG", 6.0, 12.0)]
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 600.0)  # stopped once the last hold is over
    sent: list[float] = []
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for(f"Received {len(PARAMS)} parameters") is not None, mp.lines[-20:]
        mp.send("set streamrate 20")
        sent += _param_steps(mp, steps, 10.0)  # from past the initial step to the attitude
        run.send_signal(signal.SIGINT)
        assert run.wait(timeout=120) == 130  # interrupted, and says so
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    assert not any("FDO: fault detected" in ln for ln in mp.lines), mp.lines
    log = read_columns(tmp_path / "run" / "controller.csv")
    assert not np.any(log["alarm"] > 0.5)
    t = log["t_s"]
    truth = read_columns(tmp_path / "run" / "truth.csv")
    held = truth["t_s"][truth["command_age_frames"] >= 5]  # the plant held a command 20 ms+
    disturbed = np.zeros(len(t), dtype=bool)
    for th in held:
        disturbed |= (t >= th) & (t < th + 2.0)
    loop = json.loads((tmp_path / "run" / "loop.json").read_text())
    print(f"{len(held)} frames held a command 5 frames old or more; deadline misses"
          f" {loop['deadline_misses']}, slips {loop['slips']} ({loop['slipped_ms']} ms)")
    axes = {"REF_BANK_DEG": "bank", "REF_AOA_DEG": "aoa"}
    for i, (name, value, _) in enumerate(steps):
        cmd, att = log[f"{axes[name]}_cmd_deg"], log[f"{axes[name]}_deg"]
        begin = int(np.argmax((t > sent[i]) & (np.abs(cmd - value) < 0.05)))
        assert abs(cmd[begin] - value) < 0.05, f"{name} never reached {value}"
        window = t >= t[begin] + 2.0
        nxt = [k for k in range(i + 1, len(steps)) if steps[k][0] == name]
        if nxt:  # until the next set of this axis
            window &= t < sent[nxt[0]]
        else:
            window &= t <= t[-1]
        window &= ~disturbed
        assert np.count_nonzero(window) > 250, (name, value, t[begin], held)
        assert float(np.max(np.abs(att[window] - value))) <= 0.1, (name, value)


def test_mavproxy_injects_a_gyro_bias_and_is_told_off_is_unsupported(tmp_path: Path) -> None:
    """INJECT_FAILURE on the sensors from a real ground station: SENSOR_GYRO WRONG (a bias
    of param4 deg/s on the three gyros) is accepted and measured in the controller's log
    against the truth; SENSOR_GYRO OFF is honestly UNSUPPORTED."""
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 10.0)
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for("ARMED") is not None
        msgs = _wait_tlog(mp.tlog, lambda ms: _sim_s(ms) >= 2.0, timeout=60)
        assert _sim_s(msgs) >= 2.0
        n = len(mp.lines)
        mp.send("long INJECT_FAILURE 0 1 0 0 0 0 0")
        assert mp.wait_for("INJECT_FAILURE: UNSUPPORTED", after=n) is not None, mp.lines[n:]
        n = len(mp.lines)
        mp.send("long INJECT_FAILURE 0 4 0 1.5 0 0 0")
        assert mp.wait_for("INJECT_FAILURE: ACCEPTED", after=n) is not None, mp.lines[n:]
        injected = mp.wait_for("AP: fault injected", after=n)
        assert injected is not None and "gyro bias +1.5" in injected, injected
        assert run.wait(timeout=60) == 0
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    out = tmp_path / "run"
    t_inj = float(injected.split("t=")[1].split(":")[0])
    truth, ctrl = read_columns(out / "truth.csv"), read_columns(out / "controller.csv")
    tt = {round(t, 6): i for i, t in enumerate(truth["t_s"])}
    for ax in ("p", "q", "r"):
        diff = [c - truth[f"{ax}_deg_s"][tt[round(t, 6)]]
                for t, c in zip(ctrl["t_s"], ctrl[f"{ax}_deg_s"], strict=True)
                if round(t, 6) in tt]
        ts = [t for t in ctrl["t_s"] if round(t, 6) in tt]
        before = [d for d, t in zip(diff, ts, strict=True) if t < t_inj - 1e-9]
        after = [d for d, t in zip(diff, ts, strict=True) if t >= t_inj + 1e-9]
        assert max(map(abs, before)) < 1e-4 and len(after) > 100
        assert np.allclose(after, 1.5, atol=1e-4), (ax, after[:5])


def test_a_dispersed_plant_in_real_time_stays_quiet_under_ground_station_steps(
        tmp_path: Path) -> None:
    """A real-time healthy run on a plant dispersed at the documented 1x, the controller
    under the documented bound with the model error learned (fdo.learn_s): REF_BANK_DEG and
    REF_AOA_DEG steps from MAVProxy, each set once the vehicle's time has passed the last
    one's echo by its hold; no FDO alarm, and the run says it flew the dispersed plant."""
    cfg = tmp_path / "learned.toml"
    cfg.write_text('[fdo]\nuncertainty = "documented"\nlearn_s = 2.0\n')
    port = free_port()
    mp = MavProxy(port, tmp_path / "mp")
    run = _sitl(tmp_path / "run", port, 600.0,
                ["--config", str(cfg), "--dispersion", "1:11"])
    try:
        assert mp.wait_for("Detected vehicle 1:1") is not None, mp.lines
        assert mp.wait_for(f"Received {len(PARAMS)} parameters") is not None, mp.lines[-20:]
        mp.send("set streamrate 20")
        _param_steps(mp, [("REF_BANK_DEG", 5.0, 5.0), ("REF_AOA_DEG", 5.0, 5.0)], 6.0)
        run.send_signal(signal.SIGINT)
        assert run.wait(timeout=120) == 130
    finally:
        run.kill() if run.poll() is None else None
        mp.close()
    assert not any("FDO: fault detected" in ln for ln in mp.lines), mp.lines
    log = read_columns(tmp_path / "run" / "controller.csv")
    assert not np.any(log["alarm"] > 0.5)
    assert np.max(log["learned_threshold_y_rad_s"]) > 0.0  # the learned test ran
    for axis in ("bank", "aoa"):  # both steps were flown
        assert np.min(np.abs(log[f"{axis}_cmd_deg"] - 5.0)) < 0.05, axis
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["loop"]["plant"].startswith("a dispersed plant (scale 1, seed 11"), summary[
        "loop"]
