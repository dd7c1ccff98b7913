"""Rasters with curved passes: the raster polyline generalised to smooth space curves.

A :class:`CurvedRaster` has the segment structure of the raster
:class:`models.paths.geometry.polyline.PolylinePath` the painting OCP takes — even segments the
passes (painted at constant speed), odd segments straight turnarounds between a pass's end and
the next pass's start, ``vertices`` at the pass ends, ``u = s`` the arc length — but each pass
is a smooth space curve with its own gun axis per point: a raster on a curved part
(:func:`models.paths.surface_raster.raster_on_mesh`) or a user's knots
(:class:`models.paths.knots.KnotSet`, one pass). A flat raster stays a
:class:`~models.paths.geometry.polyline.PolylinePath` (straight passes, one gun axis).

**Interpolation.** Per pass, from its samples (points, gun axes, stroke tangents), thinned to
about ``spline_step_m`` apart (ends kept): the C2 cubic spline (not-a-knot) of the points in
arc length, re-fitted twice on the spline's own arc length (Gauss–Legendre), so ``|dp/ds| = 1``
to the reparametrisation error :attr:`CurvedRaster.speed_error` (≈ 1e-7 on the shipped panel).
The gun axis and the stroke tangent are the C2 splines of their components on the same knots,
the axis normalised and the tangent Gram–Schmidt against it. A turnaround is linear in
position and in both frame vectors. Everything is a piecewise cubic in ``s``: piece ``i`` on
``[b_i, b_{i+1}]`` is ``Σ_k c_ik (s − b_i)^k`` (:meth:`CurvedRaster.piece_data`, what the
painting OCP's stage data carries per node).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.curves import _safe
from spraybench.models.paths.geometry.paint_path import CasadiPathFrame, PathFrame
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.knots import KnotSet
from spraybench.models.tolerances import KNOT_CORNER_DEG, POINT_COINCIDENCE_TOL_M

#: Default spacing of the spline knots along a pass [m].
SPLINE_STEP_M = 0.02
#: Numbers per piece in :meth:`CurvedRaster.piece_data`: the left break, then 4 × 3
#: coefficients of the point, the raw gun axis and the raw tangent.
PIECE_SIZE = 37
_GAUSS = np.polynomial.legendre.leggauss(5)


def _thin(s: np.ndarray, step: float) -> np.ndarray:
    """Indices of samples about ``step`` apart in ``s``, both ends kept (all for step 0)."""
    if step <= 0.0:
        return np.arange(s.size)
    m = max(1, math.ceil(s[-1] / step))
    idx = np.unique(np.searchsorted(s, np.linspace(0.0, s[-1], m + 1)).clip(0, s.size - 1))
    return np.union1d(idx, [0, s.size - 1])


def _arc(cs: CubicSpline) -> np.ndarray:
    """Arc length of a vector spline at its knots (Gauss–Legendre per piece)."""
    x = cs.x
    h = np.diff(x)
    pts = x[:-1, None] + 0.5 * h[:, None] * (_GAUSS[0][None, :] + 1.0)
    speed = np.linalg.norm(cs(pts, 1), axis=-1)
    return np.concatenate([[0.0], np.cumsum(0.5 * h * (speed @ _GAUSS[1]))])


def _ascending(cs: CubicSpline) -> np.ndarray:
    """A spline's pieces as ascending coefficients (pieces, 4, 3)."""
    return np.transpose(cs.c[::-1], (1, 0, 2))


def _linear(a: np.ndarray, b: np.ndarray, length: float) -> np.ndarray:
    """A linear piece from ``a`` to ``b`` over ``length`` (1, 4, 3)."""
    c = np.zeros((1, 4, 3))
    c[0, 0], c[0, 1] = a, (b - a) / length
    return c


def _poly(c: np.ndarray, d: np.ndarray, order: int) -> np.ndarray:
    """``order``-th derivative of ascending cubics ``c`` (M, 4, 3) at offsets ``d`` (M,)."""
    if order == 0:
        w = np.stack([np.ones_like(d), d, d ** 2, d ** 3], axis=1)
    elif order == 1:
        w = np.stack([np.zeros_like(d), np.ones_like(d), 2 * d, 3 * d ** 2], axis=1)
    else:
        w = np.stack([np.zeros_like(d), np.zeros_like(d), 2 * np.ones_like(d), 6 * d], axis=1)
    return np.einsum("mk,mkj->mj", w, c)


