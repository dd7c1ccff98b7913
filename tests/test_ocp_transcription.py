"""The transcriptions on a double integrator against the analytic law (ocp/transcription/).

The stage model is built directly (no robot): x = (e, ė), ë = −u, the seed's error model (4.6)
with erratum 4, min ∫u² with x(T) = 0. Its optimum is the law's open-loop solution
(:meth:`ocp.control.law.MinEnergyLaw.open_loop`), whose u(t) is affine. With a first-order hold
(u a state, u̇ the control) the transcription contains it exactly, so every method must return it
to solver precision; with a zero-order hold the discrete optimum approaches it at second order.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.nlp.guess import Guess, boundary_interpolation
from spraybench.ocp.nlp.solvers import SolverOptions, solve
from spraybench.ocp.nlp.stage_model import BoundaryCondition, StageModel
from spraybench.ocp.nlp.transcription import TranscriptionOptions, transcribe
from spraybench.ocp.nlp.transcription.collocation import collocation_coefficients
from tests.tolerances import OCP_SOLVER_ATOL, REL_ROUNDOFF

T, E0, EDOT0 = 1.0, 1.0, 0.5


def double_integrator(N: int, hold: str) -> StageModel:
    foh = hold == "foh"
    x = ca.SX.sym("x", 3 if foh else 2)
    w = ca.SX.sym("w", 1)
    r = ca.SX.sym("r", 1)
    u = x[2] if foh else w[0]
    xdot = ca.vertcat(x[1], -u, w) if foh else ca.vertcat(x[1], -u)
    names = ("e", "edot", "u")[: x.size1()]
    units = ("rad", "rad/s", "rad/s^2")[: x.size1()]
    return StageModel(
        name="double integrator", horizon=T, intervals=N,
        ode=ca.Function("ode", [x, w, r], [xdot], ["x", "w", "r"], ["xdot"]),
        lagrange=ca.Function("L", [x, w, r], [u ** 2], ["x", "w", "r"], ["L"]),
        signal=lambda t: np.zeros((np.size(t), 1)),
        initial=BoundaryCondition("initial state", (0, 1), np.array([E0, EDOT0]),
                                  ("e", "edot"), ("rad", "rad/s")),
        terminal=BoundaryCondition("terminal state", (0, 1), np.zeros(2), ("e", "edot"),
                                   ("rad", "rad/s")),
        path=(), state_names=names, control_names=("udot" if foh else "u",),
        state_unit=units, control_unit=("rad/s^3" if foh else "rad/s^2",))


def analytic(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    u, x = MinEnergyLaw(T).open_loop(t, E0, EDOT0)
    return u, x


TRANSCRIPTIONS = [
    TranscriptionOptions(method="multiple-shooting"),
    TranscriptionOptions(method="multiple-shooting", rk4_steps=3, quadrature="rk4"),
    TranscriptionOptions(method="multiple-shooting", quadrature="gauss3"),
    TranscriptionOptions(method="collocation", scheme="legendre", degree=3),
    TranscriptionOptions(method="collocation", scheme="radau", degree=3),
]


@pytest.mark.parametrize("opts", TRANSCRIPTIONS, ids=lambda o: f"{o.method}-{o.scheme}"
                         f"-{o.rk4_steps}-{o.quadrature}")
def test_first_order_hold_reproduces_the_law_exactly(opts):
    N = 8
    model = double_integrator(N, "foh")
    nlp = transcribe(model, opts)
    sol = solve(nlp, boundary_interpolation(model), "ipopt", SolverOptions(tol=1e-12))
    t = model.node_times()
    u, x = analytic(t)
    np.testing.assert_allclose(sol.x[:, 0], x[0], atol=OCP_SOLVER_ATOL)
    np.testing.assert_allclose(sol.x[:, 1], x[1], atol=OCP_SOLVER_ATOL)
    np.testing.assert_allclose(sol.x[:, 2], u, atol=OCP_SOLVER_ATOL)
    # the receding-horizon feedback of (4.9) is the first control
    law = MinEnergyLaw(T)
    assert sol.x[0, 2] == pytest.approx(law.kp * E0 + law.kd * EDOT0, abs=OCP_SOLVER_ATOL)
    # ½∫u² of (4.8) is x0ᵀ W⁻¹ x0 / 2; here ∫u² (no ½): 4 ė0²/T + 12 e0 ė0/T² + 12 e0²/T³
    expected = 4 * EDOT0 ** 2 / T + 12 * E0 * EDOT0 / T ** 2 + 12 * E0 ** 2 / T ** 3
    assert sol.objective == pytest.approx(expected, rel=REL_ROUNDOFF * 1e3)
    assert sol.is_optimal(1e-9)


def test_law_is_feasible_point_with_the_same_cost():
    """Evaluating the transcription at the analytic solution: no violation, cost = ∫u²."""
    N = 6
    model = double_integrator(N, "foh")
    t = model.node_times()
    u, x = analytic(t)
    w = np.diff(u)[:, None] / model.step

    def dense(ts: np.ndarray) -> np.ndarray:
        uu, xx = analytic(ts)
        return np.column_stack([xx[0], xx[1], uu])

    guess = Guess("law", np.column_stack([x[0], x[1], u]), w, dense=dense)
    for opts in TRANSCRIPTIONS:
        nlp = transcribe(model, opts)
        f, g = nlp.evaluate(guess)
        assert nlp.violations(g)[0].relative < 1e-13
        assert f == pytest.approx(4 * 0.25 + 12 * 0.5 + 12, rel=1e-13)


def test_zero_order_hold_converges_at_second_order():
    """ZOH: u_k → u(t_k + h/2) and the cost → ∫u² at O(h²); the ZOH optimum is above the law's."""
    errs, gaps = [], []
    for N in (16, 32, 64):  # asymptotic range (the u-error's order is 1.85 from N = 4 to 8)
        model = double_integrator(N, "zoh")
        sol = solve(transcribe(model), boundary_interpolation(model), "ipopt",
                    SolverOptions(tol=1e-12))
        mid = model.node_times()[:-1] + 0.5 * model.step
        u, _ = analytic(mid)
        errs.append(np.abs(sol.w[:, 0] - u).max())
        gaps.append(sol.objective - 19.0)
    assert all(g > 0 for g in gaps)  # restricting u to steps can only cost more
    order_u = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    order_J = np.log2(gaps[0] / gaps[1]), np.log2(gaps[1] / gaps[2])
    assert all(1.9 < p < 2.1 for p in order_u + order_J), (order_u, order_J)


