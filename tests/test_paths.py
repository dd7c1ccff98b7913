"""Space curves and paint paths: Frenet frames, arc lengths, AD derivatives, polylines."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paths.curves import FixedHand, FrenetHand, SpaceCurve
from spraybench.models.paths.paint_path import CurvePath
from spraybench.models.paths.polyline import PolylinePath
from spraybench.models.paths.seed_curves import (
    SEED_HELIX_HEIGHT,
    SEED_HELIX_RANGE,
    line_hand,
    seed_helix,
    seed_line,
    seed_parabola,
)
from tests.tolerances import PATH_FD_ATOL, PATH_FD_STEP, QUAD_ATOL, ROUNDOFF_ATOL

A = SEED_HELIX_HEIGHT


def twisted_cubic() -> CurvePath:
    """A generic curve with non-constant curvature and torsion (closed forms below)."""
    u = ca.SX.sym("u")
    return CurvePath(SpaceCurve("cubic", u, ca.vertcat(u, u ** 2, u ** 3), (0.2, 1.0)),
                     FrenetHand(1.0))


# ----------------------------------------------------------------------------- numbers

def test_arc_lengths_match_closed_forms() -> None:
    helix = math.sqrt(2 + A * A) * (math.exp(math.pi / 4) - math.exp(math.pi / 12))
    w = 2.4
    parabola = (w * math.sqrt(1 + w * w) + math.asinh(w)) / 4
    line = math.dist((1, 1.54, 0), (0.1, 2.2, 0.56))
    for path, exact, printed in ((seed_helix(), helix, 1.36551),
                                 (seed_parabola(), parabola, 1.96236),
                                 (seed_line(), line, 1.24868)):
        assert path.length == pytest.approx(exact, abs=QUAD_ATOL)
        assert round(path.length, 5) == printed
        assert path.curve.length_error < QUAD_ATOL


def test_line_direction_cosines_and_hand_frame() -> None:
    """Erratum 2: the line's direction cosines, z = 0.44847 s; the seed's α = 40° columns."""
    line = seed_line()
    fr = line.curve.frenet(np.array([0.0, 0.5, 1.0]))
    # the seed truncates (0.528558 is printed 0.52855)
    np.testing.assert_allclose(fr.T, np.tile([-0.72076, 0.52855, 0.44847], (3, 1)), atol=1e-5)
    assert np.all(fr.kappa == 0) and np.all(np.isnan(fr.N)) and np.all(np.isnan(fr.torsion))
    k = line.kinematics(np.array([0.3]), 0.3)
    np.testing.assert_allclose(k.p[0], np.array([1, 1.54, 0]) + 0.3 * fr.T[0], atol=1e-15)
    np.testing.assert_allclose(k.t[0], [-1, 0, 0], atol=0)
    np.testing.assert_allclose(k.b[0], [0, 0.76604, 0.64279], atol=5e-6)
    np.testing.assert_allclose(k.n[0], [0, 0.64279, -0.76604], atol=5e-6)
    assert np.all(k.omega_s == 0)
    assert line_hand(40.0) == line.hand


def test_helix_curvature_and_torsion_closed_forms() -> None:
    """(7.13): κ = √2/((2 + 0.577²) eᵘ); torsion 0.577/((2 + 0.577²) eᵘ); (7.14) normal."""
    u = np.linspace(*SEED_HELIX_RANGE, 41)
    fr = seed_helix().curve.frenet(u)
    np.testing.assert_allclose(fr.kappa, math.sqrt(2) / ((2 + A * A) * np.exp(u)),
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(fr.torsion, A / ((2 + A * A) * np.exp(u)), atol=ROUNDOFF_ATOL)
    c, s = np.cos(u), np.sin(u)
    np.testing.assert_allclose(fr.N, np.stack([-(s + c), c - s, 0 * u], 1) / math.sqrt(2),
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(fr.speed, math.sqrt(2 + A * A) * np.exp(u), atol=1e-14)


def test_parabola_curvature_matches_seed_726() -> None:
    u = np.linspace(0.1, 1.3, 41)
    fr = seed_parabola().curve.frenet(u)
    g = u * u - 1.4 * u + 0.5525
    seed = np.sqrt((0.25 * u - 0.175) ** 2 + 0.0625 ** 2) / (4 * g * g)
    np.testing.assert_allclose(fr.kappa, seed, atol=1e-13)
    np.testing.assert_allclose(fr.torsion, 0.0, atol=ROUNDOFF_ATOL)


def test_twisted_cubic_closed_forms() -> None:
    u = np.linspace(0.2, 1.0, 17)
    fr = twisted_cubic().curve.frenet(u)
    num = 1 + 9 * u ** 2 + 9 * u ** 4  # |r' × r''|² / 4
    np.testing.assert_allclose(fr.kappa, 2 * np.sqrt(num) / (1 + 4 * u ** 2 + 9 * u ** 4) ** 1.5,
                               atol=1e-13)
    np.testing.assert_allclose(fr.torsion, 3 / num, atol=1e-13)


# ----------------------------------------------------------------------------- frames

@pytest.mark.parametrize("make", [seed_helix, seed_parabola, twisted_cubic,
                                  lambda: seed_parabola(20.0)])
def test_frenet_and_hand_frames_orthonormal_right_handed(make, rng) -> None:
    path = make()
    u = rng.uniform(path.curve.u_min, path.curve.u_max, 25)
    fr = path.curve.frenet(u)
    R = np.stack([fr.T, fr.N, fr.B], axis=2)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.tile(np.eye(3), (25, 1, 1)),
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=ROUNDOFF_ATOL)
    k = path.kinematics(path.s_of_u(u), 0.3)
    H = np.stack([k.t, k.b, k.n], axis=2)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", H, H), np.tile(np.eye(3), (25, 1, 1)),
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(np.linalg.det(H), 1.0, atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(k.b, np.cross(k.n, k.t), atol=ROUNDOFF_ATOL)


def test_hand_rules_of_the_seed() -> None:
    """Helix: n = −N (outward, 7.15), b = B; parabola: n = +N, b = −B; tilt turns n about T."""
    h = seed_helix()
    s = np.linspace(0, h.length, 9)
    k = h.kinematics(s, 0.3)
    fr = h.curve.frenet(k.u)
    np.testing.assert_allclose(k.n, -fr.N, atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(k.b, fr.B, atol=ROUNDOFF_ATOL)
    radial = np.stack([np.cos(k.u), np.sin(k.u), 0 * k.u], 1)
    assert np.all(np.sum(k.n * radial, axis=1) > 0.7)  # outward, 45° off radial
    p = seed_parabola()
    kp = p.kinematics(np.linspace(0, p.length, 9), 0.3)
    frp = p.curve.frenet(kp.u)
    np.testing.assert_allclose(kp.n, frp.N, atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(kp.b, -frp.B, atol=ROUNDOFF_ATOL)
    kt = seed_parabola(20.0).kinematics(np.linspace(0, p.length, 9), 0.3)
    np.testing.assert_allclose(np.sum(kt.n * kp.n, axis=1), math.cos(math.radians(20)),
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(kt.n[:, 2], math.sin(math.radians(20)), atol=ROUNDOFF_ATOL)


# ----------------------------------------------------------------------------- derivatives

def _fd_frames(path: CurvePath, s: np.ndarray, lever: float, h: float = PATH_FD_STEP):
    kp, km, k0 = (path.kinematics(s + d, lever) for d in (h, -h, 0.0))
    return kp, km, k0, h


@pytest.mark.parametrize("make", [seed_helix, seed_parabola, seed_line, twisted_cubic])
def test_path_derivatives_against_finite_differences(make) -> None:
    """Tangent, wrist derivatives and the frame's angular velocity vs central differences."""
    path = make()
    s = np.linspace(0.05, path.length - 0.05, 7)
    kp, km, k0, h = _fd_frames(path, s, 0.3)
    np.testing.assert_allclose(k0.tangent, (kp.p - km.p) / (2 * h), atol=PATH_FD_ATOL)
    np.testing.assert_allclose(k0.wrist_s, (kp.wrist - km.wrist) / (2 * h), atol=PATH_FD_ATOL)
    np.testing.assert_allclose(k0.wrist_ss, (kp.wrist_s - km.wrist_s) / (2 * h),
                               atol=PATH_FD_ATOL)
    np.testing.assert_allclose(k0.omega_ss, (kp.omega_s - km.omega_s) / (2 * h),
                               atol=PATH_FD_ATOL)
    Rp, Rm, R0 = (np.stack([k.t, k.b, k.n], axis=2) for k in (kp, km, k0))
    W = np.einsum("nij,nkj->nik", (Rp - Rm) / (2 * h), R0)  # dR/ds Rᵀ = [ω_s]×
    omega_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    np.testing.assert_allclose(k0.omega_s, omega_fd, atol=PATH_FD_ATOL)


