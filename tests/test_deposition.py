"""Film integration: closed-form pass profile, mass balance, 1/speed, standoff and tilt."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import coat_plate, coat_surface
from spraybench.models.paint.deposition import (
    default_max_step,
    emitted_volume,
    film_thickness,
    plane_capture_fractions,
)
from spraybench.models.paint.gun import SprayGun, pass_profile
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.raster import RasterSpec, ideal_raster, raster_history
from spraybench.models.paint.rate import rate_matrix
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.parts.surface import (
    SurfaceSamples,
    parametric_surface,
    triangulated_surface,
)

# Tolerances (relative unless said otherwise), with their justification.
TOL = {
    # Pass profile: the trapezoid time integration dominates; its error falls like
    # step^(β+½) (the smoothness of the pattern rim). Measured at R/400 (R/1000 for the
    # uniform disc, whose rim is a jump and makes it first order), with a 5-10x margin.
    "profile_b1": 2e-3,
    "profile_b1.5": 2e-4,
    "profile_b2": 1e-5,
    "profile_b3": 1e-7,
    "culling": 1e-12,  # culling must not change a single contribution
    "full_capture_smooth": 2e-7,  # β = 3 on a 4 mm grid: rim error ~ h^(β+½)
    "full_capture_parabolic": 5e-5,  # β = 1.5: √-type rim, error ~ h^1.5
    "geometry": 2e-4,  # scaling laws of the point source, 2 mm cells, default time step
    "ray_budget": 3e-5,  # β = 1.5, 2 mm grid, exact ray budget: surface quadrature error
    "speed": 1e-12,  # film ∝ 1/speed is exact in the discretisation
    "curved": 1e-4,  # β = 3 on a 400 x 200 cylinder grid
}


def single_pass(gun: SprayGun, *, speed: float = 0.5, standoff: float | None = None,
                roll: float = 0.0, length: float = 0.8) -> GunHistory:
    """A straight pass along +x over y = 0 with the gun tilted by ``roll`` about x."""
    h = gun.standoff if standoff is None else standoff
    t = np.array([0.0, length / speed])
    p = np.array([[-length / 2, 0.0, h], [length / 2, 0.0, h]])
    a = np.tile([0.0, math.sin(roll), -math.cos(roll)], (2, 1))
    e1 = np.tile([0.0, math.cos(roll), math.sin(roll)], (2, 1))
    return GunHistory(times=t, nozzle_positions=p, axes=a, pattern_axes=e1)


def cross_section(gun: SprayGun, hist: GunHistory, *, cell: float = 0.002,
                  max_step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Film along the line x = 0 across the pass (a 1-cell-wide strip plate)."""
    plate = RectangularPlate(origin=(-cell / 2, -0.25, 0.0), size_u=cell, size_v=0.5,
                             resolution=cell, margin=0.0, edge_band=0.0)
    surf = plate.samples()
    step = default_max_step(gun) if max_step is None else max_step
    film = film_thickness(hist.resampled(step, reach=gun.standoff), surf, gun)
    return surf.points[:, 1], film


@pytest.mark.parametrize(("beta", "step_div", "tol"), [
    (1.0, 1000, TOL["profile_b1"]),
    (1.5, 400, TOL["profile_b1.5"]),
    (2.0, 400, TOL["profile_b2"]),
    (3.0, 400, TOL["profile_b3"]),
])
def test_moving_gun_profile_is_the_closed_form(beta: float, step_div: int, tol: float) -> None:
    """The 2-D integral of a straight pass is ∝ (1 − y²/R²)^(β−½), with the right scale."""
    gun = SprayGun(beta=beta)
    y, film = cross_section(gun, single_pass(gun), max_step=gun.radius / step_div)
    shape = np.clip(1.0 - (y / gun.radius) ** 2, 0.0, None) ** (beta - 0.5)
    scale = float(film @ shape / (shape @ shape))  # least-squares scale: "up to scale"
    assert np.abs(film / scale - shape).max() < tol
    # …and the scale is the one the flow rate implies.
    exact = pass_profile(gun, y, 0.5)
    assert np.abs(film - exact).max() / exact.max() < tol


def test_elliptical_pass_profile_follows_the_major_axis_exponent() -> None:
    fan = SprayGun(beta=2.0, beta_minor=4.0, half_angle_minor=math.radians(12.0))
    y, film = cross_section(fan, single_pass(fan), max_step=fan.radius2 / 400)
    exact = pass_profile(fan, y, 0.5)
    assert np.abs(film - exact).max() / exact.max() < TOL["profile_b2"]


