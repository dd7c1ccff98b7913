"""Sampled surfaces: exact tiling, regions, validation, parametric and triangulated shapes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.parts.surface import parametric_surface, triangulated_surface

TOL = {"exact": 1e-12, "midpoint_area": 1e-5}


def test_plate_cells_tile_part_and_margin_exactly() -> None:
    plate = RectangularPlate(size_u=0.5, size_v=0.3, resolution=0.007, margin=0.05,
                             edge_band=0.04)
    s = plate.samples()
    u0, u1, v0, v1 = plate.sampled_extent
    assert s.part_area == pytest.approx(0.5 * 0.3, rel=TOL["exact"])
    assert s.weights.sum() == pytest.approx((u1 - u0) * (v1 - v0), rel=TOL["exact"])
    assert u0 <= -0.05 and v1 >= 0.35  # margin rounded up to whole cells
    c = np.asarray(s.coords)
    inner = s.interior
    assert np.all((c[inner, 0] > 0.04) & (c[inner, 0] < 0.46))
    assert np.all(s.on_part[inner])
    np.testing.assert_allclose(s.normals, np.tile(plate.normal, (s.n_samples, 1)))


def test_plate_in_a_tilted_frame_maps_points_by_its_edges() -> None:
    eu = (0.0, math.cos(0.4), math.sin(0.4))
    ev = (-1.0, 0.0, 0.0)
    plate = RectangularPlate(origin=(1.0, 2.0, 0.5), edge_u=eu, edge_v=ev, size_u=0.2,
                             size_v=0.1, resolution=0.05, margin=0.0, edge_band=0.0)
    s = plate.samples()
    np.testing.assert_allclose(plate.normal, np.cross(eu, ev), atol=TOL["exact"])
    rel = s.points - np.array([1.0, 2.0, 0.5])
    np.testing.assert_allclose(rel @ plate.normal, 0.0, atol=TOL["exact"])
    np.testing.assert_allclose(rel @ np.array(eu), np.asarray(s.coords)[:, 0],
                               atol=TOL["exact"])


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"edge_u": (1.0, 1.0, 0.0)}, "edge_u: must be a unit vector"),
    ({"edge_v": (1.0, 0.0, 0.0)}, "edge_v: must be ⊥ edge_u"),
    ({"size_u": 0.0}, "size_u: must be a finite number > 0"),
    ({"resolution": -0.002}, "resolution"),
    ({"margin": -0.1}, r"margin: must be a finite number >= 0"),
    ({"edge_band": 0.2}, "leaves no interior"),
    ({"resolution": 1e-6}, "more than 20000 cells"),
    ({"origin": (0.0, 0.0)}, "origin: must be 3 finite numbers"),
])
def test_bad_plates_are_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        RectangularPlate(**kwargs)


def test_parametric_cylinder_area_and_normals() -> None:
    rho = 0.3

    def cyl(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.stack([rho * np.cos(u), rho * np.sin(u), v], axis=-1)

    s = parametric_surface(cyl, (-1.0, 1.0), (0.0, 0.5), 200, 50, part=(-0.5, 0.5, 0.1, 0.4),
                           flip_normals=True)
    # The midpoint rule on an exactly cylindrical grid gets the area to rounding.
    assert s.weights.sum() == pytest.approx(rho * 2.0 * 0.5, rel=TOL["midpoint_area"])
    assert s.part_area == pytest.approx(rho * 1.0 * 0.3, rel=TOL["midpoint_area"])
    # flipped normals point to the axis (the inside)
    radial = s.points[:, :2] / np.linalg.norm(s.points[:, :2], axis=1)[:, None]
    np.testing.assert_allclose(np.einsum("ij,ij->i", s.normals[:, :2], radial), -1.0,
                               atol=1e-8)


def test_triangulated_square_has_its_area_and_winding_normal() -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    s = triangulated_surface(v, f)
    assert s.part_area == pytest.approx(1.0, rel=TOL["exact"])
    np.testing.assert_allclose(s.normals, [[0, 0, 1], [0, 0, 1]], atol=TOL["exact"])
    with pytest.raises(InputError, match="missing vertex"):
        triangulated_surface(v, np.array([[0, 1, 7]]))
    with pytest.raises(InputError, match="degenerate"):
        triangulated_surface(v, np.array([[0, 1, 1]]))
