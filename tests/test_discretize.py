"""Exact ZOH of the error model and the sampled loop (DISCR3): tests of ocp/control/discretize.py.
"""

from __future__ import annotations

import math

import casadi as ca
import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.discretize import (
    DampingCriterion,
    analyse_sampled_loop,
    compare_responses,
    equivalent_damping,
    jury_analysis,
    sampled_equivalent_damping,
    sampled_loop_matrix,
    sampled_spectral_radius,
    stability_limit_numeric,
    symbolic_zoh,
    well_damped_range,
    zoh,
)
from spraybench.ocp.control.law import MinEnergyLaw, error_model_matrices

# Tolerances, in one place.
EXACT = 1e-12  # exact discretisations compared with each other
LIMIT = 1e-9  # stability limit, numeric vs analytic
ZETA = 1e-9  # equivalent damping at the well-damped boundary

ZETA_LAW = 2.0 / math.sqrt(6.0)


def loop_by_hand(sigma: float, T: float) -> np.ndarray:
    """Φ + ΓK for Φ = [[1, h], [0, 1]], Γ = [−h²/2, −h]ᵀ, K = [6/T², 4/T], h = σT."""
    return np.array([[1 - 3 * sigma**2, T * (sigma - 2 * sigma**2)],
                     [-6 * sigma / T, 1 - 4 * sigma]])


@pytest.mark.parametrize("h", [1e-4, 0.01, 0.3, 2.0])
def test_zoh_against_closed_form_symbolic_and_expm(h):
    Phi, Gamma = zoh(h)
    np.testing.assert_allclose(Phi, [[1, h], [0, 1]], rtol=EXACT, atol=EXACT)
    np.testing.assert_allclose(Gamma, [[-h**2 / 2], [-h]], rtol=EXACT, atol=EXACT)
    Ps, Gs = symbolic_zoh(ca.SX(h))
    np.testing.assert_allclose(np.asarray(ca.evalf(Ps)), Phi, rtol=EXACT, atol=EXACT)
    np.testing.assert_allclose(np.asarray(ca.evalf(Gs)), Gamma, rtol=EXACT, atol=EXACT)
    A, B = error_model_matrices()
    E = expm(np.block([[A, B], [np.zeros((1, 3))]]) * h)
    np.testing.assert_allclose(E[:2, :2], Phi, rtol=EXACT, atol=EXACT)
    np.testing.assert_allclose(E[:2, 2:], Gamma, rtol=EXACT, atol=EXACT)


@pytest.mark.parametrize("h", [0.0, -0.1, math.nan, math.inf])
def test_zoh_rejects_bad_period(h):
    with pytest.raises(InputError, match="sample period"):
        zoh(h)


@pytest.mark.parametrize("sigma,T", [(0.01, 0.1), (0.2, 1.0), (0.45, 3.0)])
def test_sampled_loop_matrix_by_hand(sigma, T):
    np.testing.assert_allclose(sampled_loop_matrix(sigma, T), loop_by_hand(sigma, T),
                               rtol=1e-10, atol=1e-12)


def test_vectorised_scans_match_the_c2d_route():
    grid = np.linspace(0.01, 0.8, 37)
    rho = sampled_spectral_radius(grid)
    zeta = sampled_equivalent_damping(grid)
    for s, r, z in zip(grid, rho, zeta, strict=True):
        p = analyse_sampled_loop(float(s))
        assert r == pytest.approx(p.spectral_radius, rel=1e-10)
        assert z == pytest.approx(p.zeta_equivalent, rel=1e-8, abs=1e-10)


def test_loop_depends_on_h_over_T_only():
    for s in (0.05, 0.3, 0.45):
        ref = np.sort(np.abs(np.linalg.eigvals(sampled_loop_matrix(s, 1.0))))
        for T in (0.01, 7.0):
            got = np.sort(np.abs(np.linalg.eigvals(sampled_loop_matrix(s, T))))
            np.testing.assert_allclose(got, ref, rtol=1e-10)


def test_jury_analysis_gives_half():
    """By hand: a1 = −(2 − 4σ − 3σ²), a0 = (1 − σ)(1 − 3σ), so P(−1) = 4 − 8σ."""
    jury = jury_analysis()
    np.testing.assert_allclose(jury.polynomials["P(-1)"], [4, -8, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(jury.polynomials["P(1)"], [0, 0, 6, 0, 0], atol=1e-12)
    np.testing.assert_allclose(jury.polynomials["1-a0"], [0, 4, -3, 0, 0], atol=1e-12)
    np.testing.assert_allclose(jury.polynomials["1+a0"], [2, -4, 3, 0, 0], atol=1e-12)
    assert jury.limit == pytest.approx(0.5, abs=1e-12)
    assert jury.max_T_sensitivity < 1e-10


def test_numeric_stability_limit():
    limit = stability_limit_numeric()
    assert limit == pytest.approx(0.5, abs=LIMIT)
    assert analyse_sampled_loop(limit - 1e-6).stable
    assert not analyse_sampled_loop(limit + 1e-6).stable
    # at σ = 1/2 exactly a pole sits at z = −1: marginal, not stable
    p = analyse_sampled_loop(0.5)
    assert p.spectral_radius == pytest.approx(1.0, abs=1e-12)
    assert not p.stable


@settings(max_examples=30, deadline=None)
@given(sigma=st.floats(1e-4, 3.0))
def test_stable_exactly_below_one_half(sigma):
    if abs(sigma - 0.5) < 1e-6:
        return
    assert analyse_sampled_loop(sigma).stable == (sigma < 0.5)


def test_equivalent_damping_matches_python_control_damp():
    for s in (0.05, 0.2, 0.3, 0.4, 0.49):
        M = sampled_loop_matrix(s)
        sysd = control.ss(M, np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)), s)
        _, zeta_pc, poles = sysd.damp()
        np.testing.assert_allclose(np.sort(equivalent_damping(poles, s)), np.sort(zeta_pc),
                                   rtol=1e-10, atol=1e-12)
    assert equivalent_damping(np.array([0.0]), 0.1)[0] == 1.0


