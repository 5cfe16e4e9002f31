"""Benchmark: this tree's controller step against another revision's, in the same run.

This machine switches between speeds from one minute to the next, so two benchmark runs
minutes apart cannot say whether one step is slower than another by a few per cent. Here
both revisions run at once, each in its own process (its own compiled law), and take turns:
one replay of the same recorded flight each (``bench/controller_step.py``'s ``record``:
7,500 frames of the 30 s fault_ftc run on JSBSim), then the other, in the order ABBA, so
that each pair of replays sees the machine of that moment, both on the same core (two cores
of a shared machine differ in speed). A replay's figure is the median microseconds of its
steps; a pair's ratio is this tree's over the base's.

- ``<config>_ratio_median``: the median of the pair ratios (1.0 is as fast; below is faster);
- ``<config>_ratio_lo`` / ``_hi``: the order statistics around that median that hold it
  with 95 % confidence (the binomial interval of a median, no distribution assumed);
- ``<config>_us_base`` / ``_us_head``: the medians of the replay medians.

Configurations: ``step`` (the default controller), ``wls`` (``allocation = "wls"``) and
``reconfig`` (the reconfiguring controller: WLS, isolation on, the compensation off),
``documented`` (the observer's documented bound, U1-U6), ``learned`` (that bound with
the model error learned, L1-L5) and ``navigation`` (N3, the navigation errors' share, on the
mems profile's figures), all with the compensation off. ``--configs`` picks some.

Usage: ``python bench/controller_step_against.py [--base REV] [--head REV] [--pairs N]``.
The base (and the head, if given; this tree otherwise) is exported from git into a temporary
folder and compiled there with this environment's mypyc (``tools/build_native.py``); this
tree is taken as compiled by ``make native`` (a stale build is refused on import), so both
sides have the same compiler. Each side records the flight with its own law, and the two
recordings must hash alike (the same flight, bit for bit), or the run stops. Prints one
JSON object on the last line.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# the commit before the house work (one record, one frame, the wings)
DEFAULT_BASE = "b333c97"
CONFIGS = ("step", "wls", "reconfig", "documented", "learned", "navigation")

# Runs in each side's process with that side's tree first on sys.path; it uses only what
# both layouts' bench/controller_step.py give (record, Config, Controller, step_times_us).
WORKER = r"""
import hashlib, statistics, struct, sys
root = sys.argv[1]
sys.path[:0] = [root, root + "/bench"]
import x33ftc_ctrl
assert x33ftc_ctrl.__file__.startswith(root), x33ftc_ctrl.__file__
assert x33ftc_ctrl.COMPILED, "the law is not compiled in " + root
import controller_step as cs
C = cs.Config()
overlays = {  # built when asked for: an older tree lacks the newer ones' keys
    "step": {},
    "wls": {"controller": {"allocation": "wls"}},
    "reconfig": {"controller": {"allocation": "wls", "reconfigure": True},
                 "ftc": {"enabled": False}},
    "documented": {"fdo": {"uncertainty": "documented"}, "ftc": {"enabled": False}},
    "learned": {"fdo": {"uncertainty": "documented", "learn_s": 2.0},
                "ftc": {"enabled": False}},
    "navigation": {"fdo": {"sensors": "mems", "noise": "bound"}, "ftc": {"enabled": False}},
}
configs = {}
frames = cs.record()
h = hashlib.sha256()
for m, t in frames:  # what both layouts' Measurement has
    h.update(struct.pack("<14d", *m.q_nb, *m.v_body_m_s, *m.omega_rad_s, m.qbar_pa, m.mach,
                         m.alt_m, t))
print("ready", len(frames), h.hexdigest()[:16], flush=True)
for line in sys.stdin:
    name = line.strip()
    if name not in configs:
        try:
            configs[name] = C.with_overrides(**overlays[name])
        except Exception as exc:  # the tree has no such configuration
            print("error", repr(exc), flush=True)
            continue
    cfg = configs[name]
    us = cs.step_times_us(lambda: cs.Controller(cfg), frames, 1)
    print(statistics.median(us), flush=True)
