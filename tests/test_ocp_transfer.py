"""Problem 1, the terminal transfer on the seed robot (ocp/robot/transfer.py and the OCP stack).

Independent references: the analytic closed loop of the law (q = q_d − e(t), τ = RNEA), the
closed-loop simulator, a second solver, and the robot's own NumPy functions for every
constraint-violation claim.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from spraybench.models.exceptions import SolveFailed
from spraybench.models.tolerances import INVARIANT_RTOL_PER_TOL
from spraybench.ocp.nlp.solution import InvariantViolated, OCPSolution
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.trajectory_eval import reconstruct
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.robot.forms import guess_from_motion
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    binding_torque_limits,
    check_not_above_law,
    default_reference,
    law_motion,
    motion_trajectory,
    simulate_law,
    solve_transfer,
    start_motions,
    transfer_problem,
)
from tests.tolerances import (
    FD_STEP,
    OCP_SOLVER_AGREEMENT,
    OCP_SOLVER_ATOL,
    OCP_STATE_AGREEMENT,
)

N_SMALL = 20
TOL = SolverOptions().tol


@pytest.fixture(scope="module")
def problem(seed_robot):
    return transfer_problem(seed_robot, default_reference(), TransferConfig(intervals=N_SMALL))


@pytest.fixture(scope="module")
def law(problem):
    return motion_trajectory(problem, law_motion(problem), "law")


@pytest.fixture(scope="module")
def limits(problem, law):
    return binding_torque_limits(problem, law)


@pytest.fixture(scope="module")
def limited_ipopt(seed_robot, limits):
    return solve_transfer(seed_robot, None, TransferConfig(intervals=N_SMALL,
                                                           torque_limits=limits))


# ---------------------------------------------------------------------- the law itself
def test_law_closed_loop_is_consistent_and_reaches_the_terminal_state(problem, seed_robot):
    mo = law_motion(problem)
    T, h = problem.horizon, FD_STEP
    t = np.linspace(0.02, T - 0.02, 7)
    a, b = mo(t + h), mo(t - h)
    np.testing.assert_allclose((a["q"] - b["q"]) / (2 * h), mo(t)["qd"], atol=1e-7)
    np.testing.assert_allclose((a["qd"] - b["qd"]) / (2 * h), mo(t)["qdd"], atol=1e-6)
    qr, _, qddr = problem.reference_samples(t)
    np.testing.assert_allclose(mo(t)["u"], mo(t)["qdd"] - qddr, atol=1e-12)
    ends = mo(np.array([0.0, T]))
    np.testing.assert_allclose(ends["q"][0], problem.initial.q, atol=1e-14)
    np.testing.assert_allclose(ends["qd"][0], 0.0, atol=1e-14)
    np.testing.assert_allclose(ends["q"][1], problem.terminal.q, atol=1e-14)
    np.testing.assert_allclose(ends["qd"][1], problem.terminal.qd, atol=1e-14)
    # e(t) = ė0 t (1 − t/T)² for e0 = 0: the closed form the docstring states
    e = qr - mo(t)["q"]
    edot0 = problem.reference_samples(np.zeros(1))[1][0]
    np.testing.assert_allclose(e, (t * (1 - t / T) ** 2)[:, None] * edot0, atol=1e-14)
    np.testing.assert_allclose(mo(t)["tau"], seed_robot.rnea(mo(t)["q"], mo(t)["qd"],
                                                              mo(t)["qdd"]), atol=1e-9)


def test_law_energy_is_four_rate_squared_over_T(problem, law):
    qd0 = problem.reference_samples(np.zeros(1))[1][0]
    assert law.energy("u") == pytest.approx(4 * np.sum(qd0 ** 2) / problem.horizon, rel=1e-13)


def test_simulator_converges_to_the_analytic_law(problem, law):
    """The simulator's shrinking-horizon law tends to the analytic closed loop.

    The terminal rate error is first order in the period (the horizon floor of one period);
    the energies approach the analytic ones from below as the rate grows.
    """
    coarse, fine = simulate_law(problem, rate_hz=1000.0), simulate_law(problem, rate_hz=2000.0)
    assert 1.9 < coarse.final_rate_error / fine.final_rate_error < 2.1
    e_c = law.energy("u") - coarse.energy_u
    e_f = law.energy("u") - fine.energy_u
    assert 0 < e_f < e_c and e_f < 0.015 * law.energy("u")
    assert abs(fine.energy_tau / law.energy("tau") - 1) < 0.01
    np.testing.assert_allclose(fine.peak_torque, law.peak_torque(), rtol=0.03)


def test_work_energy_balance_of_the_law(problem, law, seed_robot):
    """∫τ·q̇ dt = ΔT + ΔV (no friction, no thrust): the electrical objective's constant part."""
    w = np.zeros(6)
    weights = law.weights
    work = float(np.dot(weights, np.sum(law.tau * law.qd, axis=1)))
    ends = law_motion(problem)(np.array([0.0, problem.horizon]))
    ke, pe = seed_robot.energy(ends["q"], ends["qd"])
    assert work == pytest.approx((ke[1] + pe[1]) - (ke[0] + pe[0]), rel=1e-10)
    assert law.energy("electrical", w) == pytest.approx(work, rel=1e-13)


