"""A painting OCP next to its scenario's reference, planned and through the closed loop.

The comparison is the same reference run through the computed-torque closed loop from rest
(:mod:`ocp.control.simulate`, the scenarios study's settings); every motion is measured with
the robot's own FK on dense motions (:mod:`ocp.paint.evaluate`), never on the NLP's variables.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion, SampledTrajectory
from spraybench.ocp.paint.evaluate import DENSE_DT_S, DenseMotion, energies, path_measures
from spraybench.ocp.paint.guess import reference_windows
from spraybench.ocp.paint.problem import PaintProblem
from spraybench.ocp.paint.scenario import PaintConfig
from spraybench.ocp.paint.solve import PaintResult, solve_paint

#: Closed loop of the comparison (the scenarios study's): T = 50 ms, 1 kHz sample and hold.
CLOSED_LOOP_HORIZON_S = 0.05
CLOSED_LOOP_RATE_HZ = 1000.0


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
    "PaintComparison",
    "closed_loop_motion",
    "compare_paint",
    "motion_energies",
    "motion_row",
    "reference_motion",
]
