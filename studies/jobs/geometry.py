"""A job's part in the base frame and its path: the raster on the part, or the user's knots.

**Part frame.** ``[part] position`` [m] and ``rpy_deg`` (roll, pitch, yaw about the fixed base
axes x, y, z: ``R = Rz(yaw)·Ry(pitch)·Rx(roll)``) place the part frame in the robot base
frame. The seed plate's part frame has its origin at the plate centre, x along the 50 cm edge,
y along the 30 cm edge and z along the painted side's normal; its default placement is the
seed's (:data:`models.parts.plate.PLATE_CENTER`, inclined 60°).

**Raster on a plate** (:func:`plate_raster`). The pass direction (part frame, projected onto
the plate) and the across direction ``z × d`` span the plate. Passes are ``d = (1 − overlap)·W``
apart (or ``spacing_m``), centred on the plate across the passes, ``ceil(width/d) + 1`` of
them, so the outer passes sit on (or beyond) the edges as the seed's 3 passes do. Each pass runs
``margin_m`` past both edges, alternating direction; the connecting strokes between passes lie
in that run-out (gun off). The tool frame is constant (``t`` the first pass direction, ``n``
the inward normal), as the seed holds it. The teach-in knots are the raster's corners plus
knots clustered towards them, at most ``knot_spacing_m`` apart
(:func:`models.paths.geometry.plate_raster.raster_knots`, no jitter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.parts.plate import PLATE_SIZE, RectangularPlate, seed_plate
from spraybench.models.paths.geometry.plate_raster import raster_knots
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.knots import KnotSet, read_knots
from spraybench.models.tolerances import COUNT_SLACK
from spraybench.studies.jobs.spec import Job

#: Raster overlap when neither overlap nor spacing_m is given (the painter's rule, 50 %).
DEFAULT_OVERLAP = 0.5


def rotation_rpy(rpy_deg: tuple[float, float, float]) -> np.ndarray:
    """``Rz(yaw)·Ry(pitch)·Rx(roll)`` (3, 3) of roll, pitch, yaw [deg] about fixed x, y, z."""
    return np.asarray(Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix())


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw [deg] about fixed x, y, z of a rotation matrix (inverse of the above)."""
    r = Rotation.from_matrix(R).as_euler("xyz", degrees=True)
    return (float(r[0]), float(r[1]), float(r[2]))


def seed_placement() -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(position, rpy_deg)`` of the seed plate's part frame in the seed's placement."""
    p = seed_plate()
    R = np.column_stack([p.u_axis, p.v_axis, p.normal])
    c = p.center
    return (float(c[0]), float(c[1]), float(c[2])), rpy_of(R)


def placement(job: Job) -> tuple[np.ndarray, np.ndarray]:
    """``(R, p)``: the part frame's rotation (3, 3) and origin (3,) [m] in the base frame."""
    pos0, rpy0 = seed_placement() if job.part.mesh == "seed-plate" else ((0.0,) * 3,
                                                                           (0.0,) * 3)
    pos = job.part.position if job.part.position is not None else pos0
    rpy = job.part.rpy_deg if job.part.rpy_deg is not None else rpy0
    return rotation_rpy(rpy), np.asarray(pos, dtype=float)


def job_plate(job: Job, resolution: float | None = None) -> RectangularPlate:
    """The seed plate placed by the job, sampled at ``[coat] resolution_m`` (or ``resolution``).

    Raises:
        InputError: the job's part is a mesh, not the seed plate.
    """
    if job.part.mesh != "seed-plate":
        raise InputError("[part] mesh", "a plate is only the seed plate; a mesh part needs "
                         "spraybench.models.parts.mesh")
    R, p = placement(job)
    plate = RectangularPlate.from_center(tuple(p), tuple(R[:, 0]), tuple(R[:, 1]),
                                         PLATE_SIZE, "seed-plate")
    return replace(plate, resolution=job.coat.resolution_m if resolution is None else resolution,
                   margin=0.10, edge_band=0.05)


