"""The ``spraybench ocp`` command group: full nonlinear optimal control of the robot.

``ocp transfer`` solves problem 1 (from rest at q_d(0) onto the reference at T) and compares
it with the law on the same index; ``ocp paint SCENARIO`` solves problem 2 (a painting path
with the path constraints, free roll and free ramp-up) and compares it with the scenario's
reference through the computed-torque closed loop; ``ocp mpc`` runs problem 3 (receding
horizon) offline.

A failed solve prints its status and the largest violated constraint (name, stage, time),
as JSON too with ``--json``, and exits 3; contradictory inputs exit 2 before any solve.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from spraybench.models.exceptions import SolveFailed
from spraybench.models.robot.model import load_robot
from spraybench.ocp.nlp.problem import FORMS, HOLDS, OBJECTIVES
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.transcription import TRANSCRIPTIONS, TranscriptionOptions
from spraybench.ocp.robot.law_transfer import HOLD_MARGIN, LIMIT_FRACTION
from spraybench.ocp.robot.mpc import MPCConfig
from spraybench.ocp.robot.transfer import (
    TAU_STARTS,
    TransferConfig,
    binding_torque_limits,
    default_reference,
    law_motion,
    motion_trajectory,
    solve_transfer,
    transfer_problem,
)
from spraybench.studies.cli.common import (
    add_common,
    field_default,
    keyword_default,
    options_for,
    positive_float,
    positive_int,
    print_json,
)
from spraybench.studies.cli.motion.ocp_options import (
    add_max_iter,
    add_solver_options,
    rate_limits_arg,
    report_failure,
    torque_limits_arg,
)
from spraybench.studies.cli.motion.ocp_paint_cmd import cmd_paint, register_paint


def reference_for(name: str, robot: Any) -> Any:
    """The joint reference: the default quintic or a scenario's (:mod:`models.paths.scenarios`)."""
    if name == "quintic":
        return default_reference()
    from spraybench.models.paths.scenarios import reference_trajectory

    return reference_trajectory(name, robot)


def reference_names() -> tuple[str, ...]:
    """``quintic`` and the scenario names."""
    from spraybench.models.paths.scenarios import scenario_names

    return ("quintic", *scenario_names())


def transfer_config(args: argparse.Namespace, robot: Any) -> TransferConfig:
    """The :class:`TransferConfig` of the command-line options (``binding`` resolved)."""
    inside = {"auto": args.objective != "u", "on": True, "off": False}[args.inside]
    trans = TranscriptionOptions(method=args.transcription, codegen=args.codegen,
                                 path_inside=inside)
    cfg = TransferConfig(horizon_s=args.horizon, intervals=args.N, objective=args.objective,
                         dynamics=args.dynamics, hold=args.hold, transcription=trans,
                         rate_limits=args.rate_limits, torque_limits=None)
    limits = args.torque_limits
    if isinstance(limits, str):  # "binding": from the law's peaks on this very problem
        problem = transfer_problem(robot, reference_for(args.reference, robot), cfg)
        law = motion_trajectory(problem, law_motion(problem), "law")
        limits = binding_torque_limits(problem, law)
    return replace(cfg, torque_limits=limits)


def cmd_transfer(args: argparse.Namespace) -> int:
    """Solve the terminal transfer and compare it with the law."""
    robot = load_robot(args.robot)
    starts = tuple(args.starts) if args.starts else None
    try:
        with options_for({"intervals": "ocp transfer --N"}):
            cfg = transfer_config(args, robot)
            res = solve_transfer(robot, reference_for(args.reference, robot), cfg,
                                 solver=args.solver,
                                 solver_options=SolverOptions(max_iter=args.max_iter),
                                 starts=starts)
    except SolveFailed as err:
        return report_failure(err, args.json, args.max_iter)
    rep = res.summary()
    if args.json:
        print_json(rep)
        return 0
    b = res.best
    print(f"terminal transfer '{rep['reference']}': rest at q_d(0) -> (q_d(T), qd_d(T)), "
          f"T = {rep['horizon_s']:g} s, N = {rep['N']}, {rep['transcription']}, "
          f"{rep['dynamics']} form ({rep['hold']}), objective {rep['objective']}")
    print(f"  {b.solver}: {rep['status']} in {b.iterations} iterations, {b.wall_s:.3f} s "
          f"(build {rep['build_s']:.2f} s); largest violation {b.max_violation.relative:.2g} "
          f"({b.max_violation.constraint})")
    print(f"  energy  OCP {rep['energy_ocp']:.10g}   law {rep['energy_law']:.10g}   "
          f"ratio {rep['energy_ratio_ocp_over_law']:.8f}"
          + ("" if rep["law_feasible"] else "   (the law violates the limits)"))
    tl = rep["torque_limits_Nm"]
    print("  peak |tau| [N m]   " + "  ".join(f"j{i + 1}" + " " * 7 for i in range(6)))
    print("    OCP            " + "  ".join(f"{v:9.4g}" for v in rep["peak_torque_ocp_Nm"]))
    print("    law            " + "  ".join(f"{v:9.4g}" for v in rep["peak_torque_law_Nm"]))
    if tl is not None:
        print("    limit          " + "  ".join(f"{v:9.4g}" for v in tl))
    fo, fl = rep["final_error_ocp"], rep["final_error_law"]
    print(f"  final error  OCP {fo['position_rad']:.2g} rad, {fo['rate_rad_s']:.2g} rad/s;  "
          f"law {fl['position_rad']:.2g} rad, {fl['rate_rad_s']:.2g} rad/s")
    if "starts" in rep:
        print(f"  starts (spread {rep['spread_pct']:.3g} %):")
        for s in rep["starts"]:
            print(f"    {s['start']:<10} {s['status']:<20} {s['objective']:.10g}  "
                  f"{s['iterations']:4d} it  {s['wall_s']:.3f} s")
    if "fatrop_structure" in rep:
        fs = rep["fatrop_structure"]
        print(f"  fatrop structure: N = {fs['N']}, nx = {fs['nx_first']}, nu = {fs['nu_first']} "
              f"({'detected' if fs['detected'] else 'NOT the stage structure'})")
    return 0