"""


def export(rev: str, into: Path) -> Path:
    """The tree of ``rev`` under ``into``, with its law compiled in place."""
    tree = into / rev
    tree.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    build = subprocess.run([sys.executable, "tools/build_native.py"], cwd=tree,
                           capture_output=True, text=True)
    if build.returncode != 0:
        raise SystemExit(f"compiling {rev}'s law failed:\n{build.stdout[-2000:]}"
                         f"{build.stderr[-2000:]}")
    return tree


class Side:
    def __init__(self, tree: Path) -> None:
        self.root = tree
        env = dict(os.environ, X33FTC_ROOT=str(tree))
        # both sides on one core: two cores of a shared machine differ in speed
        cpu = min(os.sched_getaffinity(0))
        self.proc = subprocess.Popen([sys.executable, "-c", WORKER, str(tree)], cwd=tree,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                     env=env, preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
        assert self.proc.stdout is not None
        ready = self.proc.stdout.readline().split()
        if not ready or ready[0] != "ready":
            raise SystemExit(f"the worker in {tree} did not start (exit {self.proc.wait()})")
        self.frames = int(ready[1])
        self.digest = ready[2]
        """A hash of the recorded frames: both sides must replay the same flight."""

    def replay(self, config: str) -> float:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(config + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line or line.startswith("error"):
            raise SystemExit(f"the tree at {self.root} cannot step configuration {config!r}:"
                             f" {line.strip() or 'its worker stopped'}")
        return float(line)

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def median_interval(xs: list[float], confidence: float = 0.95) -> tuple[float, float]:
    """Order statistics (x_(k), x_(n+1-k)) that bracket the median of ``xs`` with at least
    ``confidence``, from the binomial(n, 1/2) distribution of the count below it."""
    s, n = sorted(xs), len(xs)
    k, tail = 0, 0.0
    while True:
        nxt = tail + math.comb(n, k) / 2.0 ** n
        if 2 * nxt > 1.0 - confidence:
            break
        tail, k = nxt, k + 1
    k = max(k, 1)
    return s[k - 1], s[n - k]


def short(rev: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev], check=True,
                          capture_output=True, text=True).stdout.strip()


def main() -> dict[str, object]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default=DEFAULT_BASE, help="git revision to compare against")
    ap.add_argument("--head", default=None,
                    help="git revision to measure (default: this tree, as it is)")
    ap.add_argument("--pairs", type=int, default=30, help="ABBA pairs per configuration")
    ap.add_argument("--configs", default=",".join(CONFIGS),
                    help=f"comma-separated, of {', '.join(CONFIGS)}")
    args = ap.parse_args()
    configs = [c for c in args.configs.split(",") if c]
    if not configs or any(c not in CONFIGS for c in configs):
        ap.error(f"--configs: each of {', '.join(CONFIGS)}, got {args.configs!r}")
    base_sha = short(args.base)
    with tempfile.TemporaryDirectory(prefix="x33-base-") as tmp:
        base = Side(export(base_sha, Path(tmp)))
        head = Side(ROOT if args.head is None else export(short(args.head), Path(tmp)))
        if (base.frames, base.digest) != (head.frames, head.digest):
            raise SystemExit(f"the two sides recorded different flights ({base.frames} frames,"
                             f" {base.digest}; {head.frames}, {head.digest}): their laws"
                             " differ, so their steps are not comparable on these frames")
        result: dict[str, object] = {"base": base_sha, "head": args.head and short(args.head),
                                     "pairs": args.pairs,
                                     "frames": head.frames}
        for config in configs:
            ratios, b_us, h_us = [], [], []
            for i in range(args.pairs):
                order = (base, head) if i % 2 == 0 else (head, base)
                got = {id(side): side.replay(config) for side in order}
                b, h = got[id(base)], got[id(head)]
                b_us.append(b)
                h_us.append(h)
                ratios.append(h / b)
            lo, hi = median_interval(ratios)
            result.update({f"{config}_ratio_median": round(statistics.median(ratios), 4),
                           f"{config}_ratio_lo": round(lo, 4),
                           f"{config}_ratio_hi": round(hi, 4),
                           f"{config}_us_base": round(statistics.median(b_us), 3),
                           f"{config}_us_head": round(statistics.median(h_us), 3)})
            print(f"{config}: head/base {statistics.median(ratios):.3f} "
                  f"(95 % {lo:.3f}-{hi:.3f}); {statistics.median(h_us):.2f} against "
                  f"{statistics.median(b_us):.2f} us", flush=True)
        base.close()
        head.close()
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
