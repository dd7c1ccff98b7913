"""N–E dynamics against Pinocchio, against the Lagrangian derivation, and physical laws."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from spraybench.models.evaluation.codegen import compiler
from spraybench.models.robot.checks.opcount import count_ops
from tests.conftest import random_states
from tests.tolerances import DYN_ATOL, FD_STEP, NE_VS_LAGRANGE_ATOL


def _pin_sym(M: np.ndarray) -> np.ndarray:
    return np.triu(M) + np.triu(M, 1).T


def test_against_pinocchio(any_robot, rng, pin, pin_reference) -> None:
    """Mass matrix, RNEA (with the paint thrust), gravity and ABA at random states."""
    model, data, _ = pin_reference.build_pinocchio(any_robot.params)
    q, qd, qdd = random_states(rng, 40)
    f_tool = np.array([0.0, 0.0, -any_robot.params.tool.thrust])
    M, tau, g = any_robot.mass_matrix(q), any_robot.rnea(q, qd, qdd), any_robot.gravity(q)
    qdd_fd = any_robot.forward_dynamics(q, qd, tau)
    for k in range(len(q)):
        fext = pin_reference.tool_fext(model, data, any_robot.params, q[k], f_tool)
        np.testing.assert_allclose(M[k], _pin_sym(pin.crba(model, data, q[k])), atol=DYN_ATOL)
        np.testing.assert_allclose(tau[k], pin.rnea(model, data, q[k], qd[k], qdd[k], fext),
                                   atol=DYN_ATOL)
        np.testing.assert_allclose(g[k], pin.computeGeneralizedGravity(model, data, q[k]),
                                   atol=DYN_ATOL)
        np.testing.assert_allclose(qdd_fd[k], pin.aba(model, data, q[k], qd[k], tau[k], fext),
                                   atol=1e-9)
        np.testing.assert_allclose(qdd_fd[k], qdd[k], atol=1e-9)


def test_heavy_wrist_thrust_matters(heavy_wrist_robot, rng) -> None:
    """The second robot's 12 N thrust gives a non-zero hand term; f_tool=0 removes it."""
    q, qd, qdd = random_states(rng, 5)
    h = heavy_wrist_robot.hand(q)
    assert np.abs(h).max() > 1.0
    tau0 = heavy_wrist_robot.rnea(q, qd, qdd, f_tool=np.zeros(3))
    np.testing.assert_allclose(heavy_wrist_robot.rnea(q, qd, qdd) - tau0, h, atol=DYN_ATOL)


def test_decomposition(any_robot, rng) -> None:
    """(3.37): tau = J(q) qdd + f(q, qd) + g(q) + h(q), and k = f + g + h."""
    q, qd, qdd = random_states(rng, 20)
    M, c = any_robot.mass_matrix(q), any_robot.coriolis(q, qd)
    g, h = any_robot.gravity(q), any_robot.hand(q)
    tau = any_robot.rnea(q, qd, qdd)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", M, qdd) + c + g + h, tau, atol=DYN_ATOL)
    np.testing.assert_allclose(any_robot.bias(q, qd), c + g + h, atol=DYN_ATOL)


def test_newton_euler_equals_lagrange(any_robot, rng) -> None:
    """The symbolic derivation check: N–E and Lagrange agree to 1e-10."""
    L = any_robot.lagrange
    q, qd, qdd = random_states(rng, 25)
    f_tool = np.array([0.0, 0.0, -any_robot.params.tool.thrust])
    tau_ne = any_robot.rnea(q, qd, qdd)
    tau_l = np.array(L["lagrange_tau"].map(len(q))(q.T, qd.T, qdd.T, f_tool)).T
    np.testing.assert_allclose(tau_l, tau_ne, atol=NE_VS_LAGRANGE_ATOL, rtol=0)
    M_l = np.array(L["lagrange_mass_matrix"].map(len(q))(q.T))
    M_ne = any_robot.mass_matrix(q)
    np.testing.assert_allclose(M_l.reshape(6, len(q), 6).transpose(1, 0, 2), M_ne,
                               atol=NE_VS_LAGRANGE_ATOL, rtol=0)
    c_l = np.array(L["lagrange_coriolis"].map(len(q))(q.T, qd.T)).T
    np.testing.assert_allclose(c_l, any_robot.coriolis(q, qd), atol=NE_VS_LAGRANGE_ATOL, rtol=0)


joint_vectors = arrays(np.float64, 6, elements=st.floats(-np.pi, np.pi))
rate_vectors = arrays(np.float64, 6, elements=st.floats(-3.0, 3.0))


@settings(max_examples=150, deadline=None)
@given(q=joint_vectors)
def test_mass_matrix_symmetric_positive_definite(seed_robot, q) -> None:
    M = seed_robot.mass_matrix(q)
    np.testing.assert_array_equal(M, M.T)
    assert np.linalg.eigvalsh(M)[0] > 1e-6