# ---------------------------------------------------------------------- OCP vs law
@pytest.mark.parametrize("transcription", [
    TranscriptionOptions(), TranscriptionOptions(method="collocation")],
    ids=["shooting", "collocation"])
def test_u_transfer_without_limits_is_the_law(seed_robot, transcription):
    res = solve_transfer(seed_robot, None, TransferConfig(intervals=N_SMALL,
                                                          transcription=transcription))
    assert res.law_feasible
    assert res.best.success
    assert res.energy_ocp <= res.energy_law_nlp * (1 + INVARIANT_RTOL_PER_TOL * TOL)
    assert res.energy_ocp == pytest.approx(res.energy_law, rel=1e-8)
    np.testing.assert_allclose(res.best.x, res.law_guess.x, atol=OCP_SOLVER_ATOL * 1e2)
    np.testing.assert_allclose(res.ocp.peak_torque(), res.law.peak_torque(), rtol=1e-6)


def test_tau_transfer_multistart_is_below_the_law(seed_robot):
    res = solve_transfer(seed_robot, None, TransferConfig(intervals=10, objective="tau"),
                         starts=("law", "gravity", "random"), n_random=1)
    assert [s.start for s in res.starts] == ["law", "gravity", "random-1"]
    assert all(s.solution.success for s in res.starts)
    assert res.law_feasible
    # the law is a feasible point, not the τ-optimum: every start ends strictly below it
    assert all(s.solution.objective < res.energy_law_nlp for s in res.starts)
    assert res.best.objective == min(s.solution.objective for s in res.starts)
    # the spread is (max − min)/min of the objectives, recomputed here; the three starts reach
    # the same optimum, so it is positive but at the level of the solver's tolerance
    vals = [s.solution.objective for s in res.starts]
    assert res.spread_pct == pytest.approx(100 * (max(vals) - min(vals)) / min(vals),
                                           rel=1e-12)
    assert 0.0 < res.spread_pct < 100 * OCP_SOLVER_AGREEMENT
    summary = res.summary()
    assert len(summary["starts"]) == 3 and summary["spread_pct"] == res.spread_pct


def test_invariant_violation_is_detected(limited_ipopt, seed_robot):
    """check_not_above_law raises when the optimum is above a feasible law (it can fail)."""
    res = solve_transfer(seed_robot, None, TransferConfig(intervals=6))
    worse = dataclasses.replace(res.best, objective=res.energy_law_nlp * 1.01)
    with pytest.raises(InvariantViolated, match="above the law"):
        check_not_above_law(dataclasses.replace(res, best=worse), TOL)
    # an infeasible law (binding limits) makes no claim
    check_not_above_law(limited_ipopt, TOL)


