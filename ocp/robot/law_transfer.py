"""The law on the transfer: its closed loop on the robot, sampled, simulated, and limits.

Under exact computed torque each joint's error obeys ë = −u, and the law with the shrinking
horizon T − t is the exact minimum-energy control of that double integrator, so its closed loop
is known analytically (:meth:`ocp.control.law.MinEnergyLaw.open_loop`): :func:`law_motion`.
:func:`motion_trajectory` samples a motion at Gauss points for its energies,
:func:`simulate_law` runs the law through the closed-loop simulator of
:mod:`ocp.control.simulate`, and :func:`binding_torque_limits` derives torque limits that bind
on the law but keep the transfer feasible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.trajectory import clipped
from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.nlp.problem import N_JOINTS, OCPProblem
from spraybench.ocp.nlp.trajectory_eval import RobotTrajectory, gauss_grid
from spraybench.ocp.robot.forms import Motion

#: Panels of the Gauss–Legendre quadrature of the law's energies (independent of N).
LAW_PANELS = 400
#: The torque-limited case: each limit is this fraction of the law's peak torque, but never
#: below the static torque to hold the arm along the law's path (times HOLD_MARGIN) nor below
#: MIN_TORQUE_LIMIT_NM.
LIMIT_FRACTION = 0.8
HOLD_MARGIN = 1.1
MIN_TORQUE_LIMIT_NM = 5.0

def law_error(law: MinEnergyLaw, t: np.ndarray, e0: np.ndarray, ed0: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The law's open-loop optimum per joint from the error state (e0, ė0) (6,) each.

    Returns:
        ``(e, ė, u)`` at times ``t`` (n, 6) [rad, rad/s, rad/s²].
    """
    e = np.empty((t.size, N_JOINTS))
    ed = np.empty_like(e)
    u = np.empty_like(e)
    for i in range(N_JOINTS):
        ui, xi = law.open_loop(t, float(e0[i]), float(ed0[i]))
        u[:, i], e[:, i], ed[:, i] = ui, xi[0], xi[1]
    return e, ed, u


def law_motion(problem: OCPProblem) -> Motion:
    """The law's closed loop (shrinking horizon, exact computed torque) as a motion.

    Returns:
        ``t -> {"q", "qd", "qdd", "tau", "u"}`` on [0, T], from the open-loop optimum of the
        symbolic derivation (:meth:`ocp.control.law.MinEnergyLaw.open_loop`) per joint.
    """
    law = MinEnergyLaw(horizon=problem.horizon)
    qr0, qdr0, _ = problem.reference_samples(np.array([0.0]))
    e0 = qr0[0] - problem.initial.q
    ed0 = qdr0[0] - problem.initial.qd
    robot, f_tool = problem.robot, problem.tool_force()

    def motion(t: np.ndarray) -> dict[str, np.ndarray]:
        ts = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, problem.horizon)
        e, ed, u = law_error(law, ts, e0, ed0)
        qr, qdr, qddr = problem.reference_samples(ts)
        q, qd, qdd = qr - e, qdr - ed, qddr + u
        tau = robot.rnea(q, qd, qdd, f_tool)
        return {"q": q, "qd": qd, "qdd": qdd, "tau": tau, "u": u}

    return motion


def motion_trajectory(problem: OCPProblem, motion: Motion, name: str,
                      panels: int = LAW_PANELS) -> RobotTrajectory:
    """A motion sampled at Gauss points of ``panels`` panels (weighted) and the nodes."""
    tg, wg, _, _ = gauss_grid(problem.horizon, panels)
    t = np.concatenate([tg, problem.node_times()])
    mo = motion(t)
    return RobotTrajectory.from_samples(
        name, t, np.concatenate([wg, np.zeros(problem.intervals + 1)]), mo["q"], mo["qd"],
        mo["qdd"], mo["tau"], mo["u"], problem.intervals + 1)