def test_culling_changes_nothing() -> None:
    rng = np.random.default_rng(11)
    gun = SprayGun(beta=1.7)
    n = 3000
    pts = np.column_stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n),
                           rng.uniform(-0.02, 0.02, n)])
    nrm = np.tile([0.0, 0.0, 1.0], (n, 1))
    surf = SurfaceSamples(points=pts, normals=nrm, weights=np.full(n, 1e-4),
                          on_part=np.ones(n, bool), interior=np.ones(n, bool))
    m = 150
    ang = rng.uniform(-0.4, 0.4, (m, 2))
    axes = np.column_stack([np.sin(ang[:, 0]), np.sin(ang[:, 1]),
                            -np.sqrt(1 - np.sin(ang[:, 0]) ** 2 - np.sin(ang[:, 1]) ** 2)])
    hist = GunHistory(times=np.linspace(0, 1, m),
                      nozzle_positions=np.column_stack([rng.uniform(-0.3, 0.3, (m, 2)),
                                                        rng.uniform(0.15, 0.3, m)]),
                      axes=axes)
    brute = rate_matrix(gun, pts, nrm, hist.nozzle_positions, hist.axes) @ hist.time_weights()
    np.testing.assert_allclose(film_thickness(hist, surf, gun), brute, rtol=TOL["culling"],
                               atol=1e-20)
    assert np.count_nonzero(brute) > n // 2


@pytest.mark.parametrize(("beta", "tol"), [(3.0, TOL["full_capture_smooth"]),
                                           (1.5, TOL["full_capture_parabolic"])])
def test_mass_balance_with_full_capture(beta: float, tol: float) -> None:
    """A margin wide enough to catch every ray: deposited (part + margin) = emitted."""
    gun = SprayGun(beta=beta)
    plate = RectangularPlate(size_u=0.3, size_v=0.2, resolution=0.004, margin=0.3,
                             edge_band=0.02)
    spec = RasterSpec(n_passes=2, overlap=0.3, run_out=0.05)
    res = coat_plate(raster_history(plate, gun, spec), plate, gun)
    b = res.metrics.budget
    assert b.beyond == pytest.approx(0.0, abs=1e-14)  # the ray budget agrees: nothing missed
    assert abs((b.on_part + b.on_margin) / b.emitted - 1.0) < tol


def test_mass_balance_closes_with_the_ray_budget() -> None:
    """Finite margin: part + margin (surface quadrature) + beyond (ray budget) = emitted."""
    gun = SprayGun()
    plate = RectangularPlate(resolution=0.002)
    res = coat_plate(ideal_raster(plate, gun), plate, gun)
    b = res.metrics.budget
    assert b.beyond is not None and b.beyond / b.emitted > 0.1  # a real test: paint escapes
    assert abs(res.metrics.budget.mass_balance_residual) < TOL["ray_budget"]
    assert res.metrics.overspray_fraction + res.metrics.transfer_efficiency == pytest.approx(
        1.0, abs=1e-15)


