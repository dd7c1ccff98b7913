"""Path subcommands: ``path`` (IK along a seed curve) and ``teach`` (teach-in through knots).

Both write ``trajectory.csv`` into ``--out DIR`` (atomically) with the header ``t``,
``q1..q6``, ``qd1..qd6``, ``qdd1..qdd6`` [s, rad, rad/s, rad/s²], one row per sample every
``--dt`` (and the end time), and print a summary, or one JSON object with ``--json``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.branch_choice import BRANCH_RULE
from spraybench.models.paths.knots import KnotSet, read_knots
from spraybench.models.paths.path_trajectory import (
    DEFAULT_DT,
    IKOptions,
    PathTrajectoryOptions,
    path_trajectory_and_branch,
)
from spraybench.models.paths.scenarios import (
    SCENARIO_SPEED,
    SCENARIOS,
    get_scenario,
    paint_path,
    scenario_knots,
)
from spraybench.models.paths.teach import SCHEMES, TeachOptions, teach_trajectory
from spraybench.models.paths.trajectory_info import path_info
from spraybench.models.robot.ik import BranchChoice, parse_branch_choice
from spraybench.models.robot.limits import check_motion_limits
from spraybench.models.trajectory import JointMotion
from spraybench.studies.cli.common import add_common, options_for, positive_float, print_json
from spraybench.studies.cli.model.robot_cmd import add_ik_method, robot_for
from spraybench.studies.motion_csv import MOTION_COLUMNS, write_motion_csv

PATH_SCENARIOS = tuple(s.name for s in SCENARIOS if s.kind == "path")
TEACH_SCENARIOS = tuple(s.name for s in SCENARIOS if s.kind == "teach")
TRAJECTORY_HEADER = list(MOTION_COLUMNS)
#: The IK options' default branch choice (``"auto"``), read from the dataclass.
DEFAULT_BRANCH_CHOICE: BranchChoice = IKOptions().branch
#: ``--branch`` help, shared by both commands.
BRANCH_HELP = (f"IK branch such as front/elbow-/wrist+ (or 0,-1,1), or {BRANCH_RULE}; the JSON "
               "says which (branch, branch_rule, branches_tried)")
STRICT_LIMITS_HELP = ("fail (exit 2) instead of warning when the trajectory exceeds the robot "
                      "file's max_speed_deg_s or max_torque_Nm")


def branch_arg(text: str) -> BranchChoice:
    """An argparse type: ``auto`` or a branch label such as ``front/elbow-/wrist+``."""
    try:
        return parse_branch_choice(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def nonnegative_float(name: str) -> Any:
    """An argparse type: a finite float >= 0, with a one-line error naming the option."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value) or value < 0.0:
            raise argparse.ArgumentTypeError(f"{name} must be a finite number >= 0, got {text}")
        return value

    return parse


def write_trajectory_csv(out_dir: str | Path, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                         qdd: np.ndarray) -> Path:
    """Write ``trajectory.csv`` atomically into ``out_dir``."""
    return write_motion_csv(Path(out_dir) / "trajectory.csv", JointMotion("path", t, q, qd, qdd))