def cmd_mpc(args: argparse.Namespace) -> int:
    """Run the receding-horizon NMPC and the law with the same fixed time-to-go."""
    from spraybench.ocp.robot.mpc import binding_limits_for_run, receding_law, run_mpc

    robot = load_robot(args.robot)
    ref = default_reference()
    limits = args.torque_limits
    if isinstance(limits, str):
        limits = binding_limits_for_run(robot, ref, args.horizon, args.duration)
    cfg = MPCConfig(horizon_s=args.horizon, intervals=args.N, duration_s=args.duration,
                    torque_limits=limits, solver=args.solver)
    with options_for({"intervals": "ocp mpc --N", "duration_s": "ocp mpc --duration"}):
        rep = run_mpc(robot, ref, cfg).summary()
    law = receding_law(robot, ref, horizon_s=args.horizon, duration_s=args.duration,
                       torque_limits=limits)
    rep["status"] = "success"
    rep["law"] = {k: v for k, v in law.items() if k not in ("t", "e", "tau", "u")}
    rep["torque_limits_Nm"] = limits
    if args.json:
        print_json(rep)
        return 0
    print(f"receding horizon over {args.duration:g} s of '{ref.name}': T = {args.horizon:g} s, "
          f"re-planned every {rep['period_s'] * 1e3:g} ms with {args.solver}")
    print(f"  NMPC  {rep['solves']} solves, {rep['time_per_solve_mean_s'] * 1e3:.2f} ms mean, "
          f"{rep['time_per_solve_max_s'] * 1e3:.2f} ms max, {rep['iterations_mean']:.1f} it "
          "mean")
    for name, r in (("NMPC", rep), ("law ", rep["law"])):
        print(f"  {name}  max |e| {r['max_tracking_error_rad']:.4g} rad, final |e| "
              f"{r['final_tracking_error_rad']:.3g} rad, ∫uᵀu {r['energy_u']:.6g}, peak |tau| "
              + " ".join(f"{v:.4g}" for v in r["peak_torque_Nm"])
              + f", limit excess {r['max_torque_limit_excess_Nm']:.3g} N m")
    return 0


#: Defaults of the options, from the dataclasses and functions that own them.
TRANSFER_DEFAULTS = TransferConfig()
MPC_DEFAULTS = MPCConfig()
#: The transfer objectives without a motor model (``electrical`` needs one).
CLI_OBJECTIVES: tuple[str, ...] = tuple(o for o in OBJECTIVES if o != "electrical")


