"""FK, Jacobian and closed-form IK, checked against Pinocchio, AD, finite differences and FK."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from spraybench.models import ShoulderSingularity, UnreachablePose, WristSingularity
from spraybench.models.exceptions import LimitWarning
from spraybench.models.robot.ik import ALL_BRANCHES, wrap_angle
from tests.conftest import random_states
from tests.tolerances import FD_ATOL, FD_STEP, KIN_ATOL

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip 'pin') is the independent reference")
from spraybench.studies.robot.pin_reference import build_pinocchio  # noqa: E402


def test_seed_fk_closed_forms(seed_robot, rng) -> None:
    """n and P of the seed notes (checked symbolically there), at random q."""
    q = rng.uniform(-np.pi, np.pi, 6)
    c, s = np.cos(q), np.sin(q)
    c234, s234 = np.cos(q[1] + q[2] + q[3]), np.sin(q[1] + q[2] + q[3])
    c23, s23 = np.cos(q[1] + q[2]), np.sin(q[1] + q[2])
    T = seed_robot.fk(q)
    n = [s[0] * c[4] + c[0] * s[4] * c234, s[0] * s[4] * c234 - c[0] * c[4], s[4] * s234]
    r = 1.0 * c[1] + 1.2 * c23 + 0.3 * c234
    P = [r * c[0], r * s[0], 0.30 + 1.0 * s[1] + 1.2 * s23 + 0.3 * s234]
    np.testing.assert_allclose(T[:3, 2], n, atol=KIN_ATOL)
    np.testing.assert_allclose(T[:3, 3], P, atol=KIN_ATOL)


@pytest.mark.filterwarnings("ignore::spraybench.models.exceptions.LimitWarning")
def test_fk_matches_pinocchio(any_robot, rng) -> None:
    model, data, fid = build_pinocchio(any_robot.params)
    q, _, _ = random_states(rng, 50)
    T = any_robot.fk(q)
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        np.testing.assert_allclose(T[k], data.oMf[fid].homogeneous, atol=KIN_ATOL)


def test_jacobian_matches_pinocchio_and_ad(any_robot, rng) -> None:
    model, data, fid = build_pinocchio(any_robot.params)
    q, _, _ = random_states(rng, 20)
    J = any_robot.jacobian(q)
    qs = ca.SX.sym("q", 6)
    T = any_robot.functions["fk"](qs)
    Jv_ad = ca.Function("jv", [qs], [ca.jacobian(T[:3, 3], qs)])
    for k in range(len(q)):
        Jp = pin.computeFrameJacobian(model, data, q[k], fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[k], Jp, atol=KIN_ATOL)
        np.testing.assert_allclose(J[k][:3], np.array(Jv_ad(q[k])), atol=KIN_ATOL)


def test_jacobian_against_finite_differences(any_robot, rng) -> None:
    """Linear rows: dP/dq. Angular rows: the axial vector of dR/dq_i R^T."""
    q = rng.uniform(-np.pi, np.pi, 6)
    J = any_robot.jacobian(q)
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = FD_STEP
        Tp, Tm = any_robot.fk(q + dq), any_robot.fk(q - dq)
        dP = (Tp[:3, 3] - Tm[:3, 3]) / (2 * FD_STEP)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * FD_STEP) @ any_robot.fk(q)[:3, :3].T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(J[:3, i], dP, atol=FD_ATOL)
        np.testing.assert_allclose(J[3:, i], w, atol=FD_ATOL)


def test_nozzle_is_tool_length_along_z6(any_robot, rng) -> None:
    q = rng.uniform(-np.pi, np.pi, 6)
    T6, Tn = any_robot.fk(q), any_robot.fk_nozzle(q)
    np.testing.assert_allclose(Tn[:3, 3], T6[:3, 3] + any_robot.params.tool.length * T6[:3, 2],
                               atol=KIN_ATOL)


def test_batched_equals_single(seed_robot, rng) -> None:
    q, _, _ = random_states(rng, 7)
    Tb, Jb = seed_robot.fk(q), seed_robot.jacobian(q)
    assert Tb.shape == (7, 4, 4) and Jb.shape == (7, 6, 6)
    for k in range(7):
        np.testing.assert_array_equal(Tb[k], seed_robot.fk(q[k]))
        np.testing.assert_array_equal(Jb[k], seed_robot.jacobian(q[k]))


def test_bad_shapes_are_rejected(seed_robot) -> None:
    with pytest.raises(ValueError, match=r"Robot\.fk: q: must have shape \(6,\) or \(N, 6\)"):
        seed_robot.fk(np.zeros(5))


# ------------------------------------------------------------------------------- IK

joint_vectors = arrays(np.float64, 6, elements=st.floats(-np.pi + 1e-6, np.pi - 1e-6))


@settings(max_examples=300, deadline=None)
@given(q=joint_vectors)
def test_fk_ik_round_trip(seed_robot, q) -> None:
    """Every configuration is among the solutions of its own pose (away from singularities)."""
    if abs(np.sin(q[4])) < 1e-6 or abs(np.sin(q[2])) < 1e-6:
        return  # the singular set has measure zero; its behaviour is tested separately
    T = seed_robot.fk(q)
    if np.hypot(T[0, 3], T[1, 3]) < 1e-6:
        return
    sols = seed_robot.ik(T)
    assert 1 <= len(sols) <= 8
    for s in sols:
        np.testing.assert_allclose(seed_robot.fk(s), T, atol=1e-9)
    dist = np.abs(wrap_angle(sols - q)).max(axis=1).min()
    # Near (not at) a singularity the inverse is ill-conditioned: an FK round-off of ~1e-16 m
    # maps to a joint error of ~1e-16 / sigma_min(J). Hypothesis finds such corners (elbow
    # and wrist both within 1e-3 of singular gives sigma_min ~ 1e-10), so the bound scales.
    sigma_min = np.linalg.svd(seed_robot.jacobian(q), compute_uv=False)[-1]
    assert dist < max(1e-9, 1e-14 / sigma_min)


def test_generic_pose_has_eight_distinct_solutions(seed_robot) -> None:
    """A wrist point well inside the workspace is reached by all 8 branches."""
    sols = seed_robot.ik_paint(np.array([1.8, 0.6, 0.9]), np.array([0.0, 0.0, 1.0]),
                               np.array([1.0, 0.0, 0.0]))
    assert len(sols) == 8
    d = np.abs(wrap_angle(sols[:, None, :] - sols[None, :, :])).max(axis=2)
    assert np.all(d[~np.eye(8, dtype=bool)] > 1e-3)


def test_batch_ik_branch_order(seed_robot, rng) -> None:
    q, _, _ = random_states(rng, 30)
    out = seed_robot.ik(seed_robot.fk(q))
    assert out.shape == (30, 8, 6)
    for k, br in enumerate(ALL_BRANCHES):
        ok = ~np.isnan(out[:, k, 0])
        Tk = seed_robot.fk(out[ok, k])
        np.testing.assert_allclose(Tk, seed_robot.fk(q[ok]), atol=1e-9)
        assert np.all(np.sign(out[ok, k, 2]) == br.elbow)
        assert np.all(np.sign(np.sin(out[ok, k, 4])) == br.wrist)


def test_paint_point_form(seed_robot) -> None:
    point = np.array([1.6, 0.7, 0.8])
    t = np.array([0.0, 0.0, 1.0])
    n = np.array([0.8, 0.6, 0.0])
    sols = seed_robot.ik_paint(point, t, n, standoff=0.25)
    for q in sols:
        Tn = seed_robot.fk_nozzle(q)
        np.testing.assert_allclose(Tn[:3, 3] + 0.25 * Tn[:3, 2], point, atol=1e-9)
        np.testing.assert_allclose(Tn[:3, 2], n, atol=1e-12)
        np.testing.assert_allclose(Tn[:3, 0], t, atol=1e-12)


def test_unreachable_gives_distance(seed_robot) -> None:
    T = seed_robot.fk(np.array([0.2, 0.3, -0.4, 0.1, 0.8, 0.2]))
    T[:3, 3] *= 3.0
    with pytest.raises(UnreachablePose) as err:
        seed_robot.ik(T, where="test pose")
    # the wrist point moved radially; the distance is measured from the outer annulus
    assert 0.0 < err.value.distance_m < np.linalg.norm(T[:3, 3])
    assert "mm outside the workspace" in str(err.value) and "test pose" in str(err.value)


def test_wrist_singularity_is_named(seed_robot) -> None:
    T = seed_robot.fk(np.array([0.2, 0.3, -0.4, 0.1, 0.0, 0.2]))
    with pytest.raises(WristSingularity, match=r"wrist singularity.*\|sin q5\|"):
        seed_robot.ik(T)


def test_wrist_singularity_tolerance_is_configurable(seed_robot) -> None:
    from spraybench.models.robot.model import Robot

    T = seed_robot.fk(np.array([0.2, 0.3, -0.4, 0.1, 1e-4, 0.2]))
    assert len(seed_robot.ik(T)) > 0
    strict = Robot(seed_robot.params, sin_q5_tol=1e-3)
    with pytest.raises(WristSingularity):
        strict.ik(T)


def test_shoulder_singularity(seed_robot) -> None:
    T = np.eye(4)
    T[:3, :3] = seed_robot.fk(np.array([0, 1.2, -0.5, 0.1, 0.7, 0.0]))[:3, :3]
    T[:3, 3] = [0.0, 0.0, 1.5]
    with pytest.raises(ShoulderSingularity):
        seed_robot.ik(T)


def test_limits_filter_solutions(heavy_wrist_robot) -> None:
    """heavy_wrist has q1 in [-170, 170] deg: a pose facing -x keeps no 'front' solution."""
    q = np.array([np.radians(175.0), 0.6, -0.9, 0.3, 1.1, -0.5])
    with pytest.warns(LimitWarning, match="joint 1 = 175 deg is outside its limits"):
        T = heavy_wrist_robot.fk(q)
    free = heavy_wrist_robot.ik(T, respect_limits=False)
    limited = heavy_wrist_robot.ik(T)
    assert len(limited) < len(free)
    lim = heavy_wrist_robot.params.limits
    assert np.all((limited >= lim[:, 0] - 1e-12) & (limited <= lim[:, 1] + 1e-12))