@settings(max_examples=60, deadline=None)
@given(q=joint_vectors, qd=rate_vectors, x=rate_vectors)
def test_passivity(heavy_wrist_robot, q, qd, x) -> None:
    """qdᵀ(dM/dt − 2C)qd = 0 with the N–E vector, and dM/dt − 2C is skew (Christoffel C)."""
    L = heavy_wrist_robot.lagrange
    Mdot = np.array(L["mass_matrix_dot"](q, qd))
    C = np.array(L["coriolis_matrix"](q, qd))
    c = heavy_wrist_robot.coriolis(q, qd)
    scale = 1.0 + np.abs(Mdot).max()
    assert abs(qd @ Mdot @ qd - 2.0 * qd @ c) < 1e-10 * scale * (1 + qd @ qd)
    np.testing.assert_allclose(C @ qd, c, atol=1e-10 * scale * (1 + np.abs(qd).max()))
    S = Mdot - 2.0 * C
    assert abs(x @ S @ x) < 1e-10 * scale * (1 + x @ x)


def test_mass_matrix_dot_against_finite_differences(heavy_wrist_robot, rng) -> None:
    q, qd, _ = random_states(rng, 1)
    q, qd = q[0], qd[0]
    fd = (heavy_wrist_robot.mass_matrix(q + FD_STEP * qd)
          - heavy_wrist_robot.mass_matrix(q - FD_STEP * qd)) / (2 * FD_STEP)
    np.testing.assert_allclose(np.array(heavy_wrist_robot.lagrange["mass_matrix_dot"](q, qd)),
                               fd, atol=1e-7)


@pytest.mark.parametrize("name", ["rnea", "forward_dynamics"])
def test_ad_derivatives_against_finite_differences(any_robot, rng, name) -> None:
    """The AD Jacobians an OCP uses (w.r.t. every input) agree with central differences."""
    f = any_robot.functions[name]
    args = [rng.uniform(-1.5, 1.5, f.size1_in(k)) for k in range(f.n_in())]
    syms = [ca.SX.sym(f.name_in(k), f.size1_in(k)) for k in range(f.n_in())]
    out = f(*syms)
    for k in range(f.n_in()):
        jac = ca.Function("j", syms, [ca.jacobian(out, syms[k])])
        J = np.array(jac(*args))
        fd = np.zeros_like(J)
        for i in range(f.size1_in(k)):
            ap = [a.copy() for a in args]
            am = [a.copy() for a in args]
            ap[k][i] += FD_STEP
            am[k][i] -= FD_STEP
            fd[:, i] = (np.array(f(*ap)).ravel() - np.array(f(*am)).ravel()) / (2 * FD_STEP)
        scale = 1.0 + np.abs(J).max()
        np.testing.assert_allclose(J, fd, atol=1e-6 * scale)


def _simulate_free(robot, x0: np.ndarray, t_end: float) -> tuple[np.ndarray, float]:
    """Torque-free motion with CVODES; returns the final state and the thrust's work [J]."""
    q, qd = ca.SX.sym("q", 6), ca.SX.sym("qd", 6)
    W = ca.SX.sym("W")
    qdd = robot.functions["forward_dynamics"](q, qd, ca.DM.zeros(6))
    Tn = robot.functions["fk_nozzle"](q)
    v_noz = ca.jtimes(Tn[:3, 3], q, qd)
    f_on_gun = Tn[:3, :3] @ ca.DM([0.0, 0.0, -robot.params.tool.thrust])
    x = ca.vertcat(q, qd, W)
    dae = {"x": x, "ode": ca.vertcat(qd, qdd, ca.dot(f_on_gun, v_noz))}
    F = ca.integrator("free", "cvodes", dae, 0.0, t_end, {"abstol": 1e-12, "reltol": 1e-12})
    xf = np.array(F(x0=np.concatenate([x0, [0.0]]))["xf"]).ravel()
    return xf[:12], float(xf[12])


def test_energy_conserved_torque_free(any_robot) -> None:
    """With zero torque, kinetic + potential energy changes only by the thrust's work."""
    x0 = np.array([0.3, 0.8, -1.1, 0.5, 0.9, -0.2, 0.5, -0.4, 0.6, 1.0, -0.8, 1.2])
    xf, work = _simulate_free(any_robot, x0, 1.0)
    e0 = sum(any_robot.energy(x0[:6], x0[6:]))
    e1 = sum(any_robot.energy(xf[:6], xf[6:]))
    assert abs(xf[:6] - x0[:6]).max() > 0.1  # it really moved (fell)
    assert abs(e1 - e0 - work) < 1e-6 * (1.0 + abs(e0))
    if any_robot.params.tool.thrust == 0.0:
        assert work == 0.0
    else:
        assert abs(work) > 1e-3  # the balance above is not trivially satisfied


@pytest.mark.skipif(compiler() is None, reason="no C compiler for CasADi code generation")
def test_compiled_equals_vm(seed_robot, rng) -> None:
    from spraybench.models.robot.model import Robot

    fast = Robot(seed_robot.params, codegen=True)
    q, qd, qdd = random_states(rng, 64)
    np.testing.assert_allclose(fast.rnea(q, qd, qdd), seed_robot.rnea(q, qd, qdd), atol=1e-11)
    np.testing.assert_allclose(fast.mass_matrix(q), seed_robot.mass_matrix(q), atol=1e-11)
    tau = seed_robot.rnea(q, qd, qdd)
    np.testing.assert_allclose(fast.forward_dynamics(q, qd, tau), qdd, atol=1e-9)


def test_operation_counts_are_sensible(seed_robot) -> None:
    ne = count_ops(seed_robot.functions["rnea"])
    lag = count_ops(seed_robot.lagrange["lagrange_tau"])
    assert 0 < ne.mul < lag.mul
    # sin and cos of q2..q6 only: joint 1 turns about the gravity axis, so q1 drops out
    assert ne.trig == 10
