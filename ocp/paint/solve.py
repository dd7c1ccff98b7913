"""Problem 2, the painting OCPs: helix, line, parabola, teach-plate and teach-helix.

The robot starts from rest at the scenario reference's q_d(0) (the seed's start), ramps up with
the gun off, then paints: the spray spot on the path at the standoff, the gun axis along the
surface normal within 1°, the roll about the gun axis free, the spot speed constant on every
painting segment (problem: :mod:`ocp.paint.problem`; formulation: :mod:`ocp.paint.model`;
phases: :mod:`ocp.paint.phases`). The default index is the actuator effort ∫τᵀτ (why:
:mod:`ocp.paint.model`).

Usage::

    res = solve_paint("helix", robot)            # a PaintResult
    res.summary()                                # the JSON of ``spraybench ocp paint``
    t, q, on = paint_joint_history("teach-plate", robot)   # 1 ms history for the coating

The scenario's settings and problem: :mod:`ocp.paint.scenario`; the warm start from the
reference: :mod:`ocp.paint.guess`; the comparison with the reference through the closed loop:
:mod:`ocp.paint.compare`. The solution is measured with the robot's own FK on dense motions
(:mod:`ocp.paint.evaluate`), never on the NLP's variables.

A failed solve raises :class:`models.exceptions.SolveFailed` whose message names the largest
violated constraint, the node, its physical time and, on a painting segment, the arc length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.paths.geometry.paint_path import PaintPath
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import COUNT_SLACK
from spraybench.models.trajectory import JointMotion, SampledTrajectory
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solution import OCPSolution, Violation
from spraybench.ocp.nlp.solvers import failure_advice, solve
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
from spraybench.ocp.paint.guess import reference_guess, reference_windows
from spraybench.ocp.paint.model import U, build_paint_model
from spraybench.ocp.paint.phases import phase_starts
from spraybench.ocp.paint.problem import PaintProblem
from spraybench.ocp.paint.scenario import PaintConfig, paint_problem

#: Solvers refused for the painting NLP with ``entry="state"``, with the reason (measured,
#: CasADi 3.8.0; the minimal reproducer: tests/test_paint_fatrop.py, docs/ocp.md).
UNSUPPORTED_SOLVERS: dict[str, str] = {
    "fatrop": "(1.1.8, CasADi 3.8) stalls on the painting NLP with entry='state': the six "
              "state-only equalities at the segment entry (spot velocity and acceleration) "
              "together never let it return from its first iteration, although each alone "
              "returns (docs/ocp.md)"}


def refused(solver: str, entry: str) -> str | None:
    """Why ``solver`` is refused for a painting NLP with this ``entry`` mode (None: it is not).

    fatrop returns on the painting NLP with ``entry="speed"`` (the entry's spot speed only).
    """
    if entry == "state" and solver in UNSUPPORTED_SOLVERS:
        return UNSUPPORTED_SOLVERS[solver]
    return None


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
    n = math.floor(tn[-1] / dt + COUNT_SLACK)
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
                nlp: TranscribedOCP | None = None, guess: Guess | None = None,
                path: PaintPath | None = None) -> PaintResult:
    """Solve the painting OCP of a scenario and measure it with the robot's functions.

    Args:
        name: a scenario of :data:`PAINT_SCENARIOS`.
        robot: the robot.
        config: the settings.
        solver: ``"ipopt"`` or ``"fatrop"``.
        reference: the scenario reference (default: built from the scenario).
        nlp: an NLP built before for the same problem (re-solve without rebuilding).
        guess: the initial point (default: from the reference).
        path: a user's path instead of the scenario's (then ``reference`` is required).

    Returns:
        The :class:`PaintResult`.

    Raises:
        SolveFailed: the solver did not succeed; the message names the largest violation in
            painting terms (node, time, phase, arc length) and the solution is attached.
        InputError: bad settings, before any solve.
    """
    cfg = config or PaintConfig()
    reason = refused(solver, cfg.entry)
    if reason is not None:
        raise InputError("solver", f"{solver} {reason}; use ipopt, or entry 'speed'")
    problem, ref = paint_problem(name, robot, cfg, reference, path)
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
        advice = failure_advice(res, cfg.solver_options, "lower the speed, relax the torque "
                                "limits or the gun-axis tolerance")
        raise SolveFailed(
            f"painting OCP '{name}': {res.solver} stopped with status '{res.status}' after "
            f"{res.iterations} iterations; largest violation: "
            f"{describe_violation(problem, res.x, res.max_violation)}{hint}; {advice}",
            result=res) from None
    motion, e_all, e_paint, durations = reconstruct_paint(problem, sol.x, sol.w)
    measures = path_measures(robot, problem.path, problem.speed, motion)
    return PaintResult(scenario=name, config=cfg, problem=problem, nlp=ocp, guess=start,
                       solution=sol, durations=durations, motion=motion, measures=measures,
                       energy=e_all, energy_painting=e_paint, reference=ref)


def _values(ocp: TranscribedOCP, sol: OCPSolution) -> list[np.ndarray]:
    """Variable values of a solution in creation order (helpers from the nodes)."""
    return ocp._flat(Guess(sol.start, sol.x, sol.w))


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


__all__ = [
    "UNSUPPORTED_SOLVERS",
    "PaintResult",
    "build_paint_nlp",
    "describe_violation",
    "node_times",
    "paint_joint_history",
    "paint_windows",
    "reconstruct_paint",
    "refused",
    "solve_paint",
]
