"""Film uniformity of an infinite raster of identical straight passes (closed form).

A perpendicular gun moving at constant speed and standoff lays the cross profile of
:func:`models.paint.gun.pass_profile`, ``g(y) ∝ (1 − y²/R²)^(β−½)`` (β − ½ along the
pattern axis of an elliptical gun, whose pattern axis lies across the passes). An infinite
raster of such passes, a spacing ``d`` apart, leaves the periodic film
``T(y) = Σ_k g(y − k·d)``. Its coefficient of variation over one period depends only on β
and on the *overlap*, defined on the full pattern width ``W = 2R``::

    d = (1 − overlap)·W,        overlap = 1 − d/W.

So 0 % overlap means passes that just touch, and the seed's 50 % rule puts the passes one
pattern radius apart. Pass direction does not matter (each pass has the same cross profile),
so serpentine and one-way rasters are the same here. Other texts define overlap on an
"effective" width (e.g. the full width at half maximum), which shifts the numbers; compare
with care.

The CV is a quadrature over one period (:func:`period_quadrature`, split at the pass edges);
:func:`optimal_overlap` scans the overlap range and refines the best scan point with a
bounded scalar minimisation.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from spraybench.models.exceptions import InputError
from spraybench.models.tolerances import AT_BOUND_REL, ROUNDOFF_REL
from spraybench.models.validate import QUADRATURE_NODE_BYTES, sample_budget

#: Default number of quadrature nodes per raster period.
DEFAULT_SAMPLES = 512
#: Default scan step of the overlap [-].
SCAN_STEP = 0.0025


def _check(beta: float, overlap: float, samples: int) -> None:
    if not (math.isfinite(beta) and beta > 0.0):
        raise InputError("overlap beta", f"must be a finite number > 0, got {beta!r}")
    if not (math.isfinite(overlap) and 0.0 <= overlap < 1.0):
        raise InputError("overlap", f"must lie in [0, 1), got {overlap!r}")
    if samples < 8:
        raise InputError("overlap samples", f"needs at least 8 samples per period, got {samples}")
    sample_budget(samples, "overlap samples", per_sample_bytes=QUADRATURE_NODE_BYTES,
                  what="quadrature nodes", hint="use fewer samples per period")


def raster_film(beta: float, overlap: float, y_over_r: np.ndarray) -> np.ndarray:
    """Relative film of an infinite raster at positions across the passes.

    Args:
        beta: pattern exponent β [-].
        overlap: overlap fraction of W [-].
        y_over_r: positions across the passes divided by R (a pass centre at 0).

    Returns:
        ``Σ_k (1 − (y − k·d)²/R²)_+^(β−½)`` [-] (the film up to a constant scale).
    """
    _check(beta, overlap, 8)
    y = np.asarray(y_over_r, dtype=float)
    d = 2.0 * (1.0 - overlap)
    k_max = math.ceil(1.0 / d) + 1
    base = np.mod(y, d)
    total = np.zeros_like(base)
    for k in range(-k_max, k_max + 1):
        z = base - k * d
        inside = np.abs(z) < 1.0
        total += np.where(inside, np.power(np.where(inside, 1.0 - z * z, 1.0), beta - 0.5), 0.0)
    return total


def period_quadrature(overlap: float, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on one raster period ``[0, d)`` in units of R.

    The film is smooth between the *breakpoints* where a pass edge (``k·d ± R``) falls, and
    behaves like a power of the distance to them. The period is split at the breakpoints
    and each piece is mapped by the sine transformation ``ψ(s) = s − sin(2πs)/(2π)``, whose
    derivative vanishes to second order at both ends, before the midpoint rule: that turns
    the endpoint singularities into smooth, rapidly decaying integrands (the error falls by
    orders of magnitude faster than the plain midpoint rule; see the tests).

    Args:
        overlap: overlap fraction of W [-].
        samples: nodes per period (shared among the pieces by length, >= 4 each).

    Returns:
        ``(y, w)``: nodes in units of R and weights summing to ``d/R``.
    """
    d = 2.0 * (1.0 - overlap)
    k_max = math.ceil(1.0 / d) + 2
    ks = np.arange(-k_max, k_max + 1) * d
    brk = np.mod(np.concatenate([ks - 1.0, ks + 1.0]), d)
    brk = np.unique(np.concatenate([[0.0, d], brk[(brk >= 0.0) & (brk <= d)]]))
    ys, ws = [], []
    for a, b in itertools.pairwise(brk):
        if b - a <= ROUNDOFF_REL * d:
            continue
        m = max(4, round(samples * (b - a) / d))
        t = (np.arange(m) + 0.5) / m
        ys.append(a + (b - a) * (t - np.sin(2.0 * np.pi * t) / (2.0 * np.pi)))
        ws.append((b - a) * (1.0 - np.cos(2.0 * np.pi * t)) / m)
    return np.concatenate(ys), np.concatenate(ws)


