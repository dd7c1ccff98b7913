"""Symbolic gains equal the closed forms: tests of ocp/control/law.py."""

from __future__ import annotations

import math

import casadi as ca
import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad_vec, solve_ivp
from scipy.linalg import expm

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.law import (
    MinEnergyLaw,
    characteristic_polynomial,
    controllability_gramian,
    derive_min_energy_law,
    error_model_matrices,
    gramian_by_quadrature,
    nilpotent_expm,
    verify_gain_constants,
)

# Tolerances, in one place.
REL_ROUNDOFF = 1e-12  # relative, for values computed from the symbolic expressions
LOG_SENS = 1e-12  # |∂ ln(·)/∂ ln T| that counts as "identically zero"
FD_REL = 1e-7  # central finite differences against symbolic derivatives
ODE_TOL = 1e-9  # solve_ivp cross-checks

HORIZONS = np.logspace(-3, 2, 60)


def closed_form(T: float) -> tuple[float, float, float, float]:
    """The seed's (4.9)–(4.12) with erratum 5: kp, kd, zeta, omega_n."""
    return 6.0 / T**2, 4.0 / T, 2.0 / math.sqrt(6.0), math.sqrt(6.0) / T


@pytest.fixture(scope="module")
def symbolic_law():
    return derive_min_energy_law()


@pytest.mark.parametrize("T", HORIZONS)
def test_gains_equal_closed_forms(T):
    law = MinEnergyLaw(T)
    kp, kd, zeta, wn = closed_form(T)
    assert law.kp == pytest.approx(kp, rel=REL_ROUNDOFF)
    assert law.kd == pytest.approx(kd, rel=REL_ROUNDOFF)
    assert law.zeta == pytest.approx(zeta, rel=REL_ROUNDOFF)
    assert law.omega_n == pytest.approx(wn, rel=REL_ROUNDOFF)
    assert law.gains() == (law.kp, law.kd)


@settings(max_examples=40, deadline=None)
@given(T=st.floats(1e-3, 1e3), rho=st.floats(1e-3, 1e3))
def test_gains_over_the_whole_space(T, rho):
    law = MinEnergyLaw(T, rho)
    kp, kd, zeta, wn = closed_form(T)
    assert law.kp == pytest.approx(kp, rel=REL_ROUNDOFF)
    assert law.kd == pytest.approx(kd, rel=REL_ROUNDOFF)
    assert law.zeta == pytest.approx(zeta, rel=REL_ROUNDOFF)
    assert law.omega_n == pytest.approx(wn, rel=REL_ROUNDOFF)


def test_constants_are_T_free_and_rho_drops_out():
    c = verify_gain_constants()
    assert c.kp_T2 == pytest.approx(6.0, rel=REL_ROUNDOFF)
    assert c.kd_T == pytest.approx(4.0, rel=REL_ROUNDOFF)
    assert c.zeta == pytest.approx(2.0 / math.sqrt(6.0), rel=REL_ROUNDOFF)
    assert c.omega_n_T == pytest.approx(math.sqrt(6.0), rel=REL_ROUNDOFF)
    assert c.max_log_sensitivity_T < LOG_SENS
    assert c.max_log_sensitivity_rho < LOG_SENS
    assert c.max_gramian_mismatch < REL_ROUNDOFF
    # The seed's printed 0.82 is a rounding, not the value.
    assert abs(c.zeta - 0.82) > 3e-3


def test_sensitivity_check_can_fail():
    """The log-derivative test is not vacuous: kp itself does depend on T (slope −2)."""
    law = derive_min_energy_law()
    f = ca.Function("f", [law.T, law.rho], [law.T * ca.jacobian(law.kp, law.T) / law.kp])
    assert float(f(0.7, 1.0)) == pytest.approx(-2.0, rel=REL_ROUNDOFF)


@pytest.mark.parametrize("seed", range(5))
def test_symbolic_derivatives_match_finite_differences(symbolic_law, seed):
    rng = np.random.default_rng(seed)
    T0, rho0 = 10 ** rng.uniform(-2, 1), 10 ** rng.uniform(-1, 1)
    law = symbolic_law
    outs = ca.vertcat(law.kp, law.kd, law.zeta, law.omega_n)
    f = ca.Function("f", [law.T, law.rho], [outs, ca.jacobian(outs, law.T)])
    _, d_sym = (np.asarray(v, dtype=float).ravel() for v in f(T0, rho0))
    h = 1e-5 * T0
    d_fd = (np.asarray(f(T0 + h, rho0)[0]).ravel() - np.asarray(f(T0 - h, rho0)[0]).ravel()) / (
        2 * h)
    scale = np.abs(np.asarray(f(T0, rho0)[0]).ravel()) / T0
    assert np.all(np.abs(d_sym - d_fd) <= FD_REL * scale + 1e-12)
    # and against the closed-form derivatives −12/T³, −4/T², 0, −√6/T²
    ref = np.array([-12 / T0**3, -4 / T0**2, 0.0, -math.sqrt(6) / T0**2])
    assert np.all(np.abs(d_sym - ref) <= 1e-10 * scale)


