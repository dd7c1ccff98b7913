"""A curved part: a panel cut from a convex circular cylinder (analytic geometry and samples).

The panel spans the axial coordinate ``u ∈ [0, size_u]`` along the cylinder's axis and the arc
length ``v ∈ [0, size_v]`` around it, on the radius ``radius``; its painted side is the outside
(the outward normal is radial). In part coordinates a point is ``(u, v, h)``: axial position,
arc length on the surface at its angle, and height above the surface (radial distance minus
the radius). Straight passes along ``u`` at constant ``v`` run along the cylinder's generators,
so a raster over the panel has straight strokes and curvature across them: the pass overlap
is what the curvature changes.

The panel of the coating studies (:func:`seed_cylinder`) is the seed plate's size (50 cm along
the axis, 30 cm of arc) on a 0.35 m radius, its centre where the seed plate's centre is
(:data:`models.parts.plate.PLATE_CENTER`) with the same outward normal there, and its axis
along the plate's 50 cm edge: the robot meets it where it meets the plate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import PLATE_CENTER, PLATE_SIZE, seed_plate
from spraybench.models.parts.surface import SurfaceSamples, parametric_surface
from spraybench.models.tolerances import COUNT_SLACK, FRAME_TOL
from spraybench.models.validate import positive, unit_vector

Vec3 = tuple[float, float, float]
#: Radius of the studies' cylinder panel [m].
SEED_CYLINDER_RADIUS_M = 0.35


@dataclass(frozen=True)
class CylinderPanel:
    """A panel of a convex cylinder, sampled on a (u, arc-length) grid with a margin.

    Attributes:
        centre: the panel's centre on the surface [m].
        axis: unit direction of the cylinder's axis (the ``u`` direction).
        normal: unit outward normal at the centre, ⊥ ``axis``.
        radius: cylinder radius [m], > 0.
        size_u: panel length along the axis [m].
        size_v: panel arc length around the axis [m], below the half circumference.
        resolution: requested cell size of the samples [m].
        margin: width of the sampled band around the part [m].
        edge_band: width of the edge band excluded from the interior [m].
        name: identifier.
    """

    centre: Vec3 = PLATE_CENTER
    axis: Vec3 = (1.0, 0.0, 0.0)
    normal: Vec3 = (0.0, -math.sqrt(3.0) / 2.0, 0.5)
    radius: float = SEED_CYLINDER_RADIUS_M
    size_u: float = PLATE_SIZE[0]
    size_v: float = PLATE_SIZE[1]
    resolution: float = 0.002
    margin: float = 0.10
    edge_band: float = 0.05
    name: str = "cylinder"

    def __post_init__(self) -> None:
        a = unit_vector(self.axis, "cylinder axis")
        n = unit_vector(self.normal, "cylinder normal")
        if abs(float(a @ n)) > FRAME_TOL:
            raise InputError("cylinder normal", f"must be ⊥ the axis (axis·normal = {a @ n:.3g})")
        for name in ("radius", "size_u", "size_v", "resolution"):
            positive(getattr(self, name), f"cylinder {name}", unit="m")
        positive(self.margin, "cylinder margin", unit="m", allow_zero=True)
        positive(self.edge_band, "cylinder edge_band", unit="m", allow_zero=True)
        if self.size_v + 2.0 * self.margin >= math.pi * self.radius:
            raise InputError("cylinder size_v", f"{self.size_v} m of arc plus the margins "
                             f"exceeds half the circumference of a {self.radius} m radius; "
                             "use a larger radius or a smaller panel")
        if 2.0 * self.edge_band >= min(self.size_u, self.size_v):
            raise InputError("cylinder edge_band", f"{self.edge_band} m leaves no interior; "
                             "make it smaller")

    # ------------------------------------------------------------------ frame
    @property
    def frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(c, e_axis, e1, e2)``: axis point, axis, the centre's radial direction, e_axis × e1.

        ``e2`` is the direction of growing arc length at the centre.
        """
        a = np.asarray(self.axis, float)
        e1 = np.asarray(self.normal, float)
        c = np.asarray(self.centre, float) - self.radius * e1
        return c, a, e1, np.cross(a, e1)

    def point(self, u: np.ndarray | float, v: np.ndarray | float,
              h: np.ndarray | float = 0.0) -> np.ndarray:
        """World points of part coordinates (…, 3) [m].

        Args:
            u: axial coordinate [m] (0 at one end of the panel).
            v: arc length [m] (0 at one edge).
            h: height above the surface [m].
        """
        c, a, e1, e2 = self.frame
        u, v, h = (np.asarray(x, dtype=float)[..., None] for x in (u, v, h))
        phi = (v - 0.5 * self.size_v) / self.radius
        radial = np.cos(phi) * e1 + np.sin(phi) * e2
        return np.asarray(c + (u - 0.5 * self.size_u) * a + (self.radius + h) * radial)

    def outward_normal(self, v: np.ndarray | float) -> np.ndarray:
        """Unit outward normals at arc lengths ``v`` (…, 3)."""
        _, _, e1, e2 = self.frame
        phi = (np.asarray(v, dtype=float)[..., None] - 0.5 * self.size_v) / self.radius
        return np.asarray(np.cos(phi) * e1 + np.sin(phi) * e2)

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """Part coordinates ``(u, v, h)`` of points (N, 3)."""
        c, a, e1, e2 = self.frame
        d = np.atleast_2d(points) - c
        x1, x2 = d @ e1, d @ e2
        return np.stack([d @ a + 0.5 * self.size_u,
                         self.radius * np.arctan2(x2, x1) + 0.5 * self.size_v,
                         np.hypot(x1, x2) - self.radius], axis=1)

    def local_expr(self, p: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """Part coordinates and the outward normal of a point as CasADi expressions.

        Args:
            p: a point (3×1) [m].

        Returns:
            ``(u, v, h, n)``: as :meth:`to_local`, and the unit radial direction through
            ``p`` (the outward normal at its foot point).
        """
        c, a, e1, e2 = (ca.DM(x) for x in self.frame)
        d = p - c
        x1, x2 = ca.dot(d, e1), ca.dot(d, e2)
        r = ca.sqrt(x1 * x1 + x2 * x2)
        return (ca.dot(d, a) + 0.5 * self.size_u, self.radius * ca.atan2(x2, x1)
                + 0.5 * self.size_v, r - self.radius, (x1 * e1 + x2 * e2) / r)

    # ------------------------------------------------------------------ samples
    def samples(self) -> SurfaceSamples:
        """Midpoint samples of part and margin on a (u, v) grid (row-major, v slowest)."""
        m = self.margin
        n_u = max(1, math.ceil((self.size_u + 2 * m) / self.resolution - COUNT_SLACK))
        n_v = max(1, math.ceil((self.size_v + 2 * m) / self.resolution - COUNT_SLACK))
        return parametric_surface(lambda u, v: self.point(u, v), (-m, self.size_u + m),
                                  (-m, self.size_v + m), n_u, n_v,
                                  part=(0.0, self.size_u, 0.0, self.size_v),
                                  edge_band=self.edge_band, flip_normals=True)


def seed_cylinder(resolution: float = 0.002) -> CylinderPanel:
    """The studies' cylinder panel: the seed plate bent round its 50 cm edge's direction.

    Its size, centre and normal are the seed plate's, its radius 0.35 m (module docstring).

    Args:
        resolution: cell size of the samples [m].
    """
    plate = seed_plate()
    return CylinderPanel(centre=tuple(float(x) for x in plate.center),  # type: ignore[arg-type]
                         axis=tuple(float(x) for x in plate.u_axis),  # type: ignore[arg-type]
                         normal=tuple(float(x) for x in plate.normal),  # type: ignore[arg-type]
                         resolution=resolution, name="cylinder")


__all__ = ["SEED_CYLINDER_RADIUS_M", "CylinderPanel", "seed_cylinder"]