def test_solution_reports_its_residuals():
    model = double_integrator(5, "foh")
    nlp = transcribe(model)
    sol = solve(nlp, boundary_interpolation(model), "ipopt")
    assert sol.success and sol.iterations >= 1 and sol.wall_s > 0
    assert set(sol.violations) == {"dynamics", "initial state", "terminal state"}
    # the violation of the returned point is recomputed from the primal values
    _, g = nlp.evaluate(Guess("sol", sol.x, sol.w))
    assert nlp.violations(g)[0].relative == pytest.approx(sol.max_violation.relative, abs=1e-15)
    # ... and independently of the transcription, with NumPy on the exact flow
    reference = _violations_by_numpy(model, sol.x, sol.w)
    for name, amount in reference.items():
        assert sol.violations[name].amount == pytest.approx(amount, rel=1e-6, abs=1e-14), name
    assert max(reference.values()) < 1e-6
    # at a point far from feasible the two still agree, to round-off
    rng = np.random.default_rng(7)
    x, w = sol.x + rng.normal(0, 1e-2, sol.x.shape), sol.w + rng.normal(0, 1e-1, sol.w.shape)
    _, worst = nlp.violations(nlp.evaluate(Guess("perturbed", x, w))[1])
    reference = _violations_by_numpy(model, x, w)
    assert min(reference.values()) > 1e-3
    for name, amount in reference.items():
        assert worst[name].amount == pytest.approx(amount, rel=1e-12), name


def _violations_by_numpy(model: StageModel, x: np.ndarray, w: np.ndarray) -> dict[str, float]:
    """The largest |row| of each constraint family of the first-order-hold double integrator.

    Within an interval u̇ = w_k is constant, so the flow is the cubic
    e(h) = e + ė h − u h²/2 − w h³/6, ė(h) = ė − u h − w h²/2, u(h) = u + w h (RK4 is exact
    for it, so the multiple-shooting defects equal these to round-off).
    """
    h = model.step
    e, edot, u, wk = x[:-1, 0], x[:-1, 1], x[:-1, 2], w[:, 0]
    flow = np.column_stack([e + edot * h - u * h**2 / 2 - wk * h**3 / 6,
                            edot - u * h - wk * h**2 / 2, u + wk * h])
    return {"dynamics": float(np.abs(x[1:] - flow).max()),
            "initial state": float(np.abs(x[0, :2] - [E0, EDOT0]).max()),
            "terminal state": float(np.abs(x[-1, :2]).max())}


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
@pytest.mark.parametrize("scheme", ["legendre", "radau"])
def test_collocation_coefficients_are_exact_for_polynomials(degree, scheme):
    tau, C, D, B = collocation_coefficients(degree, scheme)
    rng = np.random.default_rng(degree)
    p = np.poly1d(rng.normal(size=degree + 1))  # degree d: interpolated exactly
    vals = p(tau)
    np.testing.assert_allclose(vals @ C, np.polyder(p)(tau), atol=1e-11)
    assert vals @ D == pytest.approx(p(1.0), abs=1e-12)
    exact_to = 2 * degree - 1 if scheme == "legendre" else 2 * degree - 2
    q = np.poly1d(rng.normal(size=max(exact_to, 0) + 1))
    # B is the interpolatory quadrature on tau: exact to degree d for any points
    assert vals @ B == pytest.approx(np.polyint(p)(1.0), abs=1e-12)
    if exact_to >= degree:  # on the collocation points alone (B_0 = 0) up to 2d-1 / 2d-2
        assert B[0] == pytest.approx(0.0, abs=1e-14)
        assert q(tau[1:]) @ B[1:] == pytest.approx(np.polyint(q)(1.0), abs=1e-12)
