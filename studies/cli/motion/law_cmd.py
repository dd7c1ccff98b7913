"""Control-law subcommands: ``law`` (the minimum-energy law) and ``tune`` (gain tuning).

``law`` prints the gains derived symbolically and the numeric OCP converging to them; ``tune``
the python-control analysis of :mod:`ocp.control.tuning`.
"""

from __future__ import annotations

import argparse
from typing import Any

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.law import MinEnergyLaw, verify_gain_constants
from spraybench.ocp.control.law_numeric import DEFAULT_INTERVALS, MinEnergyOCP, convergence_study
from spraybench.ocp.control.tuning import (
    LoopMetrics,
    choose_horizon_for_bandwidth,
    choose_horizon_for_error_budget,
    compare_designs,
    law_metrics,
    tuning_table,
)
from spraybench.studies.cli.common import (
    add_common,
    field_default,
    finite_float,
    keyword_default,
    no_effect,
    options_for,
    positive_float,
    positive_int,
    print_json,
)

QUICK_INTERVALS: tuple[int, ...] = (5, 10, 20, 40, 80)
DEFAULT_HORIZONS: tuple[float, ...] = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0)


#: Default initial errors and control weight: those of :class:`MinEnergyOCP`.
E0: float = field_default(MinEnergyOCP, "e0")
EDOT0: float = field_default(MinEnergyOCP, "edot0")
RHO: float = field_default(MinEnergyOCP, "rho")


def law_report(horizon: float, intervals: tuple[int, ...], *, e0: float = E0,
               edot0: float = EDOT0, rho: float = RHO) -> dict[str, Any]:
    """Everything ``spraybench law`` prints, as a JSON-ready dict.

    Args:
        horizon: T [s].
        intervals: the N values of the numeric transcription.
        e0: initial position error [rad].
        edot0: initial velocity error [rad/s].
        rho: control weight ρ [-].

    Returns:
        The keys ``kp``, ``kd``, ``zeta``, ``omega_n``, ``analytic_u0``, ``numeric`` (a list of
        ``{N, u0, abs_error, …}``, increasing N) and extras.
    """
    law = MinEnergyLaw(horizon, rho)
    consts = verify_gain_constants()
    conv = convergence_study(law.horizon, intervals, e0=e0, edot0=edot0, rho=law.rho)
    Q, R = law.lqr_weights()
    return {
        "horizon_s": law.horizon,
        "kp": law.kp,
        "kd": law.kd,
        "zeta": law.zeta,
        "omega_n": law.omega_n,
        "analytic_u0": conv.analytic_u0,
        "numeric": [{"N": r.N, "u0": r.u0, "abs_error": r.abs_error,
                     "midpoint_error": r.midpoint_error, "max_violation": r.max_violation,
                     "iterations": r.iterations} for r in conv.rows],
        "observed_order": conv.observed_order,
        "observed_order_midpoint": conv.observed_order_midpoint,
        "e0_rad": e0,
        "edot0_rad_s": edot0,
        "rho": law.rho,
        "closed_loop_polynomial": law.closed_loop_polynomial(),
        "closed_loop_polynomial_in_T": (f"s^2 + ({consts.kd_T:.10g}/T) s + "
                                        f"{consts.kp_T2:.10g}/T^2"),
        "constants": {"kp_T2": consts.kp_T2, "kd_T": consts.kd_T, "zeta": consts.zeta,
                      "omega_n_T": consts.omega_n_T,
                      "max_log_sensitivity_T": consts.max_log_sensitivity_T,
                      "max_log_sensitivity_rho": consts.max_log_sensitivity_rho},
        "lqr_equivalent": {"Q": Q, "R": R},
    }