@pytest.mark.parametrize("make", [seed_helix, seed_parabola, twisted_cubic,
                                  lambda: seed_parabola(20.0)])
def test_angular_velocity_is_the_darboux_vector(make) -> None:
    """For a Frenet hand frame ω/S = τ T + κ B; the wrist moves with it: P_w' = T − lever n'."""
    path = make()
    k = path.kinematics(np.linspace(0, path.length, 11), 0.3)
    fr = path.curve.frenet(k.u)
    np.testing.assert_allclose(k.omega_s, fr.torsion[:, None] * fr.T + fr.kappa[:, None] * fr.B,
                               atol=ROUNDOFF_ATOL)
    np.testing.assert_allclose(k.wrist_s, k.tangent - 0.3 * np.cross(k.omega_s, k.n),
                               atol=ROUNDOFF_ATOL)


def test_arc_length_inverse(rng) -> None:
    for path in (seed_helix(), seed_parabola(), twisted_cubic()):
        s = np.sort(rng.uniform(0, path.length, 50))
        u = path.u_of_s(s)
        np.testing.assert_allclose(path.s_of_u(u), s, atol=1e-13)
        assert np.all(np.diff(u) > 0)
        assert path.u_of_s(0.0)[0] == pytest.approx(path.curve.u_min, abs=1e-15)
        assert path.u_of_s(path.length)[0] == pytest.approx(path.curve.u_max, abs=1e-14)
    with pytest.raises(InputError, match="arc length must lie in"):
        seed_helix().frame(np.array([2.0]))


