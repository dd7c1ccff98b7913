"""The spray-gun flux model: validation, normalisation, conservation and ray fractions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import (
    SprayGun,
    pass_profile,
    pattern_shape,
    reference_plane_rate,
)
from spraybench.models.paint.rate import deposition_rate, rate_matrix
from spraybench.models.paint.rays import _symmetric_beta_cdf, pattern_fraction, pattern_quadrature

# Tolerances, each justified where it is used.
TOL = {
    "exact": 1e-12,  # identities that hold to rounding
    "plane_smooth": 2e-6,  # midpoint rule on a 2 mm grid, β >= 3 (rim error ~ h^(β+½))
    "plane_parabolic": 1e-4,  # β = 1.5: the √-type rim limits the midpoint rule
    "fraction": 1e-9,  # piecewise Gauss with exact inner integral
    "fraction_brute": 4e-3,  # 300 x 300 ray quadrature of an indicator converges ~1/n
}


def plane_samples(size: float, cell: float, z: float = 0.0) -> tuple[np.ndarray, np.ndarray,
                                                                      float]:
    """Cell centres of a square in the plane z, normals +z, and the cell area."""
    n = round(size / cell)
    x = (np.arange(n) + 0.5) * cell - size / 2
    X, Y = np.meshgrid(x, x)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])
    return pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), cell * cell


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"beta": 0.0}, "spray gun beta: must be a finite number > 0"),
    ({"beta": -1.5}, "spray gun beta"),
    ({"beta": float("nan")}, "spray gun beta"),
    ({"standoff": 0.0}, "spray gun standoff: must be a finite number > 0"),
    ({"standoff": -0.2}, "spray gun standoff"),
    ({"half_angle": 0.0}, r"spray gun half_angle: must lie strictly between 0° and 90°"),
    ({"half_angle": math.pi / 2}, "spray gun half_angle"),
    ({"half_angle": math.radians(95.0)}, r"got 95°"),
    ({"flow_rate": 0.0}, "spray gun flow_rate"),
    ({"beta_minor": 0.0}, "spray gun beta_minor"),
    ({"half_angle_minor": math.radians(50.0)}, "exceeds half_angle"),
])
def test_bad_gun_config_is_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        SprayGun(**kwargs)


def test_gun_errors_are_one_line() -> None:
    with pytest.raises(InputError) as exc:
        SprayGun(beta=-1.0)
    assert "\n" not in str(exc.value)


def test_pattern_radius_and_peak_normalise_the_flow() -> None:
    gun = SprayGun(beta=2.0, half_angle=math.radians(30.0), standoff=0.25, flow_rate=3e-6)
    assert gun.radius == pytest.approx(0.25 * math.tan(math.radians(30.0)), rel=TOL["exact"])
    # ∫ q0 (1 − r²/R²)^(β−1) dA = q0 π R²/β must equal Q.
    assert gun.peak_rate * math.pi * gun.radius**2 / gun.beta == pytest.approx(
        gun.flow_rate, rel=TOL["exact"])


def test_elliptical_pattern_with_equal_axes_is_the_circular_one() -> None:
    rng = np.random.default_rng(3)
    s1, s2 = rng.uniform(-1, 1, 500), rng.uniform(-1, 1, 500)
    circ = SprayGun(beta=2.3)
    # Force the double-beta code path with a vanishing difference in the minor exponent.
    ell = SprayGun(beta=2.3, beta_minor=2.3 * (1 + 1e-15), half_angle_minor=circ.half_angle)
    assert ell.is_elliptical
    np.testing.assert_allclose(pattern_shape(ell, s1, s2), pattern_shape(circ, s1, s2),
                               rtol=1e-12, atol=1e-14)
    assert ell.shape_integral == pytest.approx(math.pi / 2.3, rel=1e-12)


@pytest.mark.parametrize("beta", [1.0, 1.5, 3.0])
def test_rate_on_the_reference_plane_is_the_reference_pattern(beta: float) -> None:
    gun = SprayGun(beta=beta)
    pts, nrm, _ = plane_samples(0.4, 0.01)
    nozzle = np.array([0.0, 0.0, gun.standoff])
    q = deposition_rate(gun, pts, nrm, nozzle, np.array([0.0, 0.0, -1.0]),
                        np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(q, reference_plane_rate(gun, pts[:, 0], pts[:, 1]),
                               rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(("beta", "tilt_deg", "tol"), [
    (3.0, 0.0, TOL["plane_smooth"]),
    (3.0, 30.0, TOL["plane_smooth"]),
    (5.0, 30.0, TOL["plane_smooth"]),
    (1.5, 0.0, TOL["plane_parabolic"]),
    (1.5, 30.0, TOL["plane_parabolic"]),
])
def test_paint_is_conserved_on_an_unbounded_plane(beta: float, tilt_deg: float,
                                                  tol: float) -> None:
    """∫ q dS = Q for any pose whose cone lies in front of the plane: proves the cos powers."""
    gun = SprayGun(beta=beta)
    pts, nrm, area = plane_samples(1.2, 0.002)
    t = math.radians(tilt_deg)
    axis = np.array([math.sin(t), 0.0, -math.cos(t)])
    nozzle = np.array([0.0123, -0.0071, 0.2])  # off the grid's symmetry lines
    q = deposition_rate(gun, pts, nrm, nozzle, axis)
    assert abs(q.sum() * area / gun.flow_rate - 1.0) < tol


def test_a_naive_cosine_law_would_fail_the_conservation_test() -> None:
    """Guard that the conservation test can fail: (h/l)² cos γ/cos α with the *perpendicular*
    standoff h (missing two powers of cos α) creates paint."""
    gun = SprayGun(beta=3.0)
    pts, nrm, area = plane_samples(1.2, 0.004)
    nozzle = np.array([0.0, 0.0, gun.standoff])
    q = deposition_rate(gun, pts, nrm, nozzle, np.array([0.0, 0.0, -1.0]))
    cos_a = gun.standoff / np.linalg.norm(pts - nozzle, axis=1)
    naive = q / cos_a**2  # right law · 1/cos²α
    assert naive.sum() * area / gun.flow_rate - 1.0 > 100 * TOL["plane_smooth"]


def test_elliptical_pattern_conserves_paint_and_its_roll_matters() -> None:
    fan = SprayGun(beta=1.5, beta_minor=3.0, half_angle_minor=math.radians(15.0))
    pts, nrm, area = plane_samples(1.0, 0.002)
    nozzle = np.array([0.0, 0.0, 0.2])
    axis = np.array([0.0, 0.0, -1.0])
    qx = deposition_rate(fan, pts, nrm, nozzle, axis, np.array([1.0, 0.0, 0.0]))
    qy = deposition_rate(fan, pts, nrm, nozzle, axis, np.array([0.0, 1.0, 0.0]))
    assert abs(qx.sum() * area / fan.flow_rate - 1.0) < TOL["plane_parabolic"]
    # Rolled by 90°, the footprint's long axis turns from x to y.
    wx = np.sqrt((qx * pts[:, 0] ** 2).sum() / qx.sum())
    wy = np.sqrt((qx * pts[:, 1] ** 2).sum() / qx.sum())
    assert wx > 2 * wy
    rolled_wy = np.sqrt((qy * pts[:, 1] ** 2).sum() / qy.sum())
    assert rolled_wy == pytest.approx(wx, rel=1e-6)


def test_elliptical_pattern_needs_pattern_axes() -> None:
    fan = SprayGun(half_angle_minor=math.radians(15.0))
    with pytest.raises(InputError, match="elliptical"):
        rate_matrix(fan, np.zeros((1, 3)), np.array([[0, 0, 1.0]]), np.array([[0, 0, 0.2]]),
                    np.array([[0, 0, -1.0]]))


def test_static_gun_standoff_and_tilt_move_the_footprint_as_expected() -> None:
    gun = SprayGun(beta=2.0)
    pts, nrm, _ = plane_samples(1.0, 0.004)
    axis = np.array([0.0, 0.0, -1.0])
    near = deposition_rate(gun, pts, nrm, np.array([0, 0, 0.2]), axis)
    far = deposition_rate(gun, pts, nrm, np.array([0, 0, 0.3]), axis)
    # The centre rate falls as 1/h² and the footprint widens as h.
    assert far.max() / near.max() == pytest.approx((0.2 / 0.3) ** 2, rel=2e-2)
    assert np.count_nonzero(far) > np.count_nonzero(near)
    t = math.radians(20.0)
    tilted = deposition_rate(gun, pts, nrm, np.array([0, 0, 0.2]),
                             np.array([math.sin(t), 0.0, -math.cos(t)]))
    centroid = (tilted * pts[:, 0]).sum() / tilted.sum()
    assert 0.5 * 0.2 * math.tan(t) < centroid < 2.0 * 0.2 * math.tan(t)
    assert (tilted * pts[:, 1]).sum() / tilted.sum() == pytest.approx(0.0, abs=1e-9)


def test_pass_profile_rejects_a_bad_speed() -> None:
    with pytest.raises(InputError, match="pass speed"):
        pass_profile(SprayGun(), np.zeros(3), 0.0)


# --------------------------------------------------------------------- ray fractions
def _line(normal_angle: float, offset: float) -> np.ndarray:
    """Half-plane n·s <= offset as [c0, c1, c2] with c0 + c·s >= 0."""
    return np.array([offset, -math.cos(normal_angle), -math.sin(normal_angle)])


@pytest.mark.parametrize("beta", [0.7, 1.0, 1.5, 3.0])
@pytest.mark.parametrize("angle", [0.0, 0.4, math.pi / 2, 2.2])
@pytest.mark.parametrize("offset", [-0.6, 0.0, 0.35, 0.9])
def test_half_plane_fraction_matches_the_beta_marginal(beta: float, angle: float,
                                                       offset: float) -> None:
    """For the circular pattern the marginal of any direction has density ∝ (1 − x²)^(β−½),
    so the fraction below a line at distance δ is the regularised incomplete beta function."""
    gun = SprayGun(beta=beta)
    frac = pattern_fraction(gun, _line(angle, offset)[None, None, :])[0]
    exact = special.betainc(beta + 0.5, beta + 0.5, (offset + 1.0) / 2.0)
    assert frac == pytest.approx(exact, abs=TOL["fraction"])


@pytest.mark.parametrize("wedge", [0.3, 1.0, 2.5])
def test_wedge_fraction_is_its_angle_over_two_pi(wedge: float) -> None:
    gun = SprayGun(beta=1.5)
    c = np.stack([np.array([0.0, -math.sin(0.2), math.cos(0.2)]),  # left of the ray at 0.2
                  np.array([0.0, math.sin(0.2 + wedge), -math.cos(0.2 + wedge)])])
    assert pattern_fraction(gun, c[None])[0] == pytest.approx(wedge / (2 * math.pi),
                                                              abs=TOL["fraction"])


def test_polygon_fraction_matches_a_brute_force_ray_quadrature() -> None:
    gun = SprayGun(beta=1.5, beta_minor=2.5, half_angle_minor=math.radians(20.0))
    t1, t2, w = pattern_quadrature(gun, 300)
    s1 = t1 / math.tan(gun.half_angle)
    s2 = t2 / math.tan(gun.half_angle2)
    rng = np.random.default_rng(7)
    c = rng.normal(size=(20, 4, 3))
    c[:, :, 0] = np.abs(c[:, :, 0]) * 0.6
    frac = pattern_fraction(gun, c)
    inside = np.all(c[:, :, None, 0] + c[:, :, None, 1] * s1 + c[:, :, None, 2] * s2 >= 0,
                    axis=1)
    np.testing.assert_allclose(frac, inside.astype(float) @ w, atol=TOL["fraction_brute"])
    assert np.ptp(frac) > 0.2  # the polygons really cut the pattern


def test_fraction_of_disjoint_or_containing_polygons() -> None:
    gun = SprayGun()
    contains = np.array([[[2.0, 1.0, 0.0], [2.0, 0.0, -1.0]]])
    misses = np.array([[[-2.0, 1.0, 0.0]]])
    assert pattern_fraction(gun, contains)[0] == 1.0
    assert pattern_fraction(gun, misses)[0] == 0.0


@pytest.mark.parametrize("b", [1.0, 1.5, 2.0, 3.0, 2.7])
def test_closed_form_symmetric_beta_cdfs_match_betainc(b: float) -> None:
    v = np.linspace(-1.0, 1.0, 41)
    np.testing.assert_allclose(_symmetric_beta_cdf(b, v),
                               special.betainc(b, b, 0.5 * (v + 1.0)), atol=1e-14)
