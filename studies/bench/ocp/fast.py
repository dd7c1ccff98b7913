"""Benchmark rows of the faster OCPs (issue 17), before and after in one run.

- **∫τᵀτ transfer from a cold start** (the linear interpolation, N = 100): IPOPT with CasADi's
  Hessian of the whole SX graph against IPOPT with the compiled stage Hessian
  (:mod:`ocp.nlp.transcription.stage_hessian`) and fatrop; then the warm start (from the
  optimum). Wall time and the solver's CPU time (``t_proc_total``) side by side: on a loaded
  machine the CPU time is the better estimate of the unloaded wall time, the ratio is
  measured within the run. Build time (transcription, derivatives, gcc) is its own row.
- **Growth in N** (N = 50, 100, 200): iterations of IPOPT and fatrop and the CPU time per
  iteration divided by N (constant if the cost per iteration grows linearly).
- **NMPC at 100 Hz** (:func:`ocp.robot.mpc.realtime_config`): fatrop with the NLP compiled
  (CasADi's JIT) against the same NLP in the virtual machine, every solve of the run.
- **The painting OCPs** (:mod:`ocp.paint.solve`, line and helix): IPOPT from its own initial
  barrier against :data:`PAINT_FAST_MU_INIT`, and fatrop against IPOPT on the line's
  ``entry="speed"`` formulation (fatrop stalls with ``entry="state"``, docs/ocp.md).
"""

from __future__ import annotations

from collections.abc import Callable
from statistics import median
from typing import Any

from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import MPC_ITERATE_VIOLATION_REL
from spraybench.models.trajectory import JointTrajectory
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import SolverOptions, solve
from spraybench.ocp.nlp.transcription import TranscribedOCP, TranscriptionOptions
from spraybench.ocp.robot.forms import guess_from_motion
from spraybench.ocp.robot.mpc import (
    REALTIME_MU_INIT,
    MPCConfig,
    binding_limits_for_run,
    realtime_config,
    run_mpc,
)
from spraybench.ocp.robot.starts import start_motions
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    build_transfer_nlp,
    law_motion,
    motion_trajectory,
    transfer_problem,
)
from spraybench.studies.bench.timing import BenchRow, interleaved

#: The goals of issue 17 [s]: the cold ∫τᵀτ transfer at N = 100 and every real-time solve.
GOAL_TAU_COLD_S = 0.2
GOAL_REALTIME_SOLVE_S = 0.01
#: The painting goal of issue 17 [s CPU per solve].
GOAL_PAINT_S = 0.5
#: IPOPT's own initial barrier parameter, and the smaller one of the painting rows (docs/ocp.md:
#: fewer iterations, but another local optimum on the helix).
IPOPT_MU_INIT = 0.1
PAINT_FAST_MU_INIT = 1e-3
#: The painting scenarios of the benchmark.
PAINT_SCENARIOS_BENCHED: tuple[str, ...] = ("line", "helix")
#: A real-time loop's tolerance for the NMPC rows (docs/ocp.md: fewer iterations, the closed
#: loop's ∫τᵀτ within 2e-4).
REALTIME_LOOSE_TOL = 1e-6
#: The iteration cap of the capped NMPC row (fatrop counts iteration 0: 5 means 6 reported).
REALTIME_MAX_ITER = 5
#: Intervals of the growth rows (quick mode: the first two).
SCALING_N: tuple[int, ...] = (50, 100, 200)
#: Iteration limit of the growth rows (fatrop needed 414 at N = 200 before the fix).
SCALING_MAX_ITER = 1000


def _cpu(sol: OCPSolution) -> float:
    return float(sol.stats.get("t_proc_total", sol.wall_s))


def tau_nlp(robot: Robot, ref: JointTrajectory, n: int, hessian: str
            ) -> tuple[TranscribedOCP, Guess]:
    """The ∫τᵀτ transfer's NLP with the given Hessian, and its linear-interpolation start."""
    p = transfer_problem(robot, ref, TransferConfig(intervals=n, objective="tau"))
    law = law_motion(p)
    energy = motion_trajectory(p, law, "law").energy("tau")
    opts = TranscriptionOptions(path_inside=True, hessian=hessian)
    nlp = build_transfer_nlp(p, opts, guess_from_motion(p, "law", law), energy)
    linear = guess_from_motion(p, "linear", start_motions(p, ("linear",))["linear"])
    return nlp, linear


