"""Run a job's stages: ``run_job(job, out_dir) -> JobResult`` (``spraybench run`` calls it).

The stages run in the order of :data:`studies.jobs.spec.STAGES`. The teach-in is the
reference of the closed loop and the OCP's warm start, so it is planned whenever any stage
runs (reported only when ``"teach"`` is asked for). The coat stage coats every motion that ran
(``by_motion``) and reports the **primary** motion's film at its top level: the last motion
stage of the run (``ocp``, else ``closed_loop``, else ``teach``), the same motion that
``DIR/trajectory.csv`` holds. Every motion stage also writes ``DIR/trajectory_<stage>.csv``.

Files in ``out_dir``: ``trajectory.csv`` and ``trajectory_<stage>.csv``
(:mod:`studies.motion_csv`, sampled at ``dt``), ``thickness.ply`` (per-vertex
``thickness_um``), ``thickness_<stage>.png``, ``scene.png`` (robot, part and path, equal axis
scales), ``painting.gif`` with ``[outputs] animation = true``, and ``result.json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from spraybench.models.fileio import atomic_write_text
from spraybench.models.paint.mesh_film import MeshFilm, write_thickness_ply
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import data_file
from spraybench.studies.jobs.coat import coat_motion, film_metrics, occlusion_for
from spraybench.studies.jobs.geometry import job_part, job_path
from spraybench.studies.jobs.spec import MOTION_STAGES, SEED_PLATE, Job
from spraybench.studies.jobs.stages import (
    StageMotion,
    check_ocp_path,
    closed_loop_stage,
    ocp_stage,
    teach_stage,
)
from spraybench.studies.motion_csv import write_motion_csv
from spraybench.studies.progress import progress

#: Coarser settings of ``quick``: film grid [m] and OCP interval [s] at least these.
QUICK_RESOLUTION_M = 0.01
QUICK_STEP_S = 0.1


@dataclass(frozen=True)
class JobResult:
    """What a job's run made.

    Attributes:
        job: the job (with the quick settings applied).
        out_dir: where the files are.
        stages: per stage that ran, its metrics (the JSON of ``spraybench run``).
        motions: the motions, by stage.
        films: the films, by the motion's stage.
        files: the files written, relative to ``out_dir``.
    """

    job: Job
    out_dir: Path
    stages: dict[str, dict[str, Any]]
    motions: dict[str, StageMotion] = field(repr=False)
    films: dict[str, MeshFilm] = field(repr=False)
    files: tuple[str, ...] = ()

    def summary(self) -> dict[str, Any]:
        """One JSON object: the job, per stage its metrics, and the files written."""
        return {"job": self.job.name, "robot": self.job.robot, "part": self.job.part.mesh,
                "path": self.job.path.kind, "stages": self.stages,
                "files": list(self.files)}


def robot_for(job: Job) -> Robot:
    """The job's robot: a built-in name (``models/data/<name>.toml``) or a robot file."""
    name = job.robot
    builtin = data_file(f"{name}.toml")
    return load_robot(builtin if "/" not in name and builtin.is_file() else name)


def quick_job(job: Job) -> Job:
    """The job with the quick settings (coarser film grid and OCP intervals)."""
    return replace(job, coat=replace(job.coat, resolution_m=max(job.coat.resolution_m,
                                                               QUICK_RESOLUTION_M)),
                   ocp=replace(job.ocp, step_s=max(job.ocp.step_s, QUICK_STEP_S)))


def primary_stage(motions: dict[str, StageMotion]) -> str:
    """The last motion stage that ran (what ``trajectory.csv`` and the coat's top level hold)."""
    return [s for s in MOTION_STAGES if s in motions][-1]


