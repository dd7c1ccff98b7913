"""The motion stages of a job: teach-in, the closed loop and the painting OCP.

Each stage gives a :class:`StageMotion`: the joint motion on a dense grid (1 ms, with the
torques: RNEA of the planned motion for the teach-in and the OCP, the applied held torque for
the closed loop), where the gun sprays, and the stage's metrics. The coat stage takes these
motions through the robot's FK (:mod:`studies.jobs.coat`).

- ``teach``: reach scan on every branch (:mod:`studies.jobs.reach`), then the teach-in through
  the knots at the process speed and standoff, branch ``"auto"``
  (:func:`models.paths.teach.teach_trajectory`); the gun sprays between the knots of a pass
  (off on the turnarounds), everywhere for a knot file.
- ``closed_loop``: that reference through the computed-torque closed loop from rest
  (:class:`ocp.control.simulate.Simulator`, the ``[controller]`` settings), the gun on the
  reference's knot times.
- ``ocp``: the painting OCP along the job's path (:func:`ocp.paint.solve.solve_paint` with the
  job's raster — a flat part's polyline, a curved part's
  :class:`models.paths.geometry.curved_raster.CurvedRaster`, a knot file's one smooth pass —
  and the teach-in as reference and warm start); gun on its painting phases.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.path_trajectory import time_grid
from spraybench.models.paths.teach import TeachOptions, teach_info, teach_trajectory
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion, SampledTrajectory
from spraybench.ocp.paint.evaluate import DENSE_DT_S
from spraybench.studies.jobs.geometry import JobPath
from spraybench.studies.jobs.reach import check_reach
from spraybench.studies.jobs.spec import Job


@dataclass(frozen=True)
class StageMotion:
    """The motion a stage made.

    Attributes:
        stage: ``"teach"``, ``"closed_loop"`` or ``"ocp"``.
        motion: the dense joint motion with ``tau`` [N m].
        gun_on: True where the gun sprays (M,).
        metrics: the stage's JSON metrics.
    """

    stage: str
    motion: JointMotion = field(repr=False)
    gun_on: np.ndarray = field(repr=False)
    metrics: dict[str, Any]

    def resampled(self, dt: float) -> tuple[JointMotion, np.ndarray]:
        """The motion on the uniform grid ``0, dt, …`` and the end (what trajectory.csv holds).

        Positions, rates and accelerations come from the motion's C2 quintic interpolant,
        torques by linear interpolation, the gun state from the preceding dense sample.
        """
        m = self.motion
        t = m.t[0] + time_grid(float(m.t[-1] - m.t[0]), dt)
        q, qd, qdd = m.sample(t - m.t[0])
        tau = None if m.tau is None else np.stack(
            [np.interp(t, m.t, m.tau[:, j]) for j in range(6)], axis=1)
        k = np.clip(np.searchsorted(m.t, t + 1e-12, side="right") - 1, 0, m.t.size - 1)
        return JointMotion(self.stage, t, q, qd, qdd, tau=tau), self.gun_on[k]


def torque_metrics(motion: JointMotion) -> dict[str, Any]:
    """Peak and RMS joint torques [N m] and ∫τᵀτ dt [N² m² s] of a dense motion."""
    tau = motion.tau if motion.tau is not None else np.zeros_like(motion.q)
    w = np.gradient(motion.t)
    return {"peak_torque_Nm": np.abs(tau).max(axis=0).tolist(),
            "rms_torque_Nm": np.sqrt((w @ tau**2) / w.sum()).tolist(),
            "effort_N2m2s": float(w @ np.sum(tau**2, axis=1)),
            "duration_s": float(motion.t[-1] - motion.t[0])}


def gun_state(t: np.ndarray, knot_times: np.ndarray, knot_gun_on: np.ndarray) -> np.ndarray:
    """The gun state at times ``t`` [s]: that of the knot interval they fall in (M,) bool."""
    k = np.clip(np.searchsorted(knot_times, t, side="right") - 1, 0, knot_times.size - 1)
    return np.asarray(knot_gun_on, bool)[k]


def teach_options(job: Job) -> TeachOptions:
    """The teach-in settings of a job: process speed and standoff, branch ``"auto"``."""
    return TeachOptions(speed=job.process.speed_m_s, standoff=job.process.standoff_m,
                        dt=DENSE_DT_S)


def teach_stage(robot: Robot, job: Job, jp: JobPath) -> tuple[StageMotion, SampledTrajectory]:
    """Teach-in through the job's knots (see the module docstring).

    Raises:
        InputError: no branch reaches the whole path (names the stretches).
    """
    opt = teach_options(job)
    reach = check_reach(robot, jp, opt)
    taught = teach_trajectory(robot, jp.knots, opt)
    ref = taught.sampled(robot, dt=DENSE_DT_S, path=jp.polyline)
    t = time_grid(taught.duration, DENSE_DT_S)
    q, qd, qdd = taught.sample(t)
    tau = robot.rnea(q, qd, qdd)
    motion = JointMotion("teach", t, q, qd, qdd, tau=tau)
    info = teach_info(ref)
    sel = taught.selection.summary() if taught.selection is not None else {}
    metrics = {"knots": len(jp.knots), "path_length_m": info.path_length_m,
               "passes": jp.n_passes, "pass_spacing_m": jp.spacing_m,
               "speed_m_s": info.speed_m_s, "standoff_m": info.standoff_m,
               **sel, "singularity_margins": {
                   "min_abs_sin_q5": info.min_abs_sin_q5, "min_abs_sin_q3": info.min_abs_sin_q3,
                   "max_cond_jacobian": info.max_cond_jacobian},
               **reach, **torque_metrics(motion)}
    on = gun_state(t, taught.knot_times, jp.knot_gun_on)
    return StageMotion("teach", motion, on, metrics), ref


def simulated_motion(robot: Robot, res: Any) -> JointMotion:
    """A closed-loop run (:class:`ocp.control.simulate.SimResult`) as a joint motion.

    τ is the applied, held torque (the last period's repeated at the end), q̈ the plant's
    forward dynamics under it.
    """
    tau = np.vstack([res.tau, res.tau[-1:]])
    qdd = robot.forward_dynamics(res.q, res.qd, tau)
    return JointMotion("closed_loop", res.t, res.q, res.qd, qdd, tau=tau)


def closed_loop_stage(robot: Robot, job: Job, jp: JobPath, ref: SampledTrajectory
                      ) -> StageMotion:
    """The reference through the computed-torque closed loop from rest."""
    from spraybench.ocp.control.simulate import Simulator

    res = Simulator(robot, job.controller.sim_config()).run(ref)
    motion = simulated_motion(robot, res)
    m = res.metrics()
    keep = ("max_position_error_rad", "final_position_error_rad", "max_speed_error_rad_s",
            "energy_J", "model_updates", "steps", "wall_s")
    metrics = {k: m[k] for k in keep if k in m}
    metrics.update({"horizon_s": job.controller.horizon_s, "rate_hz": job.controller.rate_hz,
                    "policy": job.controller.policy, **torque_metrics(motion)})
    on = gun_state(res.t, teach_info(ref).knot_times_s, jp.knot_gun_on)
    return StageMotion("closed_loop", motion, on, metrics)


def check_ocp_path(job: Job, jp: JobPath) -> None:
    """Raise before any stage runs if the job asks for the OCP on a path it cannot take.

    Raises:
        InputError: naming the job file and ``[stages] run``.
    """
    if "ocp" in job.stages.run and jp.polyline is None:
        where = f"{job.source}: [stages] run" if job.source is not None else "[stages] run"
        raise InputError(where, "the \"ocp\" stage takes a raster or one smooth pass, not "
                         f"this path ({jp.polyline_reason}); run teach, closed_loop and coat "
                         "on it")


def ocp_stage(robot: Robot, job: Job, jp: JobPath, ref: SampledTrajectory,
              solver: str = "ipopt") -> StageMotion:
    """The painting OCP along the job's raster, warm-started from the teach-in.

    Raises:
        InputError: the job's path is a knot file with a corner (not one smooth pass).
        SolveFailed: the solver did not succeed (names the largest violation).
    """
    from spraybench.ocp.nlp.solvers import SolverOptions
    from spraybench.ocp.paint.phases import PhaseOptions
    from spraybench.ocp.paint.scenario import PaintConfig
    from spraybench.ocp.paint.solve import solve_paint

    check_ocp_path(job, jp)
    if jp.polyline is None:  # pragma: no cover - check_ocp_path raised (a job without "ocp")
        raise InputError("[stages] run", "the painting OCP needs a raster or a smooth pass")
    cfg = PaintConfig(speed=job.process.speed_m_s, axis_tol_deg=job.ocp.axis_tol_deg,
                      phases=PhaseOptions(step_s=job.ocp.step_s),
                      solver_options=SolverOptions(max_iter=job.ocp.max_iter))
    res = solve_paint(job.name, robot, cfg, solver=solver, reference=ref, path=jp.polyline)
    dense = res.motion
    motion = JointMotion("ocp", dense.t, dense.q, dense.qd, dense.qdd, tau=dense.motion.tau)
    summary = res.summary()
    keep = ("status", "objective", "objective_value", "energy_J", "max_path_error_m",
            "speed_error_rel", "max_orientation_error_deg", "ramp_up_s", "turnaround_s",
            "iterations", "wall_s", "build_s", "N")
    metrics = {k: summary[k] for k in keep}
    metrics.update(torque_metrics(motion))
    return StageMotion("ocp", motion, dense.painting(), metrics)


__all__ = ["StageMotion", "check_ocp_path", "closed_loop_stage", "gun_state", "ocp_stage",
           "simulated_motion", "teach_options", "teach_stage", "torque_metrics"]
