"""Film thickness on a mesh part, with distance, incidence angle and self-occlusion.

:func:`film_on_mesh` integrates the gun's deposition rate (:func:`models.paint.rate.rate_matrix`,
the one rate formula: distance and incidence through ``(−u·n)/(u·a)³``) over a gun history at
every face centroid of a :class:`models.parts.mesh.MeshPart` (the midpoint rule of
:func:`models.parts.surface.triangulated_surface`, face areas as weights), through the same
integrator as the plate (:func:`models.paint.coating.coat_surface`):

* **Culling.** The face centroids are binned on a voxel grid once; each chunk of consecutive
  poses evaluates only the faces of the bins its spray cones reach
  (:func:`models.paint.deposition.film_thickness`), not every face for every pose.
* **Occlusion.** For every chunk, the faces its cones paint are tested once by ray casting
  from the chunk's middle nozzle to the face centroids against the *whole* mesh (trimesh's
  Embree scene when ``embreex`` is installed, asked its occlusion query up to just before the
  centroid; else trimesh's rtree engine, first hits): a face whose ray meets another face
  more than :data:`models.tolerances.OCCLUSION_SLACK_REL` of the distance before its centroid
  gets no paint from the chunk. The chunk length is set so that the footprint
  moves at most ``occlusion_step_m`` (default R/20) between two tests; a shadow's edge is
  therefore placed to about that footprint motion.
* **Outputs.** Per-face thickness; per-vertex thickness as the area-weighted mean of the
  adjacent faces; the metrics of the plate (:mod:`models.paint.coating`) over the area to
  paint, plus the coverage (fraction of the area to paint with any film);
  :func:`write_thickness_ply` writes the mesh with a per-vertex ``thickness_um`` property.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import atomic_write_bytes
from spraybench.models.frozen import freeze
from spraybench.models.paint.coating import CoatingResult, coat_surface, covered_fraction
from spraybench.models.paint.deposition import Progress
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.mesh import MeshPart
from spraybench.models.parts.surface import triangulated_surface
from spraybench.models.tolerances import OCCLUSION_SLACK_REL

#: Ray engines: trimesh's Embree wrapper (needs ``embreex``) and its rtree engine.
ENGINES = ("auto", "embree", "rtree")
#: Default footprint motion between two occlusion tests, as a fraction of R [-].
OCCLUSION_STEP_OF_RADIUS = 0.05


@dataclass(frozen=True)
class FilmOptions:
    """How :func:`film_on_mesh` integrates.

    Attributes:
        occlusion: cast rays for self-occlusion (else every face in a cone facing the gun is lit).
        occlusion_step_m: footprint motion between two occlusion tests [m]; ``None``: R/20.
        max_step_m: footprint motion per time sample [m]; ``None``: R/100
            (:func:`models.paint.deposition.default_max_step`).
        engine: ``"auto"`` (Embree if installed, else rtree), ``"embree"`` or ``"rtree"``.
    """

    occlusion: bool = True
    occlusion_step_m: float | None = None
    max_step_m: float | None = None
    engine: str = "auto"

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise InputError("film engine", f"must be one of {', '.join(ENGINES)}, got "
                                            f"{self.engine!r}")
        for name in ("occlusion_step_m", "max_step_m"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0.0):
                raise InputError(f"film {name}", f"must be > 0 [m] or None, got {v!r}")


def ray_engine(mesh: trimesh.Trimesh, engine: str = "auto") -> tuple[Any, str]:
    """A trimesh ray intersector for ``mesh`` and the engine's name (``"embree"``/``"rtree"``)."""
    if engine in ("auto", "embree") and trimesh.ray.has_embree:
        from trimesh.ray import ray_pyembree

        return ray_pyembree.RayMeshIntersector(mesh, scale_to_box=True), "embree"
    if engine == "embree":
        raise InputError("film engine", "embree is not installed (pip install embreex); use "
                                        "'auto' or 'rtree'")
    from trimesh.ray import ray_triangle

    return ray_triangle.RayMeshIntersector(mesh), "rtree"


class _Occlusion:
    """Visibility of face centroids from a nozzle by first-hit ray casting."""

    def __init__(self, mesh: trimesh.Trimesh, centroids: np.ndarray, engine: str) -> None:
        self.intersector, self.engine = ray_engine(mesh, engine)
        self.centroids = centroids
        self.rays = 0

    def __call__(self, idx: np.ndarray, nozzle: np.ndarray) -> np.ndarray:
        d = self.centroids[idx] - nozzle
        dist = np.linalg.norm(d, axis=1)
        d /= dist[:, None]
        origins = np.tile(nozzle, (len(d), 1))
        self.rays += len(idx)
        wrap = getattr(self.intersector, "_scene", None)  # trimesh's scaled Embree scene
        if self.engine == "embree" and wrap is not None:  # occlusion up to before the centroid
            far = (dist * (1.0 - OCCLUSION_SLACK_REL) * wrap.scale).astype(np.float32)
            return np.asarray(wrap.run(origins, d, dists=far, query="OCCLUDED")) < 0
        _, ray, loc = self.intersector.intersects_id(origins, d, multiple_hits=False,
                                                     return_locations=True)
        seen = np.ones(len(idx), bool)
        ray = np.asarray(ray, dtype=int)
        if len(ray):
            hit = np.linalg.norm(np.asarray(loc) - nozzle, axis=1)
            seen[ray[hit < dist[ray] * (1.0 - OCCLUSION_SLACK_REL)]] = False
        return seen