def test_casadi_frame_matches_the_numeric_frame() -> None:
    for path in (seed_helix(), seed_line(), seed_parabola(20.0)):
        cf = path.casadi_frame()
        assert (cf.u_min, cf.u_max) == (path.curve.u_min, path.curve.u_max)
        assert cf.function.name_out() == ["p", "t", "n", "ds_du"]
        for s in (0.0, 0.4, path.length):
            u = float(path.u_of_s(s)[0])
            p, t, n, dsdu = (np.array(x).ravel() for x in cf.function(u))
            fr = path.frame(s)
            np.testing.assert_allclose(p, fr.p[0], atol=1e-14)
            np.testing.assert_allclose(t, fr.t[0], atol=1e-14)
            np.testing.assert_allclose(n, fr.n[0], atol=1e-14)
            assert dsdu[0] == pytest.approx(path.curve.speed(u)[0], rel=1e-14)
        # usable symbolically: an OCP differentiates through it
        us = ca.SX.sym("u")
        J = ca.jacobian(cf.function(us)[0], us)
        np.testing.assert_allclose(np.array(ca.Function("J", [us], [J])(cf.u_min)).ravel(),
                                   path.curve.frenet(cf.u_min).T[0]
                                   * path.curve.speed(cf.u_min)[0], atol=1e-13)


# ----------------------------------------------------------------------------- polylines

def test_polyline_path() -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 0.5, 0]], dtype=float)
    pl = PolylinePath("L", v, (0, 0, -1), (-1, 0, 0))
    assert pl.length == pytest.approx(1.5)
    assert not pl.smooth
    fr = pl.frame(np.array([0.0, 0.5, 1.0, 1.25, 1.5]))
    np.testing.assert_allclose(fr.p, [[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1, 0.25, 0],
                                      [1, 0.5, 0]], atol=1e-15)
    np.testing.assert_allclose(fr.t, np.tile([-1, 0, 0], (5, 1)))
    np.testing.assert_allclose(pl.direction(np.array([0.5, 1.25])), [[1, 0, 0], [0, 1, 0]])
    cf = pl.casadi_frame()
    p, t, n, dsdu = (np.array(x).ravel() for x in cf.function(1.25))
    np.testing.assert_allclose(p, [1, 0.25, 0], atol=1e-15)
    np.testing.assert_allclose(t, [-1, 0, 0])
    np.testing.assert_allclose(n, [0, 0, -1])
    assert (cf.u_min, cf.u_max) == (0.0, 1.5) and dsdu[0] == 1.0
    free = PolylinePath("F", v, (0, 0, -1))
    np.testing.assert_allclose(free.frame(np.array([1.25])).t, [[0, 1, 0]])
    np.testing.assert_allclose(np.array(free.casadi_frame().function(0.3)[1]).ravel(), [1, 0, 0])


@pytest.mark.parametrize(("build", "match"), [
    (lambda: PolylinePath("x", np.zeros((1, 3)), (0, 0, 1)), "M >= 2"),
    (lambda: PolylinePath("x", np.array([[0, 0, 0], [0, 0, 0.0]]), (0, 0, 1)), "coincide"),
    (lambda: PolylinePath("x", np.array([[0, 0, 0], [0, 0, 1.0]]), (0, 0, 1)), "not orthogonal"),
    (lambda: PolylinePath("x", np.array([[0, 0, 0], [1, 0, 0.0]]), (0, 0, 2)), "unit vector"),
    (lambda: FixedHand((1, 0, 0), (0.6, 0.8, 0)), "orthogonal"),
    (lambda: FrenetHand(2.0), "must be \\+1 or -1"),
    (lambda: FrenetHand(1.0, 2.0), "tilt"),
    (lambda: SpaceCurve("c", ca.SX.sym("u"), ca.vertcat(1, 2), (0, 1)), "\\(3, 1\\)"),
    (lambda: SpaceCurve("c", ca.SX.sym("u"), ca.vertcat(1, 2, ca.SX.sym("v")), (0, 1)),
     "free symbols"),
    (lambda: SpaceCurve("c", ca.SX.sym("u"), ca.vertcat(1, 2, 3), (1, 0)), "u_min < u_max"),
])
def test_bad_paths(build, match) -> None:
    with pytest.raises(InputError, match=match):
        build()


def test_irregular_curve_is_rejected() -> None:
    u = ca.SX.sym("u")
    with pytest.raises(InputError, match="regular"):
        SpaceCurve("cusp", u, ca.vertcat(u ** 2, u ** 3, 0), (-1.0, 1.0))
