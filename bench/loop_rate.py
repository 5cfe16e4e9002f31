"""Benchmark: SITL loop rates, timing and memory (bridge and controller as two processes).

In one run:
  (a) raw UDP ping-pong between two processes with the SITL's message sizes (state datagram
      319 bytes, command 93 bytes), each end blocking in recv: the practical limit of this
      machine (``pingpong_per_s``, before and after (b)); also with both ends polling, as
      the lockstep SITL does (``pingpong_spin_per_s``);
  (b) lockstep SITL control cycles per second (paper-fault-ftc, 250 Hz, 1 kHz physics) and
      their ratio to (a); the same at 1 kHz control and 1 kHz physics (``lockstep1k_*``).
      The compute that no transport can hide is timed in this process too: one JSBSim step
      (``jsbsim_step_us``) and one controller step (``controller_step_us``). A lockstep cycle
      holds ``physics_ratio`` JSBSim steps, one controller step and one round trip in
      sequence (``lockstep_compute_us`` is the first two), so ``lockstep_ratio_ceiling`` =
      (1 / ping-pong rate) / (that compute + the faster of the polled and the blocking
      round trip) is the ratio that processes spending nothing else would reach, and
      ``lockstep_ratio_of_ceiling`` the share of it reached; ``lockstep_overhead_us`` is
      what each cycle spends beyond those (encoding, decoding, logging, the other system
      calls; ``bench/lockstep_breakdown.py`` splits it). ``lockstep_wait_*`` say how the
      processes waited (x33ftc_ctrl.link.wait);
  (c) real time at 250 Hz (1 kHz physics) and at 1 kHz (1 kHz physics) for ``--rt-seconds``:
      p99 period error, deadline-miss fraction, real-time factor;
  (d) resident memory of each process over ``--rss-hours`` of simulated time in lockstep,
      and the loop's rate in each tenth of that soak (the vehicle is on the ground from the
      first tenth on, so the last against the second compares like with like).

``--load`` runs (a) to (c) again beside one busy process per core (``loaded_*``; the
ceiling and ratios are then those measured under the load). Options shorten the run
(``--rt-seconds``, ``--rss-hours``); the figures printed say what was run. One JSON object
on the last line.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(ROOT / "bench"))

import statistics  # noqa: E402

import numpy as np  # noqa: E402
from _calibration import calibration_us  # noqa: E402
from _load import Load, cores  # noqa: E402
from controller_step import record, step_times_us  # noqa: E402

import x33ftc_ctrl  # noqa: E402
from bridge.plants.jsbsim import JSBSimPlant  # noqa: E402
from bridge.sitl.orchestrator import run  # noqa: E402
from x33ftc_ctrl.data.config import Config  # noqa: E402
from x33ftc_ctrl.law.controller import Controller  # noqa: E402
from x33ftc_ctrl.process.common import set_niceness  # noqa: E402

STATE_BYTES, COMMAND_BYTES = 319, 93


def _recvfrom(sock: socket.socket) -> tuple[bytes, Any]:
    """One datagram; a non-blocking socket is polled until it has one."""
    while True:
        try:
            return sock.recvfrom(2048)
        except BlockingIOError:
            pass


def pingpong(n: int = 20000, spin: bool = False) -> float:
    """Round trips per second between two processes; ``spin``: both ends poll their
    non-blocking sockets (as the lockstep SITL does) instead of blocking in recv."""
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    a.bind(("127.0.0.1", 0))
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b.bind(("127.0.0.1", 0))
    a.setblocking(not spin)
    b.setblocking(not spin)
    pid = os.fork()
    if pid == 0:
        reply = b"c" * COMMAND_BYTES
        for _ in range(n):
            _, src = _recvfrom(b)
            b.sendto(reply, src)
        os._exit(0)
    msg = b"s" * STATE_BYTES
    dst = b.getsockname()
    t0 = time.perf_counter()
    for _ in range(n):
        a.sendto(msg, dst)
        _recvfrom(a)
    dt = time.perf_counter() - t0
    os.waitpid(pid, 0)
    return n / dt


def compute_us() -> tuple[float, float, float]:
    """Median microseconds of one JSBSim step (the X-33 at the reentry condition, 1 kHz),
    of one controller step at 250 Hz and at 1 kHz (replaying a fault_ftc run's
    measurements), timed in this process."""
    plant = JSBSimPlant(physics_hz=1000.0)
    run_step = plant.step
    per: list[float] = []
    for _ in range(20):
        t0 = time.perf_counter()
        run_step(500)
        per.append((time.perf_counter() - t0) / 500 * 1e6)
    frames = record(12.0)  # the fault at 10 s, and detection after it
    def at(rate: float) -> float:
        cfg = Config().with_overrides(ftc={"enabled": True}, controller={"rate_hz": rate})
        return statistics.median(step_times_us(lambda: Controller(cfg), frames, 2))

    return statistics.median(per), at(250.0), at(1000.0)


def rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def memory_soak(hours: float, out: Path) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    ctrl = subprocess.Popen([sys.executable, "-m", "x33ftc_ctrl.process.node",
                             "--listen", "127.0.0.1:0",
                             "--log", str(out / "controller.csv")], stdout=subprocess.PIPE,
                            text=True)
    assert ctrl.stdout is not None
    addr = ctrl.stdout.readline().split()[-1]
    bridge = subprocess.Popen([sys.executable, "-m", "bridge.sitl.bridge_process", "--ctrl", addr,
                               "--scenario", "paper-healthy", "--out", str(out),
                               "--duration", str(hours * 3600.0)])
    samples: list[tuple[float, int, int, int]] = []
    raw = out / "truth.csv.f64"
    t0 = time.monotonic()
    while bridge.poll() is None:
        try:
            size = raw.stat().st_size if raw.exists() else 0
            samples.append((time.monotonic() - t0, rss_kb(bridge.pid), rss_kb(ctrl.pid), size))
        except (FileNotFoundError, ProcessLookupError):
            break
        time.sleep(2.0)
    bridge.wait()
    ctrl.terminate()
    ctrl.wait(timeout=600)
    loop = json.loads((out / "loop.json").read_text())
    # only while the simulation loop runs (its truth log grows), not the CSV conversion
    # both processes do after it; growth from the sample at 10 % of that span to its end
    running = [i for i in range(1, len(samples)) if samples[i][3] > samples[i - 1][3]]
    # the last growth is the bridge's final flush, when both processes start converting
    # and from the first sample at which the loop had started writing (not the start-up)
    live = samples[running[0] : running[-2] + 1] if len(running) > 2 else samples
    first = live[max(0, len(live) // 10)]
    last = live[-1]
    span = live[len(live) // 10:]
    hours = (last[0] - first[0]) / 3600.0 * loop["simulated_s"] / max(loop["wall_s"], 1e-9)

    def slope_mb_per_sim_hour(col: int) -> float:
        if len(span) < 3 or hours <= 0:
            return 0.0
        t = np.array([x[0] for x in span])
        y = np.array([x[col] for x in span]) / 1024.0
        per_wall_s = float(np.polyfit(t, y, 1)[0])
        return round(per_wall_s * float(loop["wall_s"]) / (float(loop["simulated_s"]) / 3600.0), 2)

    # the loop's own rate over the soak, from the truth log's growth (one row per cycle),
    # in each tenth of the span: does it decay? (The healthy reentry without guidance
    # reaches the ground after about 200 s simulated, in the first tenth; JSBSim's ground
    # contact then costs more per step.)
    with (out / "truth.csv").open() as fh:  # the raw log holds float64 rows of these
        row_bytes = 8 * len(fh.readline().split(","))
    def cycles_per_s(a: tuple[float, int, int, int], b: tuple[float, int, int, int]) -> float:
        return round((b[3] - a[3]) / row_bytes / (b[0] - a[0]), 1)

    edges = [round(i * (len(live) - 1) / 10) for i in range(11)]
    by_tenth = [cycles_per_s(live[a], live[b]) for a, b in itertools.pairwise(edges)
                if b > a]

    return {
        "soak_cycles_per_s_by_tenth": by_tenth,
        "soak_cycles_per_s_last_over_second_tenth": (
            round(by_tenth[-1] / by_tenth[1], 3) if len(by_tenth) > 2 else None),
        "rss_hours_simulated": round(loop["simulated_s"] / 3600.0, 4),
        "rss_wall_s": loop["wall_s"],
        "rss_samples": len(live),
        "rss_slope_mb_per_sim_hour_bridge": slope_mb_per_sim_hour(1),
        "rss_slope_mb_per_sim_hour_ctrl": slope_mb_per_sim_hour(2),
        "rss_mb_bridge_start": round(first[1] / 1024, 2),
        "rss_mb_bridge_end": round(last[1] / 1024, 2),
        "rss_mb_ctrl_start": round(first[2] / 1024, 2),
        "rss_mb_ctrl_end": round(last[2] / 1024, 2),
        "rss_growth_mb_bridge": round((last[1] - first[1]) / 1024, 2),
        "rss_growth_mb_ctrl": round((last[2] - first[2]) / 1024, 2),
    }


def lockstep_and_rt(tmp: Path, args: argparse.Namespace, prefix: str = "",
                    pingpong_n: int = 20000) -> dict[str, Any]:
    """(a) to (c) above, keys prefixed with ``prefix``."""
    result: dict[str, Any] = {}
    pp = pingpong(pingpong_n)
    result["pingpong_per_s"] = round(pp, 1)
    _, s = run("paper-fault-ftc", "lockstep", tmp / f"{prefix}lockstep", figures=False,
               quiet=True, extra_bridge=["--duration", str(args.lockstep_seconds)])
    loop = s["loop"]
    ls = loop["control_cycles"] / loop["wall_s"]
    pp_after = pingpong(pingpong_n)
    result["pingpong_per_s_after"] = round(pp_after, 1)
    result["lockstep_cycles_per_s"] = round(ls, 1)
    result["lockstep_ratio"] = round(ls / ((pp + pp_after) / 2), 4)
    result["lockstep_command_latency_ms_p50"] = loop["command_latency_ms_p50"]
    wait = loop["wait"]
    result["lockstep_wait_strategy"] = wait["strategy"]
    result["lockstep_wait_polling_fraction"] = wait["polling_fraction"]
    result["lockstep_wait_switches"] = wait["switches"]
    for k in ("cycle_us_mean", "jsbsim_us_mean", "bridge_other_us_mean"):
        result[f"lockstep_{k}"] = wait[k]
    result["lockstep_ctrl_wait_polling_fraction"] = s["controller_stats"]["wait"][
        "polling_fraction"]
    _, s = run("paper-fault-ftc", "lockstep", tmp / f"{prefix}lockstep1k", figures=False,
               quiet=True, rate_hz=1000.0,
               extra_bridge=["--duration", str(args.lockstep_seconds), "--physics-ratio", "1"])
    loop1k = s["loop"]
    ls1k = loop1k["control_cycles"] / loop1k["wall_s"]
    spin = pingpong(2 * pingpong_n, spin=True)
    jsb_us, ctrl_us, ctrl1k_us = compute_us()
    pp_mean = (pp + pp_after) / 2
    # the best round trip the machine offers now: polled when quiet, blocking when loaded
    rt_us = min(1e6 / spin, 1e6 / pp_mean)
    result["pingpong_spin_per_s"] = round(spin, 1)
    result["lockstep1k_cycles_per_s"] = round(ls1k, 1)
    result["lockstep1k_ratio"] = round(ls1k / pp_mean, 4)
    result["jsbsim_step_us"] = round(jsb_us, 2)
    result["controller_step_us"] = round(ctrl_us, 2)
    result["controller_step_us_1k"] = round(ctrl1k_us, 2)
    for key, cycles, physics, c_us in (("lockstep", ls, 4, ctrl_us),
                                       ("lockstep1k", ls1k, 1, ctrl1k_us)):
        floor_us = physics * jsb_us + c_us
        result[f"{key}_compute_us"] = round(floor_us, 2)
        result[f"{key}_ratio_ceiling"] = round(1e6 / pp_mean / (floor_us + rt_us), 4)
        result[f"{key}_ratio_of_ceiling"] = round(
            result[f"{key}_ratio"] / result[f"{key}_ratio_ceiling"], 4)
        result[f"{key}_overhead_us"] = round(1e6 / cycles - floor_us - rt_us, 2)
    for key, rate, ratio in (("rt250", 250.0, 4), ("rt1k", 1000.0, 1)):
        _, s = run("paper-fault-ftc", "realtime", tmp / f"{prefix}{key}", figures=False,
                   quiet=True, extra_bridge=["--duration", str(args.rt_seconds),
                                             "--physics-ratio", str(ratio)], rate_hz=rate)
        lp = s["loop"]
        result[f"{key}_seconds"] = args.rt_seconds
        result[f"{key}_period_error_ms_p50"] = lp["period_error_ms_p50"]
        result[f"{key}_period_error_ms_p99"] = lp["period_error_ms_p99"]
        result[f"{key}_period_error_ms_max"] = lp["period_error_ms_max"]
        result[f"{key}_deadline_miss_fraction"] = round(
            lp["deadline_misses"] / max(1, lp["control_cycles"]), 6)
        result[f"{key}_real_time_factor"] = lp["real_time_factor"]
        result[f"{key}_command_latency_ms_p99"] = lp["command_latency_ms_p99"]
        result[f"{key}_packets_lost"] = lp["packets_lost"]
    return {f"{prefix}{k}": v for k, v in result.items()}


def _line(r: dict[str, Any], p: str = "") -> str:
    return (f"ping-pong {r[p + 'pingpong_per_s']:.0f}/s; lockstep"
            f" {r[p + 'lockstep_cycles_per_s']:.0f} cycles/s (ratio"
            f" {r[p + 'lockstep_ratio']:.3f}, ceiling {r[p + 'lockstep_ratio_ceiling']:.3f},"
            f" {r[p + 'lockstep_ratio_of_ceiling']:.2f} of it, with"
            f" {r[p + 'lockstep_compute_us']:.1f} us of JSBSim and controller per cycle);"
            f" real-time p99 period error {r[p + 'rt250_period_error_ms_p99']} ms at 250 Hz"
            f" ({r[p + 'rt250_deadline_miss_fraction']:.4%} missed),"
            f" {r[p + 'rt1k_period_error_ms_p99']} ms at 1 kHz")


def main() -> dict[str, Any]:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lockstep-seconds", type=float, default=60.0)
    ap.add_argument("--rt-seconds", type=float, default=60.0)
    ap.add_argument("--rss-hours", type=float, default=1.0)
    ap.add_argument("--load", action="store_true",
                    help="also run (a) to (c) beside one busy process per core, started and"
                         " stopped here; those keys start with loaded_")
    args = ap.parse_args()
    result: dict[str, Any] = {"controller_compiled": float(bool(x33ftc_ctrl.COMPILED))}
    # the ping-pongs and the compute timed here run at the SITL processes' niceness, so that
    # the ceiling is measured under the same priority as the loop (docs/benchmarks.md)
    result["bench_nice"] = set_niceness(-10)
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        result.update(lockstep_and_rt(tmp, args))
        if args.load:
            result["loaded_busy_processes"] = cores()
            with Load(cores()):
                result["loaded_calibration_us"] = calibration_us()
                # a polled ping-pong beside the load can take a whole time slice per trip
                result.update(lockstep_and_rt(tmp, args, "loaded_", pingpong_n=4000))
            result["quiet_calibration_us"] = calibration_us()
        if args.rss_hours > 0:
            # the machine's own speed before and after the soak (it swings by 2-4x from
            # minute to minute): a change of the loop rate within the soak is the code's
            # only where the calibration did not change with it
            result["soak_calibration_us_before"] = calibration_us()
            result.update(memory_soak(args.rss_hours, tmp / "soak"))
            result["soak_calibration_us_after"] = calibration_us()
    print(_line(result))
    if args.load:
        print(f"beside {cores()} busy processes: {_line(result, 'loaded_')}")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
