"""The rectangular plate: one type for the teach-in geometry and the deposition samples.

**Geometry** (:class:`RectangularPlate`). A rectangle given by a corner ``origin``, two
orthogonal unit edge directions ``edge_u``, ``edge_v`` and its size ``size_u × size_v`` [m].
Its painted side faces ``normal = edge_u × edge_v`` (the side the gun sprays from), and the gun
axis of a perpendicular gun is ``−normal``. The same object is sampled for the deposition
integral (:meth:`RectangularPlate.samples`): a cell-centred grid of ``resolution``, a sampled
``margin`` around the part that catches overspray, and an ``edge_band`` excluded from the
interior statistics.

**The seed's plate** (:func:`seed_plate`): 50 × 30 cm. The seed's tool frame (7.30–7.32) with
erratum 3: stroke tangent ``T = −î``, gun axis ``N_H = (0, 0.866, −0.5)`` (exactly
``(0, √3/2, −1/2)``), both constant during the process. So the 50 cm edge runs along ``î``, the
30 cm edge along ``b = N_H × T = (0, 0.5, 0.866)``: the plate is inclined 60° from the
horizontal and faces the robot, outward normal ``(0, −0.866, 0.5)``.

The seed does not say where the plate is. It is placed with its centre at
:data:`PLATE_CENTER` = (0, 1.30, 0.80) m, on the y axis 1.53 m from the base origin: chosen on a
10 cm grid of centres as the one with the smallest largest cond(J) over the plate (4.3) on the
default IK branch (front/elbow-up/wrist+), far from the wrist singularity (``|sin q5| ≥ 0.97``:
with ``N_H`` in the y–z plane and the arm plane near the y axis, the gun axis is nearly in the arm
plane) and from the elbow boundary (``|sin q3| ≥ 0.78``). The paths study tabulates the corner
coordinates and the margins along the taught trajectory. Its raster and knots are
:mod:`models.paths.geometry.plate_raster`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.models.tolerances import COUNT_SLACK, FRAME_TOL
from spraybench.models.validate import PLATE_CELL_BYTES, positive, sample_budget, unit_vector

Vec3 = tuple[float, float, float]

#: The seed's plate size along the stroke (u) and across it (v) [m] (7.6).
PLATE_SIZE = (0.50, 0.30)
#: Stroke tangent T = −î (7.30 with erratum 3) and gun axis N_H (7.32), exact unit vectors.
PLATE_TANGENT = (-1.0, 0.0, 0.0)
PLATE_GUN_AXIS = (0.0, math.sqrt(3.0) / 2.0, -0.5)
#: Where the plate's centre is placed [m] (the seed leaves it open).
PLATE_CENTER = (0.0, 1.30, 0.80)


def _tuple3(x: np.ndarray) -> Vec3:
    return (float(x[0]), float(x[1]), float(x[2]))


@dataclass(frozen=True)
class RectangularPlate:
    """A flat rectangular part, sampled on a cell-centred grid with a margin around it.

    The part spans ``origin + u·edge_u + v·edge_v`` for ``u ∈ [0, size_u]``,
    ``v ∈ [0, size_v]``. Its painted side faces ``normal = edge_u × edge_v``. Cells are
    squares-ish of side ``size/ceil(size/resolution)``; the margin is rounded up to whole
    cells, so part and margin are tiled exactly by the cells.

    Attributes:
        origin: a corner of the part [m].
        edge_u: unit vector along the first edge (the stroke direction of a raster).
        edge_v: unit vector along the second edge, ⊥ ``edge_u``.
        size_u: part length along ``edge_u`` [m].
        size_v: part length along ``edge_v`` [m].
        resolution: requested cell size of the samples [m].
        margin: width of the sampled band around the part [m] (overspray catcher).
        edge_band: width of the part's edge band excluded from the interior [m].
        name: identifier.
    """

    origin: Vec3 = (0.0, 0.0, 0.0)
    edge_u: Vec3 = (1.0, 0.0, 0.0)
    edge_v: Vec3 = (0.0, 1.0, 0.0)
    size_u: float = 0.50
    size_v: float = 0.30
    resolution: float = 0.002
    margin: float = 0.10
    edge_band: float = 0.05
    name: str = "plate"

    def __post_init__(self) -> None:
        eu = unit_vector(self.edge_u, "plate edge_u")
        ev = unit_vector(self.edge_v, "plate edge_v")
        if abs(float(eu @ ev)) > FRAME_TOL:
            raise InputError("plate edge_v", f"must be ⊥ edge_u (edge_u·edge_v = {eu @ ev:.3g})")
        o = np.asarray(self.origin, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise InputError("plate origin", f"must be 3 finite numbers, got {self.origin!r}")
        positive(self.size_u, "plate size_u", unit="m")
        positive(self.size_v, "plate size_v", unit="m")
        positive(self.resolution, "plate resolution", unit="m")
        positive(self.margin, "plate margin", unit="m", allow_zero=True)
        positive(self.edge_band, "plate edge_band", unit="m", allow_zero=True)
        if 2.0 * self.edge_band >= min(self.size_u, self.size_v):
            raise InputError("plate edge_band", f"{self.edge_band} m leaves no interior on a "
                             f"{self.size_u} × {self.size_v} m plate; make it smaller")
        if max(self.size_u, self.size_v) / self.resolution > 20000:
            raise InputError("plate resolution", f"{self.resolution} m gives more than 20000 "
                             "cells along an edge; use a coarser resolution")
        (nu, nv), (mu, mv) = self.cells, self.margin_cells
        sample_budget((nu + 2 * mu) * (nv + 2 * mv), "plate resolution", what="plate cells",
                      per_sample_bytes=PLATE_CELL_BYTES,
                      hint="use a coarser resolution or a smaller plate or margin")

    @classmethod
    def from_center(cls, center: Vec3, u_axis: Vec3, v_axis: Vec3, size: tuple[float, float],
                    name: str = "plate") -> RectangularPlate:
        """A plate from its centre, edge directions (normalised here) and size ``(u, v)`` [m].

        The sampling fields keep their defaults; change them with :func:`dataclasses.replace`.
        """
        c, u, v = (np.asarray(x, dtype=float) for x in (center, u_axis, v_axis))
        u, v = u / np.linalg.norm(u), v / np.linalg.norm(v)
        origin = c - 0.5 * size[0] * u - 0.5 * size[1] * v
        eu, ev = size[0] * u, size[1] * v
        su, sv = float(np.linalg.norm(eu)), float(np.linalg.norm(ev))
        return cls(_tuple3(origin), _tuple3(eu / su), _tuple3(ev / sv), su, sv, name=name)

    # ------------------------------------------------------------------ geometry
    @property
    def size(self) -> tuple[float, float]:
        """``(length along u, length along v)`` [m]."""
        return (self.size_u, self.size_v)

    @property
    def u_axis(self) -> np.ndarray:
        """Unit vector along the first edge, (3,)."""
        return np.asarray(self.edge_u, float)

    @property
    def v_axis(self) -> np.ndarray:
        """Unit vector along the second edge, (3,)."""
        return np.asarray(self.edge_v, float)

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the painted side, ``edge_u × edge_v``."""
        return np.cross(self.u_axis, self.v_axis)

    @property
    def gun_axis(self) -> np.ndarray:
        """The gun axis perpendicular to the plate, pointing at it: ``−normal``."""
        return -self.normal

    @property
    def center(self) -> np.ndarray:
        """Centre of the plate [m]."""
        return np.asarray(self.point(0.5 * self.size_u, 0.5 * self.size_v))

    def corners(self) -> np.ndarray:
        """The corners (4, 3) [m]: origin, origin + u, origin + u + v, origin + v."""
        return self.point(np.array([0.0, self.size_u, self.size_u, 0.0]),
                          np.array([0.0, 0.0, self.size_v, self.size_v]))

    def point(self, u: np.ndarray | float, v: np.ndarray | float) -> np.ndarray:
        """World points of plate coordinates (…, 3) [m].

        Args:
            u: coordinate along ``edge_u`` [m].
            v: coordinate along ``edge_v`` [m].

        Returns:
            ``origin + u·edge_u + v·edge_v``.
        """
        u = np.asarray(u, dtype=float)[..., None]
        v = np.asarray(v, dtype=float)[..., None]
        return np.asarray(self.origin, float) + u * self.u_axis + v * self.v_axis

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """Plate coordinates ``(u, v, h)`` of points (N, 3): along u, along v, height above."""
        d = np.atleast_2d(points) - np.asarray(self.origin, float)
        return np.stack([d @ self.u_axis, d @ self.v_axis, d @ self.normal], axis=1)

    # ------------------------------------------------------------------ samples
    @property
    def cells(self) -> tuple[int, int]:
        """Number of part cells ``(n_u, n_v)``."""
        return (max(1, math.ceil(self.size_u / self.resolution - COUNT_SLACK)),
                max(1, math.ceil(self.size_v / self.resolution - COUNT_SLACK)))

    @property
    def cell_size(self) -> tuple[float, float]:
        """Cell sides ``(du, dv)`` [m]."""
        nu, nv = self.cells
        return self.size_u / nu, self.size_v / nv

    @property
    def margin_cells(self) -> tuple[int, int]:
        """Margin width in cells ``(m_u, m_v)``."""
        du, dv = self.cell_size
        return (math.ceil(self.margin / du - COUNT_SLACK),
                math.ceil(self.margin / dv - COUNT_SLACK))

    @property
    def sampled_extent(self) -> tuple[float, float, float, float]:
        """``(u0, u1, v0, v1)`` of part plus margin [m] (the margin rounded to whole cells)."""
        du, dv = self.cell_size
        mu, mv = self.margin_cells
        return (-mu * du, self.size_u + mu * du, -mv * dv, self.size_v + mv * dv)

    def samples(self) -> SurfaceSamples:
        """The cell-centred samples of part and margin (row-major, v slowest)."""
        nu, nv = self.cells
        du, dv = self.cell_size
        mu, mv = self.margin_cells
        iu = np.arange(-mu, nu + mu)
        iv = np.arange(-mv, nv + mv)
        u = (iu + 0.5) * du
        v = (iv + 0.5) * dv
        U, V = np.meshgrid(u, v)
        on_part = ((U > 0) & (U < self.size_u) & (V > 0) & (V < self.size_v)).ravel()
        b = self.edge_band
        interior = ((U > b) & (U < self.size_u - b) & (V > b) & (V < self.size_v - b)).ravel()
        pts = self.point(U.ravel(), V.ravel())
        normals = np.broadcast_to(self.normal, pts.shape)
        return SurfaceSamples(points=pts, normals=normals, weights=np.full(len(pts), du * dv),
                              on_part=on_part, interior=interior & on_part,
                              grid_shape=(len(v), len(u)),
                              coords=np.column_stack([U.ravel(), V.ravel()]),
                              part_extent=(0.0, self.size_u, 0.0, self.size_v))


def seed_plate() -> RectangularPlate:
    """The seed's 50 × 30 cm plate (``T = −î``, ``N_H = (0, 0.866, −0.5)``) at PLATE_CENTER."""
    t = np.asarray(PLATE_TANGENT)
    n = np.asarray(PLATE_GUN_AXIS)
    u_axis = -t  # the first pass runs along T = −î from the +u end
    v_axis = np.cross(n, t)  # b = n × t = (0, 0.5, 0.866)
    return RectangularPlate.from_center(PLATE_CENTER, _tuple3(u_axis), _tuple3(v_axis),
                                        PLATE_SIZE, "teach-plate")


__all__ = [
    "PLATE_CENTER",
    "PLATE_GUN_AXIS",
    "PLATE_SIZE",
    "PLATE_TANGENT",
    "RectangularPlate",
    "seed_plate",
]
