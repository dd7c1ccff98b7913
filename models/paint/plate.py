"""The inclined rectangular plate of the seed's teach-in (7.6), its raster and its knots.

**Geometry** (:class:`RectPlate`). A rectangle given by a corner ``origin`` and two orthogonal
edge vectors ``edge_u``, ``edge_v`` (their lengths are the plate's size); ``normal`` is the
unit outward normal ``û × v̂`` (the side the gun sprays from) and the gun axis is ``−normal``.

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
coordinates and the margins along the taught trajectory.

**Raster** (:func:`raster_path`). ``passes`` strokes along the 50 cm edge, alternating
direction, joined by steps along the 30 cm edge at the plate's side edges. The pass spacing is
``width / (passes − 1)``: 3 passes on 30 cm are 15 cm apart, half the 30 cm spray pattern
width, which is the seed's **50 % overlap** rule (ch. 2). The outer passes are aimed at the plate
edges, so half of their pattern falls outside the plate. The path is 3 × 50 + 2 × 15 = 180 cm.
The tool frame is held constant (``T = −î`` even on the passes that run along ``+î``), as the
seed says.

**Knots** (:func:`raster_knots`). 44 knots: the 6 raster vertices, 10 per pass and 4 per step,
spaced by the Chebyshev–Lobatto rule (denser near the corners, as the seed's programmer
triggered "more often nearby the corners") and jittered by up to ±25 % of the local spacing with
a fixed random seed (a human's uneven triggering).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.curves import PolylinePath
from spraybench.models.paths.knots import KnotSet

#: The seed's plate size along the stroke (u) and across it (v) [m] (7.6).
PLATE_SIZE = (0.50, 0.30)
#: Stroke tangent T = −î (7.30 with erratum 3) and gun axis N_H (7.32), exact unit vectors.
PLATE_TANGENT = (-1.0, 0.0, 0.0)
PLATE_GUN_AXIS = (0.0, math.sqrt(3.0) / 2.0, -0.5)
#: Where the plate's centre is placed [m] (the seed leaves it open).
PLATE_CENTER = (0.0, 1.30, 0.80)
#: Raster of the seed: 3 passes, 30 cm spray pattern width [m], 0.5 m/s average speed.
PLATE_PASSES = 3
PLATE_PATTERN_WIDTH = 0.30
PLATE_SPEED = 0.5
#: Knots: interior knots per pass and per step between passes (6 + 3·10 + 2·4 = 44).
PLATE_KNOTS_PER_PASS = 10
PLATE_KNOTS_PER_STEP = 4
#: Seed and relative amplitude of the knot jitter.
PLATE_KNOT_SEED = 7
PLATE_KNOT_JITTER = 0.25


@dataclass(frozen=True)
class RectPlate:
    """A rectangular plate in the base frame.

    Attributes:
        origin: a corner (3,) [m].
        edge_u: first edge from the corner (3,) [m]; its length is the size along u.
        edge_v: second edge (3,) [m], orthogonal to ``edge_u``.
        name: identifier.
    """

    origin: tuple[float, float, float]
    edge_u: tuple[float, float, float]
    edge_v: tuple[float, float, float]
    name: str = "plate"

    def __post_init__(self) -> None:
        for what in ("origin", "edge_u", "edge_v"):
            v = np.asarray(getattr(self, what), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise InputError(f"plate {what}", "must be 3 finite numbers")
        eu, ev = np.asarray(self.edge_u, float), np.asarray(self.edge_v, float)
        if min(np.linalg.norm(eu), np.linalg.norm(ev)) <= 0:
            raise InputError("plate edges", "must be non-zero vectors")
        cos = abs(float(eu @ ev)) / (np.linalg.norm(eu) * np.linalg.norm(ev))
        if cos > 1e-9:
            raise InputError("plate edges", f"must be orthogonal (cos = {cos:.3g})")

    @classmethod
    def from_center(cls, center: tuple[float, float, float], u_axis: tuple[float, float, float],
                    v_axis: tuple[float, float, float], size: tuple[float, float],
                    name: str = "plate") -> RectPlate:
        """A plate from its centre, unit edge directions and size ``(along u, along v)`` [m]."""
        c, u, v = (np.asarray(x, dtype=float) for x in (center, u_axis, v_axis))
        u, v = u / np.linalg.norm(u), v / np.linalg.norm(v)
        origin = c - 0.5 * size[0] * u - 0.5 * size[1] * v
        return cls(_tuple3(origin), _tuple3(size[0] * u), _tuple3(size[1] * v), name)

    @property
    def size(self) -> tuple[float, float]:
        """``(length along u, length along v)`` [m]."""
        return (float(np.linalg.norm(self.edge_u)), float(np.linalg.norm(self.edge_v)))

    @property
    def u_axis(self) -> np.ndarray:
        """Unit vector along ``edge_u``."""
        return np.asarray(self.edge_u, float) / self.size[0]

    @property
    def v_axis(self) -> np.ndarray:
        """Unit vector along ``edge_v``."""
        return np.asarray(self.edge_v, float) / self.size[1]

    @property
    def normal(self) -> np.ndarray:
        """Unit outward normal ``û × v̂`` (the sprayed side)."""
        return np.cross(self.u_axis, self.v_axis)

    @property
    def gun_axis(self) -> np.ndarray:
        """The gun axis perpendicular to the plate, pointing at it: ``−normal``."""
        return -self.normal

    @property
    def center(self) -> np.ndarray:
        """Centre of the plate [m]."""
        return (np.asarray(self.origin, float) + 0.5 * np.asarray(self.edge_u, float)
                + 0.5 * np.asarray(self.edge_v, float))

    def corners(self) -> np.ndarray:
        """The corners (4, 3) [m]: origin, origin + u, origin + u + v, origin + v."""
        o, u, v = (np.asarray(x, float) for x in (self.origin, self.edge_u, self.edge_v))
        return np.array([o, o + u, o + u + v, o + v])

    def point(self, a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
        """Points at plate coordinates ``a`` along u and ``b`` along v [m], (N, 3)."""
        aa, bb = np.broadcast_arrays(np.atleast_1d(a), np.atleast_1d(b))
        return (np.asarray(self.origin, float) + aa[:, None] * self.u_axis
                + bb[:, None] * self.v_axis)

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """Plate coordinates ``(a, b, h)`` of points (N, 3): along u, along v, height above."""
        d = np.atleast_2d(points) - np.asarray(self.origin, float)
        return np.stack([d @ self.u_axis, d @ self.v_axis, d @ self.normal], axis=1)


def _tuple3(x: np.ndarray) -> tuple[float, float, float]:
    return (float(x[0]), float(x[1]), float(x[2]))


def seed_plate() -> RectPlate:
    """The seed's 50 × 30 cm plate (``T = −î``, ``N_H = (0, 0.866, −0.5)``) at PLATE_CENTER."""
    t = np.asarray(PLATE_TANGENT)
    n = np.asarray(PLATE_GUN_AXIS)
    u_axis = -t  # the first pass runs along T = −î from the +u end
    v_axis = np.cross(n, t)  # b = n × t = (0, 0.5, 0.866)
    return RectPlate.from_center(PLATE_CENTER, _tuple3(u_axis), _tuple3(v_axis), PLATE_SIZE,
                                 "teach-plate")


