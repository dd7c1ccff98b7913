"""The coat-optimal OCP's benchmark: build time, solve time and iterations on the seed plate.

One solve of ``coat optimize plate`` (:func:`ocp.coat.solve.solve_coat`, default options; quick:
40 iterations) and the time per iteration. The issue's goal is a solve within 60 s on this
machine; the row's note says whether it was met.
"""

from __future__ import annotations

from dataclasses import replace

from spraybench.models import load_robot
from spraybench.ocp.coat.problem import CoatConfig
from spraybench.ocp.coat.solve import solve_coat
from spraybench.studies.bench.timing import BenchRow

#: The goal of a solve on the seed plate [s].
GOAL_WALL_S = 60.0
#: Iterations of the quick benchmark.
QUICK_ITERATIONS = 40


def bench_coat(quick: bool = False) -> list[BenchRow]:
    """Build, solve and per-iteration time of the coat-optimal OCP on the seed plate."""
    cfg = CoatConfig()
    if quick:
        cfg = replace(cfg, max_iter=QUICK_ITERATIONS)
    sol = solve_coat("plate", load_robot(), config=cfg)
    group, case = "coat optimize", f"seed plate, {sol.plan.n_passes} passes, default options"
    met = "met" if sol.wall_s <= GOAL_WALL_S else "not met"
    return [
        BenchRow(group, case, "build (start raster search, IK, NLP, C code)",
                 sol.setup.build_s, "s build"),
        BenchRow(group, case, "ipopt, limited-memory Hessian", sol.wall_s, "s", None,
                 f"{sol.iterations} it, {sol.status}; goal {GOAL_WALL_S:g} s {met}"),
        BenchRow(group, case, "ipopt, processor time", sol.cpu_s, "s", None,
                 "on a shared machine closer to an idle core's wall time"),
        BenchRow(group, case, "ipopt, per iteration", sol.wall_s / max(sol.iterations, 1),
                 "s/iteration"),
    ]


__all__ = ["GOAL_WALL_S", "bench_coat"]
