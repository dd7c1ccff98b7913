"""The ``spraybench ocp paint`` subcommand: a painting path as an OCP (problem 2).

Solves the painting OCP of a scenario (the path constraints, free roll and free ramp-up) and
compares it with the scenario's reference through the computed-torque closed loop.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.paths.path_trajectory import DEFAULT_DT
from spraybench.models.paths.scenarios import SCENARIO_SPEED
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.paint.compare import compare_paint
from spraybench.ocp.paint.evaluate import DenseMotion
from spraybench.ocp.paint.problem import ENTRY_MODES, ROLL_MODES, describe_objective
from spraybench.ocp.paint.scenario import PAINT_SCENARIOS, PaintConfig
from spraybench.ocp.paint.solve import PaintResult, solve_paint
from spraybench.studies.cli.common import (
    add_common,
    keyword_default,
    no_effect,
    options_for,
    positive_float,
    print_json,
)
from spraybench.studies.cli.motion.ocp_options import (
    add_max_iter,
    add_solver_options,
    report_failure,
    torque_limits_arg,
)
from spraybench.studies.jobs.inputs import MotionInput, is_file_input, motion_input

#: Defaults of the options, from the dataclass that owns them.
PAINT_DEFAULTS = PaintConfig()


def _ramp_arg(text: str) -> str:
    """``free`` or a duration > 0 [s]."""
    if text.strip().lower() == "free":
        return "free"
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"--ramp-up must be 'free' or a duration > 0 [s], got "
                                         f"{text!r}")
    return text


def _ramp_text(ramp_up_s: float | None) -> str:
    """The ``--ramp-up`` text of a ramp-up duration: ``free`` for ``None``."""
    return "free" if ramp_up_s is None else f"{ramp_up_s:g}"


def _axis_tol_arg(text: str) -> float:
    """A gun-axis tolerance in (0, 90) deg."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not 0.0 < v < 90.0:
        raise argparse.ArgumentTypeError(f"--axis-tol must be in (0, 90) deg, got {text!r}")
    return v



def _scenario_arg(text: str) -> str:
    """A painting scenario's name or a job file (argparse's one-line error otherwise)."""
    if is_file_input(text) or text in PAINT_SCENARIOS:
        return text
    choices = ", ".join(repr(c) for c in PAINT_SCENARIOS)
    raise argparse.ArgumentTypeError(f"invalid choice: {text!r} (choose from {choices}, or a "
                                     "job file JOB.toml)")


def scenario_input(text: str, robot_file: str | None) -> MotionInput | None:
    """``None`` for a scenario name, the read job for a job file.

    Raises:
        InputError: an unknown scenario, or a file that is not a job.
    """
    if not is_file_input(text):
        if text not in PAINT_SCENARIOS:
            raise InputError("ocp paint SCENARIO", f"unknown scenario {text!r}; use one of "
                             f"{', '.join(PAINT_SCENARIOS)} or a job file (.toml)")
        return None
    given = motion_input(text, robot_file)
    if given.path is None:
        raise InputError("ocp paint SCENARIO", f"{text}: the painting OCP takes a job file "
                         "(.toml), whose part and process it paints with; for knots write a "
                         "job with [path] kind = \"knots\"")
    return given


def job_ocp(given: MotionInput, robot: Robot, cfg: PaintConfig, solver: str) -> PaintResult:
    """Solve the painting OCP along a job's raster, warm-started from its teach-in.

    Raises:
        InputError: the job's knots are not one smooth pass (a corner).
    """
    assert given.path is not None
    if given.path.polyline is None:
        raise InputError("ocp paint SCENARIO", "the painting OCP takes a raster or one smooth "
                         f"pass, not this path ({given.path.polyline_reason})")
    return solve_paint(given.name, robot, cfg, solver=solver,
                       reference=given.reference,  # type: ignore[arg-type]
                       path=given.path.polyline)


def write_ocp_trajectory(motion: DenseMotion, out: Path, dt: float) -> Path:
    """Write the OCP's motion as ``out/trajectory.csv`` at ``dt``, the gun on its passes."""
    from spraybench.studies.jobs.stages import StageMotion
    from spraybench.studies.motion_csv import write_motion_csv

    m = JointMotion("ocp", motion.t, motion.q, motion.qd, motion.qdd, tau=motion.motion.tau)
    resampled, on = StageMotion("ocp", m, motion.painting(), {}).resampled(dt)
    return write_motion_csv(out / "trajectory.csv", resampled, on)