@pytest.mark.parametrize("T", [0.01, 0.3, 1.0, 7.0])
def test_closed_loop_polynomial(symbolic_law, T):
    law = MinEnergyLaw(T)
    poly = ca.Function("p", [symbolic_law.T, symbolic_law.rho],
                       [ca.vertcat(*symbolic_law.polynomial)])
    coeffs = np.asarray(poly(T, 1.0)).ravel()
    np.testing.assert_allclose(coeffs, [1.0, 4.0 / T, 6.0 / T**2], rtol=REL_ROUNDOFF)
    np.testing.assert_allclose(law.closed_loop_polynomial(), coeffs, rtol=REL_ROUNDOFF)
    # the polynomial's roots are the closed-loop eigenvalues
    eig = np.sort_complex(np.linalg.eigvals(law.closed_loop_matrix()))
    np.testing.assert_allclose(np.sort_complex(np.roots(coeffs)), eig, rtol=1e-10)


def test_characteristic_polynomial_matches_numpy():
    rng = np.random.default_rng(3)
    M = rng.normal(size=(4, 4))
    coeffs = [float(ca.evalf(c)) for c in characteristic_polynomial(ca.SX(ca.DM(M)))]
    np.testing.assert_allclose(coeffs, np.poly(M), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("T,rho", [(0.05, 1.0), (1.0, 0.1), (3.0, 20.0)])
def test_gramian_three_ways(T, rho):
    A, B = error_model_matrices()
    W_vl = np.asarray(ca.evalf(controllability_gramian(A, B, T, rho)))
    W_gl = np.asarray(ca.evalf(gramian_by_quadrature(A, B, T, rho)))
    W_num, _ = quad_vec(lambda s: expm(A * s) @ B @ B.T @ expm(A.T * s) / rho, 0.0, T,
                        epsabs=1e-14, epsrel=1e-12)
    W_ref = np.array([[T**3 / 3, T**2 / 2], [T**2 / 2, T]]) / rho
    for W in (W_vl, W_gl, W_num):
        np.testing.assert_allclose(W, W_ref, rtol=1e-10)


def test_gramian_solves_the_lyapunov_ode(symbolic_law):
    """dW/dT = A W + W Aᵀ + B ρ⁻¹ Bᵀ with W(0) = 0, checked on the symbolic W."""
    A, B = error_model_matrices()
    law = symbolic_law
    W = law.gramian
    dW = ca.reshape(ca.jacobian(ca.vec(W), law.T), 2, 2)
    rhs = ca.DM(A) @ W + W @ ca.DM(A).T + ca.DM(B @ B.T) / law.rho
    f = ca.Function("f", [law.T, law.rho], [dW - rhs, W])
    for T, rho in [(0.1, 1.0), (2.0, 5.0)]:
        assert np.abs(np.asarray(f(T, rho)[0])).max() < 1e-12 * max(1.0, T**2)
    assert np.abs(np.asarray(f(0.0, 1.0)[1])).max() == 0.0


def test_nilpotent_expm_matches_scipy():
    rng = np.random.default_rng(0)
    M = np.triu(rng.normal(size=(4, 4)), k=1)
    t = ca.SX.sym("t")
    f = ca.Function("f", [t], [nilpotent_expm(M, t)])
    np.testing.assert_allclose(np.asarray(f(0.7)), expm(0.7 * M), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("M,match", [
    (np.eye(2), "not nilpotent"),
    (np.array([[0.0, 1.0], [-1.0, 0.0]]), "not nilpotent"),
    (np.zeros((2, 3)), "square"),
])
def test_nilpotent_expm_rejects(M, match):
    with pytest.raises(InputError, match=match):
        nilpotent_expm(M, 1.0)


@pytest.mark.parametrize("T,e0,edot0", [(0.5, 1.0, 0.5), (2.0, -0.3, 1.2)])
def test_open_loop_reaches_origin(T, e0, edot0):
    """Integrate ë = −u*(t) independently: the terminal state is 0 and the states agree."""
    A, B = error_model_matrices()
    law = MinEnergyLaw(T)

    def rhs(t, x):
        u, _ = law.open_loop(t, e0, edot0)
        return A @ x + B[:, 0] * u[0]

    ts = np.linspace(0.0, T, 11)
    sol = solve_ivp(rhs, (0.0, T), [e0, edot0], t_eval=ts, rtol=1e-12, atol=1e-12)
    _, x = law.open_loop(ts, e0, edot0)
    scale = abs(e0) + abs(edot0) * T
    np.testing.assert_allclose(sol.y, x, atol=ODE_TOL * scale)
    assert np.abs(x[:, -1]).max() < 1e-12 * scale
    # the feedback at t0 is the open-loop control at t0 (receding-horizon reading)
    u0, _ = law.open_loop(0.0, e0, edot0)
    assert float(law.control(e0, edot0)) == pytest.approx(float(u0[0]), rel=REL_ROUNDOFF)


def _two_point_solution(T: float, e0: float, edot0: float) -> tuple[float, float]:
    """The minimum-energy control u = a + b t of ë = −u from (e0, ė0) to (0, 0) at T.

    Independent of the module: Pontryagin's costate of the double integrator is affine in t,
    so u is; the terminal conditions ė(T) = ė0 − aT − bT²/2 = 0 and
    e(T) = e0 + ė0T − aT²/2 − bT³/6 = 0 are a 2×2 linear system, solved here with NumPy.
    """
    a, b = np.linalg.solve([[T, T**2 / 2], [T**2 / 2, T**3 / 6]], [edot0, e0 + edot0 * T])
    return float(a), float(b)


@pytest.mark.parametrize("T,e0,edot0,rho", [(0.5, 1.0, 0.5, 1.0), (2.0, -0.3, 1.2, 7.0),
                                            (0.01, 0.2, -3.0, 0.1)])
def test_law_is_the_closed_form_two_point_solution(T, e0, edot0, rho):
    """The open loop, the feedback gains and the optimality condition against the 2×2 solve."""
    law = MinEnergyLaw(T, rho)
    a, b = _two_point_solution(T, e0, edot0)
    ts = np.linspace(0.0, T, 13)
    u, x = law.open_loop(ts, e0, edot0)
    u_scale = abs(a) + abs(b) * T
    np.testing.assert_allclose(u, a + b * ts, rtol=0, atol=REL_ROUNDOFF * u_scale)
    e_ref = e0 + edot0 * ts - a * ts**2 / 2 - b * ts**3 / 6
    edot_ref = edot0 - a * ts - b * ts**2 / 2
    np.testing.assert_allclose(x[0], e_ref, rtol=0, atol=REL_ROUNDOFF * (abs(e0) + abs(edot0) * T))
    np.testing.assert_allclose(x[1], edot_ref, rtol=0, atol=REL_ROUNDOFF * u_scale * T)
    # the receding-horizon feedback is u*(0) = a, so (kp, kd) are the a of unit initial errors
    assert float(law.control(e0, edot0)) == pytest.approx(a, rel=REL_ROUNDOFF)
    assert law.kp == pytest.approx(_two_point_solution(T, 1.0, 0.0)[0], rel=REL_ROUNDOFF)
    assert law.kd == pytest.approx(_two_point_solution(T, 0.0, 1.0)[0], rel=REL_ROUNDOFF)
    # optimality without the closed form: a change v of u keeps x(T) iff v ⟂ {1, t} on [0, T]
    # (x(T) depends on ∫v and ∫(T − t)v), and ∫u² is minimal iff u ⟂ every such v; shifted
    # Legendre P2, P3 are such v. 8-point Gauss–Legendre is exact for these polynomials.
    nodes, weights = np.polynomial.legendre.leggauss(8)
    u_gl, _ = law.open_loop(T * (nodes + 1) / 2, e0, edot0)
    for degree in (2, 3):
        v = np.polynomial.legendre.Legendre.basis(degree)(nodes)
        assert abs(weights @ (u_gl * v)) * T / 2 < REL_ROUNDOFF * u_scale * T
    # and the optimal cost ½ρ∫u² against the quadrature of the closed form
    assert 0.5 * rho * T / 2 * weights @ u_gl**2 == pytest.approx(
        0.5 * rho * (a**2 * T + a * b * T**2 + b**2 * T**3 / 3), rel=REL_ROUNDOFF)


@pytest.mark.parametrize("T", [0.02, 0.5, 1.0, 4.0])
def test_inverse_optimality_with_python_control_lqr(T):
    law = MinEnergyLaw(T)
    Q, R = law.lqr_weights()
    np.testing.assert_allclose(np.diag(Q), [36 / T**4, 4 / T**2], rtol=REL_ROUNDOFF)
    A, B = error_model_matrices()
    K, _, E = control.lqr(A, B, Q, R)
    np.testing.assert_allclose(-np.asarray(K).ravel(), [law.kp, law.kd], rtol=1e-9)
    np.testing.assert_allclose(np.sort_complex(E),
                               np.sort_complex(np.linalg.eigvals(law.closed_loop_matrix())),
                               rtol=1e-9)


def test_control_is_vectorised_over_joints():
    law = MinEnergyLaw(0.4)
    e, edot = np.linspace(-1, 1, 6), np.linspace(0.5, -0.5, 6)
    np.testing.assert_allclose(law.control(e, edot), 6 / 0.16 * e + 4 / 0.4 * edot,
                               rtol=REL_ROUNDOFF)


@pytest.mark.parametrize("kwargs,match", [
    ({"horizon": 0.0}, "horizon"),
    ({"horizon": -1.0}, "horizon"),
    ({"horizon": math.nan}, "horizon"),
    ({"horizon": math.inf}, "horizon"),
    ({"horizon": "abc"}, "horizon"),
    ({"horizon": 1.0, "rho": 0.0}, "rho"),
])
def test_law_rejects_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        MinEnergyLaw(**kwargs)
