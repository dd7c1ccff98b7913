"""The raster of the seed's plate and its teach-in knots (seed 7.6).

**Raster** (:func:`raster_path`). ``passes`` strokes along the 50 cm edge of the plate
(:func:`models.parts.plate.seed_plate`), alternating direction, joined by steps along the 30 cm
edge at the plate's side edges. The pass spacing is ``width / (passes − 1)``: 3 passes on 30 cm
are 15 cm apart, half the 30 cm spray pattern width, which is the seed's **50 % overlap** rule
(ch. 2). The outer passes are aimed at the plate edges, so half of their pattern falls outside
the plate. The path is 3 × 50 + 2 × 15 = 180 cm. The tool frame is held constant (``T = −î``
even on the passes that run along ``+î``), as the seed says.

**Knots** (:func:`raster_knots`). 44 knots: the 6 raster vertices, 10 per pass and 4 per step,
spaced by the Chebyshev–Lobatto rule (denser near the corners, as the seed's programmer
triggered "more often nearby the corners") and jittered by up to ±25 % of the local spacing with
a fixed random seed (a human's uneven triggering).
"""

from __future__ import annotations

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.paths.knots import KnotSet
from spraybench.models.paths.polyline import PolylinePath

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


def pass_spacing(plate: RectangularPlate, passes: int) -> float:
    """Distance between pass centre lines [m]: the width along v over ``passes − 1``."""
    if passes < 2:
        raise InputError("raster passes", f"need at least 2 passes, got {passes}")
    return plate.size[1] / (passes - 1)


def pattern_overlap(plate: RectangularPlate, passes: int, pattern_width: float) -> float:
    """Overlap of neighbouring spray patterns, ``1 − spacing / pattern width`` (0.5 = 50 %)."""
    if not pattern_width > 0:
        raise InputError("spray pattern width", f"must be > 0, got {pattern_width!r}")
    return 1.0 - pass_spacing(plate, passes) / pattern_width


def raster_vertices(plate: RectangularPlate, passes: int = PLATE_PASSES) -> np.ndarray:
    """Corners of the boustrophedon raster (2·passes, 3) [m]; the first pass runs along −u."""
    L = plate.size[0]
    d = pass_spacing(plate, passes)
    a, b = [], []
    for i in range(passes):
        start, end = (L, 0.0) if i % 2 == 0 else (0.0, L)
        a += [start, end]
        b += [i * d, i * d]
    return plate.point(np.array(a), np.array(b))


def raster_path(plate: RectangularPlate, passes: int = PLATE_PASSES, name: str = "teach-plate"
                ) -> PolylinePath:
    """The raster as a polyline with the tool frame held constant (``t = −û``, ``n = −normal``)."""
    return PolylinePath(name, raster_vertices(plate, passes), plate.gun_axis.tolist(),
                        (-plate.u_axis).tolist())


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
    "PLATE_KNOTS_PER_PASS",
    "PLATE_KNOTS_PER_STEP",
    "PLATE_KNOT_JITTER",
    "PLATE_KNOT_SEED",
    "PLATE_PASSES",
    "PLATE_PATTERN_WIDTH",
    "PLATE_SPEED",
    "clustered_fractions",
    "pass_spacing",
    "pattern_overlap",
    "raster_knots",
    "raster_path",
    "raster_vertices",
]
