"""``x33-sitl``: the command-line entry point of the bridge."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from bridge.plant import PSF_TO_PA, JSBSimPlant


def _info(_: argparse.Namespace) -> int:
    """Print the vehicle data the controller derives from aircraft/x33."""
    plant = JSBSimPlant()
    v = plant.vehicle
    s = plant.state()
    qbar_psf = s.qbar_pa / PSF_TO_PA
    print(f"aircraft {v.name} from {v.root / 'aircraft' / v.name}")
    print(f"mass {v.mass_lb:.0f} lb; S {v.wing_area_ft2} ft^2, b {v.span_ft} ft, c {v.chord_ft} ft")
    print("inertia J [slug*ft^2]:")
    for row in v.inertia_slugft2:
        print("   " + " ".join(f"{x:>12.0f}" for x in row))
    print("surfaces (effector order): min/max deg, rate deg/s, lag rad/s")
    for sf in v.surfaces:
        print(f"   {sf.name}  {sf.min_deg:>6.1f} {sf.max_deg:>6.1f} {sf.rate_limit_deg_s:>6.1f}"
              f" {sf.lag_rad_s:>5.1f}  {sf.description}")
    aoa = math.degrees(s.aoa_rad)
    print(f"reentry condition: h {s.alt_m:.0f} m, V {s.vt_m_s:.1f} m/s, Mach {s.mach:.3f},"
          f" qbar {s.qbar_pa:.0f} Pa ({qbar_psf:.1f} psf), alpha {aoa:.2f} deg")
    B = v.control_effectiveness(qbar_psf, s.mach, aoa)
    print("B [ft*lbf/deg] (rows L, M, N):")
    print("   " + " ".join(f"{n:>8}" for n in v.surface_names))
    for row in B:
        print("   " + " ".join(f"{x:>8.0f}" for x in row))
    return 0


def _main(args: argparse.Namespace) -> int:
    print("x33-sitl main: vehicle data of aircraft/x33 (no controller in this build)")
    return _info(args)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="x33-sitl", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", help="print the vehicle data derived from aircraft/x33")
    p.set_defaults(func=_info)
    p = sub.add_parser("main", help="the main job (what `make run` runs)")
    p.add_argument("--out", default="out", help="output directory")
    p.set_defaults(func=_main)
    return ap


def main(argv: list[str] | None = None) -> int:
    np.set_printoptions(suppress=True)
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