def test_ray_budget_of_a_perpendicular_gun_over_a_corner_is_a_quarter() -> None:
    gun = SprayGun(beta=2.0)
    plate = RectangularPlate(size_u=0.5, size_v=0.5, margin=0.0, edge_band=0.0)
    p = np.array([[0.0, 0.0, 0.2], [0.25, 0.0, 0.2], [0.25, 0.25, 0.2]])
    hist = GunHistory(times=[0.0, 1.0, 2.0], nozzle_positions=p,
                      axes=np.tile([0.0, 0.0, -1.0], (3, 1)))
    on_part, on_sampled = plane_capture_fractions(hist, plate, gun)
    np.testing.assert_allclose(on_part, [0.25, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(on_sampled, on_part, atol=1e-15)


def test_film_scales_as_one_over_speed() -> None:
    gun = SprayGun()
    plate = RectangularPlate(resolution=0.01)
    slow = coat_plate(ideal_raster(plate, gun, speed=0.25), plate, gun)
    fast = coat_plate(ideal_raster(plate, gun, speed=0.75), plate, gun)
    np.testing.assert_allclose(fast.thickness * 3.0, slow.thickness, rtol=TOL["speed"],
                               atol=1e-18)
    assert fast.metrics.part.cv == pytest.approx(slow.metrics.part.cv, rel=1e-9)


def test_standoff_widens_the_pass_and_thins_its_centre() -> None:
    gun = SprayGun(beta=2.0)
    _, near = cross_section(gun, single_pass(gun, standoff=0.2))
    _, far = cross_section(gun, single_pass(gun, standoff=0.25))
    # Point source: the centre film falls as 1/h, the width grows as h, the paint stays.
    assert far.max() / near.max() == pytest.approx(0.2 / 0.25, rel=TOL["geometry"])
    assert np.count_nonzero(far) > np.count_nonzero(near)
    assert far.sum() == pytest.approx(near.sum(), rel=TOL["geometry"])


def test_a_rolled_gun_shifts_and_skews_the_film() -> None:
    gun = SprayGun(beta=2.0)
    y, flat = cross_section(gun, single_pass(gun))
    _, rolled = cross_section(gun, single_pass(gun, roll=math.radians(15.0)))
    centroid = (rolled @ y) / rolled.sum()
    assert centroid > 0.5 * 0.2 * math.tan(math.radians(15.0))
    assert rolled.sum() == pytest.approx(flat.sum(), rel=TOL["geometry"])  # paint per length
    assert rolled.max() < flat.max()  # spread over a longer, oblique footprint


def test_time_step_convergence_of_the_default() -> None:
    gun = SprayGun()
    hist = single_pass(gun)
    _, coarse = cross_section(gun, hist)
    _, fine = cross_section(gun, hist, max_step=default_max_step(gun) / 4)
    assert np.abs(coarse - fine).max() / fine.max() < 5e-4


def test_curved_surface_catches_all_the_paint() -> None:
    """A gun on the axis of a cylinder aiming outwards: every ray hits the inside wall."""
    gun = SprayGun(beta=3.0)
    rho = 0.25

    def cyl(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.stack([rho * np.cos(u), rho * np.sin(u), v], axis=-1)

    surf = parametric_surface(cyl, (-1.2, 1.2), (-0.35, 0.35), 400, 200,
                              part=(-0.4, 0.4, -0.1, 0.1), flip_normals=True)
    hist = GunHistory(times=[0.0, 0.5], nozzle_positions=[[0.01, 0.0, -0.02], [0.03, 0, 0.02]],
                      axes=[[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    res = coat_surface(hist, surf, gun)
    b = res.metrics.budget
    assert abs((b.on_part + b.on_margin) / b.emitted - 1.0) < TOL["curved"]
    assert 0.0 < res.metrics.transfer_efficiency < 1.0
    assert b.mass_balance_residual is None  # no ray budget for general surfaces


def test_triangulated_plate_agrees_with_the_grid_plate() -> None:
    gun = SprayGun(beta=2.0)
    plate = RectangularPlate(size_u=0.3, size_v=0.2, resolution=0.005, margin=0.0,
                             edge_band=0.0)
    n_u, n_v = 60, 40
    u, v = np.meshgrid(np.linspace(0, 0.3, n_u + 1), np.linspace(0, 0.2, n_v + 1))
    verts = np.column_stack([u.ravel(), v.ravel(), np.zeros(u.size)])
    idx = np.arange(u.size).reshape(u.shape)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([a, c, d], -1).reshape(-1, 3)])
    mesh = triangulated_surface(verts, faces)
    hist = ideal_raster(plate, gun, n_passes=2, overlap=0.3)
    grid = coat_surface(hist, plate.samples(), gun).metrics
    tri = coat_surface(hist, mesh, gun).metrics
    assert tri.budget.on_part == pytest.approx(grid.budget.on_part, rel=2e-3)
    assert tri.part.mean == pytest.approx(grid.part.mean, rel=2e-3)


def test_emitted_volume_and_elliptical_guard() -> None:
    gun = SprayGun()
    hist = single_pass(gun)
    assert emitted_volume(hist, gun) == pytest.approx(gun.flow_rate * 1.6, rel=1e-12)
    fan = SprayGun(half_angle_minor=math.radians(10.0))
    bare = GunHistory(times=hist.times, nozzle_positions=hist.nozzle_positions, axes=hist.axes)
    with pytest.raises(InputError, match="pattern_axes"):
        film_thickness(bare, RectangularPlate(resolution=0.05).samples(), fan)
