"""Problem 2 as a stage model: painting along a path on the full robot.

**Problem** (the data: :class:`ocp.paint.problem.PaintProblem`). The robot starts from rest
(as the seed's robot, at the reference's q_d(0) unless told otherwise), runs the phases of
:mod:`ocp.paint.phases` and, on every painting phase, keeps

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

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.curved_raster import PIECE_SIZE, CurvedRaster, piece_frame
from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.ocp.nlp.layout import JERK_STATE, paint_state_layout
from spraybench.ocp.nlp.problem import N_JOINTS
from spraybench.ocp.nlp.stage_model import BoundaryCondition, PathConstraint, StageData, StageModel
from spraybench.ocp.paint.phases import (
    Phase,
    painting_nodes,
    phase_starts,
    segment_entry_nodes,
    segment_exit_nodes,
)
from spraybench.ocp.paint.problem import PaintProblem
from spraybench.ocp.robot.limits import limit_rows

#: Row scales (typical magnitudes) of the painting constraints: spot position [m], spot speed
#: relative to S [-].
POSITION_SCALE_M = 1e-3
SPEED_SCALE_REL = 1e-2
#: Index of the first joint-position, -rate, -acceleration state and of the progress.
Q, QD, QDD = (JERK_STATE.start(name) for name in JERK_STATE.names)
U = paint_state_layout(0).index("u")


# ---------------------------------------------------------------------- geometry
def geometry_size(path: PaintPath) -> int:
    """Numbers per node that describe the painting segment.

    A polyline's line: c, d; a curved raster's spline piece at the node
    (:data:`models.paths.geometry.curved_raster.PIECE_SIZE`).
    """
    if isinstance(path, CurvedRaster):
        return PIECE_SIZE
    return 6 if isinstance(path, PolylinePath) else 0


def segment_geometry(path: PaintPath, phase: Phase) -> np.ndarray:
    """The geometry data of a painting phase: for a polyline's segment p = c + u·d.

    Not for a curved raster, whose data varies along the phase (:func:`phase_geometry`
    handles it before it calls this).
    """
    if not isinstance(path, PolylinePath):
        return np.zeros(0)
    v = path.vertices
    sv = path.vertex_arc_lengths
    k = phase.segment
    d = (v[k + 1] - v[k]) / (sv[k + 1] - sv[k])
    return np.concatenate([v[k] - sv[k] * d, d])


def phase_geometry(path: PaintPath, phase: Phase) -> tuple[np.ndarray, np.ndarray]:
    """The geometry data of a painting phase at its intervals (N_phase, ng) and nodes.

    A straight segment's line is the same everywhere; on a curved raster's pass the progress
    at the nodes is known (u̇ = S on a fixed-duration phase, so the nodes are evenly spaced in
    u), and each node carries the spline piece it lies on, each interval the piece of its
    midpoint (for the rows inside it).
    """
    if not isinstance(path, CurvedRaster):
        g = segment_geometry(path, phase)
        return (np.broadcast_to(g, (phase.intervals, g.size)),
                np.broadcast_to(g, (phase.intervals + 1, g.size)))
    u = np.linspace(phase.u_start, phase.u_end, phase.intervals + 1)
    return (path.piece_data(0.5 * (u[:-1] + u[1:]), phase.segment),
            path.piece_data(u, phase.segment))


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
    elif isinstance(path, CurvedRaster):
        p, t, n = piece_frame(u, g)
        T = ca.jacobian(p, u)
        T = T / ca.norm_2(T)
        ds = ca.SX(1.0)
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
    painting = [p for p in phases if p.painting]
    if isinstance(problem.path, CurvedRaster) and painting:
        # Off the painting phases the geometry rows are not imposed (zero multipliers), but
        # they are still evaluated, also in the stage Hessian: zeros there would be a piece
        # with a zero gun axis, whose normalisation is 0/0. Any real piece keeps them finite.
        first = painting[0]
        neutral = problem.path.piece_data(np.array([first.u_start]), first.segment)[0]
        rows[:, lay.g], nodes[:, lay.g] = neutral, neutral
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
            rows[a:b, lay.g], nodes[a:b + 1, lay.g] = phase_geometry(problem.path, p)
        else:
            rows[a:b, lay.c] = (p.u_end - p.u_start) / p.intervals
    return StageData(rows, nodes), lay


# ---------------------------------------------------------------------- stage model
def state_names(problem: PaintProblem) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names and units of the states."""
    names = (tuple(f"q{i + 1}" for i in range(6)) + tuple(f"qd{i + 1}" for i in range(6))
             + tuple(f"qdd{i + 1}" for i in range(6)) + ("u",)
             + tuple(f"D{j + 1}" for j in range(len(problem.free))))
    units = (("rad",) * 6 + ("rad/s",) * 6 + ("rad/s^2",) * 6 + ("-",)
             + ("s",) * len(problem.free))
    return names, units


