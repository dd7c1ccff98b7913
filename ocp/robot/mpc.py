"""Problem 3, receding horizon: the law's fixed time-to-go against a nonlinear MPC (offline).

The law (4.9) read as a receding-horizon controller re-solves, at every instant, the
minimum-energy terminal problem over the fixed time-to-go T on the decoupled linear model and
applies its first control. The nonlinear MPC here does the same on the full robot with the limits
of the OCP: every period h = T/N it solves the terminal OCP over [t, t + T] (∫uᵀu, inverse form,
first-order hold, terminal state on the reference) from the current state, applies the first
interval, and shifts. Without active limits both coincide up to the re-planning period (the
first control of the OCP is the law's K·x(t)); with binding torque limits the MPC respects them
where the law saturates.

The NLP is built once (``parametric=True``: the reference window and the initial state are
Opti parameters) and warm-started from the previous solution shifted by one interval. The
plant is the robot under exact computed torque, so the error follows the applied control
exactly (ë = −u): the closed form of the applied interval moves the true state. Offline: every
solve is timed (the solver's own wall time) and reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import ROUNDOFF_REL
from spraybench.models.trajectory import HoldsMotion, JointMotion, JointTrajectory, clipped
from spraybench.models.validate import OCP_INTERVAL_BYTES, sample_budget
from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.layout import HELD, POSITION, RATE, robot_state_layout
from spraybench.ocp.nlp.problem import N_JOINTS, JointState, OCPProblem
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import SolverOptions, solve
from spraybench.ocp.nlp.trajectory_eval import error_interval
from spraybench.ocp.nlp.transcription import TranscribedOCP, TranscriptionOptions, transcribe
from spraybench.ocp.robot.forms import build_stage_model
from spraybench.ocp.robot.law_transfer import (
    binding_torque_limits,
    law_error,
    law_motion,
    motion_trajectory,
)
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    assumed_rate_limits,
    default_rate_limits,
    default_reference,
    transfer_problem,
)

#: The NLP's state (inverse form, first-order hold: e, ė, u) and the error state (e, ė).
ERR_FOH = robot_state_layout("inverse", "foh")
ERR = robot_state_layout("inverse", "zoh")


@dataclass(frozen=True)
class MPCConfig:
    """Settings of the receding-horizon run.

    Attributes:
        horizon_s: the time-to-go T of each OCP (the law's T) [s].
        intervals: N per OCP; the re-planning period is h = T/N [s].
        duration_s: length of the run [s] (the reference must extend to duration + T).
        torque_limits: |τ| limits (6,) [N m] or ``None``.
        rate_limits: |q̇| limits (6,) [rad/s] or ``None`` (default: the robot file's where it
            gives them, else :data:`ocp.robot.transfer.TRANSFER_RATE_LIMIT`; see
            :func:`ocp.robot.transfer.default_rate_limits`).
        solver: ``"ipopt"`` or ``"fatrop"``.
        solver_options: common solver settings.
        samples_per_interval: points per applied interval for the reported trajectory.
        jit: compile the NLP's functions when the solver is built
            (:attr:`ocp.nlp.transcription.TranscriptionOptions.jit`).
        accept_iterate_rel: with a ``max_iter`` cap in ``solver_options``: a solve that stops
            unconverged is applied if its last iterate violates no row by more than this
            relative to the row's scale (a real-time loop's choice; the interior-point
            iterates keep the inequalities strictly, the linear dynamics hold at every
            iterate); ``None`` (default): every solve must converge.
    """

    horizon_s: float = 0.3
    intervals: int = 15
    duration_s: float = 1.5
    torque_limits: np.ndarray | None = None
    rate_limits: np.ndarray | None = field(default_factory=assumed_rate_limits)
    solver: str = "ipopt"
    solver_options: SolverOptions = field(default_factory=SolverOptions)
    samples_per_interval: int = 8
    jit: bool = False
    accept_iterate_rel: float | None = None

    @property
    def period_s(self) -> float:
        """The re-planning period h = T/N [s]."""
        return self.horizon_s / self.intervals


@dataclass(frozen=True)
class MPCResult(HoldsMotion):
    """A receding-horizon run (``t``, ``q``… of the applied motion by name).

    Attributes:
        config: the settings.
        motion: the applied motion (t, q, q̇, q̈, τ, u) (n samples).
        e: tracking error q_d − q (n, 6) [rad].
        solve_s: the solver's wall time of every solve [s].
        solve_cpu_s: the solver's CPU time of every solve [s] (``t_proc_total``: on a loaded
            machine closer to the unloaded wall time than the wall time is).
        iterations: iterations of every solve.
        build_s: time to build the NLP and the solver (first solve) [s].
        unconverged: solves applied unconverged (:attr:`MPCConfig.accept_iterate_rel`).
    """

    config: MPCConfig
    motion: JointMotion = field(repr=False)
    e: np.ndarray = field(repr=False)
    solve_s: np.ndarray = field(repr=False)
    solve_cpu_s: np.ndarray = field(repr=False)
    iterations: np.ndarray = field(repr=False)
    build_s: float
    unconverged: int = 0

    def energy(self, objective: str = "u") -> float:
        """∫uᵀu [rad²/s³] or ∫τᵀτ [N²m²s] of the applied motion (trapezoid on the samples)."""
        return self.motion.effort("u" if objective == "u" else "tau")

    def summary(self) -> dict[str, Any]:
        """Headline numbers (JSON-ready)."""
        lim = self.config.torque_limits
        excess = 0.0 if lim is None else float(np.maximum(np.abs(self.tau) - lim, 0).max())
        return {"solves": int(self.solve_s.size), "period_s": self.config.period_s,
                "horizon_s": self.config.horizon_s, "solver": self.config.solver,
                "time_per_solve_mean_s": float(self.solve_s.mean()),
                "time_per_solve_max_s": float(self.solve_s.max()),
                "cpu_per_solve_mean_s": float(self.solve_cpu_s.mean()),
                "cpu_per_solve_max_s": float(self.solve_cpu_s.max()),
                "iterations_mean": float(self.iterations.mean()),
                "iterations_max": int(self.iterations.max()),
                "max_tracking_error_rad": float(np.abs(self.e).max()),
                "final_tracking_error_rad": float(np.abs(self.e[-1]).max()),
                "energy_u": self.energy("u"), "energy_tau": self.energy("tau"),
                "peak_torque_Nm": self.motion.peak_torque(),
                "max_torque_limit_excess_Nm": excess, "build_s": self.build_s,
                "unconverged_solves": self.unconverged}


#: The real-time NMPC (100 Hz): its horizon [s] and intervals, so that the period T/N is 10 ms
#: with the NLP of the 50 Hz default (N = 15); T = 0.3 s with N = 30 doubles the NLP.
REALTIME_HORIZON_S = 0.15
REALTIME_INTERVALS = 15
#: Initial barrier parameter of the warm-started real-time solves (fatrop's and IPOPT's
#: default 0.1 spends iterations driving a barrier down that a warm start does not need:
#: 5.8 instead of 7.4 iterations on average, measured on the 50 Hz run).
REALTIME_MU_INIT = 1e-3


def realtime_config(**overrides: Any) -> MPCConfig:
    """The settings of the 100 Hz NMPC.

    T = :data:`REALTIME_HORIZON_S`, N = :data:`REALTIME_INTERVALS`, fatrop from
    :data:`REALTIME_MU_INIT`; ``overrides`` replace any field (``jit=True`` compiles the NLP:
    the same iterates after minutes of gcc; its gain under load is in docs/ocp.md).
    """
    fields: dict[str, Any] = {
        "horizon_s": REALTIME_HORIZON_S, "intervals": REALTIME_INTERVALS, "solver": "fatrop",
        "solver_options": SolverOptions(extra={"mu_init": REALTIME_MU_INIT})}
    fields.update(overrides)
    return MPCConfig(**fields)


def binding_limits_for_run(robot: Robot, reference: JointTrajectory, horizon_s: float,
                           duration_s: float) -> np.ndarray:
    """Torque limits that bind at the start-up but let the arm follow the whole reference.

    The transfer's binding limits (:func:`ocp.robot.law_transfer.binding_torque_limits`: 0.8 of
    the law's start-up peak) raised to 1.1 × the torque that tracks the reference itself, RNEA of
    (q_d, q̇_d, q̈_d), anywhere on [0, duration + horizon] — otherwise a later stretch of the
    reference is infeasible for any controller.

    Returns:
        The limits (6,) [N m].
    """
    p = transfer_problem(robot, reference, TransferConfig(horizon_s=horizon_s))
    start = binding_torque_limits(p, motion_trajectory(p, law_motion(p), "law"))
    t = np.linspace(0.0, duration_s + horizon_s, 401)
    q, qd, qdd = reference.sample(t)
    track = np.abs(robot.rnea(q, qd, qdd, p.tool_force())).max(axis=0)
    return np.maximum(start, 1.1 * track)


def run_mpc(robot: Robot, reference: JointTrajectory | None = None,
            config: MPCConfig | None = None) -> MPCResult:
    """Run the receding-horizon NMPC through the seed's start-up (rest at q_d(0)).

    Raises:
        InputError: if the reference does not cover duration + horizon.
        SolveFailed: if a solve fails (the step and time in the message).
    """
    cfg = config or MPCConfig()
    ref = reference or default_reference()
    T, N, h = cfg.horizon_s, cfg.intervals, cfg.period_s
    if cfg.duration_s + T > ref.duration * (1 + ROUNDOFF_REL):
        raise InputError("MPCConfig.duration_s", f"duration {cfg.duration_s:g} s + horizon "
                         f"{T:g} s exceeds the reference '{ref.name}' ({ref.duration:g} s)")
    sample_budget(N, "intervals", per_sample_bytes=OCP_INTERVAL_BYTES, what="OCP intervals",
                  hint="use fewer intervals")
    sample_budget(cfg.duration_s / h * cfg.samples_per_interval, "duration_s",
                  what="applied-motion samples", hint="shorten the run or use fewer intervals")
    steps = round(cfg.duration_s / h)
    q0, _, _ = ref.sample(np.array([0.0]))
    qT, qdT, _ = ref.sample(np.array([T]))
    problem = OCPProblem(robot=robot, horizon=T, intervals=N,
                         initial=JointState(q0[0], np.zeros(N_JOINTS)),
                         terminal=JointState(qT[0], qdT[0]), reference=ref, objective="u",
                         torque_limits=cfg.torque_limits,
                         rate_limits=default_rate_limits(robot, cfg.rate_limits),
                         name=f"mpc:{ref.name}")
    model = build_stage_model(problem)
    law = MinEnergyLaw(T)

    nodes = problem.node_times()

    def law_guess(x_err: np.ndarray) -> Guess:
        """The law's open loop over the horizon from the error state: exact without limits."""
        e, ed, u = law_error(law, nodes, x_err[ERR[POSITION]], x_err[ERR[RATE]])
        return Guess("law", np.hstack([e, ed, u]), np.diff(u, axis=0) / h)

    x_err = np.concatenate([np.zeros(N_JOINTS), ref.sample(np.array([0.0]))[1][0]])
    first = law_guess(x_err)
    energy_scale = float(4 * np.sum(x_err[ERR[RATE]] ** 2) / T) or 1.0
    nlp = transcribe(model, TranscriptionOptions(parametric=True, jit=cfg.jit),
                     Scaling.from_guess(model, first, energy_scale))
    guess = first
    ts, qs, qds, qdds, taus, us, es = [], [], [], [], [], [], []
    timing: list[tuple[float, float, float, int]] = []  # build, wall, CPU, iterations
    unconverged = 0
    s_local = np.linspace(0.0, h, cfg.samples_per_interval, endpoint=False)
    for k in range(steps):
        t0 = k * h
        nlp.set_time_offset(t0)
        nlp.set_boundary("initial", x_err)
        sol = _solve_step(nlp, guess, cfg, k, t0)
        unconverged += not sol.success
        timing.append((sol.build_s, sol.wall_s, float(sol.stats.get("t_proc_total", sol.wall_s)),
                       sol.iterations))
        # apply the first interval to the plant (exact computed torque: exact closed form)
        e0, ed0, u0 = x_err[ERR[POSITION]], x_err[ERR[RATE]], sol.x[0, ERR_FOH[HELD]]
        e, ed, u = error_interval(e0, ed0, u0, sol.w[0], s_local)
        qr, qdr, qddr = ref.sample(t0 + s_local)
        q, qd, qdd = qr - e, qdr - ed, qddr + u
        ts.append(t0 + s_local)
        qs.append(q)
        qds.append(qd)
        qdds.append(qdd)
        us.append(u)
        es.append(e)
        taus.append(robot.rnea(q, qd, qdd, problem.tool_force()))
        e1, ed1, _ = error_interval(e0, ed0, u0, sol.w[0], np.array([h]))
        x_err = np.concatenate([e1[0], ed1[0]])
        # warm start: the previous plan shifted by one interval, its last interval repeated
        x_next = np.vstack([sol.x[1:], sol.x[-1:]])
        x_next[-1, ERR_FOH.span(POSITION, RATE)] = 0.0
        guess = Guess("shifted", x_next, np.vstack([sol.w[1:], sol.w[-1:]]))
    motion = JointMotion(problem.name, np.concatenate(ts), np.vstack(qs), np.vstack(qds),
                         np.vstack(qdds), tau=np.vstack(taus), u=np.vstack(us))
    build, wall, cpu, iters = np.asarray(timing, dtype=float).reshape(-1, 4).T
    return MPCResult(config=cfg, motion=motion, e=np.vstack(es), solve_s=wall, solve_cpu_s=cpu,
                     iterations=iters.astype(int), build_s=float(build.sum()),
                     unconverged=unconverged)


