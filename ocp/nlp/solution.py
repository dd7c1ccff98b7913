"""A solved (or failed) OCP as data: status, iterations, wall time, trajectories, violations.

Modelled on qpsolvers' ``Solution``: the solution knows whether the solver succeeded, how long
it took, and its largest constraint violation, named by constraint family, row, stage and time,
so that a failed solve can say exactly what went wrong (:class:`models.exceptions.SolveFailed`
carries the solution).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spraybench.models.exceptions import EXIT_INTERNAL, SprayBenchError


@dataclass(frozen=True)
class Violation:
    """One constraint row's violation.

    Attributes:
        constraint: the constraint family (``"torque limit"``, ``"dynamics"``…).
        label: the row (``"joint 2"``, ``"e3"``).
        stage: the node or interval index k.
        time: t_k [s].
        amount: by how much the row is violated, in ``unit`` (0 if satisfied).
        unit: unit of ``amount``.
        relative: ``amount`` divided by the row's scale (a torque limit, a state scale) [-].
    """

    constraint: str
    label: str
    stage: int
    time: float
    amount: float
    unit: str
    relative: float

    def describe(self) -> str:
        """One phrase: ``torque limit (joint 1) at stage 12, t = 0.036 s, by 53.2 N m``."""
        return (f"{self.constraint} ({self.label}) at stage {self.stage}, t = {self.time:.6g} s, "
                f"by {self.amount:.4g} {self.unit}")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"constraint": self.constraint, "label": self.label, "stage": self.stage,
                "time_s": self.time, "amount": self.amount, "unit": self.unit,
                "relative": self.relative}


NO_VIOLATION = Violation("none", "", 0, 0.0, 0.0, "", 0.0)


@dataclass(frozen=True)
class OCPSolution:
    """The result of one solve of a transcribed OCP.

    Attributes:
        name: the problem's name.
        solver: the backend (``"ipopt"``, ``"fatrop"``).
        transcription: ``"multiple-shooting"`` or ``"collocation"``.
        start: the name of the initial guess.
        status: the solver's own return status (IPOPT's word, fatrop's flag).
        success: the solver reports success.
        objective: the NLP objective at the returned point, unscaled, on the problem's index.
        iterations: solver iterations.
        wall_s: the solver's wall time [s] (excludes building the NLP).
        build_s: time to transcribe the NLP and construct the solver [s], spent by the first
            solve of an NLP with a given solver (0 for later solves, which reuse it).
        t: node times (N + 1,) [s].
        x: states at the nodes (N + 1, nx).
        w: controls on the intervals (N, nw).
        outputs: named node quantities (for the robot q, qd, qdd, tau, u; each (N + 1, 6));
            at the last node a zero-order-hold control is taken from the last interval.
        max_violation: the largest violation relative to its row's scale.
        violations: the largest violation of each constraint family.
        stats: the solver's statistics (raw).
    """

    name: str
    solver: str
    transcription: str
    start: str
    status: str
    success: bool
    objective: float
    iterations: int
    wall_s: float
    build_s: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    outputs: Mapping[str, np.ndarray] = field(repr=False)
    max_violation: Violation
    violations: Mapping[str, Violation] = field(repr=False)
    stats: Mapping[str, Any] = field(repr=False, compare=False)

    def is_optimal(self, eps: float) -> bool:
        """Success and every constraint row satisfied to ``eps`` relative to its scale."""
        return self.success and self.max_violation.relative <= eps

    @property
    def intervals(self) -> int:
        """N."""
        return int(self.w.shape[0])

    def output(self, name: str) -> np.ndarray:
        """A node quantity by name (``"tau"``…), (N + 1, ·)."""
        try:
            return self.outputs[name]
        except KeyError as e:
            raise KeyError(f"no output {name!r}; have {sorted(self.outputs)}") from e

    def summary(self) -> dict[str, Any]:
        """JSON-ready headline fields."""
        return {"status": "success" if self.success else self.status,
                "solver_status": self.status, "objective": self.objective,
                "iterations": self.iterations, "wall_s": self.wall_s, "build_s": self.build_s,
                "solver": self.solver, "transcription": self.transcription, "start": self.start,
                "N": self.intervals, "max_violation": self.max_violation.as_dict()}


class InvariantViolated(SprayBenchError):
    """A property that must hold by construction does not (a bug, not a user error).

    Example: the OCP's optimum above the cost of a feasible point of the same NLP.
    """

    exit_code = EXIT_INTERNAL
