"""IPOPT through CasADi: exact Hessian, ``expand=True`` by default, quiet."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import casadi as ca

from spraybench.ocp.nlp.solvers.base import SolverAdapter, SolverOptions, SolverReport


class IpoptAdapter(SolverAdapter):
    """The interior-point solver IPOPT (MUMPS linear solver), as shipped with CasADi."""

    name = "ipopt"
    takes_hessian = True

    def configure(self, opti: ca.Opti, *, expand: bool, options: SolverOptions,
                  hessian: ca.Function | None = None, jit: Mapping[str, Any] | None = None
                  ) -> None:
        """Exact Hessian, the given tolerance and iteration limit, no output unless verbose."""
        plugin = {"expand": expand, "print_time": False, "record_time": True,
                  "error_on_fail": False,
                  **({} if hessian is None else {"hess_lag": hessian}), **(jit or {})}
        ipopt: dict[str, Any] = {"print_level": 5 if options.verbose else 0, "sb": "yes",
                                 "tol": float(options.tol), "max_iter": int(options.max_iter),
                                 "hessian_approximation": "exact"}
        ipopt.update(options.extra)
        opti.solver("ipopt", plugin, ipopt)

    def report(self, stats: Mapping[str, Any]) -> SolverReport:
        """IPOPT's ``return_status`` word (e.g. ``Solve_Succeeded``, ``Infeasible_Problem_…``)."""
        iterations, wall = self._common(stats)
        return SolverReport(status=str(stats.get("return_status", "unknown")),
                            success=bool(stats.get("success", False)), iterations=iterations,
                            wall_s=wall)

    def stopped_by_iteration_limit(self, status: str, iterations: int, max_iter: int) -> bool:
        """IPOPT names it: ``Maximum_Iterations_Exceeded``."""
        return status == "Maximum_Iterations_Exceeded"
