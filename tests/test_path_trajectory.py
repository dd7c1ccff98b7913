"""Joint trajectories along paths: FK consistency, θ̇ = J⁻¹V and θ̈ against finite differences,
branch continuity, and the errors that name the arc length."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from spraybench.models.exceptions import InputError, UnreachablePose, WristSingularity
from spraybench.models.paths.branch_choice import BRANCH_RULE, check_branch, fit_limits
from spraybench.models.paths.geometry.curves import FixedHand, SpaceCurve
from spraybench.models.paths.geometry.paint_path import CurvePath
from spraybench.models.paths.geometry.seed_curves import PARABOLA_TILT_DEG, seed_parabola
from spraybench.models.paths.path_trajectory import (
    SEED_BRANCH,
    PathTrajectoryOptions,
    joint_rates,
    path_trajectory,
    path_trajectory_and_branch,
    poses,
    time_grid,
)
from spraybench.models.paths.scenarios import SCENARIOS, paint_path, reference_trajectory
from spraybench.models.paths.trajectory_info import PathInfo
from spraybench.models.robot.ik import ALL_BRANCHES, Branch
from spraybench.models.robot.model import Robot
from tests.tolerances import PATH_FD_ATOL, POSE_ATOL

PATH_NAMES = [s.name for s in SCENARIOS if s.kind == "path"]


@pytest.fixture(scope="module")
def trajectories(seed_robot):
    return {name: reference_trajectory(name, seed_robot) for name in PATH_NAMES}


def test_time_grid() -> None:
    t = time_grid(1.0, 0.3)
    np.testing.assert_allclose(t, [0, 0.3, 0.6, 0.9, 1.0])
    np.testing.assert_allclose(time_grid(0.9, 0.3), [0, 0.3, 0.6, 0.9])
    assert time_grid(0.9 + 1e-9, 0.3)[-1] == 0.9 + 1e-9 and len(time_grid(0.9 + 1e-9, 0.3)) == 4


@pytest.mark.parametrize("name", PATH_NAMES)
def test_fk_reproduces_the_path(seed_robot, trajectories, name) -> None:
    """FK of the joint history: wrist pose [t b n P_w] and the nozzle standoff before the spot."""
    tr = trajectories[name]
    m = tr.meta
    T = seed_robot.fk(tr.q)
    np.testing.assert_allclose(T[:, :3, 0], m.tangents, atol=POSE_ATOL)
    np.testing.assert_allclose(T[:, :3, 1], m.binormals, atol=POSE_ATOL)
    np.testing.assert_allclose(T[:, :3, 2], m.normals, atol=POSE_ATOL)
    np.testing.assert_allclose(T[:, :3, 3], m.wrist_points, atol=POSE_ATOL)
    Tn = seed_robot.fk_nozzle(tr.q)
    np.testing.assert_allclose(Tn[:, :3, 3] + m.standoff_m * Tn[:, :3, 2], m.points,
                               atol=POSE_ATOL)
    np.testing.assert_allclose(m.s, 0.5 * tr.t, atol=1e-12)
    assert tr.duration == pytest.approx(m.arc_length_m / 0.5, rel=1e-14)
    np.testing.assert_allclose(m.points, paint_path(name).frame(m.s).p, atol=1e-14)


@pytest.mark.parametrize("name", PATH_NAMES)
def test_joint_rates_reproduce_the_spot_velocity(seed_robot, trajectories, name) -> None:
    """J θ̇ is the wrist twist; the spray spot then moves at exactly S along the tangent."""
    tr = trajectories[name]
    m = tr.meta
    path = m.path
    k = path.kinematics(m.s, m.standoff_m + m.tool_length_m)
    tw = np.einsum("nij,nj->ni", seed_robot.jacobian(tr.q), tr.qd)
    lever = m.standoff_m + m.tool_length_m
    v_spot = tw[:, :3] + lever * np.cross(tw[:, 3:], m.normals)
    np.testing.assert_allclose(v_spot, 0.5 * k.tangent, atol=1e-12)
    np.testing.assert_allclose(tw[:, 3:], 0.5 * k.omega_s, atol=1e-12)
    # the nozzle's own velocity (not S: it sits `standoff` before the spot)
    v_noz = np.einsum("nij,nj->ni", seed_robot.jacobian_nozzle(tr.q), tr.qd)[:, :3]
    np.testing.assert_allclose(v_noz, v_spot - m.standoff_m * np.cross(tw[:, 3:],
                                                                          m.normals),
                               atol=1e-12)


def _q_qd_at(robot: Robot, path, s: np.ndarray, branch: Branch, S: float, lever: float,
             q_ref: np.ndarray):
    """q and θ̇ at arbitrary arc lengths, through the same building blocks, unwrapped to q_ref."""
    k = path.kinematics(s, lever)
    q = check_branch(robot, poses(k.wrist, k.t, k.b, k.n), branch).q
    q = q_ref + (q - q_ref + np.pi) % (2 * np.pi) - np.pi
    V = S * np.concatenate([k.wrist_s, k.omega_s], axis=1)
    A = S * S * np.concatenate([k.wrist_ss, k.omega_ss], axis=1)
    qd, qdd, _ = joint_rates(robot, q, V, A)
    return q, qd, qdd


@pytest.mark.parametrize("name", PATH_NAMES)
def test_joint_velocity_and_acceleration_against_finite_differences(seed_robot, trajectories,
                                                                    name) -> None:
    tr = trajectories[name]
    m = tr.meta
    path, S = m.path, m.speed_m_s
    lever = m.standoff_m + m.tool_length_m
    idx = np.linspace(1, len(tr.t) - 2, 6).astype(int)
    s = m.s[idx]
    br = Branch.parse(m.branch)
    h = 1e-6
    qp, qdp, _ = _q_qd_at(seed_robot, path, s + h, br, S, lever, tr.q[idx])
    qm, qdm, _ = _q_qd_at(seed_robot, path, s - h, br, S, lever, tr.q[idx])
    dt = h / S
    np.testing.assert_allclose(tr.qd[idx], (qp - qm) / (2 * dt), atol=PATH_FD_ATOL * 10)
    np.testing.assert_allclose(tr.qdd[idx], (qdp - qdm) / (2 * dt), atol=PATH_FD_ATOL * 10)


def test_jdot_term_against_finite_differences(seed_robot, rng) -> None:
    """J̇θ̇ by AD against d/dt of J(q(t)) θ̇ along q(t) = q0 + t θ̇."""
    from spraybench.models.evaluation.batch import BatchEvaluator
    from spraybench.models.paths.path_trajectory import jdot_qd_function

    q = rng.uniform(-np.pi, np.pi, (5, 6))
    qd = rng.uniform(-1, 1, (5, 6))
    jdq = BatchEvaluator(jdot_qd_function(seed_robot))(q, qd)[0]
    h = 1e-6
    Jp, Jm = seed_robot.jacobian(q + h * qd), seed_robot.jacobian(q - h * qd)
    fd = np.einsum("nij,nj->ni", (Jp - Jm) / (2 * h), qd)
    np.testing.assert_allclose(jdq, fd, atol=1e-7)
    assert isinstance(jdot_qd_function(seed_robot), ca.Function)


@pytest.mark.parametrize("name", [s.name for s in SCENARIOS])
def test_branch_continuity_along_every_scenario(seed_robot, name) -> None:
    """Every sample is the scenario branch's IK solution (mod 2π) and the history is smooth."""
    tr = reference_trajectory(name, seed_robot)
    br = Branch.parse(tr.meta.branch)
    T = seed_robot.fk(tr.q)
    ik = check_branch(seed_robot, T, br).q
    np.testing.assert_allclose(np.cos(ik - tr.q), 1.0, atol=1e-12)
    assert np.all(np.sign(np.sin(tr.q[:, 4])) == br.wrist)
    assert np.all(np.sign(np.sin(tr.q[:, 2])) == br.elbow)
    # no step larger than the rates allow (a branch jump would be ~π)
    dq = np.abs(np.diff(tr.q, axis=0))
    bound = np.abs(tr.qd).max(axis=0) * np.diff(tr.t).max() * 1.5 + 1e-9
    assert np.all(dq <= bound)
    lim = seed_robot.params.limits
    assert np.all(tr.q >= lim[:, 0] - 1e-9) and np.all(tr.q <= lim[:, 1] + 1e-9)


