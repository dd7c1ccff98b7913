"""A job's part in the base frame and its path: the raster on the part, or the user's knots.

**Part.** A mesh file is read and placed by :func:`models.parts.mesh.load_part` (``[part]
units``, ``position`` [m] and ``rpy_deg``: roll, pitch, yaw about the fixed base axes,
``R = Rz(yaw)·Ry(pitch)·Rx(roll)``). The seed plate is the same placement of the seed's
50 × 30 cm plate whose part frame has its origin at the plate centre, x along the 50 cm edge, y
along the 30 cm edge and z along the painted side's normal; its default placement is the
seed's (:data:`models.parts.plate.PLATE_CENTER`, inclined 60°), meshed on its film grid
(:func:`models.parts.mesh.plate_part`).

**Raster** (:func:`models.paths.surface_raster.raster_on_mesh`): passes ``d = (1 − overlap)·W``
apart (or ``spacing_m``), centred on the area to paint, each running ``margin_m`` past the
edges with the gun on, joined by turnarounds off the part with the gun off. The teach-in knots
are the raster's pass ends and points about ``knot_spacing_m`` apart
(:meth:`models.paths.surface_raster.SurfaceRaster.to_knots`); a flat part's raster is also the
polyline the painting OCP takes (:meth:`~models.paths.surface_raster.SurfaceRaster.to_polyline`),
a curved part's the :class:`models.paths.geometry.curved_raster.CurvedRaster` through its
passes (:meth:`~models.paths.surface_raster.SurfaceRaster.to_path`). A knot file is one pass,
the gun on along all of it (for the OCP the smooth pass through its knots,
:meth:`~models.paths.geometry.curved_raster.CurvedRaster.from_knots`, unless it has a corner).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec
from spraybench.models.parts.mesh import MeshPart, load_part, placement, plate_part
from spraybench.models.parts.plate import PLATE_SIZE, RectangularPlate, seed_plate
from spraybench.models.paths.geometry.curved_raster import CurvedRaster
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.knots import KnotSet, read_knots
from spraybench.models.paths.surface_raster import SurfaceRaster, raster_on_mesh
from spraybench.models.paths.teach import chord_samples
from spraybench.studies.jobs.spec import SEED_PLATE, Job

#: Raster overlap when neither overlap nor spacing_m is given (the ideal raster's, 50 %).
DEFAULT_OVERLAP = RasterSpec().overlap
#: Arc-length step of a knot file's reach samples along its chords [m].
CHORD_STEP_M = 0.005


def seed_placement() -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(position, rpy_deg)`` of the seed plate's part frame in the seed's placement."""
    p = seed_plate()
    R = np.column_stack([p.u_axis, p.v_axis, p.normal])
    r = Rotation.from_matrix(R).as_euler("xyz", degrees=True)
    c = p.center
    return ((float(c[0]), float(c[1]), float(c[2])), (float(r[0]), float(r[1]), float(r[2])))


def job_plate(job: Job, resolution: float | None = None) -> RectangularPlate:
    """The seed plate placed by the job, its grid ``[coat] resolution_m`` (or ``resolution``).

    Raises:
        InputError: the job's part is a mesh file, not the seed plate.
    """
    if job.part.mesh != SEED_PLATE:
        raise InputError("[part] mesh", "only the seed plate is a plate")
    pos0, rpy0 = seed_placement()
    pos = job.part.position if job.part.position is not None else pos0
    T = placement(pos, job.part.rpy_deg if job.part.rpy_deg is not None else rpy0)
    R = T[:3, :3]
    plate = RectangularPlate.from_center((pos[0], pos[1], pos[2]), tuple(R[:, 0]),
                                         tuple(R[:, 1]), PLATE_SIZE, SEED_PLATE)
    return replace(plate, resolution=job.coat.resolution_m if resolution is None else resolution)


def job_part(job: Job, resolution: float | None = None) -> MeshPart:
    """The job's part in the base frame: the mesh file placed, or the seed plate meshed."""
    if job.part.mesh == SEED_PLATE:
        return plate_part(job_plate(job, resolution))
    where = str(job.source) if job.source is not None else "job"
    units = job.part.units or "m"
    if job.part.position is None:  # pragma: no cover - load_job requires it
        raise InputError(f"{where}: [part] position", "is required with a mesh file")
    return load_part(job.part.mesh, units, job.part.position, job.part.rpy_deg or (0.0,) * 3)


