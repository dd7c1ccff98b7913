"""Benchmark rows of the optimal-control problems (the ``ocp`` group of :mod:`studies.bench.run`).

Measured side by side in one run:

- **transfer, ∫uᵀu with torque limits active, N = 100** (the issue's goal: ≤ 0.5 s wall and
  ≤ 40 iterations with IPOPT on the 2-core machine): IPOPT and fatrop on the same NLP (SX graph,
  CasADi's virtual machine), each warm-started from the law, timed in interleaved rounds
  (median); the ratio is to IPOPT. Wall time is the solver's own ``t_wall_total``: building
  the NLP (expansion, derivatives) is a separate row.
- **compiled against the virtual machine**: the same NLP with its stage functions compiled to
  C by CasADi's JIT (gcc) against the MX graph in the VM (the same graph uncompiled: same
  iterations), and against the expanded SX graph. The JIT build (tens of seconds) is reported,
  not hidden; ``--quick`` skips these rows.
- **transfer, ∫τᵀτ**: every start of the multi-start, iterations and wall time per start
  (each solved once — a start is a different problem for the solver, so it is not repeated).
- **receding horizon**: the NMPC's time per solve (mean and max over the run), IPOPT against
  fatrop.
- **the faster OCPs** (issue 17, :mod:`studies.bench.ocp.fast`): the cold ∫τᵀτ transfer
  with CasADi's and the compiled stage Hessian and fatrop, warm starts, the growth in N,
  the 100 Hz NMPC compiled and in the VM.
"""

from __future__ import annotations

from collections.abc import Callable
from statistics import median

import numpy as np

from spraybench.models import load_robot
from spraybench.models.evaluation.codegen import compiler
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointTrajectory
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import solve
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.robot.mpc import MPCConfig, binding_limits_for_run, run_mpc
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    binding_torque_limits,
    default_reference,
    law_motion,
    motion_trajectory,
    solve_transfer,
    transfer_problem,
)
from spraybench.studies.bench.ocp.fast import (
    bench_growth,
    bench_paint,
    bench_realtime_mpc,
    bench_tau_cold,
    mpc_case,
)
from spraybench.studies.bench.timing import BenchRow, interleaved

#: Intervals of the benchmark transfer (the issue's N = 100).
BENCH_N = 100
#: The ∫τᵀτ multi-start at this N in quick mode (full mode: BENCH_N).
QUICK_TAU_N = 40
GOAL_WALL_S = 0.5
GOAL_ITERATIONS = 40


def _bench_limited(robot: Robot, ref: JointTrajectory, limits: np.ndarray, case: str,
                   rounds: int) -> tuple[list[BenchRow], float, OCPSolution]:
    """∫uᵀu with binding torque limits: IPOPT against fatrop on the same NLP.

    Returns:
        The rows, IPOPT's median wall time [s] and its solution.
    """
    group = "ocp transfer u, limits"
    base = solve_transfer(robot, ref, TransferConfig(intervals=BENCH_N, torque_limits=limits))
    nlp, guess = base.nlp, base.law_guess
    sols = {"ipopt": base.best,
            "fatrop": solve(nlp, guess, "fatrop")}
    # the NLP is shared: fatrop's first solve builds only its solver
    build = {"ipopt": base.best.build_s, "fatrop": sols["fatrop"].build_s - nlp.build_s}
    walls: dict[str, list[float]] = {"ipopt": [], "fatrop": []}

    def timed(name: str) -> None:
        walls[name].append(solve(nlp, guess, name).wall_s)

    interleaved({"ipopt": lambda: timed("ipopt"), "fatrop": lambda: timed("fatrop")},
                rounds=rounds, min_time=0.0)
    ref_wall = median(walls["ipopt"])
    rows: list[BenchRow] = []
    for name in ("ipopt", "fatrop"):
        w = median(walls[name])
        it = sols[name].iterations
        note = (f"goal <= {GOAL_WALL_S} s and <= {GOAL_ITERATIONS} it: "
                f"{'met' if w <= GOAL_WALL_S and it <= GOAL_ITERATIONS else 'NOT met'}"
                if name == "ipopt" else "same NLP, structure detected automatically")
        rows.append(BenchRow(group, case, f"{name}, SX VM", w, "s",
                             None if name == "ipopt" else w / ref_wall, note))
        rows.append(BenchRow(group, case, f"{name}, SX VM", float(it), "iterations",
                             None if name == "ipopt" else it / sols["ipopt"].iterations,
                             f"objective {sols[name].objective:.10g}"))
        rows.append(BenchRow(group, case, f"{name}, SX VM", build[name], "s build", None,
                             "transcription, expansion, exact Hessian: once per problem"
                             if name == "ipopt" else "solver construction on the same NLP"))
    return rows, ref_wall, sols["ipopt"]


