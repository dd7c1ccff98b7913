"""A continuous-time OCP in stage form, independent of robots: what a transcription needs.

A :class:`StageModel` is ẋ = f(x, w, r(t)) on [0, T] with the control w held constant over
each of N intervals, a Lagrange term L(x, w, r), path constraints c(x, w, r) ∈ [lower, upper]
evaluated at the nodes, and boundary conditions on selected state components. ``r(t)`` is a
known signal (the reference q_d, q̇_d, q̈_d for the robot) that the transcription samples where
it needs it; it is a number in the NLP, never a decision variable.

Multi-phase problems (the painting OCPs: a ramp-up, then painting segments) use two optional
pieces of per-stage data. :class:`StageData` appends known numbers to r: one row per interval
(seen by f and L everywhere on that interval, its end included) and one row per node (seen by
the path constraints at that node), so a phase's time scale or path segment can change from one
interval to the next without a signal that jumps at a node. :attr:`PathConstraint.nodes`
restricts a constraint to some nodes (the painting segment), instead of rows that vanish
elsewhere (an identically zero equality row would make the constraint Jacobian rank-deficient).

The robot's problem (:class:`ocp.nlp.problem.OCPProblem`) is compiled into a stage model by
:func:`ocp.robot.forms.build_stage_model`; tests build one directly (the double integrator) to check
the transcriptions against the analytic law. Every CasADi function here is built once per
problem.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError


@dataclass(frozen=True)
class PathConstraint:
    """Rows lower ≤ c(x, w, r) ≤ upper imposed at the nodes.

    A constraint that does not depend on the control is imposed at all N + 1 nodes; one that
    does (a torque with a zero-order-hold control) at the N interval starts, where w_k is
    defined. With ``nodes`` it is imposed only at the listed nodes, and inside interval k
    (``path_inside``) only if both k and k + 1 are listed; ``interior=False`` keeps it at the
    nodes even with ``path_inside`` (an equality inside every interval can over-determine the
    controls).

    Attributes:
        name: family name used in violation reports (``"torque limit"``).
        function: ``(x, w, r) -> c`` (m,), with inputs named x, w, r and the output c.
        lower: lower bounds (m,) (``-inf`` for none).
        upper: upper bounds (m,) (``inf`` for none).
        labels: one name per row (``"joint 1"``…).
        unit: unit of c (``"N m"``).
        scale: a typical magnitude per row, used to scale the NLP row and to rank violations.
        nodes: the node indices where it is imposed (``None``: every node).
        interior: also impose it inside the intervals when the transcription asks for it.
    """

    name: str
    function: ca.Function
    lower: np.ndarray
    upper: np.ndarray
    labels: tuple[str, ...]
    unit: str
    scale: np.ndarray
    nodes: frozenset[int] | None = None
    interior: bool = True

    def at_node(self, k: int) -> bool:
        """True if the constraint is imposed at node k."""
        return self.nodes is None or k in self.nodes

    def inside(self, k: int) -> bool:
        """True if imposed inside interval k (``interior`` and both of its nodes listed)."""
        return self.interior and (self.nodes is None or (k in self.nodes and k + 1 in self.nodes))

    @property
    def size(self) -> int:
        """The number of rows m."""
        return int(self.function.size1_out(0))

    @property
    def uses_control(self) -> bool:
        """True if c depends on w (then it is not imposed at the last node)."""
        return any(self.function.which_depends("w", ["c"], 1, False))


@dataclass(frozen=True)
class BoundaryCondition:
    """x_i(t_b) = value_i for the listed state components i.

    Attributes:
        name: ``"initial state"`` or ``"terminal state"``.
        indices: the fixed state components.
        values: their values.
        labels: one name per fixed component (``"e1"``, ``"qd3"``…).
        unit: units per component.
    """

    name: str
    indices: tuple[int, ...]
    values: np.ndarray
    labels: tuple[str, ...]
    unit: tuple[str, ...]


@dataclass(frozen=True)
class StageData:
    """Known numbers per interval and per node, appended to the signal r (module docstring).

    Attributes:
        intervals: (N, nd): row k is seen on interval k (all its samples, both ends included).
        nodes: (N + 1, nd): row k is seen by the path constraints at node k (and by the
            model's outputs there).
    """

    intervals: np.ndarray
    nodes: np.ndarray

    def __post_init__(self) -> None:
        a = np.asarray(self.intervals, dtype=float)
        b = np.asarray(self.nodes, dtype=float)
        if a.ndim != 2 or b.ndim != 2 or b.shape != (a.shape[0] + 1, a.shape[1]) or not (
                np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise InputError("StageData", f"need finite intervals (N, nd) and nodes (N+1, nd), "
                             f"got {a.shape} and {b.shape}")
        object.__setattr__(self, "intervals", a)
        object.__setattr__(self, "nodes", b)

    @property
    def size(self) -> int:
        """nd, the number of data per stage."""
        return int(self.intervals.shape[1])


@dataclass(frozen=True)
class StageModel:
    """ẋ = f(x, w, r), min ∫L dt, path and boundary constraints, over N intervals of [0, T].

    Attributes:
        name: identifier.
        horizon: T [s].
        intervals: N.
        ode: ``(x, w, r) -> xdot``.
        lagrange: ``(x, w, r) -> L`` (scalar).
        signal: ``t (n,) -> r (n, nr)``, the known time signal (NumPy).
        initial: the initial condition.
        terminal: the terminal condition, or ``None``.
        path: path constraints.
        state_names: one name per state component.
        control_names: one name per control component.
        state_unit: unit per state component.
        control_unit: unit per control component.
        outputs: optional ``(x, w, r) -> named outputs`` (for the robot: q, qd, qdd, tau, u)
            evaluated at the nodes of a solution.
        state_scale_floor: smallest scale of each state component when scaling from a guess.
        control_scale_floor: the same for the controls.
        stage_data: optional per-stage data appended to r (``None``: r is the signal alone).
    """

    name: str
    horizon: float
    intervals: int
    ode: ca.Function
    lagrange: ca.Function
    signal: Callable[[np.ndarray], np.ndarray]
    initial: BoundaryCondition
    terminal: BoundaryCondition | None
    path: tuple[PathConstraint, ...]
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    state_unit: tuple[str, ...]
    control_unit: tuple[str, ...]
    outputs: ca.Function | None = None
    state_scale_floor: np.ndarray | None = field(default=None, repr=False)
    control_scale_floor: np.ndarray | None = field(default=None, repr=False)
    stage_data: StageData | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        nx, nw = self.nx, self.nw
        if self.stage_data is not None and (self.stage_data.intervals.shape[0] != self.intervals
                                            or self.stage_data.size > self.nr):
            raise InputError(f"StageModel '{self.name}'", "stage data needs one row per "
                             "interval and at most nr columns")
        if self.ode.n_in() != 3 or self.ode.size1_out(0) != nx:
            raise InputError(f"StageModel '{self.name}'", "ode must be (x, w, r) -> xdot with "
                             "xdot the size of x")
        if self.lagrange.size1_in(0) != nx or self.lagrange.size1_in(1) != nw:
            raise InputError(f"StageModel '{self.name}'", "lagrange must take (x, w, r) of the "
                             "ode's sizes")
        if len(self.state_names) != nx or len(self.control_names) != nw:
            raise InputError(f"StageModel '{self.name}'", "one name per state and control")
        for bc in (self.initial, self.terminal):
            if bc is not None and any(not 0 <= i < nx for i in bc.indices):
                raise InputError(f"StageModel '{self.name}': {bc.name}",
                                 f"state index out of range 0..{nx - 1}")
        for pc in self.path:
            if not (pc.lower.shape == pc.upper.shape == pc.scale.shape == (pc.size,)):
                raise InputError(f"StageModel '{self.name}': {pc.name}",
                                 "lower, upper and scale must have one entry per row")
            if np.any(pc.lower > pc.upper):
                raise InputError(f"StageModel '{self.name}': {pc.name}",
                                 "a lower bound is above its upper bound")
            if pc.nodes is not None and any(not 0 <= k <= self.intervals for k in pc.nodes):
                raise InputError(f"StageModel '{self.name}': {pc.name}",
                                 f"node index out of range 0..{self.intervals}")

    @property
    def nx(self) -> int:
        """Number of states."""
        return int(self.ode.size1_in(0))

    @property
    def nw(self) -> int:
        """Number of controls (per interval)."""
        return int(self.ode.size1_in(1))

    @property
    def nr(self) -> int:
        """Size of the signal r(t)."""
        return int(self.ode.size1_in(2))

    @property
    def step(self) -> float:
        """H = T/N [s]."""
        return self.horizon / self.intervals

    def node_times(self) -> np.ndarray:
        """t_k = k·h, k = 0…N [s]."""
        return np.linspace(0.0, self.horizon, self.intervals + 1)

    @property
    def nd(self) -> int:
        """Number of stage data appended to the signal (0 without stage data)."""
        return 0 if self.stage_data is None else self.stage_data.size

    def sample_signal(self, t: np.ndarray, data: np.ndarray | None = None) -> np.ndarray:
        """R at times ``t`` as an (nr, len(t)) array (columns are times).

        Args:
            t: times [s].
            data: the stage-data row of each time (len(t), nd), required with stage data.
        """
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        nd = self.nd
        r = np.asarray(self.signal(ts), dtype=float).reshape(ts.size, self.nr - nd)
        if nd:
            if data is None:
                raise InputError(f"StageModel '{self.name}'", "sampling r needs the stage data "
                                 "of every sample")
            r = np.hstack([r, np.asarray(data, dtype=float).reshape(ts.size, nd)])
        return r.T.copy()

    def interval_data(self, per_interval: int) -> np.ndarray | None:
        """Stage data for ``per_interval`` samples of every interval, interval-major."""
        if self.stage_data is None:
            return None
        return np.repeat(self.stage_data.intervals, per_interval, axis=0)

    def node_data(self) -> np.ndarray | None:
        """Stage data of the N + 1 nodes."""
        return None if self.stage_data is None else self.stage_data.nodes
