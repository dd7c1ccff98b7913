"""Overlapped cubics and the C2 spline: interpolation, continuity, locality, SciPy cross-check."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from spraybench.models.exceptions import InputError
from spraybench.models.paths.joint_splines import (
    CubicSplineC2,
    OverlappedCubics,
    SwitchedCubics,
    blend_weight,
)
from tests.tolerances import ROUNDOFF_ATOL

SCHEMES = [lambda t, y: OverlappedCubics(t, y), lambda t, y: OverlappedCubics(t, y, "forward"),
           lambda t, y: CubicSplineC2(t, y), lambda t, y: CubicSplineC2(t, y, "natural")]


def knots(rng, n: int = 14) -> tuple[np.ndarray, np.ndarray]:
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.02, 0.4, n - 1))])
    return t, rng.normal(size=(n, 6))


def halving_ratios(f, duration: float, dt: float) -> np.ndarray:
    """Largest per-sample change of velocity and acceleration at dt over that at dt/2."""
    out = []
    for h in (dt, dt / 2):
        tt = np.linspace(0, duration, round(duration / h) + 1)
        d = f.derivatives(tt)
        out.append([np.abs(np.diff(d[1], axis=0)).max(), np.abs(np.diff(d[2], axis=0)).max()])
    return np.array(out[0]) / np.array(out[1])


def test_blend_weight() -> None:
    w = blend_weight(np.array([0.0, 1.0]))
    assert list(w[0]) == [0.0, 1.0] and list(w[1]) == [0.0, 0.0] and list(w[2]) == [0.0, 0.0]
    s = np.linspace(0, 1, 11)
    h = 1e-6
    for k in range(3):
        fd = (blend_weight(s + h)[k] - blend_weight(s - h)[k]) / (2 * h)
        np.testing.assert_allclose(blend_weight(s)[k + 1], fd, atol=1e-6)


@pytest.mark.parametrize("make", SCHEMES)
def test_interpolates_the_knots(rng, make) -> None:
    t, y = knots(rng)
    np.testing.assert_allclose(make(t, y)(t), y, atol=1e-12)


@pytest.mark.parametrize("make", SCHEMES[:3])
def test_reproduces_cubics_exactly(rng, make) -> None:
    """Every 4-knot cubic of cubic data is the data, so blends and not-a-knot are exact."""
    t, _ = knots(rng)
    c = rng.normal(size=(4, 6))
    def cubic(x, d=0):
        powers = [x ** 0, x, x ** 2, x ** 3]
        der = [[1, 1, 1, 1], [0, 1, 2, 3], [0, 0, 2, 6], [0, 0, 0, 6]][d]
        sh = [np.zeros_like(x)] * d + powers[: 4 - d]
        return sum(der[k] * c[k] * sh[k][:, None] for k in range(d, 4))
    f = make(t, cubic(t))
    tt = np.linspace(t[0], t[-1], 301)
    d = f.derivatives(tt)
    for m in range(3):
        np.testing.assert_allclose(d[m], cubic(tt, m), atol=1e-9 * 10 ** m)


@pytest.mark.parametrize("make", SCHEMES[:3])
def test_junction_jumps_are_round_off(rng, make) -> None:
    t, y = knots(rng)
    f = make(t, y)
    j = f.junction_jumps()
    scale = np.abs(f.derivatives(np.linspace(t[0], t[-1], 2001))).max(axis=(1, 2))
    assert np.all(j[:3] <= 1e-13 * scale[:3]), (j, scale)


def test_overlapped_cubics_are_even_c3_the_spline_is_not(rng) -> None:
    t, y = knots(rng)
    oc, sp = OverlappedCubics(t, y), CubicSplineC2(t, y)
    scale = np.abs(oc.derivatives(np.linspace(t[0], t[-1], 2001))[3]).max()
    assert oc.junction_jumps()[3] <= 1e-12 * scale
    assert sp.junction_jumps()[3] > 1e-3 * np.abs(sp.derivatives(t)[3]).max()


def test_unjoined_cubics_jump_and_the_test_sees_it(rng) -> None:
    """The seed's cubics without a joining rule (erratum 8): C0 only. The halving test works."""
    t, y = knots(rng)
    sw = SwitchedCubics(t, y)
    np.testing.assert_allclose(sw(t), y, atol=1e-12)
    j = sw.junction_jumps()
    assert j[0] < 1e-12 and j[1] > 1e-2 and j[2] > 1e-1
    r_bad = halving_ratios(sw, t[-1], 1e-4)
    r_good = halving_ratios(OverlappedCubics(t, y), t[-1], 1e-4)
    assert r_bad[0] < 1.2 and r_bad[1] < 1.2
    assert 1.8 < r_good[0] < 2.2 and 1.8 < r_good[1] < 2.2


def test_spline_matches_scipy(rng) -> None:
    t, y = knots(rng)
    tt = np.linspace(t[0], t[-1], 997)
    for bc in ("not-a-knot", "natural"):
        ours, ref = CubicSplineC2(t, y, bc), CubicSpline(t, y, bc_type=bc)  # type: ignore[arg-type]
        d = ours.derivatives(tt)
        for m in range(4):
            scale = np.abs(ref(tt, m)).max()
            np.testing.assert_allclose(d[m], ref(tt, m), atol=1e-12 * scale * 10 ** m)


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_few_knots(rng, n) -> None:
    t, y = knots(rng, n)
    tt = np.linspace(t[0], t[-1], 51)
    for make in SCHEMES:
        np.testing.assert_allclose(make(t, y)(t), y, atol=1e-12)
    if n >= 3:
        np.testing.assert_allclose(CubicSplineC2(t, y)(tt), CubicSpline(t, y)(tt), atol=1e-12)
    if n <= 4:  # one polynomial through all knots
        np.testing.assert_allclose(OverlappedCubics(t, y)(tt), CubicSplineC2(t, y)(tt),
                                   atol=1e-10)


def test_locality(rng) -> None:
    """Moving knot i changes the overlapped cubics on the 3 intervals either side only."""
    t, y = knots(rng, 16)
    i = 8
    y2 = y.copy()
    y2[i] += 1.0
    tt = np.linspace(t[0], t[-1], 4001)
    changed_oc = np.abs(OverlappedCubics(t, y2)(tt) - OverlappedCubics(t, y)(tt)).max(axis=1)
    changed_sp = np.abs(CubicSplineC2(t, y2)(tt) - CubicSplineC2(t, y)(tt)).max(axis=1)
    inside = (tt > t[i - 3]) & (tt < t[i + 3])
    assert np.all(changed_oc[~inside] <= ROUNDOFF_ATOL)
    assert changed_oc[inside].max() > 0.1
    assert np.all(changed_sp[(tt > t[1]) & (tt < t[-2])] > 0.0)


def test_time_reversal_symmetry(rng) -> None:
    t, y = knots(rng)
    tt = np.linspace(t[0], t[-1], 501)
    f = OverlappedCubics(t, y)
    g = OverlappedCubics(t[-1] - t[::-1], y[::-1])
    np.testing.assert_allclose(f(tt), g(t[-1] - tt), atol=1e-11)


def test_bad_knots() -> None:
    with pytest.raises(InputError, match="strictly increasing"):
        OverlappedCubics(np.array([0, 1, 1.0]), np.zeros(3))
    with pytest.raises(InputError, match="at least 2"):
        CubicSplineC2(np.array([0.0]), np.zeros(1))
    with pytest.raises(InputError, match="variant"):
        OverlappedCubics(np.array([0, 1.0]), np.zeros(2), "sideways")  # type: ignore[arg-type]