def test_small_period_recovers_the_continuous_loop():
    h = 1e-4
    p = analyse_sampled_loop(h)
    assert p.zeta_equivalent == pytest.approx(ZETA_LAW, rel=1e-3)
    wn = MinEnergyLaw(1.0).omega_n
    assert p.spectral_radius == pytest.approx(math.exp(-ZETA_LAW * wn * h), rel=1e-6)


def test_well_damped_range_boundary():
    crit = DampingCriterion(0.7)
    lo, hi = well_damped_range(crit)
    assert lo == 0.0
    assert 1 / 3 < hi < 0.5
    assert analyse_sampled_loop(hi, criterion=crit).zeta_equivalent == pytest.approx(0.7,
                                                                                      abs=ZETA)
    assert analyse_sampled_loop(hi * 0.999, criterion=crit).well_damped
    assert not analyse_sampled_loop(hi * 1.001, criterion=crit).well_damped
    # Past σ = 1/3 the binding pole is negative real, z = −r: ζ = 0.7 ⇔ r = e^{−ζπ/√(1−ζ²)}.
    poles = np.array(analyse_sampled_loop(hi).poles)
    neg = poles[poles.real < 0]
    assert neg.size == 1
    assert abs(neg[0]) == pytest.approx(math.exp(-0.7 * math.pi / math.sqrt(1 - 0.49)),
                                        rel=1e-6)


@pytest.mark.parametrize("zeta_min", [0.2, 0.5, 0.7, 0.8])
def test_well_damped_range_closed_form(zeta_min):
    """Past σ = 1/3 the poles are real and the negative one, z = −r, binds. With
    r = e^{−ζπ/√(1−ζ²)}, P(−r) = 0 reads 3(1 − r)σ² − 4(1 + r)σ + (1 + r)² = 0, whose smaller
    root is σ_wd = (1 + r)(2 − √(1 + 3r)) / (3(1 − r))."""
    r = math.exp(-zeta_min * math.pi / math.sqrt(1 - zeta_min**2))
    ref = (1 + r) * (2 - math.sqrt(1 + 3 * r)) / (3 * (1 - r))
    assert well_damped_range(DampingCriterion(zeta_min))[1] == pytest.approx(ref, abs=LIMIT)


def test_well_damped_range_grows_as_the_criterion_loosens():
    his = [well_damped_range(DampingCriterion(z))[1] for z in (0.8, 0.7, 0.5, 0.2)]
    assert np.all(np.diff(his) > 0)
    assert his[-1] < 0.5


@pytest.mark.parametrize("zeta_min", [0.0, -0.1, 1.5, math.nan])
def test_damping_criterion_rejects(zeta_min):
    with pytest.raises(InputError, match="zeta_min"):
        DampingCriterion(zeta_min)


def test_criterion_above_the_law_is_an_error():
    with pytest.raises(InputError, match="exceeds the continuous law"):
        well_damped_range(DampingCriterion(0.95))


def test_sampled_response_is_exact_at_the_samples_and_converges():
    s = 0.1
    c = compare_responses(s, substeps=4, duration_over_T=2.0)
    M = loop_by_hand(s, 1.0)
    x = np.array([1.0, 0.0])
    for k in range(5):
        assert c.e_sampled[4 * k] == pytest.approx(x[0], abs=1e-12)
        x = M @ x
    # the gap to the continuous loop shrinks with h (first order: ZOH delays by h/2)
    gaps = [compare_responses(s).max_abs_difference for s in (0.04, 0.02, 0.01)]
    assert gaps[0] / gaps[1] == pytest.approx(2.0, rel=0.05)
    assert gaps[1] / gaps[2] == pytest.approx(2.0, rel=0.05)
    # the continuous overshoot is the textbook e^{−ζπ/√(1−ζ²)}, reached at t = π/ωd ≈ 2.2 T
    ref = 100 * math.exp(-ZETA_LAW * math.pi / math.sqrt(1 - ZETA_LAW**2))
    assert compare_responses(0.01).overshoot_continuous_pct == pytest.approx(ref, rel=1e-4)


@pytest.mark.parametrize("kwargs,match", [
    ({"h_over_T": 0.1, "e0": 0.0}, "e0"),
    ({"h_over_T": -0.1}, "h/T"),
    ({"h_over_T": 0.1, "substeps": 0}, "substeps"),
])
def test_compare_responses_rejects(kwargs, match):
    with pytest.raises(InputError, match=match):
        compare_responses(**kwargs)