def _bench_compiled(robot: Robot, ref: JointTrajectory, limits: np.ndarray, case: str,
                    rounds: int, sx_wall: float, sx: OCPSolution) -> list[BenchRow]:
    """The same NLP with JIT-compiled stage functions against the MX and SX graphs in the VM."""
    group = "ocp compiled vs VM"
    variants = {"MX VM": TranscriptionOptions(expand=False),
                "generated C (JIT -O2)": TranscriptionOptions(codegen=True)}
    results = {}
    for name, to in variants.items():
        r = solve_transfer(robot, ref, TransferConfig(intervals=BENCH_N, torque_limits=limits,
                                                      transcription=to))
        results[name] = r
    cwalls: dict[str, list[float]] = {name: [] for name in results}

    def ctimed(name: str) -> Callable[[], None]:
        def call() -> None:
            r = results[name]
            cwalls[name].append(solve(r.nlp, r.law_guess, "ipopt").wall_s)
        return call

    interleaved({name: ctimed(name) for name in results}, rounds=rounds, min_time=0.0)
    vm = median(cwalls["MX VM"])
    rows: list[BenchRow] = []
    for name, r in results.items():
        w = median(cwalls[name])
        rows.append(BenchRow(group, case, f"ipopt, {name}", w, "s",
                             None if name == "MX VM" else w / vm,
                             f"{r.best.iterations} it, build {r.best.build_s:.1f} s"))
    rows.append(BenchRow(group, case, "ipopt, SX VM (expand=True)", sx_wall, "s",
                         sx_wall / vm, f"{sx.iterations} it (other graph)"))
    return rows


def _bench_tau(robot: Robot, ref: JointTrajectory, quick: bool) -> list[BenchRow]:
    """∫τᵀτ multi-start: iterations and time per start."""
    n_tau = QUICK_TAU_N if quick else BENCH_N
    group = "ocp transfer tau"
    case = f"N = {n_tau}, inverse form, limits inside the intervals"
    tau = solve_transfer(robot, ref, TransferConfig(intervals=n_tau, objective="tau"))
    first = tau.starts[0].solution
    rows = [BenchRow(group, case, "ipopt build", first.build_s, "s build", None,
                     "once for all starts")]
    for s in tau.starts:
        sol = s.solution
        status = "ok" if sol.success else sol.status
        rows.append(BenchRow(group, case, f"ipopt, start {s.start}", sol.wall_s, "s", None,
                             f"{sol.iterations} it, {status}, objective {sol.objective:.8g}"))
    rows.append(BenchRow(group, case, "ipopt, spread of the starts", tau.spread_pct, "%",
                         None, f"best/law = {tau.energy_ocp / tau.energy_law:.6f}"))
    return rows


def bench_ocp(quick: bool = False) -> list[BenchRow]:
    """The ``ocp`` benchmark rows (see the module docstring)."""
    robot = load_robot()
    ref = default_reference()
    p = transfer_problem(robot, ref, TransferConfig(intervals=BENCH_N))
    limits = binding_torque_limits(p, motion_trajectory(p, law_motion(p), "law"))
    rounds = 3 if quick else 7
    case = f"N = {BENCH_N}, inverse form, RK4 shooting, from the law"
    rows, sx_wall, sx = _bench_limited(robot, ref, limits, case, rounds)
    if not quick and compiler() is not None:
        rows += _bench_compiled(robot, ref, limits, case, rounds, sx_wall, sx)
    rows += _bench_tau(robot, ref, quick)
    rows += bench_tau_cold(robot, ref, BENCH_N, rounds)
    rows += bench_growth(robot, ref, quick)
    rows += bench_mpc(quick=quick)
    rows += bench_realtime_mpc(robot, ref, 0.6 if quick else MPCConfig().duration_s, quick)
    rows += bench_paint(robot, rounds)
    return rows


def bench_mpc(quick: bool = False) -> list[BenchRow]:
    """Time per solve of the receding-horizon NMPC (problem 3), IPOPT against fatrop."""
    robot = load_robot()
    ref = default_reference()
    cfg = MPCConfig()
    duration = 0.6 if quick else cfg.duration_s
    lim = binding_limits_for_run(robot, ref, cfg.horizon_s, duration)
    group = "ocp receding horizon"
    case = mpc_case(cfg, f"binding torque limits, {duration:g} s of the start-up")
    rows: list[BenchRow] = []
    ref_mean = None
    for solver in ("ipopt", "fatrop"):
        s = run_mpc(robot, ref, MPCConfig(duration_s=duration, torque_limits=lim,
                                          solver=solver)).summary()
        mean = s["time_per_solve_mean_s"]
        ref_mean = mean if ref_mean is None else ref_mean
        rows.append(BenchRow(group, case, f"{solver}, mean per solve", mean, "s",
                             None if solver == "ipopt" else mean / ref_mean,
                             f"{s['solves']} solves, {s['iterations_mean']:.1f} it on average, "
                             "warm-started from the shifted plan"))
        rows.append(BenchRow(group, case, f"{solver}, max per solve",
                             s["time_per_solve_max_s"], "s", None,
                             f"real time needs < 0.02 s; max {s['iterations_max']} it"))
    return rows