def _solve_step(nlp: TranscribedOCP, guess: Guess, cfg: MPCConfig, k: int, t0: float
                ) -> OCPSolution:
    """One solve of the run: converged, or unconverged within ``accept_iterate_rel``.

    Raises:
        SolveFailed: naming the step and its time.
    """
    tol = cfg.accept_iterate_rel
    try:
        sol = solve(nlp, guess, cfg.solver, cfg.solver_options, raise_on_failure=tol is None)
    except SolveFailed as err:
        raise SolveFailed(f"MPC step {k} (t = {t0:.4g} s): {err}", result=err.result) from err
    if tol is not None and not sol.success and sol.max_violation.relative > tol:
        raise SolveFailed(f"MPC step {k} (t = {t0:.4g} s): {sol.solver} stopped with status "
                          f"'{sol.status}' after {sol.iterations} iterations; its last iterate "
                          f"violates {sol.max_violation.describe()} (relative "
                          f"{sol.max_violation.relative:.3g} > {tol:g})", result=sol)
    return sol


def receding_law(robot: Robot, reference: JointTrajectory | None = None, *,
                 horizon_s: float = 0.3, duration_s: float = 1.5, rate_hz: float = 2000.0,
                 torque_limits: np.ndarray | None = None) -> dict[str, Any]:
    """The law with the fixed time-to-go in the simulator (continuous computed torque).

    Returns:
        ``{"t", "e", "tau", "u"}`` arrays and the same headline numbers as
        :meth:`MPCResult.summary` (``energy_u``, ``max_tracking_error_rad``…).
    """
    from spraybench.ocp.control.simulate import SimConfig, simulate

    ref = reference or default_reference()
    cfg = SimConfig(horizon_s=horizon_s, horizon_mode="receding", rate_hz=rate_hz,
                    sample_and_hold=False, start_at_rest=True,
                    torque_limits=None if torque_limits is None else tuple(torque_limits))
    res = simulate(robot, clipped(ref, 0.0, duration_s), cfg)
    motion = res.applied_motion(robot)
    e = res.position_error[:-1]
    excess = 0.0 if torque_limits is None else float(
        np.maximum(np.abs(res.tau) - torque_limits, 0).max())
    return {"t": motion.t, "e": e, "tau": res.tau, "u": motion.u,
            "max_tracking_error_rad": float(np.abs(e).max()),
            "final_tracking_error_rad": float(np.abs(res.position_error[-1]).max()),
            "energy_u": motion.effort("u"), "energy_tau": motion.effort("tau"),
            "peak_torque_Nm": motion.peak_torque(),
            "max_torque_limit_excess_Nm": excess}


def receding_law_closed_form(reference: JointTrajectory, horizon_s: float, t: np.ndarray
                             ) -> np.ndarray:
    """e(t) of the receding law from rest at q_d(0), exact computed torque, no limits.

    ë + (4/T)ė + (6/T²)e = 0 with e(0) = 0, ė(0) = q̇_d(0): e = ė0/ω_d·e^{−ζω_n t}·sin(ω_d t).
    """
    law = MinEnergyLaw(horizon_s)
    wd = law.omega_n * math.sqrt(1.0 - law.zeta ** 2)
    edot0 = reference.sample(np.array([0.0]))[1][0]
    ts = np.asarray(t, dtype=float)[:, None]
    return edot0 / wd * np.exp(-law.zeta * law.omega_n * ts) * np.sin(wd * ts)


__all__ = ["REALTIME_HORIZON_S", "REALTIME_INTERVALS", "REALTIME_MU_INIT", "MPCConfig",
           "MPCResult", "binding_limits_for_run", "realtime_config", "receding_law",
           "receding_law_closed_form", "run_mpc"]