@dataclass(frozen=True)
class JobPath:
    """The path of a job: the knots the teach-in takes and, for a raster, its polyline.

    Attributes:
        knots: the teach-in knots (base frame).
        polyline: the raster (passes joined by connecting strokes), or ``None`` for a knot
            file (no painting OCP then).
        passes: per pass, the ``(start, end)`` arc lengths along the polyline [m]; a knot
            file is one pass over its chord length.
        spacing_m: the pass spacing of a raster [m] (``None`` for knots).
    """

    knots: KnotSet
    polyline: PolylinePath | None
    passes: tuple[tuple[float, float], ...]
    spacing_m: float | None = None

    def describe(self, s: float) -> str:
        """Where arc length ``s`` [m] lies: ``"pass 2 at 0.134 m"`` or ``"a turnaround …"``."""
        for i, (a, b) in enumerate(self.passes):
            if a - COUNT_SLACK <= s <= b + COUNT_SLACK:
                return f"pass {i + 1} at {s - a:.3f} m"
        k = sum(1 for a, _ in self.passes if a <= s)
        return f"the turnaround after pass {k} at {s:.3f} m along the path"


def pass_spacing(job: Job, gun: SprayGun) -> float:
    """Pass spacing [m]: ``spacing_m``, else ``(1 − overlap)·W`` of the gun at the standoff."""
    if job.path.spacing_m is not None:
        return job.path.spacing_m
    overlap = DEFAULT_OVERLAP if job.path.overlap is None else job.path.overlap
    return (1.0 - overlap) * gun.width


def plate_raster(job: Job, plate: RectangularPlate, gun: SprayGun) -> JobPath:
    """The raster of the job on a plate (see the module docstring).

    Raises:
        InputError: the pass direction is along the plate's normal.
    """
    R, _ = placement(job)
    d_world = R @ (np.asarray(job.path.direction, float) / math.hypot(*job.path.direction))
    d = d_world - (d_world @ plate.normal) * plate.normal
    if np.linalg.norm(d) < 1e-6:
        raise InputError("[path] direction", "is along the part's normal; give a direction "
                                             "in the plate's plane")
    d /= np.linalg.norm(d)
    c = np.cross(plate.normal, d)
    corners = plate.corners()
    along, across = corners @ d, corners @ c
    sp = pass_spacing(job, gun)
    width = float(across.max() - across.min())
    n = max(1, math.ceil(width / sp - COUNT_SLACK)) + 1
    mid = 0.5 * float(across.max() + across.min())
    a0, a1 = float(along.min()) - job.path.margin_m, float(along.max()) + job.path.margin_m
    centre = plate.center - (plate.center @ d) * d - (plate.center @ c) * c
    verts = []
    for i in range(n):
        off = mid + (i - 0.5 * (n - 1)) * sp
        start, end = (a0, a1) if i % 2 == 0 else (a1, a0)
        verts += [centre + start * d + off * c, centre + end * d + off * c]
    poly = PolylinePath(f"{job.name}-raster", np.array(verts), plate.gun_axis.tolist(),
                        d.tolist())
    ks = job.path.knot_spacing_m
    per_pass = max(0, math.ceil((a1 - a0) / ks - COUNT_SLACK) - 1)
    per_step = max(0, math.ceil(sp / ks - COUNT_SLACK) - 1)
    knots = raster_knots(poly, per_pass=per_pass, per_step=per_step, jitter=0.0)
    knots = KnotSet(job.name, knots.points, knots.tangents, knots.normals,
                    f"{job.name}: raster", ())
    sv = poly.vertex_arc_lengths
    passes = tuple((float(sv[k]), float(sv[k + 1])) for k in range(0, len(sv) - 1, 2))
    return JobPath(knots, poly, passes, sp)


def knot_path(job: Job) -> JobPath:
    """The path of a knot-file job: the knots, one pass over their chord length."""
    if job.path.knots is None:  # pragma: no cover - load_job requires it
        raise InputError("[path] knots", "is required with kind = \"knots\"")
    knots = read_knots(job.path.knots)
    return JobPath(knots, None, ((0.0, float(knots.chord_parameter()[-1])),))


__all__ = [
    "DEFAULT_OVERLAP",
    "JobPath",
    "job_plate",
    "knot_path",
    "pass_spacing",
    "placement",
    "plate_raster",
    "rotation_rpy",
    "rpy_of",
    "seed_placement",
]