def test_margins_in_the_path_info(trajectories, seed_robot) -> None:
    for tr in trajectories.values():
        m = tr.meta
        assert m.min_abs_sin_q5 == pytest.approx(np.abs(np.sin(tr.q[:, 4])).min(), abs=1e-15)
        cond = np.linalg.cond(seed_robot.jacobian(tr.q))
        assert m.max_cond_jacobian == pytest.approx(cond.max(), rel=1e-12)
        assert isinstance(m, PathInfo) and m.duration_s == tr.duration
        assert m.arc_length_m == m.path.length
        for samples in (m.points, m.tangents, m.binormals, m.normals, m.wrist_points):
            assert samples.shape == (tr.t.size, 3)


def test_speed_and_dt_options(seed_robot) -> None:
    path = paint_path("helix")
    a = path_trajectory(seed_robot, path, PathTrajectoryOptions(speed=0.5, dt=0.02))
    b = path_trajectory(seed_robot, path, PathTrajectoryOptions(speed=1.0, dt=0.01))
    assert b.duration == pytest.approx(a.duration / 2, rel=1e-14)
    np.testing.assert_allclose(b.q, a.q, atol=1e-12)  # same s samples
    np.testing.assert_allclose(b.qd, 2 * a.qd, atol=1e-12)
    np.testing.assert_allclose(b.qdd, 4 * a.qdd, atol=1e-11)
    c = path_trajectory(seed_robot, path, PathTrajectoryOptions(standoff=0.25))
    np.testing.assert_allclose(np.linalg.norm(c.meta.points - c.meta.wrist_points, axis=1),
                               0.35, atol=1e-12)