def bench_tau_cold(robot: Robot, ref: JointTrajectory, n: int, rounds: int) -> list[BenchRow]:
    """IPOPT (CasADi's Hessian, the compiled stage Hessian) and fatrop, cold and warm."""
    group = "ocp transfer tau, cold start"
    case = f"N = {n}, ∫τᵀτ, limits inside the intervals, from the linear interpolation"
    nlps = {h: tau_nlp(robot, ref, n, h) for h in ("casadi", "stage-c")}
    variants = {"ipopt, CasADi's Hessian (SX VM)": ("casadi", "ipopt"),
                "ipopt, compiled stage Hessian": ("stage-c", "ipopt"),
                "fatrop, CasADi's Hessian (SX VM)": ("casadi", "fatrop")}
    first = {name: solve(nlps[h][0], nlps[h][1], s) for name, (h, s) in variants.items()}
    samples: dict[str, list[tuple[float, float]]] = {name: [] for name in variants}

    def timed(name: str) -> Callable[[], None]:
        def call() -> None:
            h, s = variants[name]
            sol = solve(nlps[h][0], nlps[h][1], s)
            samples[name].append((sol.wall_s, _cpu(sol)))
        return call

    interleaved({name: timed(name) for name in variants}, rounds=rounds, min_time=0.0)
    ref_cpu = median(c for _, c in samples["ipopt, CasADi's Hessian (SX VM)"])
    rows: list[BenchRow] = []
    for name, (h, s) in variants.items():
        sol = first[name]
        wall = median(w for w, _ in samples[name])
        cpu = median(c for _, c in samples[name])
        warm = solve(nlps[h][0], Guess("warm", sol.x, sol.w), s,
                     SolverOptions(extra={"mu_init": REALTIME_MU_INIT}))
        rows += [
            BenchRow(group, case, name, cpu, "s CPU", cpu / ref_cpu,
                     f"{sol.iterations} it, {cpu / sol.iterations * 1e3:.1f} ms/it; goal <= "
                     f"{GOAL_TAU_COLD_S} s: {'met' if cpu <= GOAL_TAU_COLD_S else 'NOT met'}"),
            BenchRow(group, case, name, wall, "s wall (loaded)", None,
                     f"objective {sol.objective:.10g}"),
            BenchRow(group, case, name, first[name].build_s, "s build", None,
                     "transcription, derivatives" + (", gcc -O1 (cached)" if h == "stage-c"
                                                     else "")),
            BenchRow(group, case, f"{name}, warm start", _cpu(warm), "s CPU", None,
                     f"{warm.iterations} it from the optimum, mu_init {REALTIME_MU_INIT:g}"),
        ]
    return rows


def bench_growth(robot: Robot, ref: JointTrajectory, quick: bool) -> list[BenchRow]:
    """Iterations and CPU per iteration and interval of IPOPT and fatrop for N = 50…200."""
    group = "ocp transfer tau, growth in N"
    rows: list[BenchRow] = []
    per: dict[str, float] = {}
    opts = SolverOptions(max_iter=SCALING_MAX_ITER)
    for n in SCALING_N[:2] if quick else SCALING_N:
        nlp, start = tau_nlp(robot, ref, n, "stage-c")
        case = f"N = {n}, ∫τᵀτ, from the linear interpolation"
        sols = {s: solve(nlp, start, s, opts, raise_on_failure=False)
                for s in ("ipopt", "fatrop")}
        for s, sol in sols.items():
            us = _cpu(sol) / max(sol.iterations, 1) / n * 1e6
            per.setdefault(s, us)
            rows.append(BenchRow(group, case, s, float(sol.iterations), "iterations",
                                 None if s == "ipopt" else
                                 sol.iterations / max(sols["ipopt"].iterations, 1),
                                 f"{'ok' if sol.success else sol.status}, objective "
                                 f"{sol.objective:.10g}"))
            rows.append(BenchRow(group, case, s, us, "us CPU/it/interval", us / per[s],
                                 "ratio to N = 50: 1 if linear in N"))
    return rows


def mpc_case(cfg: MPCConfig, what: str) -> str:
    """The case of an NMPC row: horizon, intervals, period and ``what`` is run."""
    return (f"NMPC, T = {cfg.horizon_s:g} s, N = {cfg.intervals} (every "
            f"{cfg.period_s * 1e3:g} ms), {what}")


