"""The coat stage of a job: the film each motion lays on the part, as executed.

Each motion (:class:`studies.jobs.stages.StageMotion`) goes through the robot's FK to a
gun-pose history (nozzle position, gun axis, pattern axis), sprayed where the motion's gun is
on, and is deposited on the part's faces with distance, incidence and self-occlusion
(:func:`models.paint.mesh_film.film_on_mesh`; the seed plate is meshed on its film grid).

Metrics (:meth:`models.paint.mesh_film.MeshFilm.metrics`): ``thickness_mean_um``,
``thickness_cv``, ``thickness_min_um``, ``thickness_max_um`` over the area to paint,
``coverage`` (its fraction with any film), ``overspray_fraction``, ``transfer_efficiency``.
The film is written as ``thickness.ply`` (per-vertex ``thickness_um``) for ParaView or MeshLab
(:func:`models.paint.mesh_film.write_thickness_ply`).
"""

from __future__ import annotations

import sys
from typing import Any

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.mesh_film import FilmOptions, MeshFilm, film_on_mesh
from spraybench.models.parts.mesh import MeshPart
from spraybench.models.robot.model import Robot
from spraybench.studies.jobs.spec import SEED_PLATE, Job
from spraybench.studies.jobs.stages import StageMotion


def motion_history(robot: Robot, sm: StageMotion) -> GunHistory:
    """The gun-pose history of a motion through the robot's FK (trigger = the gun state)."""
    m = sm.motion
    return GunHistory.from_nozzle_frames(m.t - m.t[0], robot.fk_nozzle(m.q), pattern_column=1,
                                         trigger=sm.gun_on.astype(float))


def _bar(desc: str, show: bool) -> Any:
    """A tqdm progress callback ``(done, total)`` on a terminal, else ``None``."""
    if not (show and sys.stderr.isatty()):
        return None
    from tqdm import tqdm

    bar = tqdm(desc=desc, leave=False, unit="pose")

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()

    return update


def coat_motion(robot: Robot, part: MeshPart, gun: SprayGun, sm: StageMotion, *,
                occlusion: bool = True, show_progress: bool = False) -> MeshFilm:
    """The film of one motion on the part (the gun on where the motion says).

    Args:
        robot: the robot (its FK gives the nozzle frames).
        part: the part.
        gun: the gun.
        sm: the motion.
        occlusion: cast rays for self-occlusion.
        show_progress: a progress bar on a terminal.
    """
    return film_on_mesh(part, gun, motion_history(robot, sm), FilmOptions(occlusion=occlusion),
                        progress=_bar(f"film of {sm.stage}", show_progress))


def occlusion_for(job: Job) -> bool:
    """Cast occlusion rays for this job: ``[coat] occlusion`` on a mesh part, never on the plate."""
    return job.coat.occlusion and job.part.mesh != SEED_PLATE


def film_metrics(film: MeshFilm) -> dict[str, Any]:
    """The coat stage's JSON of one film (see the module docstring)."""
    return {**film.metrics(), "engine": film.engine, "wall_s": film.wall_s}


__all__ = ["coat_motion", "film_metrics", "motion_history", "occlusion_for"]
