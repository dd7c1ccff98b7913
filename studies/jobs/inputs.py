"""What ``simulate``, ``ocp paint`` and ``coat job`` take besides a scenario name: a file.

:func:`motion_input` reads a job file (``.toml``: its part, its path and the teach-in along
it), a knot CSV (header ``x,y,z,tx,ty,tz,nx,ny,nz``: taught at the scenarios' speed, the gun on
along the whole path) or a ``trajectory.csv`` (header ``t,q1,…``, :mod:`studies.motion_csv`:
replayed as the reference, with its ``gun_on`` column where present).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import decode_text
from spraybench.models.paths.knots import read_knots
from spraybench.models.paths.scenarios import SCENARIO_SPEED
from spraybench.models.paths.teach import TeachOptions, teach_info, teach_trajectory
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.trajectory import JointTrajectory
from spraybench.ocp.paint.evaluate import DENSE_DT_S
from spraybench.studies.jobs.geometry import JobPath, job_part, job_path
from spraybench.studies.jobs.load import load_job, parse_job
from spraybench.studies.jobs.spec import Job
from spraybench.studies.jobs.stages import gun_state, teach_stage
from spraybench.studies.motion_csv import read_motion_csv


@dataclass(frozen=True)
class MotionInput:
    """A reference motion read from a file, and where its gun sprays.

    Attributes:
        name: the file's stem (or the job's name).
        kind: ``"job"``, ``"knots"`` or ``"trajectory"``.
        robot: the robot (the job's, else the one given).
        reference: the joint reference.
        knot_times: for the gun state: the times [s] at which it may switch (K,).
        knot_gun_on: the gun state from each of those times on (K,) bool.
        job: the job, for a job file.
        path: the job's path, for a job file.
        part: the job's part, for a job file.
    """

    name: str
    kind: str
    robot: Robot = field(repr=False)
    reference: JointTrajectory = field(repr=False)
    knot_times: np.ndarray = field(repr=False)
    knot_gun_on: np.ndarray = field(repr=False)
    job: Job | None = None
    path: JobPath | None = field(default=None, repr=False)
    part: Any = field(default=None, repr=False)

    def gun_on(self, t: np.ndarray) -> np.ndarray:
        """The gun state at times ``t`` [s] of the reference (M,) bool."""
        return gun_state(np.asarray(t, float), self.knot_times, self.knot_gun_on)


def _header(path: Path) -> str:
    try:
        text = decode_text(path.read_bytes())
    except OSError as e:
        raise InputError(str(path), f"cannot read the file ({e.strerror})") from None
    return text.lstrip().split("\n", 1)[0].strip().replace(" ", "")


def is_file_input(text: str) -> bool:
    """True for a job, knot or trajectory file name (``.toml`` or ``.csv``)."""
    return Path(text).suffix.lower() in (".toml", ".csv")


def knot_job(path: str | Path) -> Job:
    """The job of a bare knot CSV: every default, with the knots as its path.

    The seed plate in its placement, the seed robot, gun and process, and ``[path] kind =
    "knots"`` with this file.

    Raises:
        InputError: the file is missing or not a knot file (one line, naming its row).
    """
    import json

    p = Path(path).resolve()
    read_knots(p)  # its own messages name the file and the row
    return parse_job(f"[path]\nkind = \"knots\"\nknots = {json.dumps(str(p))}\n",
                     p.with_suffix(".toml"))


def motion_input(text: str, robot_file: str | None = None) -> MotionInput:
    """Read a job file, a knot CSV or a trajectory CSV (see the module docstring).

    Args:
        text: the file.
        robot_file: the robot for a knot or trajectory file (default: the seed robot); a job
            names its own.

    Raises:
        InputError: an unreadable file, an unknown header, or ``robot_file`` with a job.
    """
    p = Path(text)
    if p.suffix.lower() == ".toml":
        if robot_file is not None:
            raise InputError("--robot", "a job file names its robot; drop --robot or edit the "
                                        "job's robot")
        from spraybench.studies.jobs.run import robot_for

        job = load_job(p)
        robot = robot_for(job)
        part = job_part(job)
        jp = job_path(job, part, job.gun.gun(job.process.standoff_m))
        _, ref = teach_stage(robot, job, jp)
        return MotionInput(job.name, "job", robot, ref, teach_info(ref).knot_times_s,
                           jp.knot_gun_on, job, jp, part)
    robot = load_robot(robot_file)
    head = _header(p)
    if head.startswith("x,y,z"):
        knots = read_knots(p)
        taught = teach_trajectory(robot, knots, TeachOptions(speed=SCENARIO_SPEED))
        ref = taught.sampled(robot, dt=DENSE_DT_S)
        return MotionInput(p.stem, "knots", robot, ref, np.zeros(1), np.ones(1, bool))
    if head.startswith("t,"):
        motion, on = read_motion_csv(p)
        times = motion.t - motion.t[0]
        gun = np.ones(times.size, bool) if on is None else on
        return MotionInput(p.stem, "trajectory", robot, motion, times, gun)
    raise InputError(str(p), "is neither a knot file (header x,y,z,tx,ty,tz,nx,ny,nz) nor a "
                             "trajectory.csv (header t,q1,...,q6,...)")


__all__ = ["MotionInput", "is_file_input", "knot_job", "motion_input"]