def test_torque_limits_bind_and_the_ocp_parts_from_the_law(limited_ipopt, limits, law):
    res = limited_ipopt
    assert not res.law_feasible and res.law_violation.constraint.startswith("torque limit")
    binding = law.peak_torque() > limits
    assert binding[0] and binding[1]  # joints 1 and 2 bind (0.8 of the law's peak)
    assert res.energy_ocp > res.energy_law  # the law is the unconstrained optimum
    q_nodes = res.best.output("q")
    law_nodes = law_motion(res.problem)(res.problem.node_times())["q"]
    assert np.abs(q_nodes - law_nodes).max() > 1e-4
    # the torques respect the limits at the nodes, recomputed with the model's RNEA
    robot = res.problem.robot
    tau = robot.rnea(q_nodes, res.best.output("qd"), res.best.output("qdd"))
    assert np.all(np.abs(tau) <= limits * (1 + 1e-7))
    np.testing.assert_allclose(tau, res.best.output("tau"), atol=1e-9)


def test_fatrop_and_ipopt_agree_and_fatrop_detects_the_stages(seed_robot, limits,
                                                              limited_ipopt):
    cfg = TransferConfig(intervals=N_SMALL, torque_limits=limits)
    fat = solve_transfer(seed_robot, None, cfg, solver="fatrop")
    assert fat.best.success
    assert fat.energy_ocp == pytest.approx(limited_ipopt.energy_ocp, rel=OCP_SOLVER_AGREEMENT)
    np.testing.assert_allclose(fat.best.x, limited_ipopt.best.x, atol=OCP_STATE_AGREEMENT)
    st = fat.best.stats["extras"]["structure"]
    assert st["N"] == N_SMALL
    assert st["nx"] == [18] * (N_SMALL + 1)
    assert st["nu"] == [6] * N_SMALL + [0]


# ---------------------------------------------------------------------- violations
def independent_violations(problem, x: np.ndarray, w: np.ndarray) -> dict[str, float]:
    """Largest absolute violation per family from the primal values, with model functions.

    Inverse form, first-order hold: the defect is the closed-form integration of ë = −u,
    u̇ = w over each interval; torques are ``robot.rnea`` at the nodes and midpoints.
    """
    h, N = problem.step, problem.intervals
    e, ed, u = x[:, 0:6], x[:, 6:12], x[:, 12:18]
    nxt = np.hstack([e[:-1] + ed[:-1] * h - u[:-1] * h ** 2 / 2 - w * h ** 3 / 6,
                     ed[:-1] - u[:-1] * h - w * h ** 2 / 2, u[:-1] + w * h])
    out = {"dynamics": float(np.abs(x[1:] - nxt).max())}
    qr, qdr, _ = problem.reference_samples(np.zeros(1))
    init = np.concatenate([qr[0] - problem.initial.q, qdr[0] - problem.initial.qd])
    out["initial state"] = float(np.abs(x[0, :12] - init).max())
    qr, qdr, _ = problem.reference_samples(np.array([problem.horizon]))
    term = np.concatenate([qr[0] - problem.terminal.q, qdr[0] - problem.terminal.qd])
    out["terminal state"] = float(np.abs(x[N, :12] - term).max())
    t = problem.node_times()
    qr, qdr, qddr = problem.reference_samples(t)
    tau = problem.robot.rnea(qr - e, qdr - ed, qddr + u)
    if problem.torque_limits is not None:
        out["torque limit"] = float(np.maximum(np.abs(tau) - problem.torque_limits, 0).max())
    return out


def test_solution_violation_report_matches_a_model_recomputation(limited_ipopt):
    res = limited_ipopt
    indep = independent_violations(res.problem, res.best.x, res.best.w)
    for family, amount in indep.items():
        assert res.best.violations[family].amount == pytest.approx(amount, abs=1e-12), family
    # the dense reconstruction (model functions between the nodes) agrees at the nodes
    dense = reconstruct(res.problem, res.best.x, res.best.w)
    node_tau = dense.tau[-(N_SMALL + 1):]
    np.testing.assert_allclose(node_tau, res.best.output("tau"), atol=1e-9)


