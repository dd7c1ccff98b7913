"""``spraybench simulate``: the computed-torque closed loop on a built-in scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.simulate import POLICIES, SimConfig
from spraybench.studies.cli.common import (
    add_common,
    no_effect,
    options_for,
    positive_float,
    positive_int,
    print_json,
)

#: The defaults of the options: those of :class:`ocp.control.simulate.SimConfig`.
SIM = SimConfig()


def _limits(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--torque-limits must be six comma-separated numbers [N m], got {text!r}") from None
    if len(vals) != 6 or min(vals) <= 0:
        raise argparse.ArgumentTypeError(
            f"--torque-limits must be six positive numbers [N m], got {text!r}")
    return vals


def _radii(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--strata-boundaries must be comma-separated radii [m], got {text!r}") from None
    return vals


def write_timeseries(res: object, out: Path) -> Path:
    """Write ``timeseries.csv``: t, q, qd, q_ref, qd_ref, tau, e, ė (tau of the period)."""
    from spraybench.ocp.control.simulate import SimResult
    from spraybench.studies.io import write_csv

    if not isinstance(res, SimResult):
        raise TypeError("write_timeseries needs a SimResult")
    j = range(1, 7)
    header = (["t"] + [f"q{i}" for i in j] + [f"qd{i}" for i in j] + [f"q_ref{i}" for i in j]
              + [f"qd_ref{i}" for i in j] + [f"tau{i}" for i in j] + [f"e{i}" for i in j]
              + [f"edot{i}" for i in j] + ["updated"])
    tau = np.vstack([res.tau, res.tau[-1:]])
    upd = np.concatenate([res.updated, [0.0]])
    data = np.hstack([res.t[:, None], res.q, res.qd, res.q_ref, res.qd_ref, tau,
                      res.position_error, res.speed_error, upd[:, None]])
    return write_csv(out / "timeseries.csv", header, data.tolist())


def _check_combination(args: argparse.Namespace) -> None:
    """Options without effect in the given combination are errors; then resolve the defaults.

    Raises:
        InputError: ``--period`` without ``--policy period``, ``--strata-boundaries`` without
            ``--policy strata``, ``--substeps`` with ``--integrator cvodes``, ``--seed``
            without noise.
    """
    if args.period is not None and args.policy != "period":
        raise no_effect("simulate --period", f"with --policy {args.policy}",
                        "add --policy period or drop --period")
    if args.strata_boundaries is not None and args.policy != "strata":
        raise no_effect("simulate --strata-boundaries", f"with --policy {args.policy}",
                        "add --policy strata or drop --strata-boundaries")
    if args.substeps is not None and args.integrator == "cvodes":
        raise no_effect("simulate --substeps", "with --integrator cvodes (it chooses its own "
                        "steps)", "use --integrator rk4 or drop --substeps")
    if args.seed is not None and not (args.noise_q or args.noise_qd):
        raise no_effect("simulate --seed", "without --noise-q or --noise-qd",
                        "add measurement noise or drop --seed")
    args.period = SIM.period_s if args.period is None else args.period
    args.substeps = SIM.n_sub if args.substeps is None else args.substeps
    args.seed = SIM.seed if args.seed is None else args.seed


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run one closed-loop simulation."""
    from spraybench.models.paths.scenarios import reference_trajectory, scenario_names
    from spraybench.models.robot.model import Robot, load_robot
    from spraybench.models.robot.variants import with_payload
    from spraybench.ocp.control.simulate import SimConfig, Simulator
    from spraybench.studies.sweep.tasks import result_row

    if args.scenario not in scenario_names():
        raise InputError("simulate SCENARIO",
                         f"unknown scenario {args.scenario!r}; choose one of "
                         f"{', '.join(scenario_names())}")
    _check_combination(args)
    robot = load_robot(args.robot)
    plant = robot
    if args.payload:
        plant = Robot(with_payload(plant.params, args.payload))
    strata = None
    if args.strata_boundaries:
        from spraybench.ocp.control.strata import Strata, shoulder

        strata = Strata(tuple(args.strata_boundaries),
                        tuple(shoulder(robot).tolist()))  # type: ignore[arg-type]
    cfg = SimConfig(
        horizon_s=args.horizon, horizon_mode=args.horizon_mode, rate_hz=args.rate,
        n_sub=args.substeps, integrator=args.integrator, policy=args.policy,
        period_s=args.period, strata=strata, torque_limits=args.torque_limits,
        noise_q_rad=args.noise_q, noise_qd_rad_s=args.noise_qd, seed=args.seed,
        start_at_rest=not args.start_on_path,
        sample_and_hold=not args.continuous, mass_scale=args.mass_scale)
    traj = reference_trajectory(args.scenario, robot)
    with options_for({"rate_hz": "simulate --rate", "n_sub": "simulate --substeps"}):
        res = Simulator(robot, cfg, plant if plant is not robot else None).run(
            traj, duration_s=args.duration)
    m = res.metrics()
    m.update({k: v for k, v in result_row(res, args.scenario, robot).items() if k not in m})
    m["build_s"] = float(res.build_s)
    if args.out:
        from spraybench.studies.plots import simulation_figures

        out = Path(args.out)
        write_timeseries(res, out)
        figs = simulation_figures(res, out, args.scenario)
        m["files"] = ["timeseries.csv"] + [f for f, _ in figs]
    if args.json:
        print_json(m)
        return 0
    print(f"{args.scenario}: {m['steps']} steps of {1e3 / args.rate:g} ms, policy {args.policy}, "
          f"T = {args.horizon:g} s ({args.horizon_mode}), {m['model_updates']} model updates")
    print(f"  max |e| {m['max_position_error_rad']:.3e} rad, final |e| "
          f"{m['final_position_error_rad']:.3e} rad, max |ė| {m['max_speed_error_rad_s']:.3e} "
          "rad/s")
    print("  peak |tau| [N m]: " + " ".join(f"{x:.1f}" for x in m["peak_torque_Nm"]))
    print(f"  energy {m['energy_J']:.1f} J (positive mechanical work), wall {m['wall_s']:.3f} s "
          f"({m['real_time_factor']:.0f}x real time)")
    if args.out:
        print(f"  written to {args.out}: " + ", ".join(m["files"]))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register ``simulate``."""
    p = sub.add_parser(
        "simulate", help="computed-torque closed loop on a built-in scenario",
        description="Simulate the computed-torque controller with the minimum-energy law "
                    "u = 6/T²·e + 4/T·ė on the full nonlinear robot, from rest (as the seed), "
                    "along a built-in scenario: line, helix, parabola, teach-helix, "
                    "teach-plate.")
    p.add_argument("scenario", metavar="SCENARIO",
                   help="line | helix | parabola | teach-helix | teach-plate")
    p.add_argument("--horizon", type=positive_float("--horizon"), default=SIM.horizon_s,
                   metavar="T", help=f"time-to-go T of the law [s] (default {SIM.horizon_s:g})")
    p.add_argument("--horizon-mode", choices=("receding", "shrinking"), default=SIM.horizon_mode,
                   help="constant T, or T shrinking to the next knot (default "
                        f"{SIM.horizon_mode})")
    p.add_argument("--policy", choices=POLICIES, default=SIM.policy,
                   help=f"when J and k are recomputed (default {SIM.policy})")
    p.add_argument("--period", type=positive_float("--period"), default=None,
                   metavar="S", help="update period of the 'period' policy [s] (default "
                                     f"{SIM.period_s:g})")
    p.add_argument("--strata-boundaries", type=_radii, default=SIM.strata, metavar="R1,R2,…",
                   help="shell radii of the 'strata' policy [m], measured from the shoulder "
                        "(default: derived from trace J, see the chapter-4 study)")
    p.add_argument("--rate", type=positive_float("--rate"), default=SIM.rate_hz, metavar="HZ",
                   help=f"controller rate [Hz] (default {SIM.rate_hz:g})")
    p.add_argument("--substeps", type=positive_int("--substeps"), default=None,
                   metavar="N", help=f"RK4 sub-steps per controller period (default {SIM.n_sub})")
    p.add_argument("--integrator", choices=("rk4", "cvodes"), default=SIM.integrator)
    p.add_argument("--continuous", action="store_true",
                   help="ideal continuous controller instead of sample and hold")
    p.add_argument("--torque-limits", type=_limits, default=SIM.torque_limits,
                   metavar="T1,…,T6", help="symmetric actuator limits [N m]")
    p.add_argument("--payload", type=float, default=0.0, metavar="KG",
                   help="model mismatch: extra mass at the nozzle of the true robot [kg]")
    p.add_argument("--mass-scale", type=positive_float("--mass-scale"), default=SIM.mass_scale,
                   metavar="F", help="model mismatch: every link mass and inertia of the true "
                                     "robot = F × nominal (the controller keeps the nominal)")
    p.add_argument("--noise-q", "--noise-std-rad", dest="noise_q", type=float,
                   default=SIM.noise_q_rad, metavar="RAD",
                   help="std of the joint-position (joint-sensor) measurement noise [rad]")
    p.add_argument("--noise-qd", type=float, default=SIM.noise_qd_rad_s, metavar="RAD_S",
                   help="std of the joint-rate measurement noise [rad/s]")
    p.add_argument("--seed", type=int, default=None,
                   help=f"seed of the measurement noise (default {SIM.seed})")
    p.add_argument("--duration", type=positive_float("--duration"), default=None, metavar="S",
                   help="run length [s] (default: the scenario's; past its end the reference "
                        "holds its last sample)")
    p.add_argument("--start-on-path", action="store_true",
                   help="start on the reference instead of at rest")
    p.add_argument("--out", metavar="DIR", help="write timeseries.csv and PNG plots to DIR")
    add_common(p)
    p.set_defaults(func=cmd_simulate)
