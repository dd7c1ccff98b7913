"""The painting OCP of a named scenario: its settings and its problem with the reference.

The scenarios (:data:`PAINT_SCENARIOS`) are the built-in paths of
:mod:`models.paths.scenarios`; :func:`paint_problem` builds the :class:`PaintProblem` of one
from a :class:`PaintConfig`, the robot starting from rest at the reference's q_d(0) (the seed's
start) or on the reference at speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.paint_path import PaintPath
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.ocp.nlp.problem import N_JOINTS, JointState
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.paint.phases import PhaseOptions, path_phases
from spraybench.ocp.paint.problem import PaintFormulation, PaintProblem

#: Scenarios with a painting OCP.
PAINT_SCENARIOS: tuple[str, ...] = ("helix", "line", "parabola", "teach-plate", "teach-helix")


@dataclass(frozen=True)
class PaintConfig(PaintFormulation):
    """Settings of a scenario's painting OCP.

    The formulation's settings are those of :class:`ocp.paint.problem.PaintFormulation`
    (keywords, checked when the problem is built); besides them:

    Attributes:
        speed: spot speed S [m/s] (default: the scenario's, 0.5 m/s).
        phases: interval counts and durations of the phases.
        from_rest: start from rest at q_d(0) with a ramp-up (default); else start on the
            reference at speed (no ramp-up: the reference is then a feasible point).
        transcription: transcription options (default: RK4 multiple shooting, Gauss cost,
            the inequality rows also at the interval midpoints, IPOPT's Hessian from the
            compiled stage function: 2.4x less CPU per solve on the line, same iterates).
        solver_options: common solver settings.
    """

    speed: float | None = None
    phases: PhaseOptions = field(default_factory=PhaseOptions)
    from_rest: bool = True
    transcription: TranscriptionOptions = field(
        default_factory=lambda: TranscriptionOptions(path_inside=True, hessian="stage-c"))
    solver_options: SolverOptions = field(default_factory=SolverOptions)


def paint_problem(name: str, robot: Robot, config: PaintConfig | None = None,
                  reference: SampledTrajectory | None = None,
                  path: PaintPath | None = None) -> tuple[PaintProblem, SampledTrajectory]:
    """The painting OCP of a scenario (or of a given path and its reference) and its reference.

    Args:
        name: a scenario of :data:`PAINT_SCENARIOS`, or any name with ``path``.
        robot: the robot.
        config: the settings.
        reference: the joint reference (default: the scenario's); required with ``path``.
        path: a user's path (a curve or a raster polyline) instead of the scenario's.

    Raises:
        InputError: unknown scenario or inconsistent settings (before any solve).
    """
    from spraybench.models.paths.scenarios import SCENARIO_SPEED, paint_path, reference_trajectory

    if path is None and name not in PAINT_SCENARIOS:
        raise InputError("ocp paint scenario", f"no painting OCP for {name!r}; use one of "
                         f"{', '.join(PAINT_SCENARIOS)}")
    if path is not None and reference is None:
        raise InputError("ocp paint path", "a user's path needs its reference trajectory")
    cfg = config or PaintConfig()
    speed = SCENARIO_SPEED if cfg.speed is None else cfg.speed
    ref = reference if reference is not None else reference_trajectory(name, robot,
                                                                       speed=speed)
    path = paint_path(name) if path is None else path
    phases = path_phases(path, speed, cfg.phases, ramp_up=cfg.from_rest)
    q0, qd0, _ = ref.sample(np.array([0.0]))
    initial = JointState(q0[0], np.zeros(N_JOINTS) if cfg.from_rest else qd0[0])
    problem = PaintProblem(robot=robot, path=path, speed=speed, phases=phases, initial=initial,
                           name=f"paint:{name}", **cfg.formulation())
    return problem, ref


__all__ = ["PAINT_SCENARIOS", "PaintConfig", "paint_problem"]
