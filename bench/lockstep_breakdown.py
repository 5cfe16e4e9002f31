"""Benchmark: where a lockstep cycle's time goes, by wait strategy, pinning and load.

Each case runs the two SITL processes (paper-fault-ftc, 250 Hz control, 1 kHz physics) in
lockstep for ``--seconds`` with ``--trace`` on both (x33ftc_ctrl.link.cycletrace): every frame's
marks on the one clock of the machine. The cycle (the bridge's frame start to the next)
is split along its critical path into

  bridge_encode   the bridge's fault step, state read and state datagram (start -> encoded)
  to_ctrl         from there to the controller holding the datagram: the sendto, the
                  kernel's transport and the controller's wake-up (encoded -> controller
                  arrived)
  ctrl_decode     the controller's parse and measurement (arrived -> decoded)
  ctrl_step       the control law (decoded -> stepped)
  ctrl_encode     the command datagram (stepped -> encoded)
  to_bridge       the same back (controller encoded -> bridge arrived)
  bridge_decode   decoding and applying the command (arrived -> applied)
  jsbsim          the physics steps (applied -> stepped)
  bridge_rest     the rest of the bridge's loop (stepped -> next start)

Each part's mean over the run in microseconds; they add up to the mean cycle. Beside the
path: each sendto's own duration (``bridge_send``, ``ctrl_send``; on a loaded machine a
sender is often preempted inside it by the process it wakes, so it may outlast the peer's
arrival), the bridge's truth row and traffic log (``bridge_rows``, while the controller
works) and the controller's log row (``ctrl_log``, while the bridge works).

Cases: the strategies (adaptive, poll, block, yield), pinned to separate cores and to one
core, at niceness 0 and at -10 (``-nice``), quiet and beside ``--load`` busy processes (one
per core by default) that this script starts and stops. ``--cases`` picks a subset. One JSON
object on the last line; each case also gives ``cycles_per_s`` and, as the ratio that
compares runs, ``cycle_over_compute`` (the mean cycle over its compute: JSBSim and the
control law as measured in the same trace).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(ROOT / "bench"))

from _load import Load, cores  # noqa: E402

from x33ftc_ctrl.link.cycletrace import load  # noqa: E402

PARTS = ("bridge_encode", "to_ctrl", "ctrl_decode", "ctrl_step", "ctrl_encode", "to_bridge",
         "bridge_decode", "jsbsim", "bridge_rest")
SIDE = ("bridge_send", "ctrl_send", "bridge_rows", "ctrl_log")
CASES = ("adaptive", "poll", "block", "yield", "poll-pin-apart", "block-pin-apart",
         "poll-pin-same", "block-pin-same", "adaptive-pin-apart", "adaptive-nice", "poll-nice")


def run_case(case: str, seconds: float, out: Path) -> dict[str, Any]:
    name = case.removesuffix("-nice")
    nice = ["--nice", "-10" if case.endswith("-nice") else "0"]
    strategy, _, pin = name.partition("-pin-")
    out.mkdir(parents=True, exist_ok=True)
    ctrl = subprocess.Popen(
        [sys.executable, "-m", "x33ftc_ctrl.process.node", "--listen", "127.0.0.1:0", "--spin-us",
         "1000", "--wait", strategy, "--trace", str(out / "ctrl.trace"), *nice],
        stdout=subprocess.PIPE, text=True, cwd=ROOT)
    assert ctrl.stdout is not None
    addr = ctrl.stdout.readline().split()[-1]
    bridge = subprocess.Popen(
        [sys.executable, "-m", "bridge.sitl.bridge_process", "--ctrl", addr, "--out", str(out),
         "--scenario", "paper-fault-ftc", "--duration", str(seconds), "--wait", strategy,
         "--trace", str(out / "bridge.trace"), *nice], cwd=ROOT)
    if pin:
        cores = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(bridge.pid, {cores[0]})
        os.sched_setaffinity(ctrl.pid, {cores[0] if pin == "same" else cores[-1]})
    bridge.wait()
    ctrl_out = ctrl.communicate(timeout=600)[0]
    ctrl_wait = json.loads(ctrl_out.strip().splitlines()[-1])["controller"]["wait"]
    loop = json.loads((out / "loop.json").read_text())
    _, b = load(out / "bridge.trace")
    _, c = load(out / "ctrl.trace")
    if len(b) != len(c) or loop["resends"]:
        raise RuntimeError(f"{case}: {len(b)} bridge frames, {len(c)} controller frames,"
                           f" {loop['resends']} resends: the traces do not pair up")
    parts: dict[str, list[float]] = {p: [] for p in (*PARTS, *SIDE)}
    for k in range(len(b) - 1):
        bs, be, bsent, brows, barr, bapp, bstep = b[k]
        carr, cdec, cstep, cenc, csent, clog = c[k]
        for name, a, z in (("bridge_encode", bs, be), ("bridge_send", be, bsent),
                           ("to_ctrl", be, carr), ("ctrl_decode", carr, cdec),
                           ("ctrl_step", cdec, cstep), ("ctrl_encode", cstep, cenc),
                           ("ctrl_send", cenc, csent), ("to_bridge", cenc, barr),
                           ("bridge_decode", barr, bapp), ("jsbsim", bapp, bstep),
                           ("bridge_rest", bstep, b[k + 1][0]),
                           ("bridge_rows", bsent, brows), ("ctrl_log", csent, clog)):
            parts[name].append((z - a) / 1e3)
    mean = {p: round(statistics.fmean(v), 2) for p, v in parts.items()}
    cycle = (b[-1][0] - b[0][0]) / 1e3 / (len(b) - 1)
    compute = mean["jsbsim"] + mean["ctrl_step"]
    return {"case": case, "cycles_per_s": round(1e6 / cycle, 1), "cycle_us": round(cycle, 2),
            "cycle_over_compute": round(cycle / compute, 3), **{f"{p}_us": v
                                                               for p, v in mean.items()},
            "bridge_wait": loop["wait"], "ctrl_wait": ctrl_wait}


def table(rows: list[dict[str, Any]]) -> str:
    head = ["case", "load", "cycles/s", "cycle", *PARTS, *(f"{p}*" for p in SIDE)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join(
            [r["case"], str(r["load"]), f"{r['cycles_per_s']:.0f}", f"{r['cycle_us']:.1f}",
             *(f"{r[p + '_us']:.1f}" for p in (*PARTS, *SIDE))]) + " |")
    return "\n".join(lines)


def main() -> dict[str, Any]:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per case")
    ap.add_argument("--load", type=int, default=cores(),
                    help="busy processes for the loaded cases (default: one per core)")
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args()
    cases = args.cases.split(",")
    for c in cases:
        if c not in CASES:
            ap.error(f"--cases: unknown case {c!r}; known: {', '.join(CASES)}")
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for load_n in (0, args.load):
            with Load(load_n):
                for case in cases:
                    r = run_case(case, args.seconds, Path(tmp) / f"{case}-{load_n}")
                    rows.append({**r, "load": load_n})
                    print(f"{case:20s} load {load_n}: {r['cycles_per_s']:7.0f} cycles/s,"
                          f" cycle {r['cycle_us']:.1f} us", flush=True)
    print(table(rows))
    result = {f"{r['case']}_load{r['load']}_{k}": v for r in rows for k, v in r.items()
              if k not in ("case", "load", "bridge_wait", "ctrl_wait")}
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
