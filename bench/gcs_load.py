"""Benchmark: what full-rate ground-station telemetry costs the control loop.

In one run, the paper-fault-ftc SITL (250 Hz control, 1 kHz physics) without and with a
ground station: lockstep cycles per second, and the real-time (250 Hz) p99 period error.
"With" means ``--gcs`` to a listener in this process, the fast telemetry group at the
control rate (``--telemetry-hz 250``), and the listener asking for the full parameter list
once a second, as a ground station does. Targets: lockstep throughput costs <= 5 %, and the
real-time p99 period error rises by <= 0.1 ms.

``--lockstep-seconds`` and ``--rt-seconds`` set the simulated durations. One JSON object on
the last line.
"""

from __future__ import annotations

import argparse
import json
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

import x33ftc_ctrl  # noqa: E402
from bridge.sitl.orchestrator import run  # noqa: E402


class Listener:
    """A minimal ground station: counts what arrives, requests parameters every second."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.datagrams = 0
        self.stop = False
        self.mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.thread.start()

    def _loop(self) -> None:
        vehicle = None
        next_req = 0.0
        while not self.stop:
            try:
                _, vehicle = self.sock.recvfrom(65535)
                self.datagrams += 1
            except TimeoutError:
                pass
            now = time.monotonic()
            if vehicle is not None and now >= next_req:
                next_req = now + 1.0
                self.sock.sendto(bytes(mavlink.MAVLink_param_request_list_message(1, 1)
                                       .pack(self.mav)), vehicle)

    def close(self) -> None:
        self.stop = True
        self.thread.join()
        self.sock.close()


def one(tmp: Path, name: str, mode: str, seconds: float, gcs: bool) -> dict[str, float]:
    listener = Listener() if gcs else None
    try:
        _, s = run("paper-fault-ftc", mode, tmp / name, figures=False, quiet=True,
                   gcs=f"127.0.0.1:{listener.port}" if listener else None,
                   extra_ctrl=["--telemetry-hz", "250"] if listener else None,
                   extra_bridge=["--duration", str(seconds)])
    finally:
        if listener is not None:
            listener.close()
    loop = s["loop"]
    out = {"cycles_per_s": loop["control_cycles"] / loop["wall_s"],
           "p99_ms": loop["period_error_ms_p99"] or 0.0}
    if listener is not None:
        out["gcs_datagrams_per_s"] = listener.datagrams / loop["wall_s"]
    return out


def main() -> dict[str, float]:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lockstep-seconds", type=float, default=60.0)
    ap.add_argument("--rt-seconds", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3, help="alternating pairs per mode")
    args = ap.parse_args()
    r: dict[str, float] = {"controller_compiled": float(bool(x33ftc_ctrl.COMPILED))}
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        ls: dict[bool, list[float]] = {False: [], True: []}
        dg: list[float] = []
        for k in range(args.repeats):  # alternate, so that machine drift hits both
            for g in (False, True):
                o = one(tmp, f"ls{k}{g}", "lockstep", args.lockstep_seconds, g)
                ls[g].append(o["cycles_per_s"])
                if g:
                    dg.append(o["gcs_datagrams_per_s"])
        rt: dict[bool, list[float]] = {False: [], True: []}
        for k in range(args.repeats):
            for g in (False, True):
                rt[g].append(one(tmp, f"rt{k}{g}", "realtime", args.rt_seconds, g)["p99_ms"])
    without, with_ = median(ls[False]), median(ls[True])
    r["lockstep_cycles_per_s_without_gcs"] = round(without, 1)
    r["lockstep_cycles_per_s_with_gcs"] = round(with_, 1)
    r["lockstep_throughput_cost"] = round(1.0 - with_ / without, 4)
    r["gcs_datagrams_per_s_lockstep"] = round(median(dg), 1)
    p_without, p_with = median(rt[False]), median(rt[True])
    r["rt_p99_ms_without_gcs"] = p_without
    r["rt_p99_ms_with_gcs"] = p_with
    r["rt_p99_increase_ms"] = round(p_with - p_without, 4)
    r["repeats"] = args.repeats
    print(f"lockstep {without:.0f} -> {with_:.0f} cycles/s with the ground station"
          f" ({100 * r['lockstep_throughput_cost']:.1f} % cost); real-time p99"
          f" {p_without} -> {p_with} ms")
    print(json.dumps(r))
    return r


if __name__ == "__main__":
    main()