@pytest.mark.parametrize("solver", ["ipopt", "fatrop"])
def test_infeasible_request_raises_with_the_violated_constraint_named(seed_robot, solver):
    """Joint 1 carries no gravity, so 20 N m passes the pre-checks but cannot catch up."""
    lim = np.array([20.0, 1e4, 1e4, 1e4, 1e4, 1e4])
    with pytest.raises(SolveFailed) as info:
        solve_transfer(seed_robot, None, TransferConfig(intervals=8, torque_limits=lim),
                       solver=solver, solver_options=SolverOptions(max_iter=300))
    err = info.value
    sol = err.result
    assert isinstance(sol, OCPSolution) and not sol.success
    msg = str(err)
    assert sol.status in msg and "largest violation" in msg and "at stage" in msg
    assert "torque limit (joint 1)" in msg  # named among the rows at their bound
    if solver == "ipopt":
        assert sol.status == "Infeasible_Problem_Detected"
    v = sol.max_violation
    assert v.relative > 1e-3 and v.constraint in {"dynamics", "initial state", "terminal state"}
    assert v.time == pytest.approx(v.stage * 0.3 / 8)
    problem = transfer_problem(seed_robot, default_reference(),
                               TransferConfig(intervals=8, torque_limits=lim))
    indep = independent_violations(problem, sol.x, sol.w)
    assert indep[v.constraint] == pytest.approx(v.amount, rel=1e-9, abs=1e-14)


def test_cli_like_failure_of_a_contradiction_is_an_input_error(seed_robot):
    from spraybench.models.exceptions import InputError

    with pytest.raises(InputError, match="rate limit"):
        solve_transfer(seed_robot, None, TransferConfig(intervals=5,
                                                        rate_limits=np.full(6, 0.2)))


# ---------------------------------------------------------------------- guesses and forms
def test_random_starts_keep_the_boundary_states_and_are_consistent(problem):
    starts = start_motions(problem, ("random",), seed=3, n_random=2)
    T, h = problem.horizon, FD_STEP
    t = np.linspace(0.01, T - 0.01, 5)
    for mo in starts.values():
        a, b = mo(t + h), mo(t - h)
        np.testing.assert_allclose((a["q"] - b["q"]) / (2 * h), mo(t)["qd"], atol=1e-7)
        np.testing.assert_allclose((a["qd"] - b["qd"]) / (2 * h), mo(t)["qdd"], atol=1e-6)
        ends = mo(np.array([0.0, T]))
        np.testing.assert_allclose(ends["q"], [problem.initial.q, problem.terminal.q],
                                   atol=1e-14)
        np.testing.assert_allclose(ends["qd"], [problem.initial.qd, problem.terminal.qd],
                                   atol=1e-13)
    again = start_motions(problem, ("random",), seed=3, n_random=2)
    np.testing.assert_array_equal(again["random-2"](t)["q"], starts["random-2"](t)["q"])


def test_reconstruction_polynomial_matches_finite_differences(problem):
    guess = guess_from_motion(problem, "law", law_motion(problem))
    dense = reconstruct(problem, guess.x, guess.w)
    order = np.argsort(dense.t)
    t, q, qd = dense.t[order], dense.q[order], dense.qd[order]
    # the law's e is one cubic on [0, T]: the piecewise reconstruction is the law itself
    exact = law_motion(problem)(t)
    np.testing.assert_allclose(q, exact["q"], atol=1e-14)
    np.testing.assert_allclose(qd, exact["qd"], atol=1e-13)
    np.testing.assert_allclose(dense.tau[order], exact["tau"], atol=1e-9)


def test_forward_form_solves_and_its_reintegration_agrees(seed_robot):
    """Forward form: re-integrating with the model's NumPy ABA reproduces the nodes."""
    cfg = TransferConfig(intervals=4, dynamics="forward", hold="foh")
    res = solve_transfer(seed_robot, None, cfg)
    assert res.best.success
    # one RK4 step per interval with robot.forward_dynamics: the transcription's own integrator
    same = reconstruct(res.problem, res.best.x, res.best.w, substeps=1)
    i = int(np.argmax(same.t))
    np.testing.assert_allclose(same.q[i], res.problem.terminal.q, atol=1e-9)
    np.testing.assert_allclose(same.qd[i], res.problem.terminal.qd, atol=1e-9)
    # finer steps: the NLP's RK4 error at h = T/4, small against the 0.1 rad motion
    fine = reconstruct(res.problem, res.best.x, res.best.w, substeps=32)
    assert np.abs(fine.q[i] - res.problem.terminal.q).max() < 1e-4
    assert res.energy_ocp == pytest.approx(res.energy_law, rel=0.05)


