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
from spraybench.models.exceptions import InputError
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import TIME_ROUNDOFF_S
from spraybench.models.trajectory import JointMotion, JointTrajectory
from spraybench.models.validate import SUBSTEP_BYTES, sample_budget
from spraybench.ocp.control.computed_torque import (
    ACCUMULATOR,
    N_ACC,
    N_P,
    StepOptions,
    build_step,
    initial_accumulator,
)
from spraybench.ocp.control.strata import Strata
from spraybench.ocp.nlp.layout import StateLayout

POLICIES = ("every-step", "strata", "period")
#: The accumulated state of a step (plant state, held model) and the measurement noise.
ACC = ACCUMULATOR
NOISE = StateLayout.joints("q", "qd")
CHUNK_STEPS = 500


@dataclass(frozen=True)
class SimConfig:
    """Closed-loop simulation settings.

    Attributes:
        horizon_s: time-to-go T of the law [s].
        horizon_mode: ``"receding"`` or ``"shrinking"`` (see the module docstring).
        min_horizon_s: floor of the shrinking horizon [s].
        rate_hz: controller rate [Hz].
        n_sub: RK4 sub-steps per controller period.
        sample_and_hold: a digital controller holding the torque over each period (default);
            ``False`` is the ideal continuous computed torque (law evaluated at every RK4
            stage, ``every-step`` policy only).
        integrator: ``"rk4"`` (generated C) or ``"cvodes"``.
        policy: ``"every-step"``, ``"strata"`` or ``"period"`` (update of J and k).
        period_s: update period of the ``period`` policy [s].
        strata: strata for the ``strata`` policy (default: derived by
            :func:`ocp.control.strata.derive_strata`).
        torque_limits: symmetric actuator limits [N m], or ``None``; the plant's robot-file
            limits ``max_torque_Nm`` apply too (per joint the smaller, see
            :meth:`models.robot.limits.Limits.from_robot`).
        noise_q_rad: standard deviation of the joint-position measurement noise [rad].
        noise_qd_rad_s: standard deviation of the joint-rate measurement noise [rad/s].
        seed: noise seed.
        start_at_rest: start from rest at q_d(0) (the seed); else on the reference.
        q0_offset_rad: initial position error added to q_d(0) [rad] (6,).
        codegen: compile the RK4 run to C (default) or use CasADi's VM.
    """

    horizon_s: float = 0.05
    horizon_mode: str = "receding"
    min_horizon_s: float = 0.01
    rate_hz: float = 1000.0
    n_sub: int = 1
    sample_and_hold: bool = True
    integrator: str = "rk4"
    policy: str = "every-step"
    period_s: float = 0.05
    strata: Strata | None = None
    torque_limits: tuple[float, ...] | None = None
    noise_q_rad: float = 0.0
    noise_qd_rad_s: float = 0.0
    seed: int = 0
    start_at_rest: bool = True
    q0_offset_rad: tuple[float, ...] | None = None
    codegen: bool = True

    def __post_init__(self) -> None:
        for name in ("horizon_s", "min_horizon_s", "rate_hz", "period_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"SimConfig.{name}", f"must be a finite number > 0, got {v}")
        if self.horizon_mode not in ("receding", "shrinking"):
            raise InputError("SimConfig.horizon_mode",
                             f"must be 'receding' or 'shrinking', got {self.horizon_mode!r}")
        if self.policy not in POLICIES:
            raise InputError("SimConfig.policy",
                             f"must be one of {', '.join(POLICIES)}, got {self.policy!r}")
        if self.integrator not in ("rk4", "cvodes"):
            raise InputError("SimConfig.integrator",
                             f"must be 'rk4' or 'cvodes', got {self.integrator!r}")
        if self.n_sub < 1:
            raise InputError("SimConfig.n_sub", f"must be >= 1, got {self.n_sub}")
        if not self.sample_and_hold and (self.policy != "every-step" or self.n_sub != 1
                                         or self.integrator != "rk4"):
            raise InputError("SimConfig.sample_and_hold",
                             "the continuous controller needs policy 'every-step', n_sub 1 and "
                             "integrator 'rk4'")
        if self.noise_q_rad < 0 or self.noise_qd_rad_s < 0:
            raise InputError("SimConfig.noise", "standard deviations must be >= 0")
        if self.torque_limits is not None and (
                len(self.torque_limits) != 6 or min(self.torque_limits) <= 0):
            raise InputError("SimConfig.torque_limits", "must be six limits > 0 [N m]")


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

    def metrics(self) -> dict[str, Any]:
        """The summary numbers of ``spraybench simulate --json``.

        ``energy_J`` is the actuators' positive mechanical work ∫ Σ max(τᵢ q̇ᵢ, 0) dt (no
        credit for regeneration); ``net_work_J`` is ∫ τ·q̇ dt and ``effort_N2m2s`` is
        ∫ τᵀτ dt (the OCP's actuator-effort index). When the plant's robot file gives
        actuator limits, ``max_rate_ratio`` and ``max_torque_ratio`` are the largest
        |q̇ᵢ| / limitᵢ and |τᵢ| / limitᵢ of the run [-] (> 1: a limit exceeded).
        """
        e, ed = np.abs(self.position_error), np.abs(self.speed_error)
        n_tail = max(1, math.ceil(0.1 * len(self.t)))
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


def _gains(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from spraybench.ocp.control.law import MinEnergyLaw

    law = MinEnergyLaw(horizon=1.0)
    # kp = c_p / T², kd = c_d / T with the constants of the symbolic derivation
    return law.kp / T ** 2, law.kd / T


def _torque_limits(plant: Robot, config: SimConfig) -> tuple[float, ...] | None:
    """The saturation: the configured limits tightened by the plant's robot-file limits."""
    if plant.params.torque_limits is None:
        return config.torque_limits
    lim = Limits.from_robot(plant, torque=config.torque_limits, position=False).torque
    return None if lim is None else tuple(float(x) for x in lim)


def horizons(config: SimConfig, t: np.ndarray, targets: np.ndarray | None) -> np.ndarray:
    """Time-to-go T at each sample instant [s]."""
    if config.horizon_mode == "receding":
        return np.full(t.shape, config.horizon_s)
    if targets is None or len(targets) == 0:
        targets = np.arange(config.horizon_s, t[-1] + config.horizon_s, config.horizon_s)
    targets = np.sort(np.asarray(targets, dtype=float))
    idx = np.searchsorted(targets, t + TIME_ROUNDOFF_S, side="right")
    nxt = np.where(idx < len(targets), targets[np.minimum(idx, len(targets) - 1)], t[-1])
    return np.maximum(nxt - t, config.min_horizon_s)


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
        run = self.step.mapaccum(CHUNK_STEPS)
        acc_traj, tau, upd, st = run(acc, P)
        chunk = ca.Function("ct_run", [acc, P], [ca.densify(o) for o in (acc_traj, tau, upd, st)],
                            ["acc0", "P"], ["acc", "tau", "updated", "stratum"])
        use_c = config.codegen and config.integrator == "rk4"
        if use_c:
            from spraybench.models.evaluation.codegen import compile_function

            chunk = compile_function(chunk)
        self._chunk = chunk
        self.build_s = time.perf_counter() - t0

    def run(self, traj: JointTrajectory, *, duration_s: float | None = None) -> SimResult:
        """Simulate the closed loop along ``traj``.

        Args:
            traj: the reference.
            duration_s: run length [s] (default: the trajectory's duration).
        """
        cfg = self.config
        period = 1.0 / cfg.rate_hz
        T_end = traj.duration if duration_s is None else float(duration_s)
        sample_budget(T_end * cfg.rate_hz, "rate_hz", what="controller steps",
                      hint="lower the rate or shorten the run")
        n = max(1, round(T_end / period))
        t = np.arange(n + 1) * period
        q_ref, qd_ref, qdd_ref = traj.sample(t)
        mid = traj.sample(t[:-1] + 0.5 * period)
        rng = np.random.default_rng(cfg.seed)
        noise = np.zeros((n, NOISE.size))
        if cfg.noise_q_rad > 0:
            noise[:, NOISE["q"]] = rng.normal(0.0, cfg.noise_q_rad, (n, 6))
        if cfg.noise_qd_rad_s > 0:
            noise[:, NOISE["qd"]] = rng.normal(0.0, cfg.noise_qd_rad_s, (n, 6))
        targets = getattr(getattr(traj, "meta", None), "knot_times_s", None)  # a teach-in's
        kp, kd = _gains(horizons(cfg, t[:-1], targets))
        k = np.arange(n)
        if cfg.policy == "every-step":
            forced = np.ones(n)
        elif cfg.policy == "period":
            every = max(1, round(cfg.period_s / period))
            forced = (k % every == 0).astype(float)
        else:
            forced = (k == 0).astype(float)
        P = np.hstack([q_ref[:-1], qd_ref[:-1], qdd_ref[:-1], *mid, q_ref[1:], qd_ref[1:],
                       qdd_ref[1:], noise, kp[:, None], kd[:, None], forced[:, None]])
        q0 = q_ref[0].copy()
        if cfg.q0_offset_rad is not None:
            q0 = q0 + np.asarray(cfg.q0_offset_rad)
        qd0 = np.zeros(6) if cfg.start_at_rest else qd_ref[0].copy()
        acc = initial_accumulator(q0, qd0)
        accs, taus, upds, sts = [], [], [], []
        t0 = time.perf_counter()
        for start in range(0, n, CHUNK_STEPS):
            stop = min(start + CHUNK_STEPS, n)
            Pc = np.zeros((CHUNK_STEPS, N_P))
            Pc[: stop - start] = P[start:stop]
            Pc[stop - start:] = P[stop - 1]  # padding steps are computed and discarded
            outs = call_columns(self._chunk, [acc, Pc])
            a, tau_c, u_c, s_c = outs
            m = stop - start
            accs.append(a[:m])
            taus.append(tau_c[:m])
            upds.append(u_c[:m, 0])
            sts.append(s_c[:m, 0])
            acc = a[m - 1].copy()
        wall = time.perf_counter() - t0
        A = np.vstack(accs)
        q = np.vstack([q0, A[:, ACC["q"]]])
        qd = np.vstack([qd0, A[:, ACC["qd"]]])
        if not np.all(np.isfinite(q)):
            bad = int(np.argmax(~np.all(np.isfinite(q), axis=1)))
            from spraybench.models.exceptions import SolveFailed

            raise SolveFailed(f"closed loop diverged (non-finite state) at t = {t[bad]:.4f} s; "
                              "check the horizon, rate and torque limits")
        meta: dict[str, object] = {"horizon_s": horizons(cfg, t[:-1], targets)}
        if cfg.policy != "every-step" and cfg.sample_and_hold:
            meta["disturbance"] = self._held_model_error(A, q, qd, q_ref, qd_ref, qdd_ref,
                                                         noise, kp, kd)
        reference = JointMotion(getattr(traj, "name", ""), t, q_ref, qd_ref, qdd_ref)
        return SimResult(reference=reference, q=q, qd=qd, tau=np.vstack(taus),
                         updated=np.concatenate(upds), stratum=np.concatenate(sts), config=cfg,
                         wall_s=wall, build_s=self.build_s, meta=meta,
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


def simulate(model: Robot, traj: JointTrajectory, config: SimConfig = SimConfig(),
             plant: Robot | None = None) -> SimResult:
    """Build the closed loop and run it once (see :class:`Simulator` to reuse the build)."""
    return Simulator(model, config, plant).run(traj)