def cmd_law(args: argparse.Namespace) -> int:
    """The minimum-energy law for one horizon: gains, and the numeric OCP converging to u0."""
    if args.quick and args.N_list:
        raise no_effect("law --quick", "with --N-list (the list sets N)",
                        "drop --quick or --N-list")
    intervals = tuple(args.N_list) if args.N_list else (
        QUICK_INTERVALS if args.quick else DEFAULT_INTERVALS)
    with options_for({"intervals": "law --N-list"}):
        rep = law_report(args.horizon, intervals, e0=args.e0, edot0=args.edot0, rho=args.rho)
    if args.robot is not None:
        rep["robot_transfer"] = law_on_robot(args.robot, args.horizon)
    if args.json:
        print_json(rep)
        return 0
    c = rep["constants"]
    print(f"minimum-energy terminal law, horizon T = {rep['horizon_s']:g} s "
          f"(receding horizon; rho = {rep['rho']:g} drops out)")
    print(f"  kp = {c['kp_T2']:.10g}/T^2 = {rep['kp']:.10g} 1/s^2")
    print(f"  kd = {c['kd_T']:.10g}/T   = {rep['kd']:.10g} 1/s")
    print(f"  closed loop {rep['closed_loop_polynomial_in_T']}: zeta = {rep['zeta']:.6f} "
          f"(seed: 0.82), omega_n = {rep['omega_n']:.6g} rad/s")
    Q = rep["lqr_equivalent"]["Q"]
    print(f"  = LQR gain for Q = diag({Q[0][0]:.6g}, {Q[1][1]:.6g}), R = 1")
    print(f"  u0 for e = {rep['e0_rad']:g} rad, edot = {rep['edot0_rad_s']:g} rad/s: "
          f"analytic {rep['analytic_u0']:.10g} rad/s^2")
    print("       N              u0       |error|   |error vs u(h/2)|")
    for r in rep["numeric"]:
        print(f"  {r['N']:6d}  {r['u0']:14.10g}  {r['abs_error']:12.4e}  "
              f"{r['midpoint_error']:12.4e}")
    print(f"  observed order in N: {rep['observed_order']:.3f} "
          f"(vs the midpoint value: {rep['observed_order_midpoint']:.3f})")
    if "robot_transfer" in rep:
        r = rep["robot_transfer"]
        print(f"  on robot {r['robot']}: transfer from rest onto the joint quintic in T: "
              f"int tau^T tau = {r['tau_effort_N2m2s']:.6g} N^2 m^2 s, peak |tau| [N m]: "
              + " ".join(f"{x:.1f}" for x in r["peak_torque_Nm"]))
    return 0


def law_on_robot(path: str, horizon: float) -> dict[str, Any]:
    """The law's transfer on a robot (either robot-file form; joint space, no IK).

    From rest onto the joint quintic of :func:`ocp.robot.transfer.default_reference` in the
    horizon, exact computed torque (:func:`ocp.robot.law_transfer.law_motion`).
    """
    from spraybench.models.robot.model import load_robot
    from spraybench.ocp.robot.law_transfer import law_motion, motion_trajectory
    from spraybench.ocp.robot.transfer import TransferConfig, default_reference, transfer_problem

    robot = load_robot(path)
    problem = transfer_problem(robot, default_reference(), TransferConfig(horizon_s=horizon))
    traj = motion_trajectory(problem, law_motion(problem), "law")
    return {"robot": robot.name, "horizon_s": horizon,
            "tau_effort_N2m2s": float(traj.energy("tau")),
            "peak_torque_Nm": traj.peak_torque().tolist()}


def _metrics_dict(T: float | None, m: LoopMetrics) -> dict[str, Any]:
    out: dict[str, Any] = {} if T is None else {"horizon_s": T}
    out |= {"kp": m.kp, "kd": m.kd, "zeta": m.zeta, "omega_n_rad_s": m.omega_n,
            "bandwidth_rad_s": m.bandwidth, "Ms": m.sensitivity_peak,
            "overshoot_pct": m.overshoot_pct, "settling_time_s": m.settling_time,
            "overshoot_no_kick_pct": m.overshoot_no_kick_pct,
            "steady_error_per_disturbance_s2": m.steady_error_per_disturbance}
    return out


