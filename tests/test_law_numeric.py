"""The numeric OCP converges to the analytic law: tests of ocp/control/law_numeric.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.control.law_numeric import (
    IpoptOptions,
    MinEnergyOCP,
    convergence_study,
    observed_order,
    solve_min_energy_ocp,
)

# Tolerances, in one place.
VIOLATION = 1e-12  # largest constraint residual of a solved transcription
ORDER_BAND = 0.1  # |observed order − predicted order|
LEADING_TERM = 0.02  # relative deviation from the predicted leading error ½h|u̇| at N = 320
SAME = 1e-12  # two discretisations that must agree

E0, EDOT0 = 1.0, 0.5
NS = (5, 10, 20, 40, 80, 160, 320)


@pytest.fixture(scope="module")
def convergence_T1():
    return convergence_study(1.0, NS, e0=E0, edot0=EDOT0)


@pytest.mark.parametrize("T", [0.3, 1.0, 2.5])
def test_analytic_reference_is_the_closed_form(T):
    res = convergence_study(T, (10,), e0=E0, edot0=EDOT0)
    assert res.analytic_u0 == pytest.approx(6 / T**2 * E0 + 4 / T * EDOT0, rel=1e-12)


def test_u0_converges_to_the_analytic_law(convergence_T1):
    res = convergence_T1
    errs = np.array([r.abs_error for r in res.rows])
    assert np.all(np.diff(errs) < 0.0)
    assert errs[-1] < 0.025
    assert abs(res.observed_order - 1.0) < ORDER_BAND
    assert abs(res.observed_order_midpoint - 2.0) < ORDER_BAND
    for r in res.rows:
        assert r.max_violation < VIOLATION


def test_leading_error_term_is_half_h_times_udot(convergence_T1):
    """u0 − u(t0) ≈ ½ h u̇ with u̇ the slope of the (affine) analytic open-loop control."""
    res = convergence_T1
    law = MinEnergyLaw(res.horizon)
    u, _ = law.open_loop(np.array([0.0, res.horizon]), E0, EDOT0)
    udot = (u[1] - u[0]) / res.horizon
    last = res.rows[-1]
    predicted = 0.5 * (res.horizon / last.N) * abs(udot)
    assert last.abs_error == pytest.approx(predicted, rel=LEADING_TERM)


def test_solution_against_the_analytic_case():
    """The whole discrete solution: controls at the midpoints, states, and the cost."""
    T, N = 0.8, 320
    law = MinEnergyLaw(T)
    sol = solve_min_energy_ocp(MinEnergyOCP(T, N, E0, EDOT0))
    assert sol.status == "Solve_Succeeded"
    assert sol.max_violation < VIOLATION
    h = T / N
    u_mid, _ = law.open_loop(h * (np.arange(N) + 0.5), E0, EDOT0)
    u_scale = np.abs(u_mid).max()
    assert np.abs(sol.u - u_mid).max() < 1e-4 * u_scale
    _, x_nodes = law.open_loop(sol.t, E0, EDOT0)
    assert np.abs(sol.x - x_nodes).max() < 1e-4
    assert np.abs(sol.x[:, -1]).max() < VIOLATION
    # the analytic optimum is the infimum: the discrete cost is above it and converges to it
    J_star, _ = quad(lambda t: 0.5 * float(law.open_loop(t, E0, EDOT0)[0][0]) ** 2, 0.0, T,
                     epsabs=1e-12, epsrel=1e-12)
    assert sol.objective >= J_star * (1.0 - 1e-12)
    assert sol.objective == pytest.approx(J_star, rel=1e-4)


def test_zoh_and_rk4_transcriptions_agree():
    a = solve_min_energy_ocp(MinEnergyOCP(1.0, 40, E0, EDOT0, discretisation="zoh"))
    b = solve_min_energy_ocp(MinEnergyOCP(1.0, 40, E0, EDOT0, discretisation="rk4"))
    np.testing.assert_allclose(a.u, b.u, rtol=SAME, atol=SAME)
    np.testing.assert_allclose(a.x, b.x, rtol=SAME, atol=SAME)


def test_rho_drops_out_of_the_numeric_solution():
    u = [solve_min_energy_ocp(MinEnergyOCP(1.0, 20, E0, EDOT0, rho=r)).u0 for r in (0.01, 1, 50)]
    assert max(u) - min(u) < 1e-9 * abs(u[0])


def test_failed_solve_raises_with_status():
    with pytest.raises(SolveFailed, match="Maximum_Iterations_Exceeded") as info:
        solve_min_energy_ocp(MinEnergyOCP(1.0, 10, E0, EDOT0), IpoptOptions(max_iter=0))
    assert isinstance(info.value.result, dict)
    assert info.value.result["success"] is False


@pytest.mark.parametrize("kwargs,match", [
    ({"horizon": 0.0, "intervals": 10}, "horizon"),
    ({"horizon": math.nan, "intervals": 10}, "horizon"),
    ({"horizon": 1.0, "intervals": 0}, "intervals"),
    ({"horizon": 1.0, "intervals": 2.5}, "intervals"),
    ({"horizon": 1.0, "intervals": 10, "e0": math.inf}, "initial error"),
    ({"horizon": 1.0, "intervals": 10, "rho": -1.0}, "rho"),
    ({"horizon": 1.0, "intervals": 10, "discretisation": "euler"}, "discretisation"),
])
def test_problem_rejects_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        MinEnergyOCP(**kwargs)


def test_convergence_study_rejects_empty_grid():
    with pytest.raises(InputError, match="at least one N"):
        convergence_study(1.0, ())


def test_observed_order_recovers_a_known_slope():
    N = np.array([4, 8, 16, 32])
    assert observed_order(N, 3.0 / N**1.5) == pytest.approx(1.5, rel=1e-12)
    assert math.isnan(observed_order([10], [0.1]))
    assert math.isnan(observed_order([10, 20], [0.1, 0.0]))
    assert math.isnan(observed_order([10, 10], [0.1, 0.2]))