def _frame_vectors(v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit gun axis from ``v`` and the tangent ``w`` made orthogonal to it."""
    n = v / np.linalg.norm(v, axis=-1, keepdims=True)
    t = w - np.sum(w * n, axis=-1, keepdims=True) * n
    return t / np.linalg.norm(t, axis=-1, keepdims=True), n


class CurvedRaster(PolylinePath):
    """A raster whose passes are smooth space curves with a gun axis per point.

    Args:
        name: identifier.
        passes: per pass ``(points, axes, tangents)``, each (M, 3), M >= 2: surface points
            [m], gun axes (pointing at the surface) and stroke tangents, in travel order.
        spline_step_m: spacing of the spline knots along a pass [m] (0: every sample).

    The polyline's attributes keep their meaning where they still have one: ``vertices`` are
    the pass ends, ``normal`` is the gun axis at the start only (the axis of every point:
    :meth:`frame`), ``tangent`` is ``None``.

    Raises:
        InputError: no pass, a pass with fewer than two distinct points, or touching passes.
    """

    def __init__(self, name: str, passes: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
                 spline_step_m: float = SPLINE_STEP_M) -> None:
        if not passes:
            raise InputError(f"raster {name!r}", "needs at least one pass")
        self.name = name
        cp: list[np.ndarray] = []
        cn: list[np.ndarray] = []
        ct: list[np.ndarray] = []
        breaks, seg = [0.0], []
        prev: tuple[np.ndarray, ...] | None = None
        for k, (pts, axes, tans) in enumerate(passes):
            c = self._pass(name, k, np.asarray(pts, float), np.asarray(axes, float),
                           np.asarray(tans, float), spline_step_m)
            if prev is not None:
                gap = float(np.linalg.norm(c[0][0, 0] - prev[0]))
                if gap <= POINT_COINCIDENCE_TOL_M:
                    raise InputError(f"raster {name!r}", f"pass {k} starts where pass {k - 1} "
                                     "ends: no turnaround between them")
                for out, a, b in zip((cp, cn, ct), prev, (c[0][0, 0], c[1][0, 0], c[2][0, 0]),
                                     strict=True):
                    out.append(_linear(a, b, gap))
                breaks.append(breaks[-1] + gap)
                seg.append(2 * k - 1)
            cp.append(c[0])
            cn.append(c[1])
            ct.append(c[2])
            breaks.extend(breaks[-1] + np.cumsum(c[3]))
            seg.extend([2 * k] * len(c[3]))
            h = float(c[3][-1])
            prev = tuple(_poly(x[-1:], np.array([h]), 0)[0] for x in c[:3])
        self._cp, self._cn, self._ct = (np.concatenate(x) for x in (cp, cn, ct))
        self._breaks = np.asarray(breaks)
        self._seg = np.asarray(seg)
        n_seg = 2 * len(passes) - 1
        self._knots_s = np.array([self._breaks[np.flatnonzero(self._seg == j)[0]]
                                  for j in range(n_seg)] + [self._breaks[-1]])
        self.vertices = self._point(self._knots_s, None)
        self.normal = self.frame_at_u(0.0).n[0]
        self.tangent = None
        chords = np.diff(self.vertices, axis=0)
        self._dirs = chords / np.linalg.norm(chords, axis=1)[:, None]

    @staticmethod
    def _pass(name: str, k: int, pts: np.ndarray, axes: np.ndarray, tans: np.ndarray,
              step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Ascending coefficients of a pass's point, axis and tangent splines, piece lengths."""
        if pts.ndim != 2 or pts.shape[1] != 3 or axes.shape != pts.shape or tans.shape != \
                pts.shape or not np.all(np.isfinite(pts)):
            raise InputError(f"raster {name!r} pass {k}", "points, axes and tangents must be "
                             "(M, 3) finite")
        chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        keep = np.concatenate([[True], chord > POINT_COINCIDENCE_TOL_M])
        pts, axes, tans = pts[keep], axes[keep], tans[keep]
        if len(pts) < 2:
            raise InputError(f"raster {name!r} pass {k}", "needs two distinct points")
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        i = _thin(s, step)
        pts, axes, tans, s = pts[i], axes[i], tans[i], s[i]
        bc = "not-a-knot" if len(s) > 3 else "natural"
        for _ in range(3):
            cs = CubicSpline(s, pts, bc_type=bc)
            s = _arc(cs)
        cs = CubicSpline(s, pts, bc_type=bc)
        return (_ascending(cs), _ascending(CubicSpline(s, axes, bc_type=bc)),
                _ascending(CubicSpline(s, tans, bc_type=bc)), np.diff(s))

    @classmethod
    def from_knots(cls, knots: KnotSet, spline_step_m: float = 0.0) -> CurvedRaster:
        """One smooth pass through a user's knots (their points, gun axes and tangents).

        The splines interpolate every knot (``spline_step_m`` 0; larger thins them).

        Raises:
            InputError: the knots turn by more than ``KNOT_CORNER_DEG`` between consecutive
                chords (a corner: a constant-speed pass through it needs an infinite
                acceleration), naming the knot.
        """
        p = np.asarray(knots.points, float)
        d = np.diff(p, axis=0)
        d /= np.linalg.norm(d, axis=1)[:, None]
        turn = np.degrees(np.arccos(np.clip(np.sum(d[1:] * d[:-1], axis=1), -1.0, 1.0)))
        if turn.size and turn.max() > KNOT_CORNER_DEG:
            j = int(np.argmax(turn)) + 1
            raise InputError(f"knots {knots.name!r}", f"the path turns by {turn[j - 1]:.0f}° "
                             f"at knot {j + 1} (a corner; at most {KNOT_CORNER_DEG:g}° between "
                             "chords): the painting OCP takes one smooth pass")
        return cls(knots.name, [(p, np.asarray(knots.normals), np.asarray(knots.tangents))],
                   spline_step_m)

    # ------------------------------------------------------------------ evaluation
    @property
    def smooth(self) -> bool:
        """False: the turnarounds meet the passes at corners."""
        return False

    @property
    def straight_passes(self) -> bool:
        """False: the passes are curves."""
        return False

    @property
    def speed_error(self) -> float:
        """Largest ``| |dp/ds| − 1 |`` on the passes at the pieces' midpoints [-]."""
        mid = 0.5 * (self._breaks[:-1] + self._breaks[1:])
        v = _poly(self._cp, mid - self._breaks[:-1], 1)
        return float(np.abs(np.linalg.norm(v, axis=1) - 1.0)[self._seg % 2 == 0].max())

    def _piece(self, s: np.ndarray, segment: int | None) -> np.ndarray:
        """Piece of each arc length; at a pass end the pass's piece, or within ``segment``."""
        P = self._seg.size
        right = np.clip(np.searchsorted(self._breaks, s, side="right") - 1, 0, P - 1)
        if segment is not None:
            idx = np.flatnonzero(self._seg == segment)
            return np.clip(right, idx[0], idx[-1])
        left = np.clip(right - 1, 0, P - 1)
        at_end = (s == self._breaks[right]) & (self._seg[left] % 2 == 0) & (right > 0)
        return np.where(at_end, left, right)

    def _eval(self, c: np.ndarray, s: np.ndarray, segment: int | None, order: int = 0
              ) -> np.ndarray:
        i = self._piece(s, segment)
        return _poly(c[i], s - self._breaks[i], order)

    def _point(self, s: np.ndarray, segment: int | None) -> np.ndarray:
        return self._eval(self._cp, np.atleast_1d(np.asarray(s, float)), segment)

    def frame_at_u(self, u: np.ndarray | float) -> PathFrame:
        """Points, tangents and gun axes at arc lengths ``u`` (pass ends: the pass's)."""
        s = self.check_arc_length(u)
        t, n = _frame_vectors(self._eval(self._cn, s, None), self._eval(self._ct, s, None))
        return PathFrame(self._eval(self._cp, s, None), t, n)

    def direction(self, s: np.ndarray | float) -> np.ndarray:
        """Unit direction of travel ``dp/ds`` at arc lengths ``s``, (N, 3)."""
        v = self._eval(self._cp, self.check_arc_length(s), None, 1)
        return v / np.linalg.norm(v, axis=1)[:, None]

    def piece_data(self, s: np.ndarray, segment: int) -> np.ndarray:
        """Per arc length the piece of ``segment`` it lies on: (len(s), :data:`PIECE_SIZE`).

        Row: the piece's left break ``b``, then the ascending coefficients of the point, the
        raw gun axis and the raw tangent (each 4 × 3, flattened coefficient-major).
        """
        i = self._piece(np.atleast_1d(np.asarray(s, float)), segment)
        return np.column_stack([self._breaks[i], self._cp[i].reshape(-1, 12),
                                self._cn[i].reshape(-1, 12), self._ct[i].reshape(-1, 12)])

    def casadi_frame(self) -> CasadiPathFrame:
        """``u -> (p, t, n, ds_du)`` with piecewise-constant coefficients (``ds/du = 1``)."""
        u = ca.SX.sym("u")
        inner = ca.DM(self._breaks[1:-1])
        data = np.column_stack([self._breaks[:-1], self._cp.reshape(-1, 12),
                                self._cn.reshape(-1, 12), self._ct.reshape(-1, 12)])
        g = ca.vertcat(*[ca.pw_const(u, inner, ca.DM(data[:, j])) for j in range(PIECE_SIZE)])
        p, t, n = piece_frame(u, g)
        fn = ca.Function(f"paint_frame_{_safe(self.name)}", [u], [p, t, n, ca.SX(1.0)],
                         ["u"], ["p", "t", "n", "ds_du"])
        return CasadiPathFrame(fn, 0.0, self.length)

    def __repr__(self) -> str:
        return (f"CurvedRaster({self.name!r}, {(len(self._knots_s)) // 2} passes, "
                f"length {self.length:.6f} m)")


def piece_frame(u: ca.SX, g: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Point, tangent and unit gun axis of a piece row ``g`` at ``u`` (CasADi).

    ``g`` is a row of :meth:`CurvedRaster.piece_data`; the twin of
    :meth:`CurvedRaster.frame_at_u`.
    """
    d = u - g[0]
    powers = [1, d, d * d, d * d * d]

    def cubic(off: int) -> ca.SX:
        return sum((powers[k] * g[off + 3 * k:off + 3 * k + 3] for k in range(4)),
                   ca.SX.zeros(3))

    p, v, w = cubic(1), cubic(13), cubic(25)
    n = v / ca.norm_2(v)
    t = w - ca.dot(w, n) * n
    return p, t / ca.norm_2(t), n


__all__ = ["PIECE_SIZE", "SPLINE_STEP_M", "CurvedRaster", "piece_frame"]