# ----------------------------------------------------------------------------- errors

def _radial_line(x0: float, x1: float) -> CurvePath:
    """Spot along x at y = z = 0, gun straight down: q1 = 0, sin q5 = 1, q234 = −π/2.

    Then the arm's plane point of the wrist is (px, py) = (x, 0.3) exactly (P_w z = 0.3 = d1,
    py = Pz − d1 − s234 l4 = l4), so the wrist leaves the reach l2 + l3 = 2.2 m at
    x = √(2.2² − 0.3²).
    """
    u = ca.SX.sym("u")
    r = ca.vertcat(x0 + u * (x1 - x0), 0, 0)
    return CurvePath(SpaceCurve("radial", u, r, (0.0, 1.0)), FixedHand((1, 0, 0), (0, 0, -1)))


def test_leaving_the_workspace_names_the_arc_length(seed_robot) -> None:
    x_exit = math.sqrt(2.2 ** 2 - 0.3 ** 2)
    opt = PathTrajectoryOptions(sin_q3_tol=1e-9, branch=SEED_BRANCH)
    with pytest.raises(UnreachablePose) as exc:
        path_trajectory(seed_robot, _radial_line(1.0, 2.5), opt)
    assert exc.value.where == f"arc length s = {x_exit - 1.0:.3f} m"
    assert "goes up to 317.9 mm outside" in str(exc.value)  # √(2.5² + 0.3²) − 2.2
    # with the default elbow tolerance the first failure is earlier, where |sin q3| = 0.02
    # (0.1 mm before the boundary, between two samples 5 mm apart)
    c3 = math.sqrt(1 - 0.02 ** 2)
    x_tol = math.sqrt(1 + 1.44 + 2.4 * c3 - 0.09)
    with pytest.raises(UnreachablePose) as exc:
        path_trajectory(seed_robot, _radial_line(1.0, 2.5),
                        PathTrajectoryOptions(branch=SEED_BRANCH))
    assert exc.value.where == f"arc length s = {x_tol - 1.0:.3f} m"


def test_seed_parabola_meets_the_wrist_singularity_on_every_branch(seed_robot) -> None:
    """With n = +N horizontal, sin q5 = 0 where n is perpendicular to the arm plane.

    Independent reference: c5 = n·(sin q1, −cos q1, 0) with q1 the azimuth of the wrist point
    (3.8), from the path frames alone; the error names the arc length where |sin q5| first
    drops below the tolerance.
    """
    path = seed_parabola(0.0)
    tol = PathTrajectoryOptions().sin_q5_tol

    def sin_q5(s: float) -> float:
        k = path.kinematics(np.array([s]), 0.3)
        q1 = math.atan2(k.wrist[0, 1], k.wrist[0, 0])
        c5 = math.sin(q1) * k.n[0, 0] - math.cos(q1) * k.n[0, 1]
        return math.sqrt(max(0.0, 1 - c5 * c5))

    s_sing = brentq(lambda s: sin_q5(s) - tol, 1.0, 1.194)
    for br in ALL_BRANCHES:
        with pytest.raises((WristSingularity, UnreachablePose)) as exc:
            path_trajectory(seed_robot, path, PathTrajectoryOptions(branch=br))
        if isinstance(exc.value, WristSingularity):
            assert exc.value.where == f"arc length s = {s_sing:.3f} m"
    with pytest.raises(WristSingularity):
        path_trajectory(seed_robot, path, PathTrajectoryOptions(branch=SEED_BRANCH))


def test_jump_safety_net(seed_robot) -> None:
    """The step-versus-rates check fires when its tolerance is below the trapezoid error."""
    with pytest.raises(InputError, match="jumps between samples") as exc:
        path_trajectory(seed_robot, paint_path("helix"),
                        PathTrajectoryOptions(jump_tol=1e-14, branch=SEED_BRANCH))
    assert exc.value.where.startswith("arc length s = ")


