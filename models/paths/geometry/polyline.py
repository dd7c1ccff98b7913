"""Polyline paint paths: piecewise-linear rasters parametrised by arc length (seed 7.30–7.32)."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.curves import _as_batch, _safe
from spraybench.models.paths.geometry.paint_path import CasadiPathFrame, PaintPath, PathFrame
from spraybench.models.tolerances import FRAME_TOL, POINT_COINCIDENCE_TOL_M
from spraybench.models.validate import unit_vector


class PolylinePath(PaintPath):
    """A piecewise-linear paint path (rasters), parametrised by arc length (``u = s``).

    Args:
        name: identifier.
        vertices: (M, 3) corner points on the surface [m], M >= 2, no two consecutive equal.
        normal: constant gun axis (3,), unit, pointing at the surface.
        tangent: constant stroke tangent (3,), unit, orthogonal to ``normal`` (the seed holds
            the plate's frame constant, 7.30–7.32); ``None``: each segment's direction,
            projected orthogonal to ``normal`` (then every segment must be orthogonal to it).

    Raises:
        InputError: fewer than two vertices, a zero-length segment, or a bad frame.
    """

    def __init__(self, name: str, vertices: np.ndarray, normal: Sequence[float],
                 tangent: Sequence[float] | None = None) -> None:
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 2 or not np.all(np.isfinite(v)):
            raise InputError(f"polyline {name!r}", "vertices must be (M, 3) finite, M >= 2")
        seg = np.diff(v, axis=0)
        lengths = np.linalg.norm(seg, axis=1)
        if lengths.min() <= POINT_COINCIDENCE_TOL_M:
            k = int(np.argmin(lengths))
            raise InputError(f"polyline {name!r}", f"vertices {k} and {k + 1} coincide")
        self.name = name
        self.vertices = v
        self.normal = unit_vector(normal, f"polyline {name!r} normal", FRAME_TOL)
        dirs = seg / lengths[:, None]
        if tangent is None:
            off = np.abs(dirs @ self.normal)
            if off.max() > FRAME_TOL:
                raise InputError(f"polyline {name!r}",
                                 f"segment {int(np.argmax(off))} is not orthogonal to the gun "
                                 "axis; give a constant tangent instead")
            self.tangent: np.ndarray | None = None
        else:
            t = unit_vector(tangent, f"polyline {name!r} tangent", FRAME_TOL)
            if abs(float(t @ self.normal)) > FRAME_TOL:
                raise InputError(f"polyline {name!r}", "tangent must be orthogonal to normal")
            self.tangent = t
        self._dirs = dirs
        self._knots_s = np.concatenate([[0.0], np.cumsum(lengths)])

    @property
    def length(self) -> float:
        """Total length of the segments [m]."""
        return float(self._knots_s[-1])

    @property
    def smooth(self) -> bool:
        """False: the corners make the velocity of a constant-speed traversal jump."""
        return False

    @property
    def straight_passes(self) -> bool:
        """True: straight segments with one gun axis (a curved raster's passes are curves)."""
        return True

    @property
    def vertex_arc_lengths(self) -> np.ndarray:
        """Arc length of each vertex [m], (M,)."""
        return self._knots_s.copy()

    def u_of_s(self, s: np.ndarray | float) -> np.ndarray:
        """The identity: a polyline is parametrised by arc length."""
        return self.check_arc_length(s)

    def s_of_u(self, u: np.ndarray | float) -> np.ndarray:
        """The identity (clipped to ``[0, length]``)."""
        return np.clip(_as_batch(u), 0.0, self.length)

    def _segment(self, s: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self._knots_s, s, side="right") - 1, 0,
                       len(self.vertices) - 2)

    def frame_at_u(self, u: np.ndarray | float) -> PathFrame:
        """Points by linear interpolation; ``t`` held or the segment's direction."""
        s = self.check_arc_length(u)
        p = np.stack([np.interp(s, self._knots_s, self.vertices[:, k]) for k in range(3)],
                     axis=1)
        n = np.broadcast_to(self.normal, p.shape).copy()
        if self.tangent is not None:
            t = np.broadcast_to(self.tangent, p.shape).copy()
        else:
            t = self._dirs[self._segment(s)]
        return PathFrame(p, t, n)

    def direction(self, s: np.ndarray | float) -> np.ndarray:
        """Unit direction of travel (the segment's) at arc lengths ``s``, (N, 3)."""
        return self._dirs[self._segment(self.check_arc_length(s))]

    def casadi_frame(self) -> CasadiPathFrame:
        """``u -> (p, t, n, ds_du)`` with ``u = s``: ``pw_lin`` points, ``ds/du = 1``.

        The function is continuous in ``p`` but not differentiable at the vertices.
        """
        u = ca.SX.sym("u")
        grid = ca.DM(self._knots_s)
        p = ca.vertcat(*[ca.pw_lin(u, grid, ca.DM(self.vertices[:, k])) for k in range(3)])
        if self.tangent is not None:
            t = ca.SX(ca.DM(self.tangent))
        else:
            inner = ca.DM(self._knots_s[1:-1]) if len(self._knots_s) > 2 else ca.DM.zeros(0, 1)
            t = ca.vertcat(*[ca.pw_const(u, inner, ca.DM(self._dirs[:, k])) for k in range(3)])
        n = ca.SX(ca.DM(self.normal))
        fn = ca.Function(f"paint_frame_{_safe(self.name)}", [u], [p, t, n, ca.SX(1.0)],
                         ["u"], ["p", "t", "n", "ds_du"])
        return CasadiPathFrame(fn, 0.0, self.length)

    def __repr__(self) -> str:
        return (f"PolylinePath({self.name!r}, {len(self.vertices)} vertices, "
                f"length {self.length:.6f} m)")


__all__ = ["PolylinePath"]
