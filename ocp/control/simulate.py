"""Closed-loop simulation of the computed-torque controller on the full nonlinear robot.

The whole run is one CasADi ``mapaccum`` of the controller step of
:mod:`ocp.control.computed_torque` (generated C code for RK4, CasADi's VM around CVODES), fed with
the reference, the noise and the gains of every step as matrices: no Python code runs per
step. The robot starts from rest at the reference's initial position, as the seed's robot
does (the seed blames this for its torque peaks).

Horizon meaning (the seed uses T both as "time-to-go" and as ``t_{k+1} − t_k``):

- ``receding`` (default): T is a constant time-to-go; the gains 6/T², 4/T are constant and
  the error decays with ζ = 2/√6, ωn = √6/T.
- ``shrinking``: T is the time left until the next target instant (the next teach-in knot, or
  every ``horizon`` seconds if the trajectory has no knots), floored at ``min_horizon`` so that
  the gains stay finite. This is the law's literal terminal-control reading.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import call_columns
from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion, JointTrajectory
from spraybench.models.validate import SUBSTEP_BYTES, sample_budget
from spraybench.ocp.control.computed_torque import (
    ACCUMULATOR,
    N_ACC,
    N_P,
    N_THETA,
    StepOptions,
    build_step,
)
from spraybench.ocp.control.sim_config import (
    BUILD_FIELDS,
    NOISE,
    POLICIES,
    RunInputs,
    SimConfig,
    horizons,
)

__all__ = ["POLICIES", "SimConfig", "SimResult", "Simulator", "horizons", "simulate"]
#: The accumulated state of a step (plant state, held model).
ACC = ACCUMULATOR
CHUNK_STEPS = 500


@dataclass
class SimResult:
    """A closed-loop run.

    Attributes:
        reference: the reference at the sample instants ``t`` (N+1,) [s], the last one the
            end of the run (its ``q``, ``qd``, ``qdd`` are ``q_ref``, ``qd_ref``, ``qdd_ref``).
        q, qd: plant joint positions [rad] and rates [rad/s] at ``t`` (N+1, 6).
        tau: applied torque during each period (N, 6) [N m].
        updated: 1 where J and k were recomputed (N,).
        stratum: stratum index seen by the controller (N,).
        config: the settings.
        wall_s: wall time of the mapaccum evaluation [s] (excludes building/compiling).
        build_s: time to build (and compile, if not cached) the step function [s].
        meta: ``horizon_s`` per step and, for held models, the ``disturbance`` they cause.
        file_limits: the plant's robot-file rate and torque limits, or ``None`` if its file
            gives none.
    """

    reference: JointMotion
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    updated: np.ndarray
    stratum: np.ndarray
    config: SimConfig
    wall_s: float
    build_s: float
    meta: dict = field(default_factory=dict)
    file_limits: Limits | None = None

    @property
    def name(self) -> str:
        """The reference's name."""
        return self.reference.name

    @property
    def t(self) -> np.ndarray:
        """Sample instants [s] (N+1,), the last one is the end of the run."""
        return self.reference.t

    @property
    def q_ref(self) -> np.ndarray:
        """q_d at ``t`` (N+1, 6) [rad]."""
        return self.reference.q

    @property
    def qd_ref(self) -> np.ndarray:
        """q̇_d at ``t`` (N+1, 6) [rad/s]."""
        return self.reference.qd

    @property
    def qdd_ref(self) -> np.ndarray:
        """q̈_d at ``t`` (N+1, 6) [rad/s²]."""
        return self.reference.qdd

    def applied_motion(self, robot: Robot) -> JointMotion:
        """The plant's motion at the start of every period (the run's end left out).

        q, q̇ of the plant, q̈ = ABA(q, q̇, τ) of ``robot`` under the applied torque τ, and
        u = q̈ − q̈_d, all (N, 6) at ``t[:-1]``.
        """
        qdd = robot.forward_dynamics(self.q[:-1], self.qd[:-1], self.tau)
        return JointMotion(self.name, self.t[:-1], self.q[:-1], self.qd[:-1], qdd,
                           tau=self.tau, u=qdd - self.qdd_ref[:-1])

    @property
    def position_error(self) -> np.ndarray:
        """E = q_d − q [rad] (N+1, 6)."""
        return self.q_ref - self.q

    @property
    def speed_error(self) -> np.ndarray:
        """ė = q̇_d − q̇ [rad/s] (N+1, 6)."""
        return self.qd_ref - self.qd

    @property
    def period_s(self) -> float:
        """Controller period [s]."""
        return 1.0 / self.config.rate_hz

    @property
    def tail_samples(self) -> int:
        """The samples of the run's last 10 % (the ``final_*`` metrics are their largest)."""
        return max(1, math.ceil(0.1 * len(self.t)))

    def metrics(self) -> dict[str, Any]:
        """The summary numbers of ``spraybench simulate --json``.

        ``energy_J`` is the actuators' positive mechanical work ∫ Σ max(τᵢ q̇ᵢ, 0) dt (no
        credit for regeneration); ``net_work_J`` is ∫ τ·q̇ dt and ``effort_N2m2s`` is
        ∫ τᵀτ dt (the OCP's actuator-effort index). When the plant's robot file gives
        actuator limits, ``max_rate_ratio`` and ``max_torque_ratio`` are the largest
        |q̇ᵢ| / limitᵢ and |τᵢ| / limitᵢ of the run [-] (> 1: a limit exceeded).
        """
        e, ed = np.abs(self.position_error), np.abs(self.speed_error)
        n_tail = self.tail_samples
        # torque is held over a period; use the mean rate over the period for the power
        qd_mid = 0.5 * (self.qd[:-1] + self.qd[1:])
        power = self.tau * qd_mid
        dt = self.period_s
        return {
            "max_position_error_rad": float(e.max()),
            "final_position_error_rad": float(e[-n_tail:].max()),
            "max_speed_error_rad_s": float(ed.max()),
            "peak_torque_Nm": np.abs(self.tau).max(axis=0).tolist(),
            "energy_J": float(np.maximum(power, 0.0).sum() * dt),
            "net_work_J": float(power.sum() * dt),
            "effort_N2m2s": float((self.tau ** 2).sum() * dt),
            "model_updates": int(self.updated.sum()),
            "steps": len(self.tau),
            "wall_s": float(self.wall_s),
            "real_time_factor": float(self.t[-1] / self.wall_s) if self.wall_s > 0 else None,
            **(self.file_limits.max_ratios(self.qd, self.tau) if self.file_limits else {}),
        }