@dataclass(frozen=True, eq=False)
class MeshFilm:
    """The film on a mesh part.

    Attributes:
        face_thickness: thickness per face (F,) [m].
        vertex_thickness: thickness per vertex (V,) [m], area-weighted over adjacent faces.
        coating: the integration's result (samples = face centroids, metrics, history).
        engine: ray engine used (``"embree"``, ``"rtree"``, or ``"none"`` without occlusion).
        rays: number of rays cast.
        wall_s: wall-clock time [s] (not deterministic).
    """

    face_thickness: np.ndarray
    vertex_thickness: np.ndarray
    coating: CoatingResult
    engine: str
    rays: int
    wall_s: float

    def __post_init__(self) -> None:
        freeze(self, face_thickness=np.array(self.face_thickness, float),
               vertex_thickness=np.array(self.vertex_thickness, float))

    @property
    def coverage(self) -> float:
        """Fraction of the area to paint with any film [-]."""
        s = self.coating.surface
        return covered_fraction(self.face_thickness, s.weights, s.on_part)

    def metrics(self) -> dict[str, Any]:
        """Film statistics and paint budget over the area to paint (µm, mL, fractions).

        Keys: ``thickness_mean_um``, ``thickness_std_um``, ``thickness_cv``,
        ``thickness_min_um``, ``thickness_max_um``, ``coverage``, ``overspray_fraction``,
        ``transfer_efficiency``, ``part_area_m2``, ``emitted_ml``, ``deposited_on_part_ml``,
        ``deposited_off_part_ml`` (on the mesh's faces outside the area to paint), ``rays``.
        """
        full = self.coating.metrics.as_dict()
        keys = ("thickness_mean_um", "thickness_std_um", "thickness_cv", "thickness_min_um",
                "thickness_max_um")
        out: dict[str, Any] = {k: full[k] for k in keys}
        out["coverage"] = self.coverage
        out["overspray_fraction"] = full["overspray_fraction"]
        out["transfer_efficiency"] = full["transfer_efficiency"]
        out["part_area_m2"] = full["part_area_m2"]
        out["emitted_ml"] = full["emitted_ml"]
        out["deposited_on_part_ml"] = full["deposited_on_part_ml"]
        out["deposited_off_part_ml"] = full["deposited_on_margin_ml"]
        out["rays"] = self.rays
        return out


def vertex_average(mesh: trimesh.Trimesh, face_values: np.ndarray) -> np.ndarray:
    """Area-weighted mean of face values over each vertex's faces (V,)."""
    inc = mesh.faces_sparse  # (V, F) incidence
    area = np.asarray(mesh.area_faces)
    num = inc @ (area * np.asarray(face_values, float))
    den = inc @ area
    return np.asarray(np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 0.0))


def film_on_mesh(part: MeshPart, gun: SprayGun, history: GunHistory,
                 options: FilmOptions = FilmOptions(), *,
                 progress: Progress | None = None) -> MeshFilm:
    """Paint a mesh part with a gun history (module docstring).

    Args:
        part: the part (base frame); its ``paint_mask`` is the area to paint.
        gun: the gun.
        history: gun poses over time, in the base frame.
        options: occlusion, steps and ray engine.
        progress: called with ``(poses done, poses)`` after every chunk of poses.

    Returns:
        The film per face and vertex with its metrics.
    """
    t0 = time.perf_counter()
    mesh = part.mesh
    surface = triangulated_surface(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                   on_part=part.paint_mask)
    occ = None
    step = None
    if options.occlusion:
        occ = _Occlusion(mesh, surface.points, options.engine)
        step = (OCCLUSION_STEP_OF_RADIUS * min(gun.radius, gun.radius2)
                if options.occlusion_step_m is None else options.occlusion_step_m)
    result = coat_surface(history, surface, gun, max_step=options.max_step_m, visible=occ,
                          occlusion_step=step, chunk_cone=True, progress=progress)
    return MeshFilm(result.thickness, vertex_average(mesh, result.thickness), result,
                    "none" if occ is None else occ.engine, 0 if occ is None else occ.rays,
                    time.perf_counter() - t0)


def metrics_text(m: dict[str, Any], um_digits: int = 2, cv_digits: int = 4) -> str:
    """One line of the film metrics of :meth:`MeshFilm.metrics` (for commands and figures)."""
    um, cv = f".{um_digits}f", f".{cv_digits}f"
    return (f"mean {m['thickness_mean_um']:{um}} µm, CV {m['thickness_cv']:{cv}}, min "
            f"{m['thickness_min_um']:{um}} / max {m['thickness_max_um']:{um}} µm, coverage "
            f"{m['coverage']:.1%}, overspray {m['overspray_fraction']:.1%}")


def write_thickness_ply(path: str | Path, part: MeshPart, film: MeshFilm) -> Path:
    """Write the part with a per-vertex ``thickness_um`` property as binary PLY, atomically.

    ParaView and MeshLab open it (colour by ``thickness_um``). Vertices are in the base frame
    [m].

    Args:
        path: the output file.
        part: the part that was painted.
        film: its film.

    Returns:
        The path written.
    """
    if len(film.vertex_thickness) != len(part.mesh.vertices):
        raise InputError(str(path), "the film belongs to another mesh (vertex counts differ)")
    out = trimesh.Trimesh(np.asarray(part.mesh.vertices), np.asarray(part.mesh.faces),
                          process=False)
    out.vertex_attributes["thickness_um"] = np.asarray(film.vertex_thickness) * 1e6
    data = trimesh.exchange.ply.export_ply(out, encoding="binary", include_attributes=True)
    return atomic_write_bytes(path, data)


__all__ = [
    "ENGINES",
    "FilmOptions",
    "MeshFilm",
    "film_on_mesh",
    "metrics_text",
    "ray_engine",
    "vertex_average",
    "write_thickness_ply",
]