def raster_cv(beta: float, overlap: float, *, samples: int = DEFAULT_SAMPLES) -> float:
    """Coefficient of variation of the film of an infinite raster [-].

    Args:
        beta: pattern exponent β [-].
        overlap: overlap fraction of W, in [0, 1).
        samples: quadrature nodes over one period (:func:`period_quadrature`).

    Returns:
        std/mean of the film over one period (uniform weight across the passes).
    """
    _check(beta, overlap, samples)
    y, w = period_quadrature(overlap, samples)
    t = raster_film(beta, overlap, y)
    total = float(w.sum())
    mean = float(t @ w) / total
    var = float(((t - mean) ** 2) @ w) / total
    return math.sqrt(max(var, 0.0)) / mean


@dataclass(frozen=True)
class OverlapOptimum:
    """The overlap minimising the raster CV in a range.

    Attributes:
        beta: pattern exponent β [-].
        overlap: optimal overlap fraction of W [-].
        cv: CV at the optimum [-].
        cv_at_50pct: CV at the seed's 50 % rule [-].
        lower: lower end of the searched range [-].
        upper: upper end of the searched range [-].
        at_bound: whether the optimum sits on an end of the range (the unconstrained
            optimum lies outside it).
        samples: midpoint samples per period used.
    """

    beta: float
    overlap: float
    cv: float
    cv_at_50pct: float
    lower: float
    upper: float
    at_bound: bool
    samples: int


def optimal_overlap(beta: float, *, lower: float = 0.05, upper: float = 0.5,
                    samples: int = DEFAULT_SAMPLES, scan_step: float = SCAN_STEP
                    ) -> OverlapOptimum:
    """The overlap in ``[lower, upper]`` that minimises the CV of an infinite raster.

    Args:
        beta: pattern exponent β [-], > 0.
        lower: lower end of the overlap range [-].
        upper: upper end of the overlap range [-], < 1.
        samples: midpoint samples per period.
        scan_step: step of the initial scan [-]; the best scan point is then refined.

    Returns:
        The optimum.
    """
    _check(beta, lower, samples)
    _check(beta, upper, samples)
    if not upper > lower:
        raise InputError("overlap range", f"needs lower < upper, got [{lower}, {upper}]")
    n = max(2, math.ceil((upper - lower) / scan_step) + 1)
    grid = np.linspace(lower, upper, n)
    cvs = np.array([raster_cv(beta, float(o), samples=samples) for o in grid])
    i = int(np.argmin(cvs))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
    res = optimize.minimize_scalar(lambda o: raster_cv(beta, float(o), samples=samples),
                                   bounds=(a, b), method="bounded",
                                   options={"xatol": 1e-7})
    best_o, best_cv = (float(res.x), float(res.fun)) if res.fun < cvs[i] else (
        float(grid[i]), float(cvs[i]))
    tol = AT_BOUND_REL * (upper - lower)
    return OverlapOptimum(beta=beta, overlap=best_o, cv=best_cv,
                          cv_at_50pct=raster_cv(beta, 0.5, samples=samples),
                          lower=lower, upper=upper,
                          at_bound=bool(best_o <= lower + tol or best_o >= upper - tol),
                          samples=samples)