def _register_transfer(ocp_sub: argparse._SubParsersAction) -> None:
    """The ``ocp transfer`` parser."""
    cfg = TRANSFER_DEFAULTS
    method = field_default(TranscriptionOptions, "method")
    rate = float(field_default(TransferConfig, "rate_limits")[0])
    p = ocp_sub.add_parser(
        "transfer", help="problem 1: from rest at q_d(0) onto the reference at time T",
        description="The seed's start-up: the robot rests at q_d(0) while the reference moves. "
                    "Solve the transfer to (q_d(T), qd_d(T)) as an OCP on the full nonlinear "
                    "robot, warm-started from the law's closed loop (shrinking horizon), and "
                    "compare energy, peak torques and final error with the law on the same "
                    "index. The OCP's cost is never above the law's when the law is feasible.")
    p.add_argument("--objective", choices=CLI_OBJECTIVES, default=cfg.objective,
                   help="u: the seed's index (4.8), ∫uᵀu with u = qdd − qdd_d; tau: ∫τᵀτ "
                        f"(multi-start, non-convex). Default {cfg.objective}")
    add_solver_options(p, keyword_default(solve_transfer, "solver"))
    p.add_argument("--reference", choices=reference_names(), default="quintic",
                   help="joint reference: the default quintic (painting-like speeds) or a "
                        "scenario's (IK of its path or teach-in)")
    p.add_argument("--N", type=positive_int("--N"), default=cfg.intervals,
                   help=f"number of intervals (default {cfg.intervals})")
    p.add_argument("--horizon", type=positive_float("--horizon"), default=cfg.horizon_s,
                   metavar="T", help=f"transfer time T [s] (default {cfg.horizon_s:g})")
    p.add_argument("--transcription", choices=tuple(TRANSCRIPTIONS),
                   default=method, help=f"default {method} (RK4)")
    p.add_argument("--dynamics", choices=FORMS, default=cfg.dynamics,
                   help="inverse: u the control, τ = RNEA (default); forward: τ the control, "
                        "qdd = ABA")
    p.add_argument("--hold", choices=tuple(sorted(HOLDS)), default=cfg.hold,
                   help="control piecewise linear (foh, default) or constant (zoh)")
    p.add_argument("--torque-limits", type=torque_limits_arg, default=cfg.torque_limits,
                   metavar="LIMITS",
                   help=f"|τ| limits: 'none' (default), 'binding' ({LIMIT_FRACTION:g} of the "
                        f"law's peaks, never below {HOLD_MARGIN:g}x the holding torque), one "
                        "number or six [N m]")
    p.add_argument("--rate-limits", type=rate_limits_arg,
                   default=field_default(TransferConfig, "rate_limits"), metavar="LIMITS",
                   help=f"|qd| limits: 'none', one number or six [rad/s] (default {rate:g})")
    p.add_argument("--starts", nargs="+", choices=TAU_STARTS, default=None,
                   help="initial guesses (default: law for u; all for tau)")
    p.add_argument("--inside", choices=("auto", "on", "off"), default="auto",
                   help="also impose the limits inside each interval (midpoint or collocation "
                        "points); auto: for tau only (default)")
    p.add_argument("--codegen", action="store_true",
                   help="compile the stage functions to C (slow build, faster solve)")
    add_max_iter(p)
    add_common(p)
    p.set_defaults(func=cmd_transfer)


def _register_mpc(ocp_sub: argparse._SubParsersAction) -> None:
    """The ``ocp mpc`` parser."""
    cfg = MPC_DEFAULTS
    p = ocp_sub.add_parser(
        "mpc", help="problem 3: the law's fixed time-to-go against a nonlinear MPC (offline)",
        description="Run the seed's start-up under a receding-horizon nonlinear MPC (the "
                    "terminal OCP over [t, t + T] on the full robot, re-solved every T/N) and "
                    "under the law with the same fixed time-to-go T; report tracking, energy, "
                    "torques and the time per solve.")
    add_solver_options(p, cfg.solver)
    p.add_argument("--horizon", type=positive_float("--horizon"), default=cfg.horizon_s,
                   metavar="T", help=f"time-to-go T [s] (default {cfg.horizon_s:g})")
    p.add_argument("--N", type=positive_int("--N"), default=cfg.intervals,
                   help=f"intervals per OCP; the period is T/N (default {cfg.intervals})")
    p.add_argument("--duration", type=positive_float("--duration"), default=cfg.duration_s,
                   help=f"run length [s] (default {cfg.duration_s:g})")
    p.add_argument("--torque-limits", type=torque_limits_arg, default=cfg.torque_limits,
                   metavar="LIMITS",
                   help="'none' (default), 'binding' (the transfer's binding set, raised to "
                        "1.1x the reference's own torque over the run), one or six [N m]")
    add_common(p)
    p.set_defaults(func=cmd_mpc)


def register(sub: argparse._SubParsersAction) -> None:
    """Register the ``ocp`` command group."""
    group = sub.add_parser(
        "ocp", help="full nonlinear optimal control of the robot (CasADi, IPOPT, fatrop)",
        description="Optimal-control problems on the complete robot dynamics, compared with "
                    "the seed's control law.")
    ocp_sub = group.add_subparsers(dest="ocp_command", metavar="PROBLEM")
    _register_transfer(ocp_sub)
    register_paint(ocp_sub)
    _register_mpc(ocp_sub)


__all__ = ["cmd_mpc", "cmd_paint", "cmd_transfer", "register", "transfer_config"]
