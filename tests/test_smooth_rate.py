"""The smooth deposition rate (models/paint/smooth.py): exact limit, backends, derivatives."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.rate import rate_matrix
from spraybench.models.paint.smooth import CASADI, smooth_film, smooth_rate
from spraybench.models.parts.plate import RectangularPlate

GUN = SprayGun()


def _pose(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    p = np.array([*rng.uniform(-0.03, 0.03, 2), rng.uniform(0.17, 0.23)])
    a = np.array([*rng.uniform(-0.1, 0.1, 2), -1.0])
    return p, a / np.linalg.norm(a)


@pytest.fixture
def points() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    X = np.c_[rng.uniform(-0.25, 0.25, (400, 2)), rng.uniform(-0.01, 0.01, 400)]
    return X, np.tile([0.0, 0.0, 1.0], (400, 1))


def test_small_softness_is_the_exact_rate(points: tuple[np.ndarray, np.ndarray]) -> None:
    X, N = points
    rng = np.random.default_rng(2)
    for _ in range(5):
        p, a = _pose(rng)
        exact = rate_matrix(GUN, X, N, p[None], a[None])[:, 0]
        smooth = smooth_rate(GUN, X, N, p, a, softness=1e-7)
        assert np.max(np.abs(smooth - exact)) <= 1e-10 * exact.max()


def test_softness_error_shrinks_and_stays_at_the_rim(points: tuple[np.ndarray, np.ndarray]
                                                     ) -> None:
    X, N = points
    p, a = np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, -1.0])
    exact = rate_matrix(GUN, X, N, p[None], a[None])[:, 0]
    errs = [np.max(np.abs(smooth_rate(GUN, X, N, p, a, softness=e) - exact)) / exact.max()
            for e in (1e-2, 1e-3, 1e-4)]
    assert errs[0] > errs[1] > errs[2]
    # away from the rim (rho^2 < 0.8) the relative error is below 1e-3 at the default width
    r2 = np.sum(X[:, :2] ** 2, axis=1) / GUN.radius ** 2
    inner = r2 < 0.8
    s = smooth_rate(GUN, X, N, p, a)
    assert np.max(np.abs(s[inner] / exact[inner] - 1.0)) < 1e-3


def test_casadi_backend_equals_numpy(points: tuple[np.ndarray, np.ndarray]) -> None:
    X, N = points
    P, A = ca.SX.sym("p", 3), ca.SX.sym("a", 3)
    f = ca.Function("f", [P, A], [smooth_rate(GUN, X, N, P, A, ops=CASADI)])
    p, a = _pose(np.random.default_rng(3))
    np.testing.assert_allclose(np.asarray(f(p, a)).ravel(), smooth_rate(GUN, X, N, p, a),
                               rtol=1e-12, atol=1e-18)


def test_gradient_matches_finite_differences(points: tuple[np.ndarray, np.ndarray]) -> None:
    """d(Σ w_i q_i)/d(pose) by CasADi's AD against central differences, seeded poses."""
    X, N = points
    rng = np.random.default_rng(4)
    weights = rng.uniform(0.5, 1.5, len(X))
    P, A = ca.SX.sym("p", 3), ca.SX.sym("a", 3)
    s = ca.dot(ca.DM(weights), smooth_rate(GUN, X, N, P, A, ops=CASADI))
    grad = ca.Function("g", [P, A], [ca.gradient(s, ca.vertcat(P, A))])
    val = ca.Function("v", [P, A], [s])
    for _ in range(4):
        p, a = _pose(rng)
        z = np.concatenate([p, a])
        g = np.asarray(grad(p, a)).ravel()
        fd = np.zeros(6)
        for i in range(6):
            e = np.zeros(6)
            e[i] = 1e-6
            fd[i] = (float(val(*np.split(z + e, 2))) - float(val(*np.split(z - e, 2)))) / 2e-6
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-9 * np.abs(fd).max())


def test_smooth_film_matches_the_ordinary_film() -> None:
    """A pass over a plate: the smooth film within 2 % of the peak of the ordinary one."""
    from spraybench.models.paint.coating import coat_surface

    plate = RectangularPlate(size_u=0.3, size_v=0.3, resolution=0.01, margin=0.0,
                             edge_band=0.05)
    surf = plate.samples()
    n = 301
    x = np.linspace(-0.15, 0.45, n)
    hist = GunHistory(times=x / 0.5, nozzle_positions=np.c_[x, np.full(n, 0.15),
                                                            np.full(n, 0.2)],
                      axes=np.tile([0.0, 0.0, -1.0], (n, 1)))
    ordinary = coat_surface(hist, surf, GUN).thickness
    smooth = smooth_film(hist, surf, GUN)
    assert np.max(np.abs(smooth - ordinary)) < 0.02 * ordinary.max()


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"softness": 0.0}, "softness"),
    ({"softness": float("nan")}, "softness"),
])
def test_bad_softness(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        smooth_rate(GUN, np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]),
                    np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, -1.0]), **kwargs)


def test_elliptical_gun_refused() -> None:
    gun = SprayGun(beta_minor=2.0, half_angle_minor=0.3)
    with pytest.raises(InputError, match="circular"):
        smooth_rate(gun, np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]),
                    np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, -1.0]))