@dataclass(frozen=True)
class SimulatedLaw:
    """The law run through :func:`ocp.control.simulate.simulate` (shrinking horizon).

    Attributes:
        rate_hz: controller rate [Hz].
        energy_u: Σ uᵀu·dt with u = ABA(q, q̇, τ) − q̈_d at the samples [rad²/s³].
        energy_tau: Σ τᵀτ·dt [N²m²s].
        peak_torque: max |τ| per joint [N m].
        final_position_error: max |q(T) − q_d(T)| [rad].
        final_rate_error: max |q̇(T) − q̇_d(T)| [rad/s].
        torque_limits: the saturation applied, or ``None``.
    """

    rate_hz: float
    energy_u: float
    energy_tau: float
    peak_torque: np.ndarray
    final_position_error: float
    final_rate_error: float
    torque_limits: np.ndarray | None


def simulate_law(problem: OCPProblem, *, rate_hz: float = 2000.0,
                 torque_limits: np.ndarray | None = None) -> SimulatedLaw:
    """The law in the closed-loop simulator with the time-to-go T − t.

    Continuous computed torque (``sample_and_hold=False``), the gains held over each RK4 step,
    the horizon floored at one period so that the gains stay finite at t → T. With
    ``torque_limits`` the computed torque saturates (then the terminal state is missed).

    Raises:
        InputError: if the problem does not start at rest at q_d(0) of a reference at t0 = 0.
    """
    from spraybench.ocp.control.simulate import SimConfig, simulate

    if problem.reference is None or problem.reference_t0 != 0.0 or not problem.initial.at_rest:
        raise InputError("simulate_law", "the simulator runs the seed's start-up only: a "
                         "reference from t = 0 and the robot at rest at q_d(0)")
    qr0, _, _ = problem.reference_samples(np.array([0.0]))
    cfg = SimConfig(horizon_s=problem.horizon, horizon_mode="shrinking",
                    min_horizon_s=1.0 / rate_hz, rate_hz=rate_hz, sample_and_hold=False,
                    start_at_rest=True, q0_offset_rad=tuple(problem.initial.q - qr0[0]),
                    torque_limits=None if torque_limits is None else tuple(torque_limits))
    res = simulate(problem.robot, clipped(problem.reference, 0.0, problem.horizon), cfg)
    dt = 1.0 / rate_hz
    motion = res.applied_motion(problem.robot)
    return SimulatedLaw(rate_hz=rate_hz, energy_u=float(np.sum(motion.signal("u") ** 2) * dt),
                        energy_tau=float(np.sum(res.tau ** 2) * dt),
                        peak_torque=motion.peak_torque(),
                        final_position_error=float(np.abs(res.position_error[-1]).max()),
                        final_rate_error=float(np.abs(res.speed_error[-1]).max()),
                        torque_limits=torque_limits)


def binding_torque_limits(problem: OCPProblem, law: RobotTrajectory,
                          fraction: float = LIMIT_FRACTION) -> np.ndarray:
    """Torque limits that bind on the law but keep the transfer feasible.

    τ_max,i = max(fraction·peak_i, HOLD_MARGIN·max_t |τ_static,i(q_law(t))|, MIN_TORQUE_LIMIT_NM),
    where τ_static is the torque that holds the arm at rest (gravity and paint thrust).

    Returns:
        The limits (6,) [N m].
    """
    if not 0.0 < fraction <= 1.0:
        raise InputError("binding_torque_limits", f"fraction must be in (0, 1], got {fraction}")
    z = np.zeros_like(law.q)
    static = np.abs(problem.robot.rnea(law.q, z, z, problem.tool_force())).max(axis=0)
    return np.maximum.reduce([fraction * law.peak_torque(), HOLD_MARGIN * static,
                              np.full(N_JOINTS, MIN_TORQUE_LIMIT_NM)])


__all__ = ["HOLD_MARGIN", "LAW_PANELS", "LIMIT_FRACTION", "MIN_TORQUE_LIMIT_NM", "SimulatedLaw",
           "binding_torque_limits", "law_error", "law_motion", "motion_trajectory",
           "simulate_law"]
