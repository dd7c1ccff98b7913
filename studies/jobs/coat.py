"""The coat stage of a job: the film each motion lays on the part, as executed.

Each motion (:class:`studies.jobs.stages.StageMotion`) goes through the robot's FK to a
gun-pose history (nozzle position, gun axis, pattern axis), sprayed where the motion's gun is
on, and is deposited on the part (:func:`models.paint.coating.coat_plate` for the seed plate:
distance and incidence per sample cell, with the ray account of the paint that misses).

Metrics (:func:`film_metrics`): ``thickness_mean_um``, ``thickness_cv``, ``thickness_min_um``,
``thickness_max_um`` over the part, ``coverage`` (fraction of the part's area with any film,
thicker than :data:`COVERAGE_FILM_M`), ``overspray_fraction``, ``transfer_efficiency`` and the
interior statistics. The film is written as ``thickness.ply`` (per-vertex ``thickness_um``)
for ParaView or MeshLab.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.fileio import atomic_write_bytes
from spraybench.models.paint.coating import CoatingResult, coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.robot.model import Robot
from spraybench.studies.coating.executed import history_from_joints
from spraybench.studies.jobs.stages import StageMotion

#: A sample counts as covered above this film [m] (1 nm: any paint at all).
COVERAGE_FILM_M = 1e-9


def coat_motion(robot: Robot, plate: RectangularPlate, gun: SprayGun, sm: StageMotion
                ) -> CoatingResult:
    """The film of one motion on the plate (the gun on where the motion says)."""
    m = sm.motion
    hist = history_from_joints(robot, m.t - m.t[0], m.q, plate, standoff=gun.standoff,
                               trigger="always", planned=sm.gun_on)
    return coat_plate(hist, plate, gun)


def film_metrics(result: CoatingResult) -> dict[str, Any]:
    """The coat stage's JSON of one film (see the module docstring)."""
    out = result.metrics.as_dict()
    part = result.surface.on_part
    w = result.surface.weights[part]
    out["coverage"] = float(w @ (result.thickness[part] > COVERAGE_FILM_M) / w.sum())
    out["wall_s"] = result.wall_s
    return out


def write_plate_ply(path: str | Path, result: CoatingResult) -> Path:
    """Write a plate's film as a PLY mesh (the cell centres, per-vertex ``thickness_um``).

    The grid of sample cells (part and margin) is triangulated, two triangles per square of
    four neighbouring cell centres.
    """
    import trimesh

    surf = result.surface
    if surf.grid_shape is None:  # pragma: no cover - a plate is always a grid
        raise ValueError("a PLY of a plate needs its grid")
    nv, nu = surf.grid_shape
    idx = np.arange(nv * nu).reshape(nv, nu)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([a, c, d], -1).reshape(-1, 3)])
    mesh = trimesh.Trimesh(surf.points, faces, process=False)
    mesh.vertex_attributes["thickness_um"] = result.thickness * 1e6
    data = trimesh.exchange.ply.export_ply(mesh, encoding="binary")
    return atomic_write_bytes(Path(path), data)


__all__ = ["COVERAGE_FILM_M", "coat_motion", "film_metrics", "write_plate_ply"]
