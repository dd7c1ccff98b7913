"""``spraybench simulate``: the computed-torque closed loop on a built-in scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.path_trajectory import DEFAULT_DT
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


def write_trajectory(res: object, robot: object, out: Path, dt: float, given: object = None
                     ) -> Path:
    """Write ``trajectory.csv`` of a closed-loop run, sampled at ``dt`` (:mod:`studies.motion_csv`).

    The gun state is the input file's (a job's passes, a trajectory's ``gun_on``), else on.
    """
    from spraybench.studies.jobs.inputs import MotionInput
    from spraybench.studies.jobs.stages import StageMotion, simulated_motion
    from spraybench.studies.motion_csv import write_motion_csv

    motion = simulated_motion(robot, res)  # type: ignore[arg-type]
    on = (given.gun_on(motion.t) if isinstance(given, MotionInput)
          else np.ones(motion.t.size, bool))
    resampled, gun = StageMotion("closed_loop", motion, on, {}).resampled(dt)
    return write_motion_csv(out / "trajectory.csv", resampled, gun)


class _Given(argparse.Action):
    """Store the value and record that the option was given (the job's defaults yield)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        namespace.given = {*getattr(namespace, "given", set()), self.dest}


#: The options a job's ``[controller]`` sets (option dest -> ControllerSpec field).
JOB_CONTROLLER = {"horizon": "horizon_s", "horizon_mode": "horizon_mode", "rate": "rate_hz",
                  "policy": "policy", "period": "period_s"}


def job_controller(args: argparse.Namespace, job: object) -> None:
    """With a job file, its ``[controller]`` gives the options the command line does not."""
    controller = getattr(job, "controller", None)
    if controller is None:
        return
    given: set[str] = getattr(args, "given", set())
    for dest, name in JOB_CONTROLLER.items():
        if dest not in given and not (dest == "period" and args.policy != "period"):
            setattr(args, dest, getattr(controller, name))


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
    from spraybench.models.robot.model import Robot, load_robot
    from spraybench.models.robot.variants import with_payload, without_drives
    from spraybench.ocp.control.simulate import SimConfig, Simulator
    from spraybench.studies.cli.motion.ocp_cmd import reference_for, reference_names
    from spraybench.studies.jobs.inputs import is_file_input, motion_input
    from spraybench.studies.sweep.tasks import result_row

    given = motion_input(args.scenario, args.robot) if is_file_input(args.scenario) else None
    if given is None and args.scenario not in reference_names():
        raise InputError("simulate SCENARIO",
                         f"unknown scenario {args.scenario!r}; choose one of "
                         f"{', '.join(reference_names())}, or give a job, knot or trajectory "
                         "file")
    if given is not None:
        job_controller(args, given.job)
    _check_combination(args)
    robot = load_robot(args.robot) if given is None else given.robot
    plant = robot
    if args.payload:
        plant = Robot(with_payload(plant.params, args.payload))
    if args.unmodelled_drives:  # the controller's model without the plant's drives
        robot = Robot(without_drives(robot.params))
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
    # "quintic" is in joint space: it needs no IK
    traj = reference_for(args.scenario, robot) if given is None else given.reference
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
        write_trajectory(res, robot, out, args.dt, given)
        figs = simulation_figures(res, out, Path(args.scenario).stem)
        m["files"] = ["timeseries.csv", "trajectory.csv"] + [f for f, _ in figs]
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
                    "teach-plate, or the joint-space quintic of 'ocp transfer' (no IK: any "
                    "robot).")
    p.add_argument("scenario", metavar="SCENARIO",
                   help="line | helix | parabola | teach-helix | teach-plate | quintic, or a "
                        "job file (.toml: its raster or knots, taught; its [controller] gives "
                        "the options not given here), a knot CSV (taught at 0.5 m/s) or a "
                        "trajectory.csv (replayed as the reference)")
    p.add_argument("--horizon", action=_Given, type=positive_float("--horizon"),
                   default=SIM.horizon_s,
                   metavar="T", help=f"time-to-go T of the law [s] (default {SIM.horizon_s:g})")
    p.add_argument("--horizon-mode", action=_Given, choices=("receding", "shrinking"),
                   default=SIM.horizon_mode,
                   help="constant T, or T shrinking to the next knot (default "
                        f"{SIM.horizon_mode})")
    p.add_argument("--policy", action=_Given, choices=POLICIES, default=SIM.policy,
                   help=f"when J and k are recomputed (default {SIM.policy})")
    p.add_argument("--period", action=_Given, type=positive_float("--period"), default=None,
                   metavar="S", help="update period of the 'period' policy [s] (default "
                                     f"{SIM.period_s:g})")
    p.add_argument("--strata-boundaries", type=_radii, default=SIM.strata, metavar="R1,R2,…",
                   help="shell radii of the 'strata' policy [m], measured from the shoulder "
                        "(default: derived from trace J, see the chapter-4 study)")
    p.add_argument("--rate", action=_Given, type=positive_float("--rate"), default=SIM.rate_hz,
                   metavar="HZ",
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
    p.add_argument("--unmodelled-drives", action="store_true",
                   help="model mismatch: the controller's model leaves out the robot file's "
                        "drives (armature, friction); the true robot keeps them")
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
    p.add_argument("--dt", type=positive_float("--dt"), default=DEFAULT_DT, metavar="DT",
                   help=f"sample interval of trajectory.csv [s] (default {DEFAULT_DT:g})")
    p.add_argument("--out", metavar="DIR",
                   help="write timeseries.csv, trajectory.csv and PNG plots to DIR")
    add_common(p)
    p.set_defaults(func=cmd_simulate)