def cmd_path(args: argparse.Namespace) -> int:
    """IK trajectory along a seed curve at constant spot speed."""
    robot = robot_for(args)
    sc = get_scenario(args.scenario)
    opt = PathTrajectoryOptions(speed=args.speed, dt=args.dt,
                                branch=args.branch if args.branch is not None else sc.branch,
                                standoff=args.standoff)
    with options_for({"dt": "path --dt"}):
        tr, selection = path_trajectory_and_branch(robot, paint_path(sc.name), opt)
    check_motion_limits(robot, tr.t, tr.q, tr.qd, tr.qdd, strict=args.strict_limits,
                        where=f"path {sc.name}")
    m = path_info(tr)
    csv = None
    if args.out:
        t = tr.t
        csv = write_trajectory_csv(args.out, t, tr.q, tr.qd, tr.qdd)
    summary = {
        "scenario": sc.name,
        "arc_length_m": m.arc_length_m,
        "duration_s": m.duration_s,
        "speed_m_s": m.speed_m_s,
        "dt_s": m.dt_s,
        "samples": int(tr.t.size),
        **selection.summary(),
        "standoff_m": m.standoff_m,
        "tool_length_m": m.tool_length_m,
        "min_abs_sin_q5": m.min_abs_sin_q5,
        "s_at_min_abs_sin_q5_m": m.s_at_min_abs_sin_q5_m,
        "min_abs_sin_q3": m.min_abs_sin_q3,
        "max_cond_jacobian": m.max_cond_jacobian,
        "s_at_max_cond_m": m.s_at_max_cond_m,
        "max_abs_qd_rad_s": float(np.abs(tr.qd).max()),
        "max_abs_qdd_rad_s2": float(np.abs(tr.qdd).max()),
        "trajectory_csv": str(csv) if csv else None,
    }
    if args.json:
        print_json(summary)
        return 0
    print(f"{sc.name}: arc length {m.arc_length_m:.6f} m, {m.duration_s:.4f} s at "
          f"{m.speed_m_s:g} m/s, {tr.t.size} samples, branch {m.branch}")
    print(f"  min |sin q5| {m.min_abs_sin_q5:.4f} at s = {m.s_at_min_abs_sin_q5_m:.3f} m, "
          f"max cond(J) {m.max_cond_jacobian:.3f} at s = {m.s_at_max_cond_m:.3f} m")
    if csv:
        print(f"  wrote {csv}")
    return 0


def _knots(arg: str) -> KnotSet:
    p = Path(arg)
    if p.exists() or arg not in TEACH_SCENARIOS:
        try:
            return read_knots(p)
        except InputError as e:
            if e.reason == "knot file not found":
                raise InputError(e.where, f"knot file not found (built-in knot sets: "
                                          f"{', '.join(TEACH_SCENARIOS)})") from e
            raise
    return scenario_knots(arg)


def cmd_teach(args: argparse.Namespace) -> int:
    """Teach-in trajectory through knots."""
    robot = robot_for(args)
    knots = _knots(args.knots)
    branch = args.branch
    if branch is None:
        branch = get_scenario(args.knots).branch if args.knots in TEACH_SCENARIOS else None
    with options_for({"dt": "teach --dt"}):
        taught = teach_trajectory(robot, knots, TeachOptions(
            speed=args.speed, total_time=args.time, dt=args.dt, scheme=args.scheme,
            standoff=args.standoff, branch=DEFAULT_BRANCH_CHOICE if branch is None else branch))
        t = taught.time_grid(args.dt)
    if taught.selection is None:  # pragma: no cover - teach_trajectory always sets it
        raise InputError("teach", "the trajectory does not say its branch")
    q, qd, qdd = taught.sample(t)
    check_motion_limits(robot, t, q, qd, qdd, strict=args.strict_limits, where="teach")
    csv = write_trajectory_csv(args.out, t, q, qd, qdd) if args.out else None
    s5 = np.abs(np.sin(q[:, 4]))
    cond = np.linalg.cond(robot.jacobian(q))
    summary = {
        "knots": str(knots.label()),
        "knot_count": len(knots),
        "duration_s": taught.duration,
        "path_length_m": taught.path_length,
        "speed_m_s": taught.path_length / taught.duration,
        "knot_times_s": taught.knot_times,
        "max_junction_jump": taught.junction_jumps(),
        "scheme": taught.options.scheme,
        **taught.selection.summary(),
        "dt_s": args.dt,
        "samples": int(t.size),
        "min_abs_sin_q5": float(s5.min()),
        "max_cond_jacobian": float(cond.max()),
        "max_abs_qd_rad_s": float(np.abs(qd).max()),
        "max_abs_qdd_rad_s2": float(np.abs(qdd).max()),
        "trajectory_csv": str(csv) if csv else None,
    }
    if args.json:
        print_json(summary)
        return 0
    jj = summary["max_junction_jump"]
    print(f"{knots.label()}: {len(knots)} knots, chord length {taught.path_length:.6f} m, "
          f"{taught.duration:.4f} s, scheme {taught.options.scheme}, branch "
          f"{taught.branch.label}")
    print(f"  junction jumps: position {jj['position']:.2e} rad, velocity "
          f"{jj['velocity']:.2e} rad/s, acceleration {jj['acceleration']:.2e} rad/s^2")
    print(f"  min |sin q5| {summary['min_abs_sin_q5']:.4f}, max cond(J) "
          f"{summary['max_cond_jacobian']:.3f}")
    if csv:
        print(f"  wrote {csv}")
    return 0