def bench_realtime_mpc(robot: Robot, ref: JointTrajectory, duration: float, quick: bool
                       ) -> list[BenchRow]:
    """Every solve of the 100 Hz NMPC: the default, a looser tolerance, and an iteration cap."""
    cfg = realtime_config()
    case = mpc_case(cfg, f"fatrop, binding limits, {duration:g} s")
    lim = binding_limits_for_run(robot, ref, cfg.horizon_s, duration)
    rows: list[BenchRow] = []
    group, ref_max = "ocp receding horizon, 100 Hz", None
    loose = SolverOptions(tol=REALTIME_LOOSE_TOL, extra={"mu_init": REALTIME_MU_INIT})
    capped = SolverOptions(tol=REALTIME_LOOSE_TOL, max_iter=REALTIME_MAX_ITER,
                           extra={"mu_init": REALTIME_MU_INIT})
    variants: list[tuple[str, bool, dict[str, Any]]] = [
        ("fatrop, SX VM", False, {}),
        (f"fatrop, SX VM, tol {REALTIME_LOOSE_TOL:g}", False, {"solver_options": loose}),
        (f"fatrop, SX VM, tol {REALTIME_LOOSE_TOL:g}, max_iter {REALTIME_MAX_ITER} (last "
         "iterate)", False, {"solver_options": capped,
                             "accept_iterate_rel": MPC_ITERATE_VIOLATION_REL})]
    # The JIT-compiled NLP is not a row: its gcc build took 400 s (uncached) and its solves
    # were not faster in two of three runs (docs/ocp.md); TranscriptionOptions(jit=True).
    for name, jit, opts in variants:
        s = run_mpc(robot, ref, realtime_config(duration_s=duration, torque_limits=lim,
                                                jit=jit, **opts)).summary()
        worst = s["cpu_per_solve_max_s"]
        ref_max = worst if ref_max is None else ref_max
        met = "met" if worst < GOAL_REALTIME_SOLVE_S else "NOT met"
        rows += [
            BenchRow(group, case, name, s["cpu_per_solve_mean_s"], "s CPU mean/solve", None,
                     f"{s['solves']} solves, {s['iterations_mean']:.1f} it on average, closed "
                     f"loop ∫τᵀτ {s['energy_tau']:.6g}, {s['unconverged_solves']} applied "
                     "unconverged"),
            BenchRow(group, case, name, worst, "s CPU max/solve", worst / ref_max,
                     f"goal every solve < {GOAL_REALTIME_SOLVE_S} s: {met}; max "
                     f"{s['iterations_max']} it"),
            BenchRow(group, case, name, s["time_per_solve_max_s"], "s wall max (loaded)",
                     None, f"mean {s['time_per_solve_mean_s']:.4g} s"),
            BenchRow(group, case, name, s["build_s"], "s build", None,
                     "NLP, derivatives" + (", gcc of every NLP function" if jit else "")),
        ]
    return rows


def _paint_variants() -> dict[tuple[str, str], tuple[str, str, float | None]]:
    """(scenario, name) -> (entry, solver, mu_init or None for the solver's default)."""
    v: dict[tuple[str, str], tuple[str, str, float | None]] = {}
    for scenario in PAINT_SCENARIOS_BENCHED:
        v[(scenario, f"ipopt, mu_init {IPOPT_MU_INIT:g} (default)")] = ("state", "ipopt", None)
        v[(scenario, f"ipopt, mu_init {PAINT_FAST_MU_INIT:g}")] = ("state", "ipopt",
                                                                   PAINT_FAST_MU_INIT)
    for solver in ("ipopt", "fatrop"):
        v[("line", f"{solver}, entry speed, mu_init {PAINT_FAST_MU_INIT:g}")] = (
            "speed", solver, PAINT_FAST_MU_INIT)
    return v


def bench_paint(robot: Robot, rounds: int) -> list[BenchRow]:
    """The painting OCPs: IPOPT's initial barrier, and fatrop on the ``speed`` entry."""
    from spraybench.ocp.paint.scenario import PaintConfig
    from spraybench.ocp.paint.solve import PaintResult, solve_paint

    variants = _paint_variants()
    built: dict[tuple[str, str], PaintResult] = {}
    cpu: dict[tuple[str, str], list[float]] = {key: [] for key in variants}

    def timed(key: tuple[str, str]) -> Callable[[], None]:
        def call() -> None:
            entry, solver, mu = variants[key]
            opts = SolverOptions(extra={} if mu is None else {"mu_init": mu})
            prev = built.get(key)
            res = solve_paint(key[0], robot, PaintConfig(entry=entry, solver_options=opts),
                              solver=solver, nlp=None if prev is None else prev.nlp)
            built.setdefault(key, res)
            cpu[key].append(_cpu(res.solution))
        return call

    interleaved({f"{k[0]}: {k[1]}": timed(k) for k in variants}, rounds=rounds, min_time=0.0)
    rows: list[BenchRow] = []
    ref_cpu: dict[str, float] = {}
    for key in variants:
        sol, c = built[key].solution, median(cpu[key])
        ref_cpu.setdefault(key[0], c)
        case = f"{key[0]}, ∫(τᵀτ + q̈ᵀq̈), free ramp-up, from the reference"
        rows += [
            BenchRow("ocp paint", case, key[1], c, "s CPU", c / ref_cpu[key[0]],
                     f"{sol.iterations} it; goal <= {GOAL_PAINT_S} s: "
                     f"{'met' if c <= GOAL_PAINT_S else 'NOT met'}"),
            BenchRow("ocp paint", case, key[1], float(sol.iterations), "iterations", None,
                     f"objective {sol.objective:.10g}, duration "
                     f"{built[key].duration_s:.4g} s"),
        ]
    return rows


__all__ = ["GOAL_PAINT_S", "GOAL_REALTIME_SOLVE_S", "GOAL_TAU_COLD_S", "IPOPT_MU_INIT",
           "PAINT_FAST_MU_INIT", "PAINT_SCENARIOS_BENCHED", "REALTIME_LOOSE_TOL",
           "REALTIME_MAX_ITER",
           "SCALING_N", "bench_growth", "bench_paint", "bench_realtime_mpc", "bench_tau_cold",
           "mpc_case", "tau_nlp"]