def tune_report(horizons: tuple[float, ...], *, bandwidth: float | None = None,
                error_budget: float | None = None, disturbance: float | None = None,
                bound: str = "steady", compare: float | None = None) -> dict[str, Any]:
    """Everything ``spraybench tune`` prints, as a JSON-ready dict.

    Args:
        horizons: horizons T of the tuning table [s].
        bandwidth: if given, also choose T for this −3 dB bandwidth [rad/s].
        error_budget: if given (with ``disturbance``), choose T for this error budget [rad].
        disturbance: constant acceleration disturbance |d| [rad/s²].
        bound: ``"steady"`` or ``"peak"`` error for the budget.
        compare: if given, compare LQR and pole placement with the law at this T [s].

    Returns:
        ``{"tuning": […], …}``.

    Raises:
        InputError: if only one of ``error_budget`` and ``disturbance`` is given.
    """
    if (error_budget is None) != (disturbance is None):
        raise InputError("tune --error-budget/--disturbance",
                         "give both the error budget [rad] and the disturbance [rad/s^2]")
    rep: dict[str, Any] = {"tuning": [_metrics_dict(T, m) for T, m in tuning_table(horizons)]}
    if bandwidth is not None:
        T = choose_horizon_for_bandwidth(bandwidth)
        m = law_metrics(T)
        rep["horizon_for_bandwidth"] = {"bandwidth_rad_s": bandwidth, "horizon_s": T,
                                        "kp": m.kp, "kd": m.kd,
                                        "achieved_bandwidth_rad_s": m.bandwidth}
    if error_budget is not None and disturbance is not None:
        T = choose_horizon_for_error_budget(error_budget, disturbance,
                                            bound="peak" if bound == "peak" else "steady")
        m = law_metrics(T)
        rep["horizon_for_error_budget"] = {
            "error_budget_rad": error_budget, "disturbance_rad_s2": disturbance, "bound": bound,
            "horizon_s": T, "kp": m.kp, "kd": m.kd,
            "steady_error_rad": disturbance * m.steady_error_per_disturbance,
            "peak_error_rad": (disturbance * m.steady_error_per_disturbance
                               * (1.0 + m.overshoot_no_kick_pct / 100.0))}
    if compare is not None:
        rep["comparison"] = [{"family": r.family, "parameters": r.parameters,
                              **_metrics_dict(None, r.metrics)}
                             for r in compare_designs(compare)]
    return rep


#: The default error bound of the budget: that of :func:`tune_report`.
BOUND: str = keyword_default(tune_report, "bound")


def _print_rows(rows: list[dict[str, Any]], labels: list[str], first: str) -> None:
    width = max(len(first), *(len(lb) for lb in labels))
    print(f"  {first:<{width}} {'kp':>11} {'kd':>9} {'zeta':>7} {'wn':>8} {'bw [rad/s]':>11} "
          f"{'Ms':>7} {'OS [%]':>7} {'ts [s]':>8}")
    for lb, r in zip(labels, rows, strict=True):
        print(f"  {lb:<{width}} {r['kp']:11.5g} {r['kd']:9.5g} {r['zeta']:7.4f} "
              f"{r['omega_n_rad_s']:8.4g} {r['bandwidth_rad_s']:11.5g} {r['Ms']:7.4f} "
              f"{r['overshoot_pct']:7.3f} {r['settling_time_s']:8.4g}")