def _add_ik_tail(p: argparse.ArgumentParser, branch_default: str, func: Any) -> None:
    """The options ``path`` and ``teach`` share: branch, standoff, output, limits, IK method."""
    p.add_argument("--branch", type=branch_arg, default=None,
                   help=f"{BRANCH_HELP} (default: {branch_default})")
    p.add_argument("--standoff", type=nonnegative_float("--standoff"), default=None,
                   metavar="M", help="nozzle-to-surface distance [m] (default: the robot's)")
    p.add_argument("--out", metavar="DIR", default=None, help="write DIR/trajectory.csv")
    p.add_argument("--strict-limits", action="store_true", help=STRICT_LIMITS_HELP)
    add_ik_method(p)
    add_common(p)
    p.set_defaults(func=func)


def register(sub: argparse._SubParsersAction) -> None:
    """Register the ``path`` and ``teach`` subcommands."""
    p = sub.add_parser(
        "path", help="joint trajectory along a seed curve (line, helix, parabola)",
        description="IK along a seed curve with the spray spot at constant speed, on one IK "
                    "branch; joint rates by J^-1 V. Prints the arc length, the duration and the "
                    "singularity margins; --out writes trajectory.csv.")
    p.add_argument("scenario", choices=PATH_SCENARIOS, help="the curve")
    p.add_argument("--speed", type=positive_float("--speed"), default=SCENARIO_SPEED,
                   metavar="S", help=f"spot speed [m/s] (default {SCENARIO_SPEED:g})")
    p.add_argument("--dt", type=positive_float("--dt"), default=DEFAULT_DT, metavar="DT",
                   help=f"sample interval [s] (default {DEFAULT_DT:g})")
    _add_ik_tail(p, "the scenario's own branch, the one the report uses", cmd_path)

    p = sub.add_parser(
        "teach", help="teach-in trajectory through knots (overlapped cubics)",
        description="Teach-in with off-line planning: IK at every knot, chord-length timing "
                    "by --speed or --time, overlapped cubics (C2) or a C2 spline in joint "
                    "space. --knots takes a CSV file (header x,y,z,tx,ty,tz,nx,ny,nz) or a "
                    f"built-in set ({', '.join(TEACH_SCENARIOS)}).")
    p.add_argument("--knots", required=True, metavar="FILE", help="knot CSV file or built-in "
                                                                   "name")
    timing = p.add_mutually_exclusive_group(required=True)
    timing.add_argument("--speed", type=positive_float("--speed"), default=None, metavar="S",
                        help="average speed over the chord length [m/s] (5.16)")
    timing.add_argument("--time", type=positive_float("--time"), default=None, metavar="T",
                        help="total task time [s] (5.15)")
    p.add_argument("--dt", type=positive_float("--dt"), default=DEFAULT_DT, metavar="DT",
                   help=f"sample interval of trajectory.csv [s] (default {DEFAULT_DT:g})")
    p.add_argument("--scheme", choices=SCHEMES, default=SCHEMES[0],
                   help="joint-space interpolation (default: overlapped)")
    _add_ik_tail(p, f"{DEFAULT_BRANCH_CHOICE} for a knot file; a built-in set keeps its own "
                    "branch, the one the report uses", cmd_teach)