def test_nlp_jacobian_matches_finite_differences(seed_robot):
    """CasADi's derivative of every NLP row (dynamics, boundary, torque, limits) against
    central differences at a random point near the law."""
    import casadi as ca

    from spraybench.ocp.robot.transfer import build_transfer_nlp

    cfg = TransferConfig(intervals=3, torque_limits=np.full(6, 1e3),
                         transcription=TranscriptionOptions(path_inside=True))
    problem = transfer_problem(seed_robot, default_reference(), cfg)
    guess = guess_from_motion(problem, "law", law_motion(problem))
    nlp = build_transfer_nlp(problem, cfg.transcription_options(), guess, 1.0)
    xs = ca.vertcat(*[ca.vec(v) for v in nlp._order])
    jac = ca.Function("nlp_jacobian", [xs],
                      [ca.jacobian(nlp.g, xs), ca.gradient(nlp.objective, xs)])
    rng = np.random.default_rng(11)
    flat = np.concatenate([v.ravel(order="F") for v in nlp._flat(guess)])
    x0 = flat + 1e-3 * rng.normal(size=flat.size) * (1 + np.abs(flat))
    J, grad = (np.asarray(ca.densify(m)) for m in jac(x0))
    g_f = ca.Function("nlp_rows", [xs], [nlp.g, nlp.objective])
    h = FD_STEP
    for i in rng.choice(flat.size, 12, replace=False):
        e = np.zeros(flat.size)
        e[i] = h * (1 + abs(x0[i]))
        gp, fp = (np.asarray(v).ravel() for v in g_f(x0 + e))
        gm, fm = (np.asarray(v).ravel() for v in g_f(x0 - e))
        np.testing.assert_allclose((gp - gm) / (2 * e[i]), J[:, i], rtol=1e-5, atol=1e-5)
        assert (fp[0] - fm[0]) / (2 * e[i]) == pytest.approx(grad[i, 0], rel=1e-5, abs=1e-5)


def test_electrical_objective_is_weighted_effort_plus_the_energy_change(seed_robot):
    """The electrical cost is W·∫τᵀτ + ∫τ·q̇, the last term the change of mechanical energy by
    the work–energy theorem, up to the quadrature error; the electrical optimum costs no more
    than the ∫τᵀτ optimum does on the electrical index (a feasible point)."""
    from spraybench.ocp.nlp.guess import Guess
    from spraybench.ocp.nlp.problem import MotorModel

    motor = MotorModel(gear_ratio=np.full(6, 100.0), torque_constant=np.full(6, 0.5),
                       resistance=np.full(6, 1.0))
    W = float(motor.copper_weight[0])
    base = dict(intervals=8, transcription=TranscriptionOptions(path_inside=True))
    el = solve_transfer(seed_robot, None, TransferConfig(objective="electrical", motor=motor,
                                                         **base), starts=("law",))
    tau = solve_transfer(seed_robot, None, TransferConfig(objective="tau", **base),
                         starts=("law",))
    ends = law_motion(el.problem)(np.array([0.0, el.problem.horizon]))
    ke, pe = seed_robot.energy(ends["q"], ends["qd"])
    d_mech = (ke[1] + pe[1]) - (ke[0] + pe[0])
    # on the smooth law the 2-point Gauss quadrature (degree 3) leaves ~4e-6 J at N = 8
    el_law, _ = el.nlp.evaluate(el.law_guess)
    tau_law, _ = tau.nlp.evaluate(tau.law_guess)
    assert abs(el_law - W * tau_law - d_mech) < 1e-4
    el_of_tau_opt, _ = el.nlp.evaluate(Guess("tau-opt", tau.best.x, tau.best.w))
    assert el.energy_ocp <= el_of_tau_opt * (1 + INVARIANT_RTOL_PER_TOL * TOL)
    # the optimum on a dense grid with the model's functions (exact states, 4 Gauss points)
    dense_el = el.ocp.energy("electrical", motor.copper_weight)
    assert abs(dense_el - W * el.ocp.energy("tau") - d_mech) < 1e-5