def cmd_paint(args: argparse.Namespace) -> int:
    """Solve a painting OCP and compare it with the reference through the closed loop."""
    from spraybench.ocp.paint.phases import PhaseOptions

    if args.ramp_up is not None and args.on_path:
        raise no_effect("ocp paint --ramp-up", "with --on-path (no ramp-up)", "drop --ramp-up")
    given = scenario_input(args.scenario, args.robot)
    robot = load_robot(args.robot) if given is None else given.robot
    if given is not None and given.job is not None and args.speed is None:
        args.speed = given.job.process.speed_m_s
    text = _ramp_text(PAINT_DEFAULTS.phases.ramp_up_s) if args.ramp_up is None else args.ramp_up
    ramp = None if text == "free" else float(text)
    phases = PhaseOptions(step_s=args.step, ramp_up_s=ramp)
    cfg = PaintConfig(speed=args.speed, phases=phases, from_rest=not args.on_path,
                      roll=args.roll, entry=args.entry, axis_tol_deg=args.axis_tol,
                      torque_limits=args.torque_limits,
                      solver_options=SolverOptions(max_iter=args.max_iter))
    try:
        with options_for({"solver": "ocp paint --solver", "step_s": "ocp paint --step"}):
            if given is None:
                cmp = compare_paint(args.scenario, robot, cfg, solver=args.solver,
                                    closed_loop=not args.no_compare)
            else:
                cmp = compare_paint(given.name, robot, cfg, solver=args.solver,
                                    closed_loop=not args.no_compare,
                                    result=job_ocp(given, robot, cfg, args.solver))
    except SolveFailed as err:
        return report_failure(err, args.json, args.max_iter)
    rep = cmp.summary()
    if args.out is not None:
        rep["files"] = [write_ocp_trajectory(cmp.ocp.motion, Path(args.out), args.dt).name]
    if args.json:
        print_json(rep)
        return 0
    print(f"painting OCP '{args.scenario}': {rep['N']} intervals, S = {rep['speed_m_s']:g} m/s, "
          f"roll {rep['roll']}, ramp-up {rep['ramp_up_s']:.3f} s "
          f"({'free' if ramp is None else 'fixed'}), objective {describe_objective(cfg)}")
    print(f"  {rep['solver']}: {rep['status']} in {rep['iterations']} iterations, "
          f"{rep['wall_s']:.3f} s (build {rep['build_s']:.2f} s)")
    rows = [("OCP", rep)] + ([("closed loop", rep["closed_loop"])] if "closed_loop" in rep
                             else [])
    print(f"  {'':<12} {'energy J':>10} {'∫τᵀτ':>11} {'path mm':>9} {'speed %':>8} "
          f"{'axis deg':>9}  peak |tau| N m")
    for name, r in rows:
        print(f"  {name:<12} {r['energy_J']:10.4g} {r['effort_N2m2s']:11.5g} "
              f"{r['max_path_error_m'] * 1e3:9.3g} {r['speed_error_rel'] * 100:8.3g} "
              f"{r['max_orientation_error_deg']:9.3g}  "
              + " ".join(f"{v:.4g}" for v in r["peak_torque_Nm"]))
    if args.out is not None:
        print(f"  written to {args.out}: trajectory.csv")
    return 0



def register_paint(ocp_sub: argparse._SubParsersAction) -> None:
    """The ``ocp paint`` parser."""
    cfg = PAINT_DEFAULTS
    low, high = cfg.phases.ramp_bounds_s
    p = ocp_sub.add_parser(
        "paint", help="problem 2: a painting path as an OCP (path constraints, free roll, free "
                      "ramp-up)",
        description="From rest at the reference's q_d(0): a ramp-up with the gun off (free "
                    "duration), then the spray spot on the path at the standoff, the gun axis "
                    "along the surface normal within a tolerance, the roll about the gun axis "
                    "free and the spot speed constant; on a raster the turnarounds between "
                    f"passes are free too. Minimises {describe_objective(cfg)} over the whole "
                    "motion and compares with the scenario's reference (IK of the curve or the "
                    "cubic teach-in) run through the computed-torque closed loop. Every error is "
                    "measured with the robot's own FK on a 1 ms reconstruction.")
    p.add_argument("scenario", metavar="SCENARIO", type=_scenario_arg,
                   help="one of " + ", ".join(PAINT_SCENARIOS) + ", or a job file (.toml) "
                        "(a raster on its part, flat or curved, or its knot file as one "
                        "smooth pass; its teach-in is the reference)")
    add_solver_options(p, keyword_default(compare_paint, "solver"))
    p.add_argument("--speed", type=positive_float("--speed"), default=cfg.speed,
                   help=f"spot speed S [m/s] (default: the scenario's, {SCENARIO_SPEED:g})")
    p.add_argument("--roll", choices=ROLL_MODES, default=cfg.roll,
                   help="free: the roll about the gun axis is the optimiser's (default); path: "
                        "the path frame's roll, as the reference")
    p.add_argument("--entry", choices=ENTRY_MODES, default=cfg.entry,
                   help="state: the segment entry's spot velocity and acceleration are the "
                        "constant-speed motion's (default); speed: only its spot speed (the "
                        "form fatrop solves, docs/ocp.md)")
    p.add_argument("--ramp-up", default=None, metavar="SECONDS", type=_ramp_arg,
                   help=f"ramp-up duration [s], or 'free' (default "
                        f"{_ramp_text(cfg.phases.ramp_up_s)}, bounds {low:g}-{high:g} s)")
    p.add_argument("--on-path", action="store_true",
                   help="start on the path at speed (the reference's state) instead of from "
                        "rest with a ramp-up")
    p.add_argument("--axis-tol", type=_axis_tol_arg, default=cfg.axis_tol_deg, metavar="DEG",
                   help=f"gun-axis tolerance about the surface normal [deg] (default "
                        f"{cfg.axis_tol_deg:g})")
    p.add_argument("--step", type=positive_float("--step"), default=cfg.phases.step_s,
                   help=f"target interval length on the painting segments [s] (default "
                        f"{cfg.phases.step_s:g})")
    p.add_argument("--torque-limits", type=torque_limits_arg, default=cfg.torque_limits,
                   metavar="LIMITS", help="|τ| limits: 'none' (default), one number or six [N m]")
    p.add_argument("--no-compare", action="store_true",
                   help="skip the closed-loop comparison")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the OCP's motion as DIR/trajectory.csv")
    p.add_argument("--dt", type=positive_float("--dt"), default=DEFAULT_DT, metavar="DT",
                   help=f"sample interval of trajectory.csv [s] (default {DEFAULT_DT:g})")
    add_max_iter(p)
    add_common(p)
    p.set_defaults(func=cmd_paint)




__all__ = ["cmd_paint", "job_ocp", "register_paint", "scenario_input", "write_ocp_trajectory"]
