"""The cylinder panel (models/parts/cylinder.py): coordinates, normals, samples, errors."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.parts.cylinder import CylinderPanel, seed_cylinder
from spraybench.models.parts.plate import seed_plate


def test_point_and_local_round_trip() -> None:
    cyl = seed_cylinder()
    rng = np.random.default_rng(0)
    u, v, h = rng.uniform(0, 0.5, 50), rng.uniform(0, 0.3, 50), rng.uniform(0, 0.3, 50)
    np.testing.assert_allclose(cyl.to_local(cyl.point(u, v, h)), np.c_[u, v, h], atol=1e-12)


def test_casadi_local_equals_numpy() -> None:
    cyl = seed_cylinder()
    p = ca.SX.sym("p", 3)
    f = ca.Function("f", [p], list(cyl.local_expr(p)))
    x = cyl.point(0.1, 0.2, 0.15)
    u, v, h, n = (np.asarray(a).ravel() for a in f(x))
    np.testing.assert_allclose(np.r_[u, v, h], cyl.to_local(x)[0], atol=1e-12)
    np.testing.assert_allclose(n, cyl.outward_normal(0.2), atol=1e-12)


def test_centre_matches_the_seed_plate() -> None:
    cyl, plate = seed_cylinder(), seed_plate()
    np.testing.assert_allclose(cyl.point(0.25, 0.15), plate.center, atol=1e-12)
    np.testing.assert_allclose(cyl.outward_normal(0.15), plate.normal, atol=1e-12)


def test_samples_area_and_normals() -> None:
    cyl = seed_cylinder(resolution=0.01)
    s = cyl.samples()
    # the part's area is its length times its arc length (midpoint rule of |r_u × r_v|)
    assert abs(s.part_area - cyl.size_u * cyl.size_v) < 1e-9
    local = cyl.to_local(s.points)
    np.testing.assert_allclose(s.normals, cyl.outward_normal(local[:, 1]), atol=1e-6)
    np.testing.assert_allclose(local[:, 2], 0.0, atol=1e-12)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"radius": 0.1}, "circumference"),
    ({"normal": (1.0, 0.0, 0.0)}, "normal"),
    ({"radius": -1.0}, "radius"),
    ({"edge_band": 0.2}, "edge_band"),
])
def test_bad_cylinder(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        CylinderPanel(**kwargs)