def cmd_tune(args: argparse.Namespace) -> int:
    """The gain-tuning table of the law, horizon choices and the design comparison."""
    if args.bound is not None and args.error_budget is None:
        raise no_effect("tune --bound", "without --error-budget",
                        "add --error-budget and --disturbance or drop --bound")
    rep = tune_report(tuple(args.horizons), bandwidth=args.bandwidth,
                      error_budget=args.error_budget, disturbance=args.disturbance,
                      bound=args.bound or BOUND, compare=args.compare)
    if args.json:
        print_json(rep)
        return 0
    print("minimum-energy law per joint: T(s) = (kd s + kp)/(s^2 + kd s + kp), "
          "S(s) = s^2/(s^2 + kd s + kp)")
    _print_rows(rep["tuning"], [f"{r['horizon_s']:g}" for r in rep["tuning"]], "T [s]")
    if "horizon_for_bandwidth" in rep:
        b = rep["horizon_for_bandwidth"]
        print(f"bandwidth {b['bandwidth_rad_s']:g} rad/s -> T = {b['horizon_s']:.6g} s "
              f"(kp = {b['kp']:.6g}, kd = {b['kd']:.6g}; achieved "
              f"{b['achieved_bandwidth_rad_s']:.6g} rad/s)")
    if "horizon_for_error_budget" in rep:
        b = rep["horizon_for_error_budget"]
        print(f"error budget {b['error_budget_rad']:g} rad ({b['bound']}) under "
              f"|d| = {b['disturbance_rad_s2']:g} rad/s^2 -> T = {b['horizon_s']:.6g} s "
              f"(steady error {b['steady_error_rad']:.4g} rad, peak {b['peak_error_rad']:.4g} "
              "rad)")
    if "comparison" in rep:
        print(f"the law among LQR and pole-placement designs (T = {args.compare:g} s):")
        _print_rows(rep["comparison"],
                    [f"{r['family']}: {r['parameters']}" for r in rep["comparison"]], "design")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register the ``law`` and ``tune`` subcommands."""
    p = sub.add_parser(
        "law", help="the minimum-energy terminal law: gains, and the numeric OCP",
        description="Gains of the seed's minimum-energy terminal law (4.9) for a horizon T, "
                    "derived symbolically, and the first control of the CasADi Opti "
                    "transcription (IPOPT) converging to the analytic one as N grows.")
    p.add_argument("--horizon", type=positive_float("--horizon"), required=True, metavar="T",
                   help="horizon (time-to-go) T [s]")
    p.add_argument("--N-list", dest="N_list", nargs="+", type=positive_int("--N-list"),
                   metavar="N", default=None,
                   help=f"numbers of intervals (default {' '.join(map(str, DEFAULT_INTERVALS))})")
    p.add_argument("--quick", action="store_true",
                   help=f"use N = {' '.join(map(str, QUICK_INTERVALS))}")
    p.add_argument("--e0", type=finite_float("--e0"), default=E0,
                   help=f"initial position error [rad] (default {E0:g})")
    p.add_argument("--edot0", type=finite_float("--edot0"), default=EDOT0,
                   help=f"initial velocity error [rad/s] (default {EDOT0:g})")
    p.add_argument("--rho", type=positive_float("--rho"), default=RHO,
                   help=f"control weight rho (drops out of the law; default {RHO:g})")
    p.add_argument("--robot", metavar="FILE", default=None,
                   help="also report the law's transfer from rest onto the joint quintic on "
                        "this robot (either robot-file form; no IK)")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_law)

    p = sub.add_parser(
        "tune", help="gain tuning of the law with python-control",
        description="Bandwidth, sensitivity peak, overshoot and settling time of the law per "
                    "joint as functions of T; choose T for a bandwidth or an error budget; "
                    "compare with LQR and pole placement.")
    p.add_argument("--horizons", nargs="+", type=positive_float("--horizons"), metavar="T",
                   default=list(DEFAULT_HORIZONS),
                   help=f"horizons [s] (default {' '.join(map(str, DEFAULT_HORIZONS))})")
    p.add_argument("--bandwidth", type=positive_float("--bandwidth"), metavar="W",
                   default=None, help="choose T for this -3 dB bandwidth [rad/s]")
    p.add_argument("--error-budget", type=positive_float("--error-budget"), metavar="E",
                   default=None, help="choose T for this error budget [rad] (needs --disturbance)")
    p.add_argument("--disturbance", type=positive_float("--disturbance"), metavar="D",
                   default=None, help="constant acceleration disturbance |d| [rad/s^2]")
    p.add_argument("--bound", choices=("steady", "peak"), default=None,
                   help=f"budget the steady-state error or the transient peak (default {BOUND})")
    p.add_argument("--compare", type=positive_float("--compare"), metavar="T", default=None,
                   help="also compare LQR and pole placement with the law at horizon T [s]")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_tune)