def _motions(job: Job, robot: Robot, jp: Any, solver: str, show: bool
             ) -> dict[str, StageMotion]:
    wanted = [s for s in MOTION_STAGES if s in job.stages.run]
    motions: dict[str, StageMotion] = {}
    steps = ["teach", *[s for s in wanted if s != "teach"]]
    ref = None
    for stage in progress(steps, desc=f"{job.name}: motion stages", enabled=show):
        if stage == "teach":
            motions["teach"], ref = teach_stage(robot, job, jp)
        elif stage == "closed_loop":
            assert ref is not None
            motions["closed_loop"] = closed_loop_stage(robot, job, jp, ref)
        else:
            assert ref is not None
            motions["ocp"] = ocp_stage(robot, job, jp, ref, solver=solver)
    return motions


def _write_motions(out: Path, motions: dict[str, StageMotion], dt: float) -> list[str]:
    files = []
    for stage, sm in motions.items():
        motion, on = sm.resampled(dt)
        write_motion_csv(out / f"trajectory_{stage}.csv", motion, on)
        files.append(f"trajectory_{stage}.csv")
        if stage == primary_stage(motions):
            write_motion_csv(out / "trajectory.csv", motion, on)
            files.insert(0, "trajectory.csv")
    return files


def run_job(job: Job, out_dir: str | Path, *, dt: float | None = None, quick: bool = False,
            animation: bool | None = None, solver: str = "ipopt", show_progress: bool = True
            ) -> JobResult:
    """Run the job's stages and write their files into ``out_dir``.

    Args:
        job: the job (:func:`studies.jobs.load.load_job`).
        out_dir: the output folder (created).
        dt: sample interval of the trajectory files [s] (default ``[process] dt_s``).
        quick: coarser film grid and OCP intervals (:func:`quick_job`).
        animation: write ``painting.gif`` (default ``[outputs] animation``).
        solver: the painting OCP's solver.
        show_progress: progress bars (or lines) on stderr.

    Returns:
        The :class:`JobResult`; ``result.json`` in ``out_dir`` holds its summary.

    Raises:
        InputError: a bad job (unreachable stretches named, a knot file with ``ocp``, ...).
        SolveFailed: the painting OCP did not converge.
    """
    job = quick_job(job) if quick else job
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = robot_for(job)
    gun = job.gun.gun(job.process.standoff_m)
    part = job_part(job)
    jp = job_path(job, part, gun)
    check_ocp_path(job, jp)
    motions = _motions(job, robot, jp, solver, show_progress)
    stages = {s: motions[s].metrics for s in MOTION_STAGES if s in job.stages.run}
    files = _write_motions(out, {s: m for s, m in motions.items() if s in stages}
                           or {"teach": motions["teach"]}, job.process.dt_s if dt is None
                           else dt)
    films: dict[str, MeshFilm] = {}
    if "coat" in job.stages.run:
        occlusion = occlusion_for(job)
        coated = {s: m for s, m in motions.items() if s in stages} or {"teach": motions["teach"]}
        for stage in progress(list(coated), desc=f"{job.name}: coat", enabled=show_progress):
            films[stage] = coat_motion(robot, part, gun, coated[stage], occlusion=occlusion,
                                       show_progress=show_progress)
        main = primary_stage(coated)
        stages["coat"] = {"motion": main, **film_metrics(films[main]),
                          "by_motion": {s: film_metrics(f) for s, f in films.items()}}
        write_thickness_ply(out / "thickness.ply", part, films[main])
        files.append("thickness.ply")
    anim = job.outputs.animation if animation is None else animation
    if job.outputs.figures or anim:
        from spraybench.studies.jobs.figures import GIF_RESOLUTION_M, job_figures

        coarse = (job_part(job, GIF_RESOLUTION_M) if anim and job.part.mesh == SEED_PLATE
                  else None)
        files += job_figures(out, job, robot, part, jp, motions, films, gun,
                             figures=job.outputs.figures, animation=anim, coarse_part=coarse)
    res = JobResult(job, out, stages, motions, films, (*files, "result.json"))
    atomic_write_text(out / "result.json", json.dumps(res.summary(), indent=2, default=float)
                      + "\n")
    return res


__all__ = ["JobResult", "primary_stage", "quick_job", "robot_for", "run_job"]