@dataclass(frozen=True)
class _Symbols:
    """The stage model's symbols and the expressions every constraint is written in."""

    x: ca.SX
    w: ca.SX
    r: ca.SX
    q: ca.SX
    qd: ca.SX
    qdd: ca.SX
    u: ca.SX
    D: ca.SX
    tau: ca.SX
    g: ca.SX

    def function(self, name: str, expr: ca.SX) -> ca.Function:
        """``(x, w, r) -> c`` named after the constraint."""
        return ca.Function(name.replace(" ", "_"), [self.x, self.w, self.r], [expr],
                           ["x", "w", "r"], ["c"])

    def row(self, name: str, expr: ca.SX, lower: np.ndarray, upper: np.ndarray,
            labels: tuple[str, ...], unit: str, scale: np.ndarray,
            nodes: frozenset[int] | None = None, interior: bool = True) -> PathConstraint:
        """A path constraint on ``expr``."""
        return PathConstraint(name, self.function(name, expr), np.asarray(lower, float),
                              np.asarray(upper, float), labels, unit,
                              np.asarray(scale, float), nodes, interior)


def _dynamics(problem: PaintProblem, lay: DataLayout, ds_du: ca.Function
              ) -> tuple[_Symbols, ca.Function, ca.Function, ca.Function]:
    """The symbols, the ODE, the Lagrange term and the outputs (q, q̇, q̈, τ)."""
    robot = problem.robot
    N = problem.intervals
    m = lay.m
    x = ca.SX.sym("x", problem.nx)
    w = ca.SX.sym("w", N_JOINTS)
    r = ca.SX.sym("r", lay.size)
    q, qd, qdd, u = x[Q:Q + 6], x[QD:QD + 6], x[QDD:QDD + 6], x[U]
    D = x[U + 1:U + 1 + m]
    alpha, beta, phi, c = r[0], r[1:1 + m], r[lay.phi], r[lay.c]
    dt_dtau = N * (alpha + (ca.dot(beta, D) if m else 0.0))
    du = dt_dtau * phi * problem.speed / ds_du(u) + N * c
    xdot = ca.vertcat(dt_dtau * qd, dt_dtau * qdd, dt_dtau * w, du, ca.SX.zeros(m))
    tau = robot.functions["rnea"](q, qd, qdd, ca.DM(problem.tool_force()))
    L = (ca.sumsqr(tau) + problem.qdd_weight * ca.sumsqr(qdd) if problem.objective == "tau"
         else ca.sumsqr(qdd))
    ode = ca.Function("paint_ode", [x, w, r], [xdot], ["x", "w", "r"], ["xdot"])
    lagrange = ca.Function("paint_lagrange", [x, w, r], [dt_dtau * L], ["x", "w", "r"], ["L"])
    outputs = ca.Function("paint_outputs", [x, w, r], [q, qd, qdd, tau], ["x", "w", "r"],
                          ["q", "qd", "qdd", "tau"])
    sym = _Symbols(x, w, r, q, qd, qdd, u, D, tau, r[lay.g])
    return sym, ode, lagrange, outputs


