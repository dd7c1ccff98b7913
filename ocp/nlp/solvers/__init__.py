"""Solver backends selected by name, and :func:`solve`, which turns a solve into data.

``SOLVERS`` maps a name to its adapter: ``"ipopt"`` (:mod:`ocp.nlp.solvers.ipopt_`) and
``"fatrop"`` (:mod:`ocp.nlp.solvers.fatrop_`). :func:`solve` warm-starts a transcribed OCP from a
guess, runs the backend, and returns an :class:`ocp.nlp.solution.OCPSolution` with the solver's
status, iterations, wall time and the largest violation of the returned point, named; a solve
that does not succeed raises :class:`models.exceptions.SolveFailed` with that solution attached
(``raise_on_failure=False`` returns it instead, for multi-start studies).
"""

from __future__ import annotations

import time

import casadi as ca

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers.base import SolverAdapter, SolverOptions, SolverReport
from spraybench.ocp.nlp.solvers.fatrop_ import FatropAdapter
from spraybench.ocp.nlp.solvers.ipopt_ import IpoptAdapter
from spraybench.ocp.nlp.transcription.base import TranscribedOCP
from spraybench.ocp.nlp.transcription.options import nlp_jit_options

SOLVERS: dict[str, type[SolverAdapter]] = {"ipopt": IpoptAdapter, "fatrop": FatropAdapter}


def get_solver(name: str) -> SolverAdapter:
    """The adapter of the backend ``name``.

    Raises:
        InputError: for an unknown or unavailable backend.
    """
    if name not in SOLVERS:
        raise InputError("solver", f"unknown solver {name!r}; use one of {', '.join(SOLVERS)}")
    if not ca.has_nlpsol(name):
        raise InputError("solver", f"this CasADi build ({ca.__version__}) has no {name!r} "
                         "plugin; use another solver")
    return SOLVERS[name]()


def configure(ocp: TranscribedOCP, solver: str = "ipopt",
              options: SolverOptions | None = None) -> bool:
    """Select and set up the backend on the NLP; CasADi builds it at the next solve.

    Repeated calls with the same solver and options keep the built solver.

    Returns:
        True if the solver was (re)configured, i.e. the next solve builds it.
    """
    opts = options or SolverOptions()
    key = (solver, repr(opts))
    if ocp.solver_key == key:
        return False
    adapter = get_solver(solver)
    t0 = time.perf_counter()
    hessian = ocp.stage_hessian() if adapter.takes_hessian else None
    jit = nlp_jit_options() if ocp.options.jit else None
    adapter.configure(ocp.opti, expand=ocp.options.evaluation == "sx-vm", options=opts,
                      hessian=hessian, jit=jit)
    ocp.configure_s = time.perf_counter() - t0
    ocp.solver_key = key
    ocp.adapter = adapter
    return True


def solve(ocp: TranscribedOCP, guess: Guess, solver: str = "ipopt",
          options: SolverOptions | None = None, *, raise_on_failure: bool = True
          ) -> OCPSolution:
    """Solve a transcribed OCP from a warm start.

    Args:
        ocp: the NLP (built once; may be solved repeatedly from different guesses).
        guess: the initial point.
        solver: backend name, a key of :data:`SOLVERS`.
        options: common solver settings.
        raise_on_failure: raise :class:`SolveFailed` unless the backend reports success.

    Returns:
        The :class:`OCPSolution`.

    Raises:
        SolveFailed: the backend did not succeed (``err.result`` is the solution), or it raised.
        InputError: unknown solver or a guess of the wrong shape.
    """
    fresh = configure(ocp, solver, options)
    adapter: SolverAdapter = ocp.adapter
    ocp.set_initial(guess)
    t0 = time.perf_counter()
    error = ""
    try:
        ocp.opti.solve_limited()
        accessor = ocp.opti.value
    except RuntimeError as e:  # evaluation errors (NaN in a model function…)
        error = str(e).strip().splitlines()[-1]
        accessor = ocp.opti.debug.value
    measured = time.perf_counter() - t0
    try:
        stats = dict(ocp.opti.stats())
    except RuntimeError:
        stats = {}
    report: SolverReport = adapter.report(stats)
    if error and "return_status" not in stats:
        report = SolverReport(status=f"error: {error}", success=False,
                              iterations=report.iterations, wall_s=measured,
                              extras=report.extras)
    try:
        values = ocp.read_values(accessor)
    except RuntimeError:
        values = ocp._flat(guess)
    x, w = ocp.split(values)
    objective, g = ocp.evaluate_values(values)
    worst, per_family = ocp.violations(g)
    wall = report.wall_s if report.wall_s == report.wall_s else measured
    # the first solve after configuring also builds the solver (expansion, derivatives, JIT)
    build = ocp.build_s + ocp.configure_s + max(measured - wall, 0.0) if fresh else 0.0
    stats.update({"extras": dict(report.extras)})
    sol = OCPSolution(
        name=ocp.model.name, solver=adapter.name, transcription=ocp.method, start=guess.name,
        status=report.status, success=report.success, objective=objective,
        iterations=report.iterations, wall_s=wall, build_s=build, t=ocp.t.copy(),
        x=x, w=w, outputs=ocp.node_outputs(x, w), max_violation=worst, violations=per_family,
        stats=stats)
    if raise_on_failure and not sol.success:
        binding = ocp.binding_rows(g)
        hint = f"; at bound: {binding}" if binding else ""
        advice = failure_advice(sol, options, "relax the limits or change the boundary states "
                                "or horizon")
        raise SolveFailed(
            f"OCP '{ocp.model.name}': {adapter.name} stopped with status '{report.status}' "
            f"after {report.iterations} iterations (start '{guess.name}'); largest violation: "
            f"{worst.describe()}{hint}; {advice}", result=sol)
    return sol


def iteration_limit_advice(max_iter: int, field: str = "max_iter") -> str:
    """The advice for a solve stopped by the iteration limit, naming its field (or option)."""
    return f"raise {field} (now {max_iter})"


def failure_advice(solution: OCPSolution, options: SolverOptions | None, otherwise: str) -> str:
    """What to do about a failed solve: raise the iteration limit if it stopped the solver.

    Args:
        solution: the failed solve (its solver, status and iterations).
        options: the settings it ran with (default :class:`SolverOptions`).
        otherwise: the advice for any other failure (the problem's own: relax a limit…).
    """
    max_iter = (options or SolverOptions()).max_iter
    adapter = SOLVERS.get(solution.solver)
    if adapter is not None and adapter().stopped_by_iteration_limit(
            solution.status, solution.iterations, max_iter):
        return iteration_limit_advice(max_iter)
    return otherwise


__all__ = ["SOLVERS", "SolverOptions", "configure", "failure_advice", "get_solver",
           "iteration_limit_advice", "solve"]