def pass_spacing(plate: RectPlate, passes: int) -> float:
    """Distance between pass centre lines [m]: the width along v over ``passes − 1``."""
    if passes < 2:
        raise InputError("raster passes", f"need at least 2 passes, got {passes}")
    return plate.size[1] / (passes - 1)


def pattern_overlap(plate: RectPlate, passes: int, pattern_width: float) -> float:
    """Overlap of neighbouring spray patterns, ``1 − spacing / pattern width`` (0.5 = 50 %)."""
    if not pattern_width > 0:
        raise InputError("spray pattern width", f"must be > 0, got {pattern_width!r}")
    return 1.0 - pass_spacing(plate, passes) / pattern_width


def raster_vertices(plate: RectPlate, passes: int = PLATE_PASSES) -> np.ndarray:
    """Corners of the boustrophedon raster (2·passes, 3) [m]; the first pass runs along −u."""
    L = plate.size[0]
    d = pass_spacing(plate, passes)
    a, b = [], []
    for i in range(passes):
        start, end = (L, 0.0) if i % 2 == 0 else (0.0, L)
        a += [start, end]
        b += [i * d, i * d]
    return plate.point(np.array(a), np.array(b))


def raster_path(plate: RectPlate, passes: int = PLATE_PASSES, name: str = "teach-plate"
                ) -> PolylinePath:
    """The raster as a polyline with the tool frame held constant (``t = −û``, ``n = −normal``)."""
    return PolylinePath(name, raster_vertices(plate, passes), _tuple3(plate.gun_axis),
                        _tuple3(-plate.u_axis))


def clustered_fractions(k: int, rng: np.random.Generator, jitter: float) -> np.ndarray:
    """``k`` interior fractions of a segment, Chebyshev–Lobatto spaced, jittered, increasing.

    The base fractions ``(1 − cos(π i/(k+1)))/2`` crowd towards both ends; each is moved by
    ``jitter`` times the smaller neighbouring gap, times a uniform number in [−1, 1].
    """
    i = np.arange(1, k + 1)
    f = 0.5 * (1.0 - np.cos(np.pi * i / (k + 1)))
    full = np.concatenate([[0.0], f, [1.0]])
    gap = np.minimum(np.diff(full)[:-1], np.diff(full)[1:])
    return f + jitter * gap * rng.uniform(-1.0, 1.0, k)


def raster_knots(path: PolylinePath, *, per_pass: int = PLATE_KNOTS_PER_PASS,
                 per_step: int = PLATE_KNOTS_PER_STEP, seed: int = PLATE_KNOT_SEED,
                 jitter: float = PLATE_KNOT_JITTER) -> KnotSet:
    """Knots along a raster: every vertex plus clustered interior knots on each segment.

    Args:
        path: the raster (segments alternate pass, step, pass, …).
        per_pass: interior knots on each pass (even-numbered segments).
        per_step: interior knots on each step (odd-numbered segments).
        seed: seed of the jitter.
        jitter: relative jitter amplitude (< 0.5 keeps the order).

    Returns:
        The knots, with the path's constant tool frame.
    """
    rng = np.random.default_rng(seed)
    sv = path.vertex_arc_lengths
    s = [sv[:1]]
    for k in range(len(sv) - 1):
        m = per_pass if k % 2 == 0 else per_step
        s.append(sv[k] + (sv[k + 1] - sv[k]) * clustered_fractions(m, rng, jitter))
        s.append(sv[k + 1:k + 2])
    ss = np.concatenate(s)
    fr = path.frame(ss)
    return KnotSet(path.name, fr.p, fr.t, fr.n,
                   f"built-in {path.name} (raster knots, seed {seed})")


__all__ = [
    "PLATE_CENTER",
    "PLATE_GUN_AXIS",
    "PLATE_PASSES",
    "PLATE_PATTERN_WIDTH",
    "PLATE_SIZE",
    "PLATE_SPEED",
    "PLATE_TANGENT",
    "RectPlate",
    "clustered_fractions",
    "pass_spacing",
    "pattern_overlap",
    "raster_knots",
    "raster_path",
    "raster_vertices",
    "seed_plate",
]
