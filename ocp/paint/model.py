"""Problem 2 as data and as a stage model: painting along a path on the full robot.

**Problem** (:class:`PaintProblem`). The robot starts from rest (as the seed's robot, at the
reference's q_d(0) unless told otherwise), runs the phases of :mod:`ocp.paint.phases` and, on
every painting phase, keeps

- the spray spot, nozzle + standoff·z_nozzle (:meth:`models.robot.model.Robot.fk_nozzle`), on the
  path at the progress u: spot(q) = p(u) (equality, at every painting node);
- the gun axis z_nozzle along the path's gun axis n(u) within ``axis_tol_deg``:
  1 − z·n ≤ 1 − cos θ_tol (at every painting node, and inside the intervals with
  ``path_inside``);
- the spot speed: the spot velocity J_spot(q)q̇ along the path's unit tangent equals S at the
  first and last node of every painting phase (``speed_nodes="ends"``, default) or at every
  painting node (``"all"``). In between, the positions at the nodes pin the speed: the path
  progress advances as u̇ = S/(ds/du), so the nodes are S·h apart along the path;
- the roll about the gun axis free (the spray cone is axisymmetric), or, with ``roll="path"``,
  the gun's x axis along the path frame's tangent t within ``roll_tol_deg`` (the reference's
  roll, for comparison).

The speed rows are only at the segment ends by default because more over-constrains the
transcription: with a first-order hold each interval has six jerks, the spot's position takes
three of them, and joint 6 (the roll) does not move the spot, so position *and* the full
velocity at every node would be six conditions on five inputs. With the ends only, the clamped
cubic spline of an exact constant-speed trajectory through the nodes is a feasible point.

**Stage model** (:func:`build_paint_model`), in the normalised time τ ∈ [0, 1] of N intervals:

- state x = (q, q̇, q̈, u, D_1 … D_m) — joint positions, rates, accelerations (inverse form
  with a first-order hold: the torque τ = RNEA(q, q̇, q̈) is a function of the state, continuous
  in time), the path progress, and the durations of the m free phases (Ḋ = 0);
- control w = the jerk d q̈/dt, held over each interval;
- dt/dτ = N (α_k + Σ_j β_kj D_j) on interval k: α_k = T/N_phase on a fixed phase, β_kj =
  1/N_phase on the free phase j (per-interval stage data, :class:`ocp.nlp.stage_model.StageData`);
- du/dτ = (dt/dτ) φ_k S/(ds/du)(u) + N c_k: φ_k = 1 on a painting phase; c_k moves u over a
  turnaround;
- cost ∫L dt = ∫L (dt/dτ) dτ with L = τᵀτ (``objective="tau"``, default) or q̈ᵀq̈ (``"qdd"``).

Why the inverse form (q̈ as the control's integral, τ an expression): the painting constraints
are kinematic, functions of q and q̇ only, and the ODE stays linear in the joints, so RK4
integrates the joint motion exactly (the state is a cubic in time per interval); the forward form
would put the ABA inside RK4 and make the kinematic constraints functions of integrated
dynamics (measured for problem 1: ≈ 12× the cost per solve).

Why ∫τᵀτ by default: on the painting segment the IK/teach-in reference is itself feasible, so
∫uᵀu against it (u = q̈ − q̈_d) is zero there and the OCP would only plan the ramp-up; and
∫q̈ᵀq̈ falls like 1/T with the ramp-up time T, so a free ramp-up would run to its upper bound.
The actuator effort ∫τᵀτ includes holding the arm against gravity, which charges every second
of ramp-up: the free ramp-up then has a finite optimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.curves import CurvePath, PaintPath, PolylinePath
from spraybench.models.robot.model import Robot
from spraybench.ocp.nlp.layout import JERK_STATE, paint_state_layout
from spraybench.ocp.nlp.problem import LIMIT_SLACK, N_JOINTS, JointState, _vector
from spraybench.ocp.nlp.stage_model import BoundaryCondition, PathConstraint, StageData, StageModel
from spraybench.ocp.paint.phases import (
    Phase,
    free_phases,
    painting_nodes,
    phase_starts,
    segment_entry_nodes,
    segment_exit_nodes,
)

PaintObjective = Literal["tau", "qdd"]
PAINT_OBJECTIVES: tuple[str, ...] = ("tau", "qdd")
ROLL_MODES: tuple[str, ...] = ("free", "path")
SPEED_NODES: tuple[str, ...] = ("ends", "all")
ENTRY_MODES: tuple[str, ...] = ("state", "speed")
#: Row scales (typical magnitudes) of the painting constraints: spot position [m], spot speed
#: relative to S [-].
POSITION_SCALE_M = 1e-3
SPEED_SCALE_REL = 1e-2
#: Index of the first joint-position, -rate, -acceleration state and of the progress.
Q, QD, QDD = (JERK_STATE.start(name) for name in JERK_STATE.names)
U = paint_state_layout(0).index("u")


@dataclass(frozen=True)
class PaintProblem:
    """A painting OCP of the robot along a path.

    Attributes:
        robot: the model.
        path: the paint path (:class:`models.paths.curves.CurvePath` or a raster polyline).
        speed: spot speed S on the painting segments [m/s].
        phases: the phases (:func:`ocp.paint.phases.path_phases`).
        initial: the state at t = 0 (at rest after a ramp-up phase; on the path at speed
            without one).
        objective: ``"tau"`` (∫τᵀτ [N²m²s], default) or ``"qdd"`` (∫q̈ᵀq̈ [rad²/s³]).
        axis_tol_deg: largest angle between the gun axis and the path's gun axis [deg].
        roll: ``"free"`` or ``"path"`` (the path frame's roll, within ``roll_tol_deg``).
        roll_tol_deg: roll tolerance of ``roll="path"`` [deg].
        speed_nodes: ``"ends"`` or ``"all"`` (module docstring).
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
        name: identifier for messages.

    Raises:
        InputError: on inconsistent data, before any solve.
    """

    robot: Robot
    path: PaintPath
    speed: float
    phases: tuple[Phase, ...]
    initial: JointState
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
    name: str = "paint"

    def __post_init__(self) -> None:
        where = f"painting OCP '{self.name}'"
        if not self.phases or not any(p.painting for p in self.phases):
            raise InputError(f"{where}: phases", "need at least one painting phase")
        if self.objective not in PAINT_OBJECTIVES:
            raise InputError(f"{where}: objective", f"use one of {', '.join(PAINT_OBJECTIVES)}, "
                             f"got {self.objective!r}")
        if self.roll not in ROLL_MODES:
            raise InputError(f"{where}: roll", f"use free or path, got {self.roll!r}")
        if self.speed_nodes not in SPEED_NODES:
            raise InputError(f"{where}: speed_nodes", f"use ends or all, got "
                             f"{self.speed_nodes!r}")
        if self.entry not in ENTRY_MODES:
            raise InputError(f"{where}: entry", f"use state or speed, got {self.entry!r}")
        for name in ("qdd_weight", "position_tol_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"{where}: {name}", f"must be a finite number >= 0, got {v!r}")
        if self.position_tol_m <= 0:
            raise InputError(f"{where}: position_tol_m", "must be > 0 [m]")
        for name in ("axis_tol_deg", "roll_tol_deg"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 < v < 90.0):
                raise InputError(f"{where}: {name}", f"must be in (0, 90) deg, got {v!r}")
        if not (isinstance(self.speed, (int, float)) and math.isfinite(self.speed)
                and self.speed > 0):
            raise InputError(f"{where}: speed", f"must be a finite S > 0 [m/s], got "
                             f"{self.speed!r}")
        if not isinstance(self.initial, JointState):
            raise InputError(f"{where}: initial", "must be a JointState(q, qd)")
        if self.phases[0].kind == "ramp" and not self.initial.at_rest:
            raise InputError(f"{where}: initial", "a ramp-up starts from rest (qd = 0)")
        for name in ("torque_limits", "rate_limits"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _vector(f"{where}: {name}", v, positive=True))
        if self.initial_acceleration is not None:
            object.__setattr__(self, "initial_acceleration", _vector(
                f"{where}: initial_acceleration", self.initial_acceleration))
        self._check_initial(where)

    def _check_initial(self, where: str) -> None:
        s = self.initial
        if self.joint_limits:
            lim = self.robot.params.limits
            span = lim[:, 1] - lim[:, 0]
            bad = (s.q < lim[:, 0] - LIMIT_SLACK * span) | (s.q > lim[:, 1] + LIMIT_SLACK * span)
            if np.any(bad):
                i = int(np.argmax(bad))
                raise InputError(f"{where}: initial state", f"q{i + 1} = "
                                 f"{math.degrees(s.q[i]):.6g} deg lies outside the joint limits")
        if self.rate_limits is not None and np.any(np.abs(s.qd) > self.rate_limits):
            i = int(np.argmax(np.abs(s.qd) - self.rate_limits))
            raise InputError(f"{where}: initial state", f"|qd{i + 1}| exceeds its rate limit")
        if self.torque_limits is not None and s.at_rest:
            z = np.zeros(N_JOINTS)
            hold = self.robot.rnea(s.q, z, z, self.tool_force())
            over = np.abs(hold) > self.torque_limits * (1 + LIMIT_SLACK)
            if np.any(over):
                i = int(np.argmax(np.abs(hold) - self.torque_limits))
                raise InputError(f"{where}: initial state", f"holding the arm at rest takes "
                                 f"|tau{i + 1}| = {abs(hold[i]):.6g} N m, above the torque limit "
                                 f"{self.torque_limits[i]:.6g} N m; raise the limit")

    # ------------------------------------------------------------------ helpers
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
        from dataclasses import replace

        return replace(self, **changes)  # type: ignore[arg-type]


# ---------------------------------------------------------------------- geometry
def geometry_size(path: PaintPath) -> int:
    """Numbers per node that describe the painting segment (a polyline's line: c, d)."""
    return 6 if isinstance(path, PolylinePath) else 0


def segment_geometry(path: PaintPath, phase: Phase) -> np.ndarray:
    """The geometry data of a painting phase: for a polyline's segment p = c + u·d."""
    if not isinstance(path, PolylinePath):
        return np.zeros(0)
    v = path.vertices
    sv = path.vertex_arc_lengths
    k = phase.segment
    d = (v[k + 1] - v[k]) / (sv[k + 1] - sv[k])
    return np.concatenate([v[k] - sv[k] * d, d])


def path_functions(path: PaintPath) -> tuple[ca.Function, ca.Function]:
    """CasADi functions of the path for the constraints and the progress ODE.

    Returns:
        ``geometry(u, g) -> (p, T, t, n)``: surface point [m], unit direction of travel, the
        path frame's tangent (hand x axis) and gun axis; ``g`` is the segment data of
        :func:`segment_geometry` (empty for a curve). And ``ds_du(u)`` [m per unit of u].
    """
    u = ca.SX.sym("u")
    ng = geometry_size(path)
    g = ca.SX.sym("g", ng)
    if isinstance(path, CurvePath):
        fn = path.casadi_frame().function
        p, t, n, ds = fn(u)
        T = ca.jacobian(p, u) / ds
    elif isinstance(path, PolylinePath):
        p = g[0:3] + u * g[3:6]
        T = g[3:6]
        t = ca.SX(ca.DM(path.tangent)) if path.tangent is not None else T
        n = ca.SX(ca.DM(path.normal))
        ds = ca.SX(1.0)
    else:  # pragma: no cover - rejected by path_phases
        raise InputError(f"path {path.name!r}", "unsupported path type")
    geometry = ca.Function("paint_geometry", [u, g], [p, T, t, n], ["u", "g"],
                           ["p", "T", "t", "n"])
    ds_du = ca.Function("paint_ds_du", [u], [ds], ["u"], ["ds_du"])
    return geometry, ds_du


# ---------------------------------------------------------------------- stage data
@dataclass(frozen=True)
class DataLayout:
    """Where things sit in the stage data r = (α, β_1…β_m, φ, c, g).

    Attributes:
        m: number of free phases.
        ng: geometry numbers per node.
    """

    m: int
    ng: int

    @property
    def size(self) -> int:
        """Nd = 1 + m + 2 + ng."""
        return 3 + self.m + self.ng

    @property
    def phi(self) -> int:
        """Index of the painting flag φ."""
        return 1 + self.m

    @property
    def c(self) -> int:
        """Index of the progress rate c of the free phases."""
        return 2 + self.m

    @property
    def g(self) -> slice:
        """The geometry slice."""
        return slice(3 + self.m, 3 + self.m + self.ng)


def stage_data(problem: PaintProblem) -> tuple[StageData, DataLayout]:
    """Per-interval time scales and progress rates, per-node segment geometry."""
    phases = problem.phases
    free = problem.free
    lay = DataLayout(len(free), geometry_size(problem.path))
    N = problem.intervals
    starts = phase_starts(phases)
    rows = np.zeros((N, lay.size))
    nodes = np.zeros((N + 1, lay.size))
    for i, p in enumerate(phases):
        a, b = int(starts[i]), int(starts[i + 1])
        if p.free:
            rows[a:b, 1 + free.index(i)] = 1.0 / p.intervals
        else:
            assert p.duration_s is not None
            rows[a:b, 0] = p.duration_s / p.intervals
        if p.painting:
            rows[a:b, lay.phi] = 1.0
            # the interval rows carry it too: the constraints inside an interval see those
            rows[a:b, lay.g] = segment_geometry(problem.path, p)
            nodes[a:b + 1, lay.g] = segment_geometry(problem.path, p)
        else:
            rows[a:b, lay.c] = (p.u_end - p.u_start) / p.intervals
    return StageData(rows, nodes), lay


# ---------------------------------------------------------------------- stage model
def _joint_labels(prefix: str = "joint ") -> tuple[str, ...]:
    return tuple(f"{prefix}{i + 1}" for i in range(N_JOINTS))


def state_names(problem: PaintProblem) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names and units of the states."""
    names = (tuple(f"q{i + 1}" for i in range(6)) + tuple(f"qd{i + 1}" for i in range(6))
             + tuple(f"qdd{i + 1}" for i in range(6)) + ("u",)
             + tuple(f"D{j + 1}" for j in range(len(problem.free))))
    units = (("rad",) * 6 + ("rad/s",) * 6 + ("rad/s^2",) * 6 + ("-",)
             + ("s",) * len(problem.free))
    return names, units


def build_paint_model(problem: PaintProblem) -> tuple[StageModel, DataLayout]:
    """Compile a painting problem into a :class:`StageModel` (CasADi functions built once).

    Returns:
        The stage model (horizon 1 in normalised time, N intervals) and the stage-data layout.
    """
    robot = problem.robot
    N = problem.intervals
    data, lay = stage_data(problem)
    m = lay.m
    nx = problem.nx
    x = ca.SX.sym("x", nx)
    w = ca.SX.sym("w", N_JOINTS)
    r = ca.SX.sym("r", lay.size)
    q, qd, qdd, u = x[Q:Q + 6], x[QD:QD + 6], x[QDD:QDD + 6], x[U]
    D = x[U + 1:U + 1 + m]
    alpha, beta, phi, c = r[0], r[1:1 + m], r[lay.phi], r[lay.c]
    g = r[lay.g]
    geometry, ds_du = path_functions(problem.path)
    dt_dtau = N * (alpha + (ca.dot(beta, D) if m else 0.0))
    S = problem.speed
    du = dt_dtau * phi * S / ds_du(u) + N * c
    xdot = ca.vertcat(dt_dtau * qd, dt_dtau * qdd, dt_dtau * w, du, ca.SX.zeros(m))
    tau = robot.functions["rnea"](q, qd, qdd, ca.DM(problem.tool_force()))
    L = (ca.sumsqr(tau) + problem.qdd_weight * ca.sumsqr(qdd) if problem.objective == "tau"
         else ca.sumsqr(qdd))
    ode = ca.Function("paint_ode", [x, w, r], [xdot], ["x", "w", "r"], ["xdot"])
    lagrange = ca.Function("paint_lagrange", [x, w, r], [dt_dtau * L], ["x", "w", "r"], ["L"])
    outputs = ca.Function("paint_outputs", [x, w, r], [q, qd, qdd, tau], ["x", "w", "r"],
                          ["q", "qd", "qdd", "tau"])

    T_noz = robot.functions["fk_nozzle"](q)
    z_gun, x_gun = T_noz[0:3, 2], T_noz[0:3, 0]
    spot = T_noz[0:3, 3] + problem.standoff * z_gun
    v_spot = ca.jtimes(spot, q, qd)
    a_spot = ca.jtimes(v_spot, ca.vertcat(q, qd), ca.vertcat(qd, qdd))
    p_path, T_path, t_path, n_path = geometry(u, g)
    # node 0 is fixed by the initial state: without a ramp-up it is on the path by construction
    paint = painting_nodes(problem.phases) - {0}
    entry = segment_entry_nodes(problem.phases) - {0}
    exit_ = segment_exit_nodes(problem.phases)

    def pc(name: str, expr: ca.SX, lower: np.ndarray, upper: np.ndarray, labels: tuple[str, ...],
           unit: str, scale: np.ndarray, nodes: frozenset[int] | None = None,
           interior: bool = True) -> PathConstraint:
        fn = ca.Function(name.replace(" ", "_"), [x, w, r], [expr], ["x", "w", "r"], ["c"])
        return PathConstraint(name, fn, np.asarray(lower, float), np.asarray(upper, float),
                              labels, unit, np.asarray(scale, float), nodes, interior)

    path: list[PathConstraint] = []
    xyz = ("x", "y", "z")
    tol = problem.position_tol_m
    path.append(pc("spot position", spot - p_path, np.full(3, -tol), np.full(3, tol), xyz, "m",
                   np.full(3, POSITION_SCALE_M), paint))
    cos_tol = math.cos(math.radians(problem.axis_tol_deg))
    path.append(pc("gun axis", 1.0 - ca.dot(z_gun, n_path), np.array([-1.0]),
                   np.array([1.0 - cos_tol]), ("1 - cos angle",), "-",
                   np.array([1.0 - cos_tol]), paint))
    speed_at = (exit_ | entry) if problem.speed_nodes == "ends" else paint
    if problem.entry == "state":
        speed_at = speed_at - entry
        dT_ds = ca.jacobian(T_path, u) / ds_du(u)
        path.append(pc("segment entry velocity", v_spot - S * T_path, np.zeros(3), np.zeros(3),
                       xyz, "m/s", np.full(3, SPEED_SCALE_REL * S), entry, interior=False))
        path.append(pc("segment entry acceleration", a_spot - S * S * dT_ds, np.zeros(3),
                       np.zeros(3), xyz, "m/s^2", np.full(3, SPEED_SCALE_REL * S), entry,
                       interior=False))
    if speed_at:
        path.append(pc("spot speed", ca.dot(v_spot, T_path) - S, np.zeros(1), np.zeros(1),
                       ("along the path",), "m/s", np.array([SPEED_SCALE_REL * S]), speed_at,
                       interior=False))
    if problem.roll == "path":
        b_path = ca.cross(n_path, t_path)
        sr = math.sin(math.radians(problem.roll_tol_deg))
        path.append(pc("roll", ca.dot(x_gun, b_path), np.array([-sr]), np.array([sr]),
                       ("sin roll",), "-", np.array([sr]), paint))
    if problem.joint_limits:
        lim = robot.params.limits
        half = np.maximum(0.5 * (lim[:, 1] - lim[:, 0]), 1e-3)
        path.append(pc("joint limit", q, lim[:, 0].copy(), lim[:, 1].copy(), _joint_labels(),
                       "rad", half))
    if problem.torque_limits is not None:
        lim = problem.torque_limits
        path.append(pc("torque limit", tau, -lim, lim, _joint_labels(), "N m",
                       np.where(np.isfinite(lim), lim, 1.0)))
    if problem.rate_limits is not None:
        lim = problem.rate_limits
        path.append(pc("rate limit", qd, -lim, lim, _joint_labels(), "rad/s",
                       np.where(np.isfinite(lim), lim, 1.0)))
    if m:
        lo = np.array([problem.phases[i].bounds_s[0] for i in problem.free])
        hi = np.array([problem.phases[i].bounds_s[1] for i in problem.free])
        labels = tuple(f"{problem.phases[i].kind} {i}" for i in problem.free)
        path.append(pc("phase duration", D, lo, hi, labels, "s", hi, frozenset({0}),
                       interior=False))

    names, units = state_names(problem)
    first = problem.phases[0]
    fixed = JERK_STATE.span("q", "qd")
    idx = [*list(range(fixed.start, fixed.stop)), U]
    values = np.concatenate([problem.initial.q, problem.initial.qd, [first.u_start]])
    labels = (*names[fixed], names[U])
    bunits = (*units[fixed], units[U])
    if problem.initial_acceleration is not None:
        fixed = JERK_STATE.span("q", "qdd")
        idx = [*list(range(fixed.start, fixed.stop)), U]
        values = np.concatenate([problem.initial.q, problem.initial.qd,
                                 problem.initial_acceleration, [first.u_start]])
        labels = (*names[fixed], names[U])
        bunits = (*units[fixed], units[U])
    initial = BoundaryCondition("initial state", tuple(idx), values, labels, bunits)

    def no_signal(t: np.ndarray) -> np.ndarray:
        return np.zeros((np.atleast_1d(t).size, 0))

    floors = np.concatenate([np.full(6, 1.0), np.full(6, 0.1), np.full(6, 1.0), [1.0],
                             np.full(m, 0.1)])
    model = StageModel(
        name=problem.name, horizon=1.0, intervals=N, ode=ode, lagrange=lagrange,
        signal=no_signal, initial=initial, terminal=None, path=tuple(path), state_names=names,
        control_names=tuple(f"jerk{i + 1}" for i in range(6)), state_unit=units,
        control_unit=("rad/s^3",) * 6, outputs=outputs, state_scale_floor=floors,
        control_scale_floor=np.full(6, 10.0), stage_data=data)
    return model, lay


__all__ = [
    "ENTRY_MODES",
    "PAINT_OBJECTIVES",
    "QD",
    "QDD",
    "ROLL_MODES",
    "SPEED_NODES",
    "DataLayout",
    "PaintObjective",
    "PaintProblem",
    "Q",
    "U",
    "build_paint_model",
    "geometry_size",
    "path_functions",
    "segment_geometry",
    "stage_data",
    "state_names",
]
