"""Closed-form infinite raster: exact CVs, the optimum and its stability under refinement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.overlap import optimal_overlap, raster_cv, raster_film

TOL = {
    "exact": 1e-10,  # the breakpoint-split quadrature is exact for these piecewise laws
    "refine_overlap": 1e-5,  # optimum moves less than this from 128 to 1024 nodes
    "refine_cv": 5e-6,  # relative change of the optimal CV, 128 -> 1024 nodes
    "brute_overlap": 3e-3,  # plain-midpoint brute force on a 0.002 overlap grid
}


def test_uniform_strip_raster_cv_is_exact() -> None:
    """β = ½ gives a flat strip profile: at 25 % overlap a third of each period is doubly
    covered, CV = 1/(2√2); at 0 % and 50 % the film is uniform."""
    assert raster_cv(0.5, 0.25) == pytest.approx(1.0 / (2.0 * math.sqrt(2.0)), abs=TOL["exact"])
    assert raster_cv(0.5, 0.0) == pytest.approx(0.0, abs=TOL["exact"])
    assert raster_cv(0.5, 0.5) == pytest.approx(0.0, abs=TOL["exact"])


def test_parabolic_profile_at_50_percent_is_exact() -> None:
    """β = 1.5, spacing R: T = 1 + 2y − 2y² on a period, CV = √5/20."""
    assert raster_cv(1.5, 0.5) == pytest.approx(math.sqrt(5.0) / 20.0, abs=TOL["exact"])


def test_raster_film_is_periodic_and_sums_the_passes() -> None:
    y = np.linspace(0.0, 1.0, 7)
    d = 2.0 * (1.0 - 0.3)
    np.testing.assert_allclose(raster_film(2.0, 0.3, y), raster_film(2.0, 0.3, y + 3 * d),
                               atol=1e-12)
    # at a pass centre with spacing > R only that pass contributes
    assert raster_film(2.0, 0.3, np.array([0.0]))[0] == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("beta", [1.0, 1.5, 2.0, 3.0])
def test_optimum_is_stable_under_refinement(beta: float) -> None:
    coarse = optimal_overlap(beta, samples=128)
    fine = optimal_overlap(beta, samples=1024)
    assert abs(coarse.overlap - fine.overlap) < TOL["refine_overlap"]
    assert coarse.cv == pytest.approx(fine.cv, rel=TOL["refine_cv"])
    assert 0.05 <= fine.overlap <= 0.5
    assert fine.cv <= fine.cv_at_50pct + 1e-15


@pytest.mark.parametrize("beta", [1.0, 1.5, 2.0])
def test_optimum_agrees_with_an_independent_brute_force(beta: float) -> None:
    """Plain midpoint sampling of the film (no breakpoint splitting), dense overlap grid."""
    def cv_plain(o: float, n: int = 8000) -> float:
        d = 2.0 * (1.0 - o)
        y = (np.arange(n) + 0.5) / n * d
        z = y[:, None] - d * np.arange(-3, 4)[None, :]
        f = (np.clip(1 - z * z, 0.0, None) ** (beta - 0.5) * (np.abs(z) < 1)).sum(axis=1)
        return float(f.std() / f.mean())

    grid = np.arange(0.05, 0.5005, 0.002)
    brute = grid[int(np.argmin([cv_plain(o) for o in grid]))]
    assert abs(optimal_overlap(beta).overlap - brute) < TOL["brute_overlap"]


def test_parabolic_optimum_is_near_the_literature_30_percent() -> None:
    """Literature sanity check (parabolic cross profile → best overlap ≈ 30 %)."""
    opt = optimal_overlap(1.5)
    assert 0.28 < opt.overlap < 0.32
    assert not opt.at_bound


def test_peaked_pattern_optimum_sits_on_the_50_percent_bound() -> None:
    opt = optimal_overlap(5.0)
    assert opt.at_bound and opt.overlap == pytest.approx(0.5, abs=1e-6)


@pytest.mark.parametrize(("args", "match"), [
    ((0.0, 0.3), "overlap beta: must be a finite number > 0"),
    ((-1.0, 0.3), "overlap beta"),
    ((1.5, 1.0), r"overlap: must lie in \[0, 1\)"),
    ((1.5, -0.1), "overlap"),
])
def test_bad_raster_arguments_are_rejected(args: tuple[float, float], match: str) -> None:
    with pytest.raises(InputError, match=match):
        raster_cv(*args)


def test_bad_overlap_range_is_rejected() -> None:
    with pytest.raises(InputError, match="needs lower < upper"):
        optimal_overlap(1.5, lower=0.4, upper=0.3)
