"""The settings of a closed-loop run and what they feed the compiled loop, step by step.

:class:`SimConfig` holds the settings of :mod:`ocp.control.simulate`; :class:`RunInputs`
turns one configuration into the per-step inputs of the compiled loop (noise, gains, the
forced-update flag), the initial state and the plant's parameters, so that every run of a
batch is prepared by the same code as a single run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.tolerances import TIME_ROUNDOFF_S
from spraybench.ocp.control.computed_torque import initial_accumulator
from spraybench.ocp.control.strata import Strata
from spraybench.ocp.nlp.layout import StateLayout

POLICIES = ("every-step", "strata", "period")
#: The measurement noise of a step.
NOISE = StateLayout.joints("q", "qd")
#: The SimConfig fields that shape the compiled loop; the others may differ run by run in
#: one batch (:meth:`ocp.control.simulate.Simulator.run_batch`).
BUILD_FIELDS = ("rate_hz", "n_sub", "sample_and_hold", "integrator", "policy", "strata",
                "torque_limits", "codegen")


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
        mass_scale: model mismatch: every link mass and inertia of the plant is
            ``mass_scale`` × its robot file's (the controller keeps the file's) [-]; an input
            of the compiled loop (:func:`ocp.control.computed_torque.plant_ode`).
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
    mass_scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("horizon_s", "min_horizon_s", "rate_hz", "period_s", "mass_scale"):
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


def gains(T: Any) -> tuple[Any, Any]:
    """The law's gains kp = 6/T², kd = 4/T at the horizons ``T`` [s].

    ``T`` may be a number, an array or a CasADi symbol (the exported C controller's gains).
    """
    from spraybench.ocp.control.law import MinEnergyLaw

    law = MinEnergyLaw(horizon=1.0)
    # kp = c_p / T², kd = c_d / T with the constants of the symbolic derivation
    return law.kp / T ** 2, law.kd / T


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


@dataclass(frozen=True)
class RunInputs:
    """What one run of a batch feeds the compiled loop.

    Attributes:
        config: the run's settings.
        acc0: the accumulated state at t = 0 (N_ACC,).
        per_step: noise (12), kp, kd and the forced-update flag of every step (n, 15).
        theta: the plant's parameters (N_THETA,).
        horizon_s: the time-to-go T of every step [s] (n,).
    """

    config: SimConfig
    acc0: np.ndarray
    per_step: np.ndarray
    theta: np.ndarray
    horizon_s: np.ndarray

    @classmethod
    def build(cls, cfg: SimConfig, t: np.ndarray, q_ref0: np.ndarray, qd_ref0: np.ndarray,
              targets: np.ndarray | None) -> RunInputs:
        """The inputs of ``cfg`` on the sample instants ``t`` (n+1,) of the reference."""
        n = len(t) - 1
        period = 1.0 / cfg.rate_hz
        rng = np.random.default_rng(cfg.seed)
        noise = np.zeros((n, NOISE.size))
        if cfg.noise_q_rad > 0:
            noise[:, NOISE["q"]] = rng.normal(0.0, cfg.noise_q_rad, (n, 6))
        if cfg.noise_qd_rad_s > 0:
            noise[:, NOISE["qd"]] = rng.normal(0.0, cfg.noise_qd_rad_s, (n, 6))
        T = horizons(cfg, t[:-1], targets)
        kp, kd = gains(T)
        k = np.arange(n)
        if cfg.policy == "every-step":
            forced = np.ones(n)
        elif cfg.policy == "period":
            every = max(1, round(cfg.period_s / period))
            forced = (k % every == 0).astype(float)
        else:
            forced = (k == 0).astype(float)
        q0 = q_ref0.copy()
        if cfg.q0_offset_rad is not None:
            q0 = q0 + np.asarray(cfg.q0_offset_rad)
        qd0 = np.zeros(6) if cfg.start_at_rest else qd_ref0.copy()
        return cls(cfg, initial_accumulator(q0, qd0),
                   np.hstack([noise, kp[:, None], kd[:, None], forced[:, None]]),
                   np.array([cfg.mass_scale]), T)
