"""Problem 2, the painting OCPs: helix, line, parabola, teach-plate and teach-helix.

The robot starts from rest at the scenario reference's q_d(0) (the seed's start), ramps up with
the gun off, then paints: the spray spot on the path at the standoff, the gun axis along the
surface normal within 1°, the roll about the gun axis free, the spot speed constant on every
painting segment (formulation: :mod:`ocp.paint.model`; phases: :mod:`ocp.paint.phases`). The
default index is the actuator effort ∫τᵀτ (why: :mod:`ocp.paint.model`).

Usage::

    res = solve_paint("helix", robot)            # a PaintResult
    res.summary()                                # the JSON of ``spraybench ocp paint``
    t, q, on = paint_joint_history("teach-plate", robot)   # 1 ms history for the coating

The warm start is the scenario's own reference (IK of the curve at constant speed, or the
overlapped-cubic teach-in), preceded on the ramp-up by a quintic from rest onto its start
state. The comparison is the same reference run through the computed-torque closed loop from
rest (:mod:`ocp.control.simulate`, the scenarios study's settings); everything is measured with the
robot's own FK on dense motions (:mod:`ocp.paint.evaluate`), never on the NLP's variables.

A failed solve raises :class:`models.exceptions.SolveFailed` whose message names the largest
violated constraint, the node, its physical time and, on a painting segment, the arc length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.paths.curves import CurvePath, PaintPath, PolylinePath
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion, SampledTrajectory
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.layout import JERK_STATE as J
from spraybench.ocp.nlp.problem import N_JOINTS, JointState
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solution import OCPSolution, Violation
from spraybench.ocp.nlp.solvers import SolverOptions, solve
from spraybench.ocp.nlp.transcription import TranscribedOCP, TranscriptionOptions, transcribe
from spraybench.ocp.paint.evaluate import (
    DENSE_DT_S,
    DenseMotion,
    PaintWindow,
    cubic_motion,
    energies,
    gauss_panels,
    path_measures,
)
from spraybench.ocp.paint.model import QDD, PaintProblem, U, build_paint_model
from spraybench.ocp.paint.phases import Phase, PhaseOptions, path_phases, phase_starts

#: Scenarios with a painting OCP.
PAINT_SCENARIOS: tuple[str, ...] = ("helix", "line", "parabola", "teach-plate", "teach-helix")
#: Solvers refused for the painting NLP, with the reason (measured, CasADi 3.8.0).
UNSUPPORTED_SOLVERS: dict[str, str] = {
    "fatrop": "(1.1.8, CasADi 3.8) stalls on the painting NLP: no progress after iteration 0, "
              "with finite constraints and Jacobian, on every scenario tried (docs/ocp.md)"}
#: Closed loop of the comparison (the scenarios study's): T = 50 ms, 1 kHz sample and hold.
CLOSED_LOOP_HORIZON_S = 0.05
CLOSED_LOOP_RATE_HZ = 1000.0


@dataclass(frozen=True)
class PaintConfig:
    """Settings of a painting OCP.

    Attributes:
        speed: spot speed S [m/s] (default: the scenario's, 0.5 m/s).
        phases: interval counts and durations of the phases.
        from_rest: start from rest at q_d(0) with a ramp-up (default); else start on the
            reference at speed (no ramp-up: the reference is then a feasible point).
        objective: ``"tau"`` (∫τᵀτ, default) or ``"qdd"`` (∫q̈ᵀq̈).
        axis_tol_deg: gun-axis tolerance [deg].
        roll: ``"free"`` or ``"path"`` (the path frame's roll, like the reference).
        roll_tol_deg: tolerance of ``roll="path"`` [deg].
        speed_nodes: where the spot speed is imposed, ``"ends"`` or ``"all"``.
        entry: how a painting segment is entered, ``"state"`` (default) or ``"speed"``
            (:class:`ocp.paint.model.PaintProblem`).
        torque_limits: |τ| limits (6,) [N m] or ``None``.
        rate_limits: |q̇| limits (6,) [rad/s] or ``None``.
        transcription: transcription options (default: RK4 multiple shooting, Gauss cost,
            the inequality rows also at the interval midpoints).
        solver_options: common solver settings.
    """

    speed: float | None = None
    phases: PhaseOptions = field(default_factory=PhaseOptions)
    from_rest: bool = True
    objective: str = "tau"
    axis_tol_deg: float = 1.0
    roll: str = "free"
    roll_tol_deg: float = 1.0
    speed_nodes: str = "ends"
    entry: str = "state"
    torque_limits: np.ndarray | None = None
    rate_limits: np.ndarray | None = None
    transcription: TranscriptionOptions = field(
        default_factory=lambda: TranscriptionOptions(path_inside=True))
    solver_options: SolverOptions = field(default_factory=SolverOptions)


# ---------------------------------------------------------------------- the reference
def reference_windows(path: PaintPath, reference: SampledTrajectory, speed: float
                      ) -> tuple[PaintWindow, ...]:
    """Where the reference paints: its time windows of the painting segments.

    A smooth path's IK reference covers s = S·t; a teach-in covers the whole path in its
    duration; on a raster each pass runs between the times of the teach-in knots at its
    vertices.
    """
    if isinstance(path, CurvePath):
        return (PaintWindow(0.0, reference.duration, 0.0, path.length),)
    assert isinstance(path, PolylinePath)
    meta = reference.meta
    sv = path.vertex_arc_lengths
    if "knot_times_s" in meta:
        pts = np.asarray(meta["knots"].points)
        times = np.asarray(meta["knot_times_s"])
        tv = np.array([times[int(np.argmin(np.linalg.norm(pts - v, axis=1)))]
                       for v in path.vertices])
    else:
        tv = sv / speed
    return tuple(PaintWindow(float(tv[k]), float(tv[k + 1]), float(sv[k]), float(sv[k + 1]))
                 for k in range(0, len(sv) - 1, 2))


def _phase_reference_windows(problem: PaintProblem, windows: tuple[PaintWindow, ...]
                             ) -> list[tuple[float, float]]:
    """The reference's time window of every phase (a point at its start for the ramp-up)."""
    out: list[tuple[float, float]] = []
    k = 0
    for p in problem.phases:
        if p.kind == "paint":
            out.append((windows[k].t0, windows[k].t1))
            k += 1
        elif p.kind == "turn":
            out.append((windows[k - 1].t1, windows[k].t0))
        else:
            out.append((windows[0].t0, windows[0].t0))
    return out


def _quintic(x0: np.ndarray, v0: np.ndarray, a0: np.ndarray, x1: np.ndarray, v1: np.ndarray,
             a1: np.ndarray, T: float, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per-joint quintic from (x0, v0, a0) at 0 to (x1, v1, a1) at T, with two derivatives."""
    A = np.array([[T ** 3, T ** 4, T ** 5], [3 * T ** 2, 4 * T ** 3, 5 * T ** 4],
                  [6 * T, 12 * T ** 2, 20 * T ** 3]])
    rhs = np.vstack([x1 - x0 - v0 * T - a0 * T ** 2 / 2, v1 - v0 - a0 * T, a1 - a0])
    c3, c4, c5 = np.linalg.solve(A, rhs)
    s = t[:, None]
    q = x0 + v0 * s + a0 * s ** 2 / 2 + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5
    qd = v0 + a0 * s + 3 * c3 * s ** 2 + 4 * c4 * s ** 3 + 5 * c5 * s ** 4
    qdd = a0 + 6 * c3 * s + 12 * c4 * s ** 2 + 20 * c5 * s ** 3
    return q, qd, qdd


def reference_guess(problem: PaintProblem, reference: SampledTrajectory,
                    windows: tuple[PaintWindow, ...], name: str = "reference") -> Guess:
    """The warm start from the reference: each phase mapped onto the reference's window.

    Painting phases and turnarounds take the reference's motion over the same stretch (time
    scaled if the durations differ); the ramp-up is a quintic from the initial state onto the
    reference's start state. The jerk is the difference quotient of q̈ over each interval.
    """
    phases = problem.phases
    starts = phase_starts(phases)
    durations = problem.durations()
    N = problem.intervals
    x = np.zeros((N + 1, problem.nx))
    ref_w = _phase_reference_windows(problem, windows)
    for i, p in enumerate(phases):
        a, b = int(starts[i]), int(starts[i + 1])
        tl = np.linspace(0.0, durations[i], p.intervals + 1)
        if p.kind == "ramp":
            qr, qdr, qddr = reference.sample(np.array([ref_w[i][0]]))
            q0 = problem.initial.q
            z = np.zeros(N_JOINTS)
            q, qd, qdd = _quintic(q0, problem.initial.qd, z, qr[0], qdr[0], qddr[0],
                                  durations[i], tl)
            u = np.full(tl.size, p.u_start)
        else:
            t0, t1 = ref_w[i]
            f = (t1 - t0) / durations[i]
            q, qd, qdd = reference.sample(t0 + f * tl)
            qd, qdd = qd * f, qdd * f * f
            frac = tl / durations[i]
            if p.painting:
                u = problem.path.u_of_s(p.s_start + frac * p.length_m)
            else:
                u = p.u_start + frac * (p.u_end - p.u_start)
        x[a:b + 1, J["q"]], x[a:b + 1, J["qd"]], x[a:b + 1, J["qdd"]] = q, qd, qdd
        x[a:b + 1, U] = u
    if problem.free:
        x[:, U + 1:] = durations[list(problem.free)]
    if not phases[0].kind == "ramp":
        x[0, J["q"]], x[0, J["qd"]] = problem.initial.q, problem.initial.qd
    h = problem.interval_lengths()
    w = np.diff(x[:, QDD:QDD + 6], axis=0) / h[:, None]
    return Guess(name, x, w)


def clamped_spline_guess(problem: PaintProblem, reference: SampledTrajectory,
                         windows: tuple[PaintWindow, ...]) -> Guess:
    """The reference as an exactly representable point of an on-path OCP (no ramp-up).

    On each phase, the C2 cubic spline through the reference's node positions, clamped to the
    reference's rates at both ends: a first-order-hold jerk motion that is on the path at
    every node, at speed at the segment ends, and off it by O(h⁴) between the nodes. For a
    smooth path (one painting phase) it is a feasible point of the NLP.
    """
    from scipy.interpolate import CubicSpline

    base = reference_guess(problem, reference, windows, name="reference spline")
    if problem.phases[0].kind == "ramp" or len(problem.phases) != 1:
        raise InputError("clamped_spline_guess", "needs a single painting phase without "
                         "ramp-up (from_rest=False on a smooth path)")
    t = np.concatenate([[0.0], np.cumsum(problem.interval_lengths())])
    x = base.x.copy()
    _qr, qdr, _ = reference.sample(np.array([windows[0].t0, windows[0].t1]))
    x[0, J["q"]], x[0, J["qd"]] = problem.initial.q, problem.initial.qd
    cs = CubicSpline(t, x[:, J["q"]], axis=0, bc_type=((1, x[0, J["qd"]]), (1, qdr[1])))
    x[:, J["qd"]] = cs(t, 1)
    x[:, J["qdd"]] = cs(t, 2)
    h = np.diff(t)
    w = np.diff(x[:, J["qdd"]], axis=0) / h[:, None]
    return Guess("reference spline", x, w)


# ---------------------------------------------------------------------- problem
def paint_problem(name: str, robot: Robot, config: PaintConfig | None = None,
                  reference: SampledTrajectory | None = None) -> tuple[PaintProblem,
                                                                        SampledTrajectory]:
    """The painting OCP of a scenario and its reference.

    Raises:
        InputError: unknown scenario or inconsistent settings (before any solve).
    """
    from spraybench.models.paths.scenarios import SCENARIO_SPEED, paint_path, reference_trajectory

    if name not in PAINT_SCENARIOS:
        raise InputError("ocp paint scenario", f"no painting OCP for {name!r}; use one of "
                         f"{', '.join(PAINT_SCENARIOS)}")
    cfg = config or PaintConfig()
    speed = SCENARIO_SPEED if cfg.speed is None else cfg.speed
    ref = reference if reference is not None else reference_trajectory(name, robot,
                                                                       speed=speed)
    path = paint_path(name)
    phases = path_phases(path, speed, cfg.phases, ramp_up=cfg.from_rest)
    q0, qd0, _ = ref.sample(np.array([0.0]))
    initial = JointState(q0[0], np.zeros(N_JOINTS) if cfg.from_rest else qd0[0])
    problem = PaintProblem(
        robot=robot, path=path, speed=speed, phases=phases, initial=initial,
        objective=cfg.objective,  # type: ignore[arg-type]
        axis_tol_deg=cfg.axis_tol_deg, roll=cfg.roll, roll_tol_deg=cfg.roll_tol_deg,
        speed_nodes=cfg.speed_nodes, entry=cfg.entry, torque_limits=cfg.torque_limits,
        rate_limits=cfg.rate_limits, name=f"paint:{name}")
    return problem, ref


# ---------------------------------------------------------------------- results
@dataclass(frozen=True)
class PaintResult:
    """A solved painting OCP, reconstructed and measured with the robot's functions.

    Attributes:
        scenario: the scenario name.
        config: the settings.
        problem: the OCP.
        nlp: the transcribed NLP (reusable for more solves).
        guess: the warm start.
        solution: the solver's solution.
        durations: every phase's duration at the solution [s].
        motion: the dense (1 ms) reconstruction, with RNEA torques.
        measures: path, speed and gun-axis errors on the painting segments (FK).
        energy: ∫τᵀτ, ∫q̈ᵀq̈, positive and net work of the whole motion (quadrature).
        energy_painting: the same over the painting segments.
        reference: the scenario's reference.
    """

    scenario: str
    config: PaintConfig
    problem: PaintProblem = field(repr=False)
    nlp: TranscribedOCP = field(repr=False)
    guess: Guess = field(repr=False)
    solution: OCPSolution = field(repr=False)
    durations: np.ndarray
    motion: DenseMotion = field(repr=False)
    measures: dict[str, float]
    energy: dict[str, float]
    energy_painting: dict[str, float]
    reference: SampledTrajectory = field(repr=False)

    @property
    def ramp_up_s(self) -> float:
        """Duration of the ramp-up [s] (0 without one)."""
        p = self.problem.phases
        return float(self.durations[0]) if p[0].kind == "ramp" else 0.0

    @property
    def duration_s(self) -> float:
        """Length of the whole motion [s]."""
        return float(self.durations.sum())

    def summary(self) -> dict[str, Any]:
        """The JSON of ``spraybench ocp paint``."""
        sol = self.solution
        m = self.measures
        turns = [float(d) for p, d in zip(self.problem.phases, self.durations, strict=True)
                 if p.kind == "turn"]
        return {
            "status": "success" if sol.success else sol.status,
            "solver_status": sol.status,
            "scenario": self.scenario,
            "objective": self.problem.objective,
            "objective_value": sol.objective,
            "energy_J": self.energy["energy_J"],
            "effort_N2m2s": self.energy["effort_N2m2s"],
            "energy_painting_J": self.energy_painting["energy_J"],
            "effort_painting_N2m2s": self.energy_painting["effort_N2m2s"],
            "max_path_error_m": m["max_path_error_m"],
            "rms_path_error_m": m["rms_path_error_m"],
            "speed_error_rel": m["speed_error_rel"],
            "max_orientation_error_deg": m["max_orientation_error_deg"],
            "axis_tolerance_deg": self.problem.axis_tol_deg,
            "ramp_up_s": self.ramp_up_s,
            "turnaround_s": turns,
            "duration_s": self.duration_s,
            "speed_m_s": self.problem.speed,
            "peak_torque_Nm": self.motion.peak_torque().tolist(),
            "iterations": sol.iterations,
            "wall_s": sol.wall_s,
            "build_s": sol.build_s,
            "solver": sol.solver,
            "N": self.problem.intervals,
            "roll": self.problem.roll,
            "from_rest": self.config.from_rest,
            "max_violation": sol.max_violation.as_dict(),
        }


def node_times(problem: PaintProblem, x: np.ndarray) -> np.ndarray:
    """Physical node times of a solution (its free durations in the state) [s]."""
    free = x[0, U + 1:] if problem.free else None
    return np.concatenate([[0.0], np.cumsum(problem.interval_lengths(free))])


def paint_windows(problem: PaintProblem, durations: np.ndarray) -> tuple[PaintWindow, ...]:
    """The OCP motion's painting windows in its own time."""
    t = np.concatenate([[0.0], np.cumsum(durations)])
    return tuple(PaintWindow(float(t[i]), float(t[i + 1]), p.s_start, p.s_end)
                 for i, p in enumerate(problem.phases) if p.painting)


def reconstruct_paint(problem: PaintProblem, x: np.ndarray, w: np.ndarray, name: str = "ocp",
                      dt: float = DENSE_DT_S) -> tuple[DenseMotion, dict[str, float],
                                                       dict[str, float], np.ndarray]:
    """The OCP motion on a dense grid, its energies (whole and painting) and phase durations."""
    tn = node_times(problem, x)
    durations = np.diff(tn[phase_starts(problem.phases)])
    n = math.floor(tn[-1] / dt + 1e-9)
    t = np.union1d(np.arange(n + 1) * dt, [tn[-1]])
    q, qd, qdd = cubic_motion(tn, x, w, t)
    tau = problem.robot.rnea(q, qd, qdd, problem.tool_force())
    windows = paint_windows(problem, durations)
    motion = DenseMotion(JointMotion(name, t, q, qd, qdd, tau=tau), windows)
    tg, wg = gauss_panels(tn)
    f = problem.tool_force()
    e_all = energies(problem.robot, tg, wg, *cubic_motion(tn, x, w, tg), f)
    on = np.zeros(tg.size, dtype=bool)
    for win in windows:
        on |= (tg >= win.t0) & (tg <= win.t1)
    e_paint = energies(problem.robot, tg[on], wg[on], *cubic_motion(tn, x, w, tg[on]), f)
    return motion, e_all, e_paint, durations


def build_paint_nlp(problem: PaintProblem, guess: Guess, options: TranscriptionOptions
                    ) -> TranscribedOCP:
    """Transcribe with scales from the guess and the guess's cost."""
    model, _ = build_paint_model(problem)
    scaling = Scaling.from_guess(model, guess.check(model), 1.0)
    nlp = transcribe(model, options, scaling)
    cost, _ = nlp.evaluate(guess)
    if options.scale and np.isfinite(cost) and cost > 0:
        nlp = transcribe(model, options, replace(scaling, cost=float(cost)))
    return nlp


def describe_violation(problem: PaintProblem, x: np.ndarray, v: Violation) -> str:
    """A violation in painting terms: node, physical time, phase and arc length."""
    if v.constraint == "none":
        return "none"
    tn = node_times(problem, x)
    k = min(max(v.stage, 0), problem.intervals)
    starts = phase_starts(problem.phases)
    i = min(int(np.searchsorted(starts, k, side="right")) - 1, len(problem.phases) - 1)
    ph = problem.phases[i]
    where = f"node {k} (t = {tn[k]:.4g} s, {ph.kind} phase"
    if ph.painting:
        frac = (k - starts[i]) / ph.intervals
        where += f", s = {ph.s_start + frac * ph.length_m:.4g} m"
    return f"{v.constraint} ({v.label}) at {where}) by {v.amount:.4g} {v.unit}"


def solve_paint(name: str, robot: Robot, config: PaintConfig | None = None, *,
                solver: str = "ipopt", reference: SampledTrajectory | None = None,
                nlp: TranscribedOCP | None = None, guess: Guess | None = None) -> PaintResult:
    """Solve the painting OCP of a scenario and measure it with the robot's functions.

    Args:
        name: a scenario of :data:`PAINT_SCENARIOS`.
        robot: the robot.
        config: the settings.
        solver: ``"ipopt"`` or ``"fatrop"``.
        reference: the scenario reference (default: built from the scenario).
        nlp: an NLP built before for the same problem (re-solve without rebuilding).
        guess: the initial point (default: from the reference).

    Returns:
        The :class:`PaintResult`.

    Raises:
        SolveFailed: the solver did not succeed; the message names the largest violation in
            painting terms (node, time, phase, arc length) and the solution is attached.
        InputError: bad settings, before any solve.
    """
    cfg = config or PaintConfig()
    if solver in UNSUPPORTED_SOLVERS:
        raise InputError("ocp paint --solver", f"{solver} {UNSUPPORTED_SOLVERS[solver]}; use "
                         "ipopt")
    problem, ref = paint_problem(name, robot, cfg, reference)
    windows = reference_windows(problem.path, ref, problem.speed)
    start = guess if guess is not None else reference_guess(problem, ref, windows)
    ocp = nlp if nlp is not None else build_paint_nlp(problem, start, cfg.transcription)
    try:
        sol = solve(ocp, start, solver, cfg.solver_options)
    except SolveFailed as err:
        res = err.result
        if not isinstance(res, OCPSolution):
            raise
        _, g = ocp.evaluate_values(_values(ocp, res))
        binding = ocp.binding_rows(g)
        hint = f"; at bound: {binding}" if binding else ""
        raise SolveFailed(
            f"painting OCP '{name}': {res.solver} stopped with status '{res.status}' after "
            f"{res.iterations} iterations; largest violation: "
            f"{describe_violation(problem, res.x, res.max_violation)}{hint}; lower the speed, "
            "relax the torque limits or the gun-axis tolerance", result=res) from None
    motion, e_all, e_paint, durations = reconstruct_paint(problem, sol.x, sol.w)
    measures = path_measures(robot, problem.path, problem.speed, motion)
    return PaintResult(scenario=name, config=cfg, problem=problem, nlp=ocp, guess=start,
                       solution=sol, durations=durations, motion=motion, measures=measures,
                       energy=e_all, energy_painting=e_paint, reference=ref)


def _values(ocp: TranscribedOCP, sol: OCPSolution) -> list[np.ndarray]:
    """Variable values of a solution in creation order (helpers from the nodes)."""
    return ocp._flat(Guess(sol.start, sol.x, sol.w))


# ---------------------------------------------------------------------- comparisons
def reference_motion(problem: PaintProblem, reference: SampledTrajectory,
                     dt: float = DENSE_DT_S) -> DenseMotion:
    """The scenario reference itself on a dense grid (as planned, τ by RNEA)."""
    n = round(reference.duration / dt)
    t = np.arange(n + 1) * dt
    q, qd, qdd = reference.sample(t)
    tau = problem.robot.rnea(q, qd, qdd, problem.tool_force())
    windows = reference_windows(problem.path, reference, problem.speed)
    return DenseMotion(JointMotion("reference", t, q, qd, qdd, tau=tau), windows)


def closed_loop_motion(problem: PaintProblem, reference: SampledTrajectory,
                       simulator: Any = None) -> tuple[DenseMotion, dict[str, Any]]:
    """The reference through the computed-torque closed loop from rest (1 kHz, T = 50 ms).

    Returns:
        The motion (τ the applied, held torque) and the simulator's metrics.
    """
    from spraybench.ocp.control.simulate import SimConfig, Simulator

    sim = simulator or Simulator(problem.robot, SimConfig(horizon_s=CLOSED_LOOP_HORIZON_S,
                                                          rate_hz=CLOSED_LOOP_RATE_HZ))
    res = sim.run(reference)
    tau = np.vstack([res.tau, res.tau[-1:]])
    qdd = problem.robot.forward_dynamics(res.q, res.qd, tau)
    windows = reference_windows(problem.path, reference, problem.speed)
    return (DenseMotion(JointMotion("closed loop", res.t, res.q, res.qd, qdd, tau=tau), windows),
            res.metrics())


def paint_joint_history(name: str, robot: Robot, config: PaintConfig | None = None, *,
                        solver: str = "ipopt", dt: float = DENSE_DT_S
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The painting OCP's joint history at ``dt`` (default 1 ms) from its own reconstruction.

    Args:
        name: a scenario of :data:`PAINT_SCENARIOS` (the coating uses ``"teach-plate"``).
        robot: the robot.
        config: the settings.
        solver: the backend.
        dt: sample interval [s].

    Returns:
        ``(t, q, painting)``: times (M,) [s] from the start of the ramp-up, joint angles
        (M, 6) [rad], and True where the OCP paints (its painting phases; the gun is off on the
        ramp-up and the turnarounds).
    """
    res = solve_paint(name, robot, config, solver=solver)
    motion = res.motion
    if dt != DENSE_DT_S:
        motion, _, _, _ = reconstruct_paint(res.problem, res.solution.x, res.solution.w, dt=dt)
    return motion.t.copy(), motion.q.copy(), motion.painting()

def _trapezoid_weights(t: np.ndarray, on: np.ndarray | None = None) -> np.ndarray:
    """Trapezoid weights on the grid ``t``, over the intervals whose two ends are ``on``."""
    dt = np.diff(t)
    if on is not None:
        dt = dt * (on[:-1] & on[1:])
    w = np.zeros(t.size)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


def motion_energies(problem: PaintProblem, motion: DenseMotion) -> tuple[dict[str, float],
                                                                       dict[str, float]]:
    """Energies of a sampled motion (trapezoid on its grid): whole motion and painting windows.

    The painting energies integrate only inside the windows: on a raster, the turnarounds
    between two windows are not painting time.
    """
    f = problem.tool_force()
    args = (motion.q, motion.qd, motion.qdd, f)
    e_all = energies(problem.robot, motion.t, _trapezoid_weights(motion.t), *args)
    e_paint = energies(problem.robot, motion.t,
                       _trapezoid_weights(motion.t, motion.painting()), *args)
    return e_all, e_paint


def motion_row(problem: PaintProblem, motion: DenseMotion,
               energy: tuple[dict[str, float], dict[str, float]] | None = None
               ) -> dict[str, Any]:
    """The comparison metrics of one motion: energies, peak torques, path/speed/axis errors."""
    e_all, e_paint = energy if energy is not None else motion_energies(problem, motion)
    m = path_measures(problem.robot, problem.path, problem.speed, motion)
    return {"energy_J": e_all["energy_J"], "effort_N2m2s": e_all["effort_N2m2s"],
            "energy_painting_J": e_paint["energy_J"],
            "effort_painting_N2m2s": e_paint["effort_N2m2s"],
            "max_path_error_m": m["max_path_error_m"],
            "rms_path_error_m": m["rms_path_error_m"],
            "speed_error_rel": m["speed_error_rel"],
            "speed_error_rms_rel": m["speed_error_rms_rel"],
            "max_orientation_error_deg": m["max_orientation_error_deg"],
            "peak_torque_Nm": motion.peak_torque().tolist(),
            "duration_s": float(motion.t[-1] - motion.t[0])}


@dataclass(frozen=True)
class PaintComparison:
    """A painting OCP next to its scenario's reference through the computed-torque loop.

    Attributes:
        ocp: the solved OCP.
        closed_loop: the closed-loop metrics (:func:`motion_row`), or ``None``.
        reference: the planned reference's metrics (as planned, no controller).
        closed_loop_motion: the closed loop's dense motion, or ``None``.
    """

    ocp: PaintResult
    closed_loop: dict[str, Any] | None
    reference: dict[str, Any]
    closed_loop_motion: DenseMotion | None = field(default=None, repr=False)

    def summary(self) -> dict[str, Any]:
        """The JSON of ``spraybench ocp paint``: the OCP's keys, plus ``closed_loop``."""
        out = self.ocp.summary()
        out["reference"] = self.reference
        if self.closed_loop is not None:
            out["closed_loop"] = self.closed_loop
        return out


def compare_paint(name: str, robot: Robot, config: PaintConfig | None = None, *,
                  solver: str = "ipopt", closed_loop: bool = True,
                  result: PaintResult | None = None) -> PaintComparison:
    """Solve (or take) a painting OCP and measure the reference and the closed loop the same way.

    Args:
        name: the scenario.
        robot: the robot.
        config: the OCP's settings.
        solver: ``"ipopt"`` or ``"fatrop"``.
        closed_loop: also simulate the reference under computed torque from rest.
        result: an OCP already solved for this scenario (not solved again).
    """
    res = result if result is not None else solve_paint(name, robot, config, solver=solver)
    ref_motion = reference_motion(res.problem, res.reference)
    ref_row = motion_row(res.problem, ref_motion)
    cl_row = motion = None
    if closed_loop:
        motion, metrics = closed_loop_motion(res.problem, res.reference)
        cl_row = motion_row(res.problem, motion)
        cl_row["max_tracking_error_rad"] = float(metrics["max_position_error_rad"])
    return PaintComparison(res, cl_row, ref_row, motion)


__all__ = [
    "CLOSED_LOOP_HORIZON_S",
    "CLOSED_LOOP_RATE_HZ",
    "PAINT_SCENARIOS",
    "UNSUPPORTED_SOLVERS",
    "PaintComparison",
    "PaintConfig",
    "PaintResult",
    "Phase",
    "build_paint_nlp",
    "clamped_spline_guess",
    "closed_loop_motion",
    "compare_paint",
    "describe_violation",
    "motion_energies",
    "motion_row",
    "node_times",
    "paint_joint_history",
    "paint_problem",
    "paint_windows",
    "reconstruct_paint",
    "reference_guess",
    "reference_motion",
    "reference_windows",
    "solve_paint",
]