@dataclass(frozen=True)
class JobPath:
    """The path of a job: the teach-in knots, the gun state, the samples the reach scan takes.

    Attributes:
        knots: the teach-in knots (base frame, surface points).
        knot_gun_on: per knot, the gun state on the stretch after it (K,) bool.
        points: dense path samples (M, 3) [m] for the reach scan.
        tangents: their stroke tangents (M, 3).
        normals: their gun axes (M, 3), pointing at the surface.
        pass_index: the pass of each sample, ``-1`` on a turnaround (M,).
        pass_s: arc length of each sample from its pass's start [m] (M,).
        polyline: the painting OCP's path: the raster polyline of a flat part, a curved
            raster (curved part, or a knot file's one smooth pass), or ``None`` (a knot file
            with a corner; ``polyline_reason`` says why).
        raster: the surface raster, or ``None`` for a knot file.
        spacing_m: pass spacing [m] (``None`` for a knot file).
    """

    knots: KnotSet
    knot_gun_on: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    tangents: np.ndarray = field(repr=False)
    normals: np.ndarray = field(repr=False)
    pass_index: np.ndarray = field(repr=False)
    pass_s: np.ndarray = field(repr=False)
    polyline: PolylinePath | None = None
    raster: SurfaceRaster | None = field(default=None, repr=False)
    spacing_m: float | None = None
    polyline_reason: str = ""

    @property
    def n_passes(self) -> int:
        """Number of passes."""
        return int(self.pass_index.max()) + 1


def pass_spacing(job: Job, gun: SprayGun) -> float:
    """Pass spacing [m]: ``spacing_m``, else ``(1 − overlap)·W`` of the gun at the standoff."""
    if job.path.spacing_m is not None:
        return job.path.spacing_m
    overlap = DEFAULT_OVERLAP if job.path.overlap is None else job.path.overlap
    return (1.0 - overlap) * gun.width


def raster_path(job: Job, part: MeshPart, gun: SprayGun) -> JobPath:
    """The job's raster on its part (see the module docstring)."""
    r = raster_on_mesh(part, direction=job.path.direction, spacing_m=pass_spacing(job, gun),
                       margin_m=job.path.margin_m, standoff_m=job.process.standoff_m,
                       name=job.name)
    arc = r.arc_lengths()
    start = np.zeros(r.n_samples)
    for p in r.passes:
        start[p.start:p.stop] = arc[p.start]
    ks = job.path.knot_spacing_m
    return JobPath(r.to_knots(ks), r.knot_gun_on(ks), r.points, r.tangents, r.axes,
                   r.pass_index, arc - start, r.to_path(), r, r.spacing_m)


def knot_path(job: Job) -> JobPath:
    """The path of a knot-file job: its knots, one pass with the gun on along all of it."""
    if job.path.knots is None:  # pragma: no cover - load_job requires it
        raise InputError("[path] knots", "is required with kind = \"knots\"")
    knots = read_knots(job.path.knots)
    chords = np.linalg.norm(np.diff(knots.points, axis=0), axis=1)
    p, t, n = chord_samples(knots, max(1, int(np.ceil(chords.max() / CHORD_STEP_M))))
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    poly, why = None, ""
    try:
        poly = CurvedRaster.from_knots(knots)
    except InputError as e:
        why = e.reason
    return JobPath(knots, np.ones(len(knots), bool), p, t, n, np.zeros(len(s), int), s,
                   poly, polyline_reason=why)


def job_path(job: Job, part: MeshPart, gun: SprayGun) -> JobPath:
    """The raster on the part or the knot file, as the job says."""
    return raster_path(job, part, gun) if job.path.kind == "raster" else knot_path(job)


__all__ = [
    "DEFAULT_OVERLAP",
    "JobPath",
    "job_part",
    "job_path",
    "job_plate",
    "knot_path",
    "pass_spacing",
    "raster_path",
    "seed_placement",
]
