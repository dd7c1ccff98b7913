"""An optimal-control problem of the 6R robot, as data that checks itself before any solve.

The problem is the full nonlinear robot (RNEA/ABA of :mod:`models.robot.dynamics`) over a fixed
horizon [0, T] split into N intervals, with

- a dynamics *form* (see :mod:`ocp.robot.forms`): ``"inverse"`` (the decoupled input u = q̈ − q̈_d is
  the control and the torque τ = RNEA(q, q̇, q̈) an expression) or ``"forward"`` (τ is the
  control and q̈ = ABA(q, q̇, τ));
- a *hold* of that control over each interval: ``"zoh"`` (piecewise constant) or ``"foh"``
  (piecewise linear and continuous; the control becomes a state and its rate the decision);
- an *objective*: ``"u"`` = ∫uᵀu dt, the seed's index (4.8) with ρ = 1 and without the ½
  [rad²/s³]; ``"tau"`` = ∫τᵀτ dt, the actuator effort [N²m²s]; ``"electrical"`` = the electrical
  energy of :class:`MotorModel` [J];
- boundary states (the initial one fixed, the terminal one fixed or free), joint limits (the
  robot file's), optional joint-rate and torque limits.

Validation happens in ``__post_init__`` and raises :class:`models.exceptions.InputError` with one
line (what, where, how to fix): a boundary state outside the joint or rate limits, a torque
limit below the gravity torque of a resting boundary state (the seed's start-up holds the arm
at rest at q_d(0), which takes τ = g(q_d(0))), a reference shorter than the horizon, …
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import Literal

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import ROUNDOFF_REL, TIME_ROUNDOFF_S
from spraybench.models.trajectory import JointTrajectory
from spraybench.models.validate import joint_vector

Objective = Literal["u", "tau", "electrical"]
DynamicsForm = Literal["inverse", "forward"]
ControlHold = Literal["zoh", "foh"]

OBJECTIVES: tuple[str, ...] = ("u", "tau", "electrical")
FORMS: tuple[str, ...] = ("inverse", "forward")
HOLDS: tuple[str, ...] = ("zoh", "foh")
N_JOINTS = 6

def holding_torque(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The torque that holds the arm at rest at q against gravity and the paint thrust [N m].

    Args:
        robot: the robot (its tool's thrust loads the gun at the nozzle).
        q: joint positions (6,) [rad].
    """
    z = np.zeros(N_JOINTS)
    return np.asarray(robot.rnea(q, z, z, np.array([0.0, 0.0, -robot.params.tool.thrust])))


@dataclass(frozen=True)
class JointState:
    """A joint-space state of the robot.

    Attributes:
        q: joint positions (6,) [rad].
        qd: joint rates (6,) [rad/s].
    """

    q: np.ndarray
    qd: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "q", joint_vector(self.q, "JointState.q"))
        object.__setattr__(self, "qd", joint_vector(self.qd, "JointState.qd"))

    @property
    def at_rest(self) -> bool:
        """True if every joint rate is exactly zero."""
        return bool(np.all(self.qd == 0.0))


@dataclass(frozen=True)
class MotorModel:
    """Joint drives for the electrical-energy objective.

    Model (per joint i, a DC motor behind a gear of ratio G_i, no friction or iron losses):
    motor current i_i = τ_i / (G_i k_i), copper loss R_i i_i², mechanical power τ_i q̇_i, so the
    electrical power drawn is P = Σ_i [R_i/(G_i k_i)² τ_i² + τ_i q̇_i]. Regeneration is ideal
    (P < 0 is credited), which keeps the integrand smooth. By the work–energy theorem the
    mechanical part integrates to the change of kinetic plus potential energy, fixed by the
    boundary states, so minimising this energy is minimising the weighted ∫τᵀWτ with
    W = diag(R/(Gk)²); :mod:`tests.test_ocp_transfer` checks that balance.

    Attributes:
        gear_ratio: G (6,) [-].
        torque_constant: k (6,) [N m/A].
        resistance: winding resistance R (6,) [Ω].
    """

    gear_ratio: np.ndarray
    torque_constant: np.ndarray
    resistance: np.ndarray

    def __post_init__(self) -> None:
        for name in ("gear_ratio", "torque_constant", "resistance"):
            arr = joint_vector(getattr(self, name), f"MotorModel.{name}", positive=True)
            if not np.all(np.isfinite(arr)):
                raise InputError(f"MotorModel.{name}", "must be finite")
            object.__setattr__(self, name, arr)

    @property
    def copper_weight(self) -> np.ndarray:
        """W_i = R_i/(G_i k_i)² of P = τᵀWτ + τᵀq̇ [W/(N m)²]."""
        return self.resistance / (self.gear_ratio * self.torque_constant) ** 2