def _painting_rows(problem: PaintProblem, s: _Symbols, geometry: ca.Function,
                   ds_du: ca.Function) -> list[PathConstraint]:
    """The painting constraints: spot position, gun axis, entry state, spot speed, roll."""
    S = problem.speed
    T_noz = problem.robot.functions["fk_nozzle"](s.q)
    z_gun, x_gun = T_noz[0:3, 2], T_noz[0:3, 0]
    spot = T_noz[0:3, 3] + problem.standoff * z_gun
    v_spot = ca.jtimes(spot, s.q, s.qd)
    a_spot = ca.jtimes(v_spot, ca.vertcat(s.q, s.qd), ca.vertcat(s.qd, s.qdd))
    p_path, T_path, t_path, n_path = geometry(s.u, s.g)
    # node 0 is fixed by the initial state: without a ramp-up it is on the path by construction
    paint = painting_nodes(problem.phases) - {0}
    entry = segment_entry_nodes(problem.phases) - {0}
    exit_ = segment_exit_nodes(problem.phases)

    path: list[PathConstraint] = []
    xyz = ("x", "y", "z")
    tol = problem.position_tol_m
    path.append(s.row("spot position", spot - p_path, np.full(3, -tol), np.full(3, tol), xyz,
                      "m", np.full(3, POSITION_SCALE_M), paint))
    cos_tol = math.cos(math.radians(problem.axis_tol_deg))
    path.append(s.row("gun axis", 1.0 - ca.dot(z_gun, n_path), np.array([-1.0]),
                      np.array([1.0 - cos_tol]), ("1 - cos angle",), "-",
                      np.array([1.0 - cos_tol]), paint))
    speed_at = (exit_ | entry) if problem.speed_nodes == "ends" else paint
    if problem.entry == "state":
        speed_at = speed_at - entry
        dT_ds = ca.jacobian(T_path, s.u) / ds_du(s.u)
        path.append(s.row("segment entry velocity", v_spot - S * T_path, np.zeros(3),
                          np.zeros(3), xyz, "m/s", np.full(3, SPEED_SCALE_REL * S), entry,
                          interior=False))
        path.append(s.row("segment entry acceleration", a_spot - S * S * dT_ds, np.zeros(3),
                          np.zeros(3), xyz, "m/s^2", np.full(3, SPEED_SCALE_REL * S), entry,
                          interior=False))
    if speed_at:
        path.append(s.row("spot speed", ca.dot(v_spot, T_path) - S, np.zeros(1), np.zeros(1),
                          ("along the path",), "m/s", np.array([SPEED_SCALE_REL * S]),
                          speed_at, interior=False))
    if problem.roll == "path":
        b_path = ca.cross(n_path, t_path)
        sr = math.sin(math.radians(problem.roll_tol_deg))
        path.append(s.row("roll", ca.dot(x_gun, b_path), np.array([-sr]), np.array([sr]),
                          ("sin roll",), "-", np.array([sr]), paint))
    return path


def _duration_rows(problem: PaintProblem, s: _Symbols) -> list[PathConstraint]:
    """The bounds of the free phases' durations (imposed once, at node 0)."""
    if not problem.free:
        return []
    lo = np.array([problem.phases[i].bounds_s[0] for i in problem.free])
    hi = np.array([problem.phases[i].bounds_s[1] for i in problem.free])
    labels = tuple(f"{problem.phases[i].kind} {i}" for i in problem.free)
    return [s.row("phase duration", s.D, lo, hi, labels, "s", hi, frozenset({0}),
                  interior=False)]


def _initial_condition(problem: PaintProblem) -> BoundaryCondition:
    """The fixed initial state: q, q̇ (and q̈ if given) and the progress at the start."""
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
    return BoundaryCondition("initial state", tuple(idx), values, labels, bunits)


def _no_signal(t: np.ndarray) -> np.ndarray:
    return np.zeros((np.atleast_1d(t).size, 0))


def build_paint_model(problem: PaintProblem) -> tuple[StageModel, DataLayout]:
    """Compile a painting problem into a :class:`StageModel` (CasADi functions built once).

    The path constraints, in order: the painting rows, the limits
    (:func:`ocp.robot.limits.limit_rows`), the free phases' durations.

    Returns:
        The stage model (horizon 1 in normalised time, N intervals) and the stage-data layout.
    """
    data, lay = stage_data(problem)
    geometry, ds_du = path_functions(problem.path)
    s, ode, lagrange, outputs = _dynamics(problem, lay, ds_du)
    path = (*_painting_rows(problem, s, geometry, ds_du),
            *limit_rows(problem.limits, s.x, s.w, s.r, q=s.q, qd=s.qd, tau=s.tau),
            *_duration_rows(problem, s))
    names, units = state_names(problem)
    floors = np.concatenate([np.full(6, 1.0), np.full(6, 0.1), np.full(6, 1.0), [1.0],
                             np.full(lay.m, 0.1)])
    model = StageModel(
        name=problem.name, horizon=1.0, intervals=problem.intervals, ode=ode,
        lagrange=lagrange, signal=_no_signal, initial=_initial_condition(problem),
        terminal=None, path=path, state_names=names,
        control_names=tuple(f"jerk{i + 1}" for i in range(6)), state_unit=units,
        control_unit=("rad/s^3",) * 6, outputs=outputs, state_scale_floor=floors,
        control_scale_floor=np.full(6, 10.0), stage_data=data)
    return model, lay


__all__ = [
    "QD",
    "QDD",
    "DataLayout",
    "Q",
    "U",
    "build_paint_model",
    "geometry_size",
    "path_functions",
    "phase_geometry",
    "segment_geometry",
    "stage_data",
    "state_names",
]
