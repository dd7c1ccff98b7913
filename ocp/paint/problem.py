"""Problem 2 as data: a painting OCP of the robot along a path, checked before any solve.

:class:`PaintFormulation` holds the formulation's settings (objective, tolerances, modes,
limits), declared once: :class:`PaintProblem` (the problem of one path, robot and start) and
:class:`ocp.paint.scenario.PaintConfig` (the settings of a scenario's OCP) both extend it. What
the settings mean, constraint by constraint: :mod:`ocp.paint.model`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import partial
from typing import Any, Literal

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.paint_path import PaintPath
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.validate import joint_vector, open_interval, positive
from spraybench.ocp.nlp.layout import paint_state_layout
from spraybench.ocp.nlp.problem import JointState, holding_torque
from spraybench.ocp.paint.phases import Phase, free_phases

PaintObjective = Literal["tau", "qdd"]
PAINT_OBJECTIVES: tuple[str, ...] = ("tau", "qdd")
ROLL_MODES: tuple[str, ...] = ("free", "path")
SPEED_NODES: tuple[str, ...] = ("ends", "all")
ENTRY_MODES: tuple[str, ...] = ("state", "speed")


@dataclass(frozen=True, kw_only=True)
class PaintFormulation:
    """The settings of a painting OCP's formulation (keyword-only).

    Attributes:
        objective: ``"tau"`` (∫τᵀτ [N²m²s], default) or ``"qdd"`` (∫q̈ᵀq̈ [rad²/s³]).
        axis_tol_deg: largest angle between the gun axis and the path's gun axis [deg].
        roll: ``"free"`` or ``"path"`` (the path frame's roll, within ``roll_tol_deg``).
        roll_tol_deg: roll tolerance of ``roll="path"`` [deg].
        speed_nodes: where the spot speed is imposed, ``"ends"`` or ``"all"``
            (:mod:`ocp.paint.model`).
        entry: ``"state"`` (default): at the first node of every painting phase after node 0
            the spot velocity and acceleration equal those of the constant-speed motion
            (S·T and S²·dT/ds), so the ramp-up or turnaround hands over smoothly; ``"speed"``:
            only the spot speed along the path there, like the exit.
        torque_limits: |τ| limits (6,) [N m] or ``None``.
        rate_limits: |q̇| limits (6,) [rad/s] or ``None``.
        joint_limits: impose the robot file's joint limits.
        initial_acceleration: fix q̈(0) to this (6,) [rad/s²], or ``None`` (free: the torque
            may jump at the start).
        qdd_weight: weight of ∫q̈ᵀq̈ added to ∫τᵀτ with ``objective="tau"`` [N²m²s³/rad²]
            (keeps the free roll's joint 6, which carries almost no torque, determined).
        position_tol_m: half-width of the spot-position band per axis [m].
    """

    objective: PaintObjective = "tau"
    axis_tol_deg: float = 1.0
    roll: str = "free"
    roll_tol_deg: float = 1.0
    speed_nodes: str = "ends"
    entry: str = "state"
    torque_limits: np.ndarray | None = None
    rate_limits: np.ndarray | None = None
    joint_limits: bool = True
    initial_acceleration: np.ndarray | None = None
    qdd_weight: float = 1.0
    position_tol_m: float = 1e-5

    def formulation(self) -> dict[str, Any]:
        """The formulation's fields by name (to build a :class:`PaintProblem` from them)."""
        return {f.name: getattr(self, f.name) for f in fields(PaintFormulation)}

    def _check_formulation(self, where: str) -> None:
        """Validate the settings and store the limits as arrays (``where`` opens messages)."""
        for name, allowed in (("objective", PAINT_OBJECTIVES), ("roll", ROLL_MODES),
                              ("speed_nodes", SPEED_NODES), ("entry", ENTRY_MODES)):
            v = getattr(self, name)
            if v not in allowed:
                raise InputError(f"{where}: {name}", f"use one of {', '.join(allowed)}, got "
                                 f"{v!r}")
        positive(self.qdd_weight, f"{where}: qdd_weight", allow_zero=True)
        positive(self.position_tol_m, f"{where}: position_tol_m", unit="m")
        for name in ("axis_tol_deg", "roll_tol_deg"):
            open_interval(getattr(self, name), f"{where}: {name}", 0.0, 90.0, unit="deg")
        for name in ("torque_limits", "rate_limits"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, joint_vector(v, f"{where}: {name}",
                                                            positive=True))
        if self.initial_acceleration is not None:
            object.__setattr__(self, "initial_acceleration", joint_vector(
                self.initial_acceleration, f"{where}: initial_acceleration"))


def describe_objective(formulation: PaintFormulation) -> str:
    """The objective of a painting OCP as one formula, e.g. ``∫(τᵀτ + q̈ᵀq̈)``.

    The one statement of the objective (the Lagrange term of :mod:`ocp.paint.model`): the CLI
    help, the CLI's output and the report all quote it.

    Args:
        formulation: the settings (``objective`` and ``qdd_weight``).
    """
    if formulation.objective == "qdd":
        return "∫q̈ᵀq̈"
    w = formulation.qdd_weight
    if w == 0.0:
        return "∫τᵀτ"
    return f"∫(τᵀτ + {'' if w == 1.0 else f'{w:g}·'}q̈ᵀq̈)"


@dataclass(frozen=True)
class PaintProblem(PaintFormulation):
    """A painting OCP of the robot along a path (the formulation's settings are keywords).

    Attributes:
        robot: the model.
        path: the paint path (:class:`models.paths.geometry.paint_path.CurvePath`, a raster
            polyline, or a raster with curved passes).
        speed: spot speed S on the painting segments [m/s].
        phases: the phases (:func:`ocp.paint.phases.path_phases`).
        initial: the state at t = 0 (at rest after a ramp-up phase; on the path at speed
            without one).
        name: identifier for messages.

    The formulation's settings: :class:`PaintFormulation`.

    Raises:
        InputError: on inconsistent data, before any solve.
    """

    robot: Robot
    path: PaintPath
    speed: float
    phases: tuple[Phase, ...]
    initial: JointState
    name: str = "paint"

    def __post_init__(self) -> None:
        where = f"painting OCP '{self.name}'"
        if not self.phases or not any(p.painting for p in self.phases):
            raise InputError(f"{where}: phases", "need at least one painting phase")
        self._check_formulation(where)
        positive(self.speed, f"{where}: speed", unit="m/s")
        if not isinstance(self.initial, JointState):
            raise InputError(f"{where}: initial", "must be a JointState(q, qd)")
        if self.phases[0].kind == "ramp" and not self.initial.at_rest:
            raise InputError(f"{where}: initial", "a ramp-up starts from rest (qd = 0)")
        self.limits.check_state(self.initial.q, self.initial.qd,
                                where=f"{where}: initial state", which="initial",
                                holding_torque=partial(holding_torque, self.robot))

    # ------------------------------------------------------------------ helpers
    @property
    def limits(self) -> Limits:
        """The limits imposed: joint (if ``joint_limits``), rate and torque limits."""
        return Limits.from_robot(self.robot, rate=self.rate_limits, torque=self.torque_limits,
                                 position=self.joint_limits)

    @property
    def intervals(self) -> int:
        """N, the intervals of all phases."""
        return sum(p.intervals for p in self.phases)

    @property
    def free(self) -> tuple[int, ...]:
        """Indices of the phases with a free duration."""
        return free_phases(self.phases)

    @property
    def nx(self) -> int:
        """Number of states: q, q̇, q̈, u and one duration per free phase."""
        return paint_state_layout(len(self.free)).size

    @property
    def standoff(self) -> float:
        """Nozzle-to-spot distance along the gun axis [m] (the robot file's)."""
        return float(self.robot.params.tool.standoff)

    def tool_force(self) -> np.ndarray:
        """The paint thrust on the gun at the nozzle in frame 6, (0, 0, −thrust) [N]."""
        return np.array([0.0, 0.0, -self.robot.params.tool.thrust])

    def interval_lengths(self, durations: np.ndarray | None = None) -> np.ndarray:
        """Physical length of every interval [s], (N,).

        Args:
            durations: the free phases' durations in order (default: their guesses).
        """
        d = self.durations(durations)
        return np.concatenate([np.full(p.intervals, d[i] / p.intervals)
                               for i, p in enumerate(self.phases)])

    def durations(self, free_values: np.ndarray | None = None) -> np.ndarray:
        """Every phase's duration [s]: fixed ones, free ones from ``free_values`` or guesses."""
        d = np.array([p.guess_s for p in self.phases], dtype=float)
        if free_values is not None:
            fv = np.asarray(free_values, dtype=float).ravel()
            if fv.size != len(self.free):
                raise InputError("durations", f"need {len(self.free)} free durations")
            d[list(self.free)] = fv
        return d

    def with_changes(self, **changes: object) -> PaintProblem:
        """A copy with some fields replaced (validated again)."""
        return replace(self, **changes)  # type: ignore[arg-type]


__all__ = [
    "ENTRY_MODES",
    "PAINT_OBJECTIVES",
    "ROLL_MODES",
    "SPEED_NODES",
    "PaintFormulation",
    "PaintObjective",
    "PaintProblem",
    "describe_objective",
]
