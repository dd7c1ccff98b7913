"""Problem 1, the terminal transfer: from rest at q_d(0) onto the reference at time T.

The seed's start-up: the robot rests at q_d(0) while the reference already moves with
q̇_d(0) ≠ 0. The transfer brings it to (q_d(T), q̇_d(T)) at t = T. Two ways to do it:

- **The law** in closed loop with the *shrinking* horizon T − t (time-to-go to the terminal
  instant). Under exact computed torque each joint's error obeys ë = −u, and the law is the
  exact minimum-energy control of that double integrator (principle of optimality: re-solving
  from the current state with the remaining time reproduces the open-loop optimum). So the
  closed loop is known analytically: e(t) is the open-loop optimum of
  :meth:`ocp.control.law.MinEnergyLaw.open_loop` (from the symbolic derivation; with e(0) = 0 and
  ė(0) = q̇_d(0) it is e(t) = ė(0)·t(1 − t/T)²), u(t) is affine, q = q_d − e, and
  τ = RNEA(q, q̇, q̈). Its ∫uᵀu is 4Σė_i(0)²/T. :func:`simulate_law` also runs it through the
  simulator of :mod:`ocp.control.simulate` (continuous computed torque, shrinking horizon).
- **The OCP** on the full nonlinear robot (:mod:`ocp.robot.forms`, :mod:`ocp.nlp.transcription`,
  :mod:`ocp.nlp.solvers`), warm-started from the law's own closed-loop trajectory.

On the same index the OCP's cost can never exceed the law's when the law is a feasible point
of the same NLP: :func:`solve_transfer` evaluates the NLP objective and constraints *at the
law's trajectory* and raises :class:`ocp.nlp.solution.InvariantViolated` if the optimum is above it
(beyond the solver tolerance). With a first-order hold in the inverse form the law is exactly
feasible when no limit binds; with binding torque limits it is not, and the OCP pays for them.

∫τᵀτ is non-convex (gravity): :func:`solve_transfer` solves it from several starts (the law,
linear interpolation, gravity compensation, seeded random perturbations of the law) on one
built NLP and reports the spread.

The law's side lives in :mod:`ocp.robot.law_transfer` and the starts in :mod:`ocp.robot.starts`;
their public names are re-exported here, the API of the transfer.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, cast

import numpy as np

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import FEASIBLE_RTOL, INVARIANT_RTOL_PER_TOL
from spraybench.models.trajectory import JointTrajectory, PolynomialTrajectory
from spraybench.models.validate import OCP_INTERVAL_BYTES, sample_budget
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.problem import N_JOINTS, JointState, OCPProblem
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solution import InvariantViolated, OCPSolution, Violation
from spraybench.ocp.nlp.solvers import SolverOptions, solve
from spraybench.ocp.nlp.trajectory_eval import (
    RobotTrajectory,
    final_error,
    largest,
    model_violations,
    reconstruct,
)
from spraybench.ocp.nlp.transcription import TranscribedOCP, TranscriptionOptions, transcribe
from spraybench.ocp.robot.forms import build_stage_model, guess_from_motion
from spraybench.ocp.robot.law_transfer import (
    SimulatedLaw,
    binding_torque_limits,
    law_motion,
    motion_trajectory,
    simulate_law,
)
from spraybench.ocp.robot.starts import RANDOM_SEED, RANDOM_STARTS, TAU_STARTS, start_motions

#: Default horizon of the transfer [s] (the issue's 0.3 s example).
DEFAULT_HORIZON_S = 0.3
#: Default number of intervals.
DEFAULT_INTERVALS = 100
#: Joint-rate limit of the transfer [rad/s] (all joints). An assumption — the seed gives no
#: rate limits — of the order of a mid-size arm's main axes, 4x the reference's fastest joint.
#: It never binds under ∫uᵀu; under ∫τᵀτ it keeps the nearly cost-free wrist from running to
#: its joint limits (without it the ∫τᵀτ optimum spins joints 4–6 at up to ~90 rad/s).
TRANSFER_RATE_LIMIT = 2.0


class AssumedRateLimits(np.ndarray):
    """The default rate limits of the transfer and the NMPC, :data:`TRANSFER_RATE_LIMIT` [rad/s].

    A type of its own, so that :func:`default_rate_limits` tells this default (an
    assumption, which gives way to the robot file's limits) from limits a caller gives.
    """


def assumed_rate_limits() -> np.ndarray:
    """A new array of the default rate limits (6,) [rad/s] (an :class:`AssumedRateLimits`)."""
    return np.full(N_JOINTS, TRANSFER_RATE_LIMIT).view(AssumedRateLimits)


def default_reference() -> JointTrajectory:
    """A smooth joint reference on the seed robot at painting-like speed.

    A quintic per joint over 2 s around q = (0.3, 0.8, −1.2, 0.4, 1.0, 0.2) rad (wrist away
    from the singularity, |sin q5| ≥ 0.48), starting with q̇_d(0) = (0.4, −0.3, 0.35, 0.5,
    −0.4, 0.5) rad/s; the nozzle moves at 0.53–0.88 m/s. The colleague's painting scenarios
    plug in instead through :class:`models.trajectory.JointTrajectory`.

    Returns:
        The :class:`PolynomialTrajectory` named ``"quintic"``.
    """
    c = np.zeros((6, N_JOINTS))
    c[0] = [0.3, 0.8, -1.2, 0.4, 1.0, 0.2]
    c[1] = [0.4, -0.3, 0.35, 0.5, -0.4, 0.5]
    c[2] = [-0.1, 0.05, 0.02, -0.1, 0.1, 0.05]
    c[3] = [0.01, -0.01, 0.005, 0.01, -0.02, 0.01]
    c[5] = [0.002, 0.001, -0.002, 0.001, 0.002, -0.001]
    return cast(JointTrajectory, PolynomialTrajectory("quintic", c, 2.0))


@dataclass(frozen=True)
class TransferConfig:
    """Settings of one transfer.

    Attributes:
        horizon_s: T [s].
        intervals: N.
        objective: ``"u"`` or ``"tau"`` (or ``"electrical"`` with ``motor``).
        dynamics: ``"inverse"`` or ``"forward"``.
        hold: ``"foh"`` or ``"zoh"``.
        transcription: transcription options (default: multiple shooting, path constraints
            also at the interval midpoints for every objective but ∫uᵀu, see
            :meth:`transcription_options`).
        torque_limits: |τ| limits (6,) [N m] or ``None``.
        rate_limits: |q̇| limits (6,) [rad/s] or ``None`` (default :func:`assumed_rate_limits`:
            the robot file's ``max_speed_deg_s`` where it gives one, else
            :data:`TRANSFER_RATE_LIMIT`; see :func:`default_rate_limits`).
        joint_limits: impose the robot file's joint limits.
        motor: drives for the electrical objective.
    """

    horizon_s: float = DEFAULT_HORIZON_S
    intervals: int = DEFAULT_INTERVALS
    objective: str = "u"
    dynamics: str = "inverse"
    hold: str = "foh"
    transcription: TranscriptionOptions | None = None
    torque_limits: np.ndarray | None = None
    rate_limits: np.ndarray | None = field(default_factory=assumed_rate_limits)
    joint_limits: bool = True
    motor: Any = None


    def transcription_options(self) -> TranscriptionOptions:
        """The given transcription options, or the default for the objective.

        ∫uᵀu has smooth optima (the dense model check finds no violation between the nodes), so
        node constraints suffice; ∫τᵀτ chatters in the wrist between the nodes, so its path
        constraints are also imposed at the midpoints, and its Hessian (second derivatives of
        RNEA at four points per interval: 70 % of the solve in CasADi's virtual machine) comes
        from the compiled stage function (:mod:`ocp.nlp.transcription.stage_hessian`).
        """
        if self.transcription is not None:
            return self.transcription
        if self.objective == "u":
            return TranscriptionOptions()
        return TranscriptionOptions(path_inside=True, hessian="stage-c")


def default_rate_limits(robot: Robot, rate_limits: np.ndarray | None) -> np.ndarray | None:
    """The rate limits a transfer or NMPC imposes for its configured ``rate_limits``.

    The default :func:`assumed_rate_limits` (the assumption :data:`TRANSFER_RATE_LIMIT`) gives
    way to the robot file's ``max_speed_deg_s`` on every joint that has one; limits a caller
    gives are kept (and :meth:`models.robot.limits.Limits.from_robot` tightens them to the
    file's). For a robot file without rate limits this is ``rate_limits`` itself.

    Returns:
        The rate limits (6,) [rad/s], or ``None``.
    """
    own = robot.params.rate_limits
    if not isinstance(rate_limits, AssumedRateLimits) or own is None:
        return rate_limits
    return np.where(np.isfinite(own), own, TRANSFER_RATE_LIMIT)


def transfer_problem(robot: Robot, reference: JointTrajectory, config: TransferConfig
                     ) -> OCPProblem:
    """The OCP of the transfer: rest at q_d(0) to (q_d(T), q̇_d(T)).

    Raises:
        InputError: if the reference is not a :class:`JointTrajectory` or the problem data
            contradict each other (see :class:`ocp.nlp.problem.OCPProblem`).
    """
    if not isinstance(reference, JointTrajectory):
        raise InputError("transfer reference", "must implement spraybench.models.trajectory."
                         "JointTrajectory (name, duration, sample(t))")
    sample_budget(config.intervals, "intervals", per_sample_bytes=OCP_INTERVAL_BYTES,
                  what="OCP intervals", hint="use fewer intervals")
    T = config.horizon_s
    q0, _, _ = reference.sample(np.array([0.0]))
    qT, qdT, _ = reference.sample(np.array([float(T)]))
    return OCPProblem(
        robot=robot, horizon=T, intervals=config.intervals,
        initial=JointState(q0[0], np.zeros(N_JOINTS)), terminal=JointState(qT[0], qdT[0]),
        reference=reference, objective=config.objective,  # type: ignore[arg-type]
        dynamics=config.dynamics, hold=config.hold,  # type: ignore[arg-type]
        torque_limits=config.torque_limits,
        rate_limits=default_rate_limits(robot, config.rate_limits),
        joint_limits=config.joint_limits, motor=config.motor, name=f"transfer:{reference.name}")


# ---------------------------------------------------------------------- solving
@dataclass(frozen=True)
class StartResult:
    """One start of a multi-start.

    Attributes:
        start: the start's name.
        solution: the solution (also for a failed solve).
        error: the failure message, empty on success.
    """

    start: str
    solution: OCPSolution
    error: str = ""


@dataclass(frozen=True)
class TransferResult:
    """A solved transfer, compared with the law on the same index.

    Attributes:
        config: the settings.
        problem: the OCP.
        nlp: the transcribed NLP (reusable for more solves).
        law: the law's closed loop (dense, exact).
        law_guess: the law's trajectory in the NLP's layout.
        energy_law: the law's cost on the objective, ∫ over the dense trajectory.
        energy_law_nlp: the NLP objective evaluated at the law's trajectory.
        law_violation: the NLP's largest violation at the law's trajectory (named).
        starts: every start's result, in order.
        best: the successful start with the lowest objective.
        ocp: the best solution reconstructed with the model's functions.
        ocp_model_violations: violations of the reconstruction, per family (model functions).
    """

    config: TransferConfig
    problem: OCPProblem
    nlp: TranscribedOCP = field(repr=False)
    law: RobotTrajectory = field(repr=False)
    law_guess: Guess = field(repr=False)
    energy_law: float
    energy_law_nlp: float
    law_violation: Violation
    starts: tuple[StartResult, ...]
    best: OCPSolution
    ocp: RobotTrajectory = field(repr=False)
    ocp_model_violations: dict[str, Violation] = field(repr=False)

    @property
    def law_feasible(self) -> bool:
        """The law's trajectory satisfies every NLP row (so the OCP must not cost more)."""
        return self.law_violation.relative <= FEASIBLE_RTOL

    @property
    def energy_ocp(self) -> float:
        """The best OCP objective (the NLP's quadrature of the index)."""
        return self.best.objective

    @property
    def spread_pct(self) -> float:
        """(max − min)/min of the successful starts' objectives [%] (0 for one start)."""
        vals = [s.solution.objective for s in self.starts if s.solution.success]
        if len(vals) < 2:
            return 0.0
        return 100.0 * (max(vals) - min(vals)) / min(vals)

    def summary(self) -> dict[str, Any]:
        """The JSON of ``spraybench ocp transfer``."""
        b = self.best
        pos_ocp, rate_ocp = final_error(self.problem, self.ocp)
        pos_law, rate_law = final_error(self.problem, self.law)
        out: dict[str, Any] = {
            "status": "success" if b.success else b.status,
            "solver_status": b.status,
            "objective": self.config.objective,
            "energy_ocp": self.energy_ocp,
            "energy_law": self.energy_law,
            "energy_law_nlp": self.energy_law_nlp,
            "energy_ratio_ocp_over_law": self.energy_ocp / self.energy_law,
            "energy_ocp_dense": self.ocp.energy(self.config.objective, self._motor_weight()),
            "law_feasible": self.law_feasible,
            "law_violation": self.law_violation.as_dict(),
            "iterations": b.iterations,
            "wall_s": b.wall_s,
            "build_s": sum(s.solution.build_s for s in self.starts),
            "solver": b.solver,
            "transcription": b.transcription,
            "dynamics": self.config.dynamics,
            "hold": self.config.hold,
            "horizon_s": self.problem.horizon,
            "N": self.problem.intervals,
            "start": b.start,
            "max_violation": b.max_violation.as_dict(),
            "max_violation_model": largest(self.ocp_model_violations).as_dict(),
            "peak_torque_ocp_Nm": self.ocp.peak_torque(),
            "peak_torque_law_Nm": self.law.peak_torque(),
            "torque_limits_Nm": (None if self.problem.torque_limits is None
                                 else self.problem.torque_limits),
            "final_error_ocp": {"position_rad": pos_ocp, "rate_rad_s": rate_ocp},
            "final_error_law": {"position_rad": pos_law, "rate_rad_s": rate_law},
            "reference": self.problem.reference.name if self.problem.reference else None,
        }
        if b.solver == "fatrop":
            out["fatrop_structure"] = structure_summary(b, self.problem.intervals)
        if len(self.starts) > 1:
            out["starts"] = [{"start": s.start, "status": "success" if s.solution.success
                              else s.solution.status, "objective": s.solution.objective,
                              "iterations": s.solution.iterations, "wall_s": s.solution.wall_s}
                             for s in self.starts]
            out["spread_pct"] = self.spread_pct
        return out

    def _motor_weight(self) -> np.ndarray | None:
        m = self.problem.motor
        return None if m is None else m.copper_weight


def structure_summary(sol: OCPSolution, intervals: int) -> dict[str, Any]:
    """Fatrop's detected structure and whether it is the transcription's stage structure."""
    st = dict(sol.stats.get("extras", {})).get("structure", {})
    nx = st.get("nx") or []
    detected = st.get("N")
    return {"N": detected, "nx_first": nx[0] if nx else None,
            "nu_first": (st.get("nu") or [None])[0], "detected": detected == intervals}


def build_transfer_nlp(problem: OCPProblem, options: TranscriptionOptions,
                       law_guess: Guess, law_cost: float) -> TranscribedOCP:
    """Transcribe the transfer with scales taken from the law's trajectory and cost."""
    model = build_stage_model(problem)
    scaling = Scaling.from_guess(model, law_guess.check(model), law_cost)
    return transcribe(model, options, scaling)


def solve_transfer(robot: Robot, reference: JointTrajectory | None = None,
                   config: TransferConfig | None = None, *, solver: str = "ipopt",
                   solver_options: SolverOptions | None = None,
                   starts: Sequence[str] | None = None, seed: int = RANDOM_SEED,
                   n_random: int = RANDOM_STARTS, check_invariant: bool = True
                   ) -> TransferResult:
    """Solve the transfer OCP and compare it with the law on the same index.

    Args:
        robot: the robot.
        reference: the joint reference (default :func:`default_reference`).
        config: the transfer settings.
        solver: ``"ipopt"`` or ``"fatrop"``.
        solver_options: common solver settings.
        starts: initial guesses (default: ``("law",)`` for ∫uᵀu, :data:`TAU_STARTS` otherwise).
        seed: seed of the random starts.
        n_random: number of random starts.
        check_invariant: raise if the optimum costs more than the law while the law is feasible.

    Returns:
        The :class:`TransferResult`.

    Raises:
        SolveFailed: no start succeeded (the first failure's solution attached).
        InvariantViolated: the OCP's optimum is above the law's cost with the law feasible.
        InputError: contradictory problem data (before any solve).
    """
    cfg = config or TransferConfig()
    ref = reference or default_reference()
    problem = transfer_problem(robot, ref, cfg)
    kinds = tuple(starts) if starts else (("law",) if cfg.objective == "u" else TAU_STARTS)
    motions = start_motions(problem, kinds, seed=seed, n_random=n_random)
    law = law_motion(problem)
    law_traj = motion_trajectory(problem, law, "law")
    motor_w = None if problem.motor is None else problem.motor.copper_weight
    energy_law = law_traj.energy(cfg.objective, motor_w)
    law_guess = guess_from_motion(problem, "law", law)
    nlp = build_transfer_nlp(problem, cfg.transcription_options(), law_guess, energy_law)
    energy_law_nlp, g_law = nlp.evaluate(law_guess)
    law_violation = nlp.violations(g_law)[0]
    opts = solver_options or SolverOptions()
    results: list[StartResult] = []
    for name, motion in motions.items():
        guess = law_guess if name == "law" else guess_from_motion(problem, name, motion)
        try:
            sol = solve(nlp, guess, solver, opts)
            results.append(StartResult(name, sol))
        except SolveFailed as e:
            if not isinstance(e.result, OCPSolution):
                raise
            results.append(StartResult(name, e.result, str(e)))
    ok = [r for r in results if r.solution.success]
    if not ok:
        first = results[0]
        raise SolveFailed(first.error or f"transfer: no start succeeded ({first.solution.status})",
                          result=first.solution)
    best = min(ok, key=lambda r: r.solution.objective).solution
    result = TransferResult(
        config=cfg, problem=problem, nlp=nlp, law=law_traj, law_guess=law_guess,
        energy_law=energy_law, energy_law_nlp=energy_law_nlp, law_violation=law_violation,
        starts=tuple(results), best=best, ocp=reconstruct(problem, best.x, best.w, "ocp"),
        ocp_model_violations={})
    result = replace(result, ocp_model_violations=model_violations(problem, result.ocp))
    if check_invariant:
        check_not_above_law(result, opts.tol)
    return result


def check_not_above_law(result: TransferResult, tol: float) -> None:
    """Raise if the OCP's optimum costs more than the law while the law is a feasible point.

    Raises:
        InvariantViolated: with both costs and the law's largest violation.
    """
    if not result.law_feasible:
        return
    slack = INVARIANT_RTOL_PER_TOL * tol * abs(result.energy_law_nlp)
    if result.energy_ocp > result.energy_law_nlp + slack:
        raise InvariantViolated(
            f"OCP '{result.problem.name}': optimum {result.energy_ocp:.12g} is above the law's "
            f"{result.energy_law_nlp:.12g} on the same NLP although the law is feasible "
            f"(largest violation {result.law_violation.relative:.2g}); this is a bug in the "
            "transcription or the solver setup")



__all__ = [
    "DEFAULT_HORIZON_S",
    "DEFAULT_INTERVALS",
    "RANDOM_SEED",
    "RANDOM_STARTS",
    "TAU_STARTS",
    "TRANSFER_RATE_LIMIT",
    "AssumedRateLimits",
    "SimulatedLaw",
    "StartResult",
    "TransferConfig",
    "TransferResult",
    "assumed_rate_limits",
    "binding_torque_limits",
    "build_transfer_nlp",
    "check_not_above_law",
    "default_rate_limits",
    "default_reference",
    "law_motion",
    "motion_trajectory",
    "simulate_law",
    "solve_transfer",
    "start_motions",
    "structure_summary",
    "transfer_problem",
]
