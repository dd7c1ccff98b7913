"""The contract of a solver backend: configure an Opti instance, read its statistics.

One small adapter per backend (:mod:`ocp.nlp.solvers.ipopt_`, :mod:`ocp.nlp.solvers.fatrop_`), as in
qpsolvers. Both are quiet by default and use the exact Hessian of the Lagrangian.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import casadi as ca

from spraybench.models.exceptions import InputError


@dataclass(frozen=True)
class SolverOptions:
    """Settings shared by the backends.

    Attributes:
        max_iter: iteration limit.
        tol: overall (scaled) convergence tolerance.
        verbose: let the solver print its iterations.
        extra: backend-specific options, passed through (IPOPT or fatrop names).
    """

    max_iter: int = 500
    tol: float = 1e-8
    verbose: bool = False
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int) or \
                self.max_iter < 0:
            raise InputError("SolverOptions.max_iter", f"must be an integer >= 0, got "
                             f"{self.max_iter!r}")
        if not (isinstance(self.tol, (int, float)) and 0.0 < self.tol < 1.0):
            raise InputError("SolverOptions.tol", f"must be in (0, 1), got {self.tol!r}")


@dataclass(frozen=True)
class SolverReport:
    """What a backend says about one solve.

    Attributes:
        status: the backend's own status word or flag.
        success: the backend reports success.
        iterations: iterations.
        wall_s: the backend's wall time [s] (from CasADi's ``t_wall_total``).
        extras: backend-specific facts (fatrop's detected structure…).
    """

    status: str
    success: bool
    iterations: int
    wall_s: float
    extras: Mapping[str, Any] = field(default_factory=dict)


class SolverAdapter(ABC):
    """One NLP backend behind CasADi's Opti."""

    name: str = "base"
    #: The backend takes a Hessian of the Lagrangian (``hess_lag``, upper triangle): IPOPT
    #: does, fatrop's nlpsol does not.
    takes_hessian: bool = False

    @abstractmethod
    def configure(self, opti: ca.Opti, *, expand: bool, options: SolverOptions,
                  hessian: ca.Function | None = None, jit: Mapping[str, Any] | None = None
                  ) -> None:
        """Select and set up the backend on ``opti``.

        Args:
            opti: the Opti instance.
            expand: expand the NLP to SX (CasADi's virtual machine) before solving.
            options: common settings.
            hessian: the Hessian of the Lagrangian (``hess_lag`` of CasADi's nlpsol), or
                ``None`` for CasADi's own.
            jit: nlpsol options that compile the NLP's functions (CasADi's JIT), or ``None``.
        """

    @abstractmethod
    def report(self, stats: Mapping[str, Any]) -> SolverReport:
        """Translate CasADi's solver statistics."""

    def stopped_by_iteration_limit(self, status: str, iterations: int, max_iter: int) -> bool:
        """Whether the iteration limit stopped a failed solve (default: the count reached it)."""
        return iterations >= max_iter

    @staticmethod
    def _common(stats: Mapping[str, Any]) -> tuple[int, float]:
        iterations = int(stats.get("iter_count", -1))
        wall = float(stats.get("t_wall_total", float("nan")))
        return iterations, wall
