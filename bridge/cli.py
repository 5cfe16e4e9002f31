"""``x33-sitl``: the command-line entry point of the bridge."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from bridge.experiments.margin import CRITERIA
from bridge.files import writable_dir
from bridge.flight.dispersion import Draw, dispersion_arg, dispersion_text
from bridge.plants.jsbsim import JSBSimPlant
from bridge.plants.sensors import PSF_TO_PA
from x33ftc_ctrl.data.sensorspec import profiles
from x33ftc_ctrl.link.wait import STRATEGIES
from x33ftc_ctrl.process.common import (
    SEED_ARG,
    SPIN_ARG,
    SYSID_ARG,
    Parser,
    count_arg,
    nice_arg,
    positive_arg,
    rt_priority_arg,
)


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


def _experiment(args: argparse.Namespace) -> int:
    from bridge.experiments.paper import run_experiment
    from bridge.flight.record import Sensors
    from bridge.flight.spec import paper_flight
    from x33ftc_ctrl.data.config import ConfigError, load_config

    try:
        cfg = load_config(args.config)
        if args.rate is not None:
            cfg = cfg.with_overrides(controller={"rate_hz": args.rate})
        from x33ftc_ctrl.data.aircraft import load_vehicle
        from x33ftc_ctrl.law.controller import check_profile

        check_profile(cfg, load_vehicle())
        spec = paper_flight(duration_s=args.duration, physics_ratio=args.physics_ratio,
                            actuator_limits=not args.no_actuator_limits,
                            sensors=Sensors(args.sensors, args.sensor_seed),
                            dispersion=(Draw() if args.dispersion is None
                                        else args.dispersion).dispersion())
        if not spec.dispersion.nominal and (args.plant != "jsbsim" or args.name != "paper"):
            raise ValueError("--dispersion is for experiment paper on --plant jsbsim (the"
                             " rigid plant is the paper's model at one flight point)")
        if args.sensors != "ideal" and args.plant != "jsbsim":
            raise ValueError(f"--sensors {args.sensors} needs --plant jsbsim (the rigid plant"
                             " has no sensors)")
        if args.name == "faults" and args.plant != "jsbsim":
            raise ValueError("experiment faults flies JSBSim only (--plant jsbsim): the fault"
                             " kinds are JSBSim's")
        writable_dir(Path(args.out), "--out")
    except (ConfigError, ValueError) as exc:
        print(f"x33-sitl: {exc}", file=sys.stderr)
        return 2
    if args.name == "delay-margin":
        from bridge.experiments.margin import delay_margin
        from bridge.experiments.margin import table as margin_table

        print(margin_table(delay_margin(cfg, Path(args.out), args.duration, args.sensors,
                                        fault=args.fault, criterion=args.criterion)))
        return 0
    if args.name == "faults":
        from bridge.experiments.fault_sweep import run_fault_experiment, table

        rows = run_fault_experiment(cfg, Path(args.out), args.duration,
                                    figures=not args.no_figures)
        print(table(rows))
        return 0
    plants = ["rigid", "jsbsim"] if args.plant == "both" else [args.plant]
    for plant in plants:
        out = Path(args.out) / plant if len(plants) > 1 else Path(args.out)
        run_experiment(plant, cfg, spec, out, figures=not args.no_figures)
    return 0


def _given(args: argparse.Namespace, *names: str) -> list[str]:
    """The options among ``names`` given on the command line, as arguments to pass on."""
    out: list[str] = []
    for name in names:
        v = getattr(args, name, None)
        if v is not None:
            out += [f"--{name.replace('_', '-')}", str(v)]
    return out


def _run(args: argparse.Namespace) -> int:
    from bridge.sitl.orchestrator import RunError, run

    extra = _given(args, "physics_ratio", "duration", "link_timeout", "resend_timeout",
                   "spin_us", "nice", "wait", "rt_priority", "dispersion")
    extra_ctrl = _given(args, "sysid", "gcs_bind", "telemetry_hz", "signing_passphrase_file",
                        "nice", "wait", "rt_priority")
    if getattr(args, "signing_allow_unsigned_reads", False):
        extra_ctrl.append("--signing-allow-unsigned-reads")
    try:
        rc, _ = run(args.scenario, args.mode, Path(args.out), gcs=args.gcs,
                    config=Path(args.config) if args.config else None, extra_bridge=extra,
                    figures=not args.no_figures, rate_hz=getattr(args, "rate", None),
                    extra_ctrl=extra_ctrl)
    except RunError as exc:
        print(f"x33-sitl: {exc}", file=sys.stderr)
        return exc.status
    except (ValueError, RuntimeError) as exc:  # every input error is a ValueError
        print(f"x33-sitl: {exc}", file=sys.stderr)
        return 2
    return rc


def _main(args: argparse.Namespace) -> int:
    print("x33-sitl main: scenario paper-fault-ftc, bridge (JSBSim) and controller as two"
          f" processes over MAVLink/UDP in lockstep -> {args.out}/")
    args.scenario, args.mode, args.gcs, args.config = "paper-fault-ftc", "lockstep", None, None
    args.no_figures = False
    return _run(args)


def _list(_: argparse.Namespace) -> int:
    """Print what can be named: scenarios, campaigns, sensor profiles, initial conditions."""
    import tomllib
    from importlib import resources

    from bridge.campaign.plan import shipped_campaigns
    from bridge.scenarios import initial_conditions, shipped_scenarios

    for title, package, names in (("scenarios (run --scenario NAME)", "bridge.scenarios",
                                   shipped_scenarios()),
                                  ("campaigns (campaign run NAME)", "bridge.campaign.shipped",
                                   shipped_campaigns())):
        print(title + ":")
        for n in names:
            raw = tomllib.loads((resources.files(package) / f"{n}.toml").read_text())
            text = " ".join(str(raw.get("description", "")).split())
            print(f"  {n:20s} {text[:76] + '...' if len(text) > 79 else text}")
    print("sensor profiles (--sensors NAME, sensors = NAME): " + ", ".join(profiles()))
    print("initial conditions (initial_condition = NAME): " + ", ".join(initial_conditions()))
    return 0


def version_text() -> str:
    import importlib.metadata

    import jsbsim

    from bridge.campaign.store import lock_hash

    try:
        pkg = importlib.metadata.version("x33ftc")
    except importlib.metadata.PackageNotFoundError:
        pkg = "unknown"
    return f"x33-sitl {pkg} (JSBSim {jsbsim.__version__}, lock {lock_hash()})"


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="x33-sitl", description=__doc__)
    ap.add_argument("--version", action="version", version=version_text())
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="list the shipped scenarios and campaigns, the sensor"
                                    " profiles and the initial conditions")
    p.set_defaults(func=_list)
    p = sub.add_parser("info", help="print the vehicle data derived from aircraft/x33")
    p.set_defaults(func=_info)
    p = sub.add_parser("experiment", help="run an experiment in-process")
    p.add_argument("name", choices=["paper", "faults", "delay-margin"],
                   help="which experiment (paper: Section 4; faults: each fault kind under"
                        " delta_N, delta_F and the reconfiguring controller, JSBSim;"
                        " delay-margin: the largest link delay each controller holds)")
    p.add_argument("--plant", choices=["rigid", "jsbsim", "both"], default="jsbsim")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--config", help="controller configuration (TOML)")
    p.add_argument("--rate", type=positive_arg, help="control rate [Hz] (default 250)")
    p.add_argument("--physics-ratio", type=count_arg, default=4,
                   help="physics steps per control frame (default 4)")
    p.add_argument("--duration", type=positive_arg, default=30.0, help="seconds per case")
    p.add_argument("--sensors", default="ideal", choices=profiles(),
                   help="JSBSim's sensor profile (aircraft/x33/sensors/; default ideal)")
    p.add_argument("--sensor-seed", type=SEED_ARG, default=0, help="the sensors' noise seed")
    p.add_argument("--dispersion", type=dispersion_arg, metavar="SCALE[:SEED]",
                   help="JSBSim: fly a plant dispersed from aircraft/x33 by SCALE times its"
                        " documented uncertainty, drawn from SEED (default: none)")
    p.add_argument("--no-actuator-limits", action="store_true",
                   help="rigid plant without position/rate limits (the paper's model)")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--fault", action="store_true",
                   help="delay-margin: fly the paper's fault (rft 50 %% at 10 s) in each case")
    p.add_argument("--criterion", choices=CRITERIA, default="actuators",
                   help="delay-margin: a delay is held when the attitude stays within 1 deg"
                        " after 5 s and (actuators, the default) the surfaces are at their"
                        " rate limit in under 1 %% of the last 10 s's surface-frames, no"
                        " limit cycle on the rate limits; attitude: the error alone")
    p.set_defaults(func=_experiment)
    p = sub.add_parser("run", help="SITL: bridge and controller as two processes over UDP")
    p.add_argument("--scenario", default="paper-fault-ftc",
                   help="shipped scenario name (paper-healthy, paper-fault-normal,"
                        " paper-fault-ftc) or a TOML file")
    p.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--gcs", help="ground station at HOST[:PORT] (port 14550 if omitted): the"
                                 " controller is a vehicle to it")
    p.add_argument("--gcs-bind", help="local address of the controller's ground-station"
                                      " socket (default 127.0.0.1:0)")
    p.add_argument("--sysid", type=SYSID_ARG, help="the vehicle's MAVLink system id (default 1)")
    p.add_argument("--telemetry-hz", type=positive_arg,
                   help="rate of the fast telemetry group [Hz] (default 10)")
    p.add_argument("--signing-passphrase-file",
                   help="MAVLink 2 signing on the ground-station link (key = SHA-256 of the"
                        " passphrase); every unsigned message is then refused but RADIO_STATUS")
    p.add_argument("--signing-allow-unsigned-reads", action="store_true",
                   help="with signing: let in unsigned parameter and mission reads (anyone"
                        " on the link can read the parameters)")
    p.add_argument("--spin-us", type=SPIN_ARG,
                   help="bridge: poll instead of blocking for up to N us of each wait"
                        " (default 2000; lockstep: the adaptive window's cap)")
    p.add_argument("--wait", choices=STRATEGIES,
                   help="lockstep, both processes: how to wait for the peer (adaptive, the"
                        " default; poll; block; yield: docs/sitl.md)")
    p.add_argument("--config", help="controller configuration (TOML); the scenario's"
                                    " [controller] overrides apply on top")
    p.add_argument("--rate", type=positive_arg, help="control rate [Hz] (default 250)")
    p.add_argument("--physics-ratio", type=count_arg, help="physics steps per frame (default 4)")
    p.add_argument("--duration", type=positive_arg, help="seconds (default: the scenario's)")
    p.add_argument("--link-timeout", type=positive_arg,
                   help="realtime: failsafe after this many seconds without a command")
    p.add_argument("--dispersion", type=dispersion_text, metavar="SCALE[:SEED]",
                   help="fly a plant dispersed from aircraft/x33 by SCALE times its documented"
                        " uncertainty, drawn from SEED (default: the scenario's, none)")
    p.add_argument("--nice", type=nice_arg,
                   help="both processes: run at this niceness where allowed (default -10)")
    p.add_argument("--rt-priority", type=rt_priority_arg,
                   help="realtime, both processes: SCHED_FIFO priority where allowed"
                        " (default 10; 0: the fair scheduler)")
    p.add_argument("--resend-timeout", type=positive_arg,
                   help="lockstep: resend a frame after this many seconds without answer")
    p.add_argument("--no-figures", action="store_true")
    p.set_defaults(func=_run)
    from bridge.campaign.commands import add_parser as add_campaign

    add_campaign(sub)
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