def test_polyline_is_rejected(seed_robot) -> None:
    with pytest.raises(InputError, match="teach-in"):
        path_trajectory(seed_robot, paint_path("teach-plate"))


def test_joint_limits_are_enforced(seed_robot) -> None:
    p = seed_robot.params
    links = list(p.links)
    links[0] = dataclasses.replace(links[0], limits=(-0.1, 0.6))  # helix q1 runs 0.45 → 0.89
    robot = Robot(dataclasses.replace(p, links=tuple(links)))
    with pytest.raises(InputError, match="joint 1 sweeps"):
        path_trajectory(robot, paint_path("helix"))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"speed": 0.0}, "speed"), ({"dt": -1.0}, "dt"), ({"speed": float("nan")}, "speed"),
    ({"standoff": -0.1}, "standoff"), ({"sin_q5_tol": 0.0}, "sin_q5_tol"),
    ({"branch": (0, 1, 1)}, "Branch"),
])
def test_bad_options(kwargs, match) -> None:
    with pytest.raises(InputError, match=match):
        PathTrajectoryOptions(**kwargs)


# ---- the IK branch: "auto" by default (issue 12, item 7)

def test_a_history_crossing_180_deg_is_shifted_by_2pi_into_its_limits() -> None:
    """A roll from −170° down to −190° (unwrapped) fits [−90°, 270°] once shifted by +360°;
    it fits no shift of [−180°, 180°]."""
    q = np.zeros((21, 6))
    q[:, 5] = np.radians(np.linspace(-170.0, -190.0, 21))
    wide = np.tile(np.radians([-180.0, 180.0]), (6, 1))
    shifted = wide.copy()
    shifted[5] = np.radians([-90.0, 270.0])
    out, bad = fit_limits(q, shifted)
    assert bad is None
    np.testing.assert_allclose(out[:, 5], q[:, 5] + 2.0 * math.pi, atol=1e-15)
    np.testing.assert_array_equal(out[:, :5], q[:, :5])
    out, bad = fit_limits(q, wide)
    assert bad == 5 and out is q


def test_the_default_branch_is_chosen_among_the_feasible_ones(seed_robot) -> None:
    """The tilted parabola runs only on front/elbow-/wrist- (the scenario's branch): the default
    finds it, and its samples equal the explicit branch's."""
    path = seed_parabola(PARABOLA_TILT_DEG)
    tr, sel = path_trajectory_and_branch(seed_robot, path, PathTrajectoryOptions(dt=0.02))
    assert sel.rule == BRANCH_RULE and sel.branch == Branch(0, -1, -1)
    assert [o.feasible for o in sel.tried] == [br == Branch(0, -1, -1) for br in ALL_BRANCHES]
    assert tr.meta.branch == "front/elbow-/wrist-"
    ref = path_trajectory(seed_robot, path, PathTrajectoryOptions(dt=0.02, branch=sel.branch))
    np.testing.assert_array_equal(tr.q, ref.q)


def test_no_feasible_branch_along_a_path_lists_the_reasons(seed_robot) -> None:
    with pytest.raises(InputError) as exc:
        path_trajectory(seed_robot, seed_parabola(0.0))
    msg = str(exc.value)
    assert msg.startswith("path 'parabola': no IK branch is feasible: ") and "\n" not in msg
    # the same reason on all eight branches is said once
    assert "no IK branch is feasible: every branch: wrist singularity at arc length s = " in msg


def test_the_path_choice_is_the_stated_rule(seed_robot) -> None:
    """Brute force over the branches on the helix: each planned explicitly, scored by hand."""
    path = paint_path("helix")
    scores = {}
    for br in ALL_BRANCHES:
        try:
            q = path_trajectory(seed_robot, path, PathTrajectoryOptions(dt=0.02, branch=br)).q
        except (InputError, UnreachablePose, WristSingularity):
            continue
        margin = np.minimum(np.abs(np.sin(q[:, 4])), np.abs(np.sin(q[:, 2]))).min()
        scores[br] = (float(margin), float(np.abs(np.diff(q, axis=0)).sum()))
    best = max(m for m, _ in scores.values())
    tied = [br for br in ALL_BRANCHES if br in scores and scores[br][0] >= best - 1e-9]
    least = min(scores[br][1] for br in tied)
    expected = next(br for br in tied if scores[br][1] <= least + 1e-9)
    runs = [path_trajectory_and_branch(seed_robot, path, PathTrajectoryOptions(dt=0.02))[1]
            for _ in range(2)]
    assert runs[0].branch == expected and runs[0].summary() == runs[1].summary()
    assert {o.branch for o in runs[0].tried if o.feasible} == set(scores)