@dataclass(frozen=True)
class OCPProblem:
    """A fixed-horizon optimal-control problem of the robot.

    Attributes:
        robot: the model (its joint limits are used; its paint thrust loads the tool).
        horizon: T [s].
        intervals: N, the number of intervals (shooting or collocation).
        initial: the state at t = 0 (fixed).
        terminal: the state at t = T (fixed), or ``None`` for a free terminal state.
        reference: q_d(t); the decoupled input is u = q̈ − q̈_d (default: q_d ≡ 0, u = q̈). The
            OCP's time t maps to the reference's time ``reference_t0 + t``.
        reference_t0: reference time at the start of the horizon [s].
        objective: ``"u"``, ``"tau"`` or ``"electrical"`` (see the module docstring).
        dynamics: ``"inverse"`` or ``"forward"``.
        hold: ``"zoh"`` or ``"foh"``.
        torque_limits: symmetric actuator limits |τ_i| ≤ τ_max,i (6,) [N m] (inf: none), or
            ``None``.
        rate_limits: symmetric joint-rate limits |q̇_i| ≤ q̇_max,i (6,) [rad/s], or ``None``.
        joint_limits: impose the robot file's joint limits on q(t).
        motor: drives of the ``"electrical"`` objective.
        name: a short identifier for messages and reports.

    Raises:
        InputError: on any inconsistent or contradictory input (see the module docstring).
    """

    robot: Robot
    horizon: float
    intervals: int
    initial: JointState
    terminal: JointState | None = None
    reference: JointTrajectory | None = None
    reference_t0: float = 0.0
    objective: Objective = "u"
    dynamics: DynamicsForm = "inverse"
    hold: ControlHold = "foh"
    torque_limits: np.ndarray | None = None
    rate_limits: np.ndarray | None = None
    joint_limits: bool = True
    motor: MotorModel | None = None
    name: str = "ocp"

    def __post_init__(self) -> None:
        where = f"OCP '{self.name}'"
        T = self.horizon
        if not isinstance(T, (int, float)) or not math.isfinite(T) or T <= 0.0:
            raise InputError(f"{where}: horizon", f"must be a finite T > 0 [s], got {T!r}")
        object.__setattr__(self, "horizon", float(T))
        N = self.intervals
        if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 1:
            raise InputError(f"{where}: intervals", f"N must be an integer >= 1, got {N!r}")
        object.__setattr__(self, "intervals", int(N))
        for name, allowed in (("objective", OBJECTIVES), ("dynamics", FORMS), ("hold", HOLDS)):
            v = getattr(self, name)
            if v not in allowed:
                raise InputError(f"{where}: {name}", f"use one of {', '.join(allowed)}, got {v!r}")
        if not isinstance(self.initial, JointState):
            raise InputError(f"{where}: initial", "must be a JointState(q, qd)")
        if self.terminal is not None and not isinstance(self.terminal, JointState):
            raise InputError(f"{where}: terminal", "must be a JointState(q, qd) or None")
        if self.objective == "electrical" and self.motor is None:
            raise InputError(f"{where}: motor", "the 'electrical' objective needs a MotorModel "
                             "(gear ratios, torque constants, resistances)")
        if self.torque_limits is not None:
            object.__setattr__(self, "torque_limits", joint_vector(
                self.torque_limits, f"{where}: torque_limits [N m]", positive=True))
        if self.rate_limits is not None:
            object.__setattr__(self, "rate_limits", joint_vector(
                self.rate_limits, f"{where}: rate_limits [rad/s]", positive=True))
        if not math.isfinite(self.reference_t0):
            raise InputError(f"{where}: reference_t0", "must be finite")
        if self.reference is not None:
            end = self.reference_t0 + self.horizon
            if self.reference_t0 < 0.0 or end > (self.reference.duration * (1 + ROUNDOFF_REL)
                                                + TIME_ROUNDOFF_S):
                raise InputError(
                    f"{where}: reference", f"the horizon [{self.reference_t0:g}, {end:g}] s "
                    f"leaves the reference '{self.reference.name}' (duration "
                    f"{self.reference.duration:g} s); shorten the horizon or extend the "
                    "reference")
        self._check_boundary("initial", self.initial)
        if self.terminal is not None:
            self._check_boundary("terminal", self.terminal)

    # ------------------------------------------------------------------ checks
    def _check_boundary(self, which: str, state: JointState) -> None:
        self.limits.check_state(state.q, state.qd, where=f"OCP '{self.name}': {which} state",
                                which=which, holding_torque=partial(holding_torque, self.robot))

    # ------------------------------------------------------------------ helpers
    @property
    def limits(self) -> Limits:
        """The limits imposed: joint (if ``joint_limits``), rate and torque limits."""
        return Limits.from_robot(self.robot, rate=self.rate_limits, torque=self.torque_limits,
                                 position=self.joint_limits)

    @property
    def step(self) -> float:
        """The interval length h = T/N [s]."""
        return self.horizon / self.intervals

    def node_times(self) -> np.ndarray:
        """The N + 1 node times t_k = k·h [s] (OCP time, starting at 0)."""
        return np.linspace(0.0, self.horizon, self.intervals + 1)

    def reference_samples(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_d, q̇_d, q̈_d at OCP times ``t`` [s], each (len(t), 6); zeros without a reference."""
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        if self.reference is None:
            z = np.zeros((ts.size, N_JOINTS))
            return z, z.copy(), z.copy()
        return self.reference.sample(self.reference_t0 + ts)

    def tool_force(self) -> np.ndarray:
        """The force on the gun at the nozzle in frame 6, (0, 0, −thrust) [N]."""
        return np.array([0.0, 0.0, -self.robot.params.tool.thrust])

    def with_changes(self, **changes: object) -> OCPProblem:
        """A copy with some fields replaced (validated again)."""
        from dataclasses import fields, replace

        names = {f.name for f in fields(self) if f.init}
        bad = sorted(set(changes) - names)
        if bad:
            raise InputError(f"OCP '{self.name}'", f"unknown field(s) {bad}")
        return replace(self, **changes)  # type: ignore[arg-type]