def _torque_limits(plant: Robot, config: SimConfig) -> tuple[float, ...] | None:
    """The saturation: the configured limits tightened by the plant's robot-file limits."""
    if plant.params.torque_limits is None:
        return config.torque_limits
    lim = Limits.from_robot(plant, torque=config.torque_limits, position=False).torque
    return None if lim is None else tuple(float(x) for x in lim)


class Simulator:
    """Builds (and caches) the compiled closed loop of one robot pair and configuration.

    Args:
        model: the controller's nominal robot.
        plant: the true robot (default: ``model``).
        config: settings.
    """

    def __init__(self, model: Robot, config: SimConfig, plant: Robot | None = None) -> None:
        self.model = model
        self.plant = plant or model
        self.config = config
        strata = config.strata
        if config.policy == "strata" and strata is None:
            from spraybench.ocp.control.strata import derive_strata

            strata, _ = derive_strata(model)
        self.strata = strata
        sample_budget(config.n_sub, "n_sub", per_sample_bytes=SUBSTEP_BYTES,
                      what="unrolled RK4 sub-steps", hint="use fewer sub-steps")
        t0 = time.perf_counter()
        self.step = build_step(model, self.plant, StepOptions(
            period_s=1.0 / config.rate_hz, n_sub=config.n_sub,
            sample_and_hold=config.sample_and_hold, integrator=config.integrator,
            strata=strata if config.policy == "strata" else None,
            torque_limits=_torque_limits(self.plant, config), cvodes_tol=1e-10))
        own = Limits.from_robot(self.plant, position=False)
        self.file_limits = own if own.rate is not None or own.torque is not None else None
        acc = ca.MX.sym("acc", N_ACC)
        P = ca.MX.sym("P", N_P, CHUNK_STEPS)
        theta = ca.MX.sym("theta", N_THETA)
        run = self.step.mapaccum(CHUNK_STEPS)
        acc_traj, tau, upd, st = run(acc, P, ca.repmat(theta, 1, CHUNK_STEPS))
        chunk = ca.Function("ct_run", [acc, P, theta],
                            [ca.densify(o) for o in (acc_traj, tau, upd, st)],
                            ["acc0", "P", "theta"], ["acc", "tau", "updated", "stratum"])
        use_c = config.codegen and config.integrator == "rk4"
        if use_c:
            from spraybench.models.evaluation.codegen import compile_function

            chunk = compile_function(chunk)
        self._chunk = chunk
        self._maps: dict[int, ca.Function] = {}
        self.build_s = time.perf_counter() - t0

    def run(self, traj: JointTrajectory, *, duration_s: float | None = None) -> SimResult:
        """Simulate the closed loop along ``traj``.

        Args:
            traj: the reference.
            duration_s: run length [s] (default: the trajectory's duration).

        Raises:
            SolveFailed: the closed loop diverged.
        """
        res = self.run_batch(traj, [self.config], duration_s=duration_s)[0]
        if isinstance(res, SolveFailed):
            raise res
        return res

    def run_batch(self, traj: JointTrajectory, configs: list[SimConfig], *,
                  duration_s: float | None = None) -> list[SimResult | SolveFailed]:
        """Simulate one run per configuration in one compiled call per chunk of steps.

        The runs share the reference and the compiled loop (the fields :data:`BUILD_FIELDS`
        of every configuration equal this simulator's); their horizons, noise, seeds, initial
        states and plant mass scales differ. The chunk of :data:`CHUNK_STEPS` steps is mapped
        over the batch (``Function.map``): one call evaluates every run. :meth:`run` is a
        batch of one, so a run's numbers do not depend on its batch.

        Args:
            traj: the reference.
            configs: one configuration per run.
            duration_s: run length [s] (default: the trajectory's duration).

        Returns:
            Per run its :class:`SimResult`, or the :class:`SolveFailed` of a diverged run.
        """
        for c in configs:
            bad = [f for f in BUILD_FIELDS if getattr(c, f) != getattr(self.config, f)]
            if bad:
                raise InputError("run_batch configs", f"{', '.join(bad)} differ from the "
                                 "simulator's; build one Simulator per value")
        period = 1.0 / self.config.rate_hz
        T_end = traj.duration if duration_s is None else float(duration_s)
        sample_budget(T_end * self.config.rate_hz * max(1, len(configs)), "rate_hz",
                      what="controller steps", hint="lower the rate or shorten the run")
        n = max(1, round(T_end / period))
        t = np.arange(n + 1) * period
        q_ref, qd_ref, qdd_ref = traj.sample(t)
        mid = traj.sample(t[:-1] + 0.5 * period)
        ref = np.hstack([q_ref[:-1], qd_ref[:-1], qdd_ref[:-1], *mid, q_ref[1:], qd_ref[1:],
                         qdd_ref[1:]])
        targets = getattr(getattr(traj, "meta", None), "knot_times_s", None)  # a teach-in's
        runs = [RunInputs.build(c, t, q_ref[0], qd_ref[0], targets) for c in configs]
        t0 = time.perf_counter()
        A, tau, upd, st = self._evaluate(ref, runs)
        wall = (time.perf_counter() - t0) / max(1, len(runs))
        reference = JointMotion(getattr(traj, "name", ""), t, q_ref, qd_ref, qdd_ref)
        return [self._result(reference, r, A[b], tau[b], upd[b], st[b], wall)
                for b, r in enumerate(runs)]

    def _mapped(self, batch: int) -> ca.Function:
        """The compiled chunk mapped over ``batch`` runs (cached)."""
        if batch not in self._maps:
            self._maps[batch] = self._chunk.map(batch)
        return self._maps[batch]

    def _evaluate(self, ref: np.ndarray, runs: list[RunInputs]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every run's accumulator (B, n, N_ACC), torque (B, n, 6), flags (B, n).

        The accumulator keeps only the plant state (B, n, 12) when the model is updated at
        every step (nothing held to analyse).
        """
        B, n = len(runs), ref.shape[0]
        fn = self._mapped(B)
        acc = np.array([r.acc0 for r in runs])
        theta = np.array([r.theta for r in runs])
        held = self.config.policy != "every-step" and self.config.sample_and_hold
        width = N_ACC if held else ACC.span("q", "qd").stop
        A, taus = np.empty((B, n, width)), np.empty((B, n, 6))
        upd, st = np.empty((B, n)), np.empty((B, n))
        Pc = np.empty((B, CHUNK_STEPS, N_P))
        for start in range(0, n, CHUNK_STEPS):
            stop = min(start + CHUNK_STEPS, n)
            m = stop - start
            Pc[:, :m, :ref.shape[1]] = ref[start:stop]
            for b, r in enumerate(runs):
                Pc[b, :m, ref.shape[1]:] = r.per_step[start:stop]
            Pc[:, m:] = Pc[:, m - 1:m]  # padding steps are computed and discarded
            a, tau_c, u_c, s_c = call_columns(fn, [acc, Pc, theta])
            a = a.reshape(B, CHUNK_STEPS, N_ACC)
            A[:, start:stop] = a[:, :m, :width]
            taus[:, start:stop] = tau_c.reshape(B, CHUNK_STEPS, 6)[:, :m]
            upd[:, start:stop] = u_c.reshape(B, CHUNK_STEPS)[:, :m]
            st[:, start:stop] = s_c.reshape(B, CHUNK_STEPS)[:, :m]
            acc = a[:, m - 1].copy()
        return A, taus, upd, st

    def _result(self, reference: JointMotion, r: RunInputs, A: np.ndarray, tau: np.ndarray,
                upd: np.ndarray, st: np.ndarray, wall: float) -> SimResult | SolveFailed:
        """One run's :class:`SimResult` (or its divergence)."""
        t = reference.t
        q = np.vstack([r.acc0[ACC["q"]], A[:, ACC["q"]]])
        qd = np.vstack([r.acc0[ACC["qd"]], A[:, ACC["qd"]]])
        if not np.all(np.isfinite(q)):
            bad = int(np.argmax(~np.all(np.isfinite(q), axis=1)))
            return SolveFailed(f"closed loop diverged (non-finite state) at t = {t[bad]:.4f} s; "
                               "check the horizon, rate and torque limits")
        cfg = r.config
        meta: dict[str, object] = {"horizon_s": r.horizon_s}
        if cfg.policy != "every-step" and cfg.sample_and_hold:
            meta["disturbance"] = self._held_model_error(
                A, q, qd, reference.q, reference.qd, reference.qdd, r.per_step[:, :NOISE.size],
                r.per_step[:, NOISE.size], r.per_step[:, NOISE.size + 1])
        return SimResult(reference=reference, q=q, qd=qd, tau=tau, updated=upd, stratum=st,
                         config=cfg, wall_s=wall, build_s=self.build_s, meta=meta,
                         file_limits=self.file_limits)

    def _held_model_error(self, A: np.ndarray, q: np.ndarray, qd: np.ndarray,
                          q_ref: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray,
                          noise: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> np.ndarray:
        """Acceleration error caused by holding J and k: d = J⁻¹[(J_held − J)a + k_held − k].

        It enters the error dynamics as ë + kd ė + kp e = −d, so it bounds the accuracy the
        updating policy gives up. Evaluated at the sample instants with the nominal model.
        """
        qm, qdm = q[:-1] + noise[:, NOISE["q"]], qd[:-1] + noise[:, NOISE["qd"]]
        M = self.model.mass_matrix(qm)
        k = self.model.bias(qm, qdm)
        M_held = A[:, ACC["J_held"]].reshape(-1, 6, 6).transpose(0, 2, 1)
        k_held = A[:, ACC["k_held"]]
        a = qdd_ref[:-1] + kp[:, None] * (q_ref[:-1] - qm) + kd[:, None] * (qd_ref[:-1] - qdm)
        rhs = np.einsum("nij,nj->ni", M_held - M, a) + k_held - k
        return np.linalg.solve(M, rhs[..., None])[..., 0]


def simulate(model: Robot, traj: JointTrajectory, config: SimConfig | None = None,
             plant: Robot | None = None) -> SimResult:
    """Build the closed loop and run it once (see :class:`Simulator` to reuse the build)."""
    return Simulator(model, config or SimConfig(), plant).run(traj)
