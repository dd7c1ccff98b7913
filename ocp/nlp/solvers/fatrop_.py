"""fatrop through CasADi: the OCP structure detected automatically from the Jacobian.

fatrop (a structure-exploiting interior-point method, Riccati-based linear algebra) needs
the stage-wise layout of :mod:`ocp.nlp.transcription.base`. With ``structure_detection: "auto"``
CasADi reads N and the per-stage sizes (nx, nu, ng) from the sparsity of the constraint
Jacobian; :meth:`FatropAdapter.report` returns them so callers can check that the detected
structure is the transcription's (N stages of nx states), not a single dense stage.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import casadi as ca

from spraybench.models.tolerances import FATROP_LU_PIVOT_TOL
from spraybench.ocp.nlp.solvers.base import SolverAdapter, SolverOptions, SolverReport


class FatropAdapter(SolverAdapter):
    """The OCP solver fatrop, shipped with CasADi ≥ 3.6.7."""

    name = "fatrop"

    def configure(self, opti: ca.Opti, *, expand: bool, options: SolverOptions,
                  hessian: ca.Function | None = None, jit: Mapping[str, Any] | None = None
                  ) -> None:
        """Automatic structure detection, exact Hessian, quiet unless verbose.

        fatrop's nlpsol takes no ``hess_lag``: ``hessian`` is ignored (CasADi's own is used).
        The LU pivot tolerance is :data:`models.tolerances.FATROP_LU_PIVOT_TOL` (why: there).
        """
        fatrop: dict[str, Any] = {"print_level": 5 if options.verbose else 0,
                                  "tol": float(options.tol),
                                  "max_iter": int(options.max_iter),
                                  "linsol_lu_fact_tol": FATROP_LU_PIVOT_TOL}
        fatrop.update(options.extra)
        plugin: dict[str, Any] = {"expand": expand, "print_time": False, "record_time": True,
                  "error_on_fail": False, "structure_detection": "auto", "fatrop": fatrop}
        plugin.update(jit or {})
        opti.solver("fatrop", plugin)

    def report(self, stats: Mapping[str, Any]) -> SolverReport:
        """Fatrop's return flag and the detected structure (``N``, ``nx``, ``nu``, ``ng``)."""
        iterations, wall = self._common(stats)
        flag = stats.get("return_status", "unknown")
        unified = stats.get("unified_return_status", "")
        status = f"fatrop flag {flag}" + (f" ({unified})" if unified else "")
        extras = {"structure": {key: stats.get(key) for key in ("N", "nx", "nu", "ng")}}
        return SolverReport(status=status, success=bool(stats.get("success", False)),
                            iterations=iterations, wall_s=wall, extras=extras)
