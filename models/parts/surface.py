"""Sampled surfaces for the deposition integral: points, normals, area weights and regions.

A surface is reduced to quadrature samples: a point, its unit outward normal (pointing to
the painted side, towards the gun) and the area it stands for, so that ``Σ T_i·w_i`` is the
deposited volume. Every sample is labelled:

* ``on_part``: the part to be painted. Everything else is the *margin*, a band of the
  surrounding surface (or its extension) that catches overspray landing just outside the
  part. Paint that misses both is accounted separately (:mod:`models.paint.coating`).
* ``interior``: the part minus an edge band. Raster defects concentrate at the part edges
  (stroke ends, outer passes), so film statistics are reported both over the whole part and
  over the interior.

Three builders: :meth:`models.parts.plate.RectangularPlate.samples` (cell-centred grid, the
seed's plate), and, for any other shape, :func:`parametric_surface` and
:func:`triangulated_surface`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.frozen import freeze
from spraybench.models.tolerances import NONZERO_FLOOR, SAMPLED_UNIT_TOL


@dataclass(frozen=True, eq=False)
class SurfaceSamples:
    """Quadrature samples of a surface.

    Attributes:
        points: sample points (N, 3) [m].
        normals: unit outward normals (N, 3), towards the painted side.
        weights: area represented by each sample (N,) [m²].
        on_part: mask (N,) of samples on the part (the rest is margin).
        interior: mask (N,) of part samples outside the edge band (subset of ``on_part``).
        grid_shape: ``(n_v, n_u)`` if the samples are a row-major grid (for heat maps).
        coords: in-surface coordinates (N, 2) [m] for plotting, or ``None``.
        part_extent: ``(u0, u1, v0, v1)`` of the part in ``coords`` [m], or ``None``.
    """

    points: np.ndarray
    normals: np.ndarray
    weights: np.ndarray
    on_part: np.ndarray
    interior: np.ndarray
    grid_shape: tuple[int, int] | None = None
    coords: np.ndarray | None = None
    part_extent: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        nrm = np.array(self.normals, dtype=float)
        w = np.array(self.weights, dtype=float)
        part = np.array(self.on_part, dtype=bool)
        inner = np.array(self.interior, dtype=bool)
        n = len(pts)
        if pts.shape != (n, 3) or nrm.shape != (n, 3):
            raise InputError("surface samples", f"points and normals must be (N, 3), got "
                             f"{pts.shape} and {nrm.shape}")
        if w.shape != (n,) or part.shape != (n,) or inner.shape != (n,):
            raise InputError("surface samples", "weights, on_part and interior must be (N,)")
        if n == 0:
            raise InputError("surface samples", "the surface has no samples")
        if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(nrm)) and np.all(np.isfinite(w))):
            raise InputError("surface samples", "points, normals and weights must be finite")
        if np.any(w < 0.0):
            raise InputError("surface samples", "area weights must be >= 0")
        nn = np.linalg.norm(nrm, axis=1)
        if np.any(np.abs(nn - 1.0) > SAMPLED_UNIT_TOL):
            raise InputError("surface samples", "normals must be unit vectors")
        if np.any(inner & ~part):
            raise InputError("surface samples", "interior samples must lie on the part")
        if not np.any(part):
            raise InputError("surface samples", "no sample is on the part")
        freeze(self, points=pts, normals=nrm, weights=w, on_part=part, interior=inner)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.points)

    @property
    def part_area(self) -> float:
        """Area of the part [m²]."""
        return float(self.weights[self.on_part].sum())

    @property
    def spacing(self) -> float:
        """Typical sample spacing, ``sqrt(mean area weight)`` [m]."""
        return float(math.sqrt(max(float(self.weights.mean()), NONZERO_FLOOR)))


def parametric_surface(surface: Callable[[np.ndarray, np.ndarray], np.ndarray],
                       u_range: tuple[float, float], v_range: tuple[float, float],
                       n_u: int, n_v: int, *,
                       part: tuple[float, float, float, float] | None = None,
                       edge_band: float = 0.0, flip_normals: bool = False,
                       fd_step: float = 1e-6) -> SurfaceSamples:
    """Sample a parametric surface ``r(u, v)`` with the midpoint rule.

    Normals are ``r_u × r_v`` (central differences), flipped if asked, and the area weight
    of each cell is ``|r_u × r_v|·Δu·Δv``.

    Args:
        surface: vectorised map from parameter arrays (same shape) to points (…, 3) [m].
        u_range: ``(u0, u1)`` of the sampled parameter domain.
        v_range: ``(v0, v1)`` of the sampled parameter domain.
        n_u: cells along u, >= 1.
        n_v: cells along v, >= 1.
        part: ``(u0, u1, v0, v1)`` of the part inside the domain (the rest is margin), or
            ``None`` for the whole domain.
        edge_band: width of the part's edge band in *parameter* units (interior test).
        flip_normals: use ``r_v × r_u`` instead (so the normal faces the gun).
        fd_step: relative central-difference step on the parameters.

    Returns:
        The samples (row-major grid, v slowest).
    """
    if n_u < 1 or n_v < 1:
        raise InputError("parametric surface", f"needs n_u, n_v >= 1, got {n_u}, {n_v}")
    (u0, u1), (v0, v1) = u_range, v_range
    if not (u1 > u0 and v1 > v0):
        raise InputError("parametric surface", "ranges must be increasing (lo, hi) pairs")
    du, dv = (u1 - u0) / n_u, (v1 - v0) / n_v
    U, V = np.meshgrid(u0 + (np.arange(n_u) + 0.5) * du, v0 + (np.arange(n_v) + 0.5) * dv)
    hu = fd_step * max(1.0, abs(u0), abs(u1))
    hv = fd_step * max(1.0, abs(v0), abs(v1))
    pts = np.asarray(surface(U, V), dtype=float).reshape(-1, 3)
    ru = (np.asarray(surface(U + hu, V), float) - np.asarray(surface(U - hu, V), float))
    rv = (np.asarray(surface(U, V + hv), float) - np.asarray(surface(U, V - hv), float))
    cross = np.cross(ru.reshape(-1, 3) / (2 * hu), rv.reshape(-1, 3) / (2 * hv))
    jac = np.linalg.norm(cross, axis=1)
    if np.any(jac <= 0.0):
        raise InputError("parametric surface", "degenerate parametrisation (r_u × r_v = 0)")
    normals = cross / jac[:, None] * (-1.0 if flip_normals else 1.0)
    pu0, pu1, pv0, pv1 = part if part is not None else (u0, u1, v0, v1)
    Uf, Vf = U.ravel(), V.ravel()
    on_part = (Uf > pu0) & (Uf < pu1) & (Vf > pv0) & (Vf < pv1)
    b = edge_band
    interior = on_part & (Uf > pu0 + b) & (Uf < pu1 - b) & (Vf > pv0 + b) & (Vf < pv1 - b)
    return SurfaceSamples(points=pts, normals=normals, weights=jac * du * dv, on_part=on_part,
                          interior=interior, grid_shape=(n_v, n_u),
                          coords=np.column_stack([Uf, Vf]), part_extent=(pu0, pu1, pv0, pv1))


def triangulated_surface(vertices: np.ndarray, faces: np.ndarray, *,
                         on_part: np.ndarray | None = None,
                         interior: np.ndarray | None = None) -> SurfaceSamples:
    """Sample a triangle mesh: one sample per face at its centroid (midpoint rule).

    Args:
        vertices: vertex positions (V, 3) [m].
        faces: vertex indices (F, 3), counter-clockwise seen from the painted side (the
            normal is ``(b − a) × (c − a)``).
        on_part: mask (F,) of faces on the part (default all).
        interior: mask (F,) of interior faces (default: ``on_part``).

    Returns:
        The samples, with face areas as weights.
    """
    vtx = np.asarray(vertices, dtype=float)
    tri = np.asarray(faces)
    if vtx.ndim != 2 or vtx.shape[1] != 3 or tri.ndim != 2 or tri.shape[1] != 3:
        raise InputError("triangulated surface", "vertices must be (V, 3) and faces (F, 3)")
    if tri.size and (tri.min() < 0 or tri.max() >= len(vtx)):
        raise InputError("triangulated surface", "a face refers to a missing vertex")
    a, b, c = vtx[tri[:, 0]], vtx[tri[:, 1]], vtx[tri[:, 2]]
    cross = np.cross(b - a, c - a)
    area2 = np.linalg.norm(cross, axis=1)
    if np.any(area2 <= 0.0):
        raise InputError("triangulated surface", f"face {int(np.argmin(area2))} is degenerate")
    part = np.ones(len(tri), bool) if on_part is None else np.asarray(on_part, bool)
    inner = part if interior is None else np.asarray(interior, bool) & part
    return SurfaceSamples(points=(a + b + c) / 3.0, normals=cross / area2[:, None],
                          weights=0.5 * area2, on_part=part, interior=inner)
