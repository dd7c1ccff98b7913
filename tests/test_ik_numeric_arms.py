"""Numerical IK on the shipped URDF arms (UR5, PUMA 560): round trips, continuation, the CLI.

Neither arm has the seed's structure, so ``ik_method="auto"`` is the numerical search; the
reference is FK (the original joint vector must be among the solutions, every solution must
reproduce the pose).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from spraybench.models.robot.ik import wrap_angle
from spraybench.models.robot.ik.follow import follow
from spraybench.models.robot.ik.numeric import pose_residuals
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import data_file
from spraybench.models.tolerances import IK_FK_TOL_M, IK_FK_TOL_RAD
from tests.test_path_cli import run
from tests.tolerances import IK_MATCH_ATOL

ARMS = ["ur5.toml", "puma560.toml"]
POSES = 60


@pytest.fixture(scope="module", params=ARMS)
def arm(request: pytest.FixtureRequest) -> Robot:
    return load_robot(data_file(request.param))


def test_urdf_arms_use_the_numerical_search(arm) -> None:
    assert not arm.closed_form and arm.summary()["ik_method"] == "numeric"


def test_round_trip_over_random_poses(arm, rng) -> None:
    lim = arm.params.limits
    q = rng.uniform(lim[:, 0], lim[:, 1], (POSES, 6))
    T = arm.fk(q)
    sols = arm.ik(T)  # the batch form: (N, 8, 6)
    assert sols.shape == (POSES, 8, 6)
    hits = 0
    for k in range(POSES):
        found = arm.ik(T[k])
        pos, rot = pose_residuals(arm.fk(found), np.broadcast_to(T[k], (len(found), 4, 4)))
        assert pos.max() <= IK_FK_TOL_M and rot.max() <= IK_FK_TOL_RAD
        assert np.all(found >= lim[:, 0]) and np.all(found <= lim[:, 1])
        hits += bool(np.min(np.max(np.abs(wrap_angle(found - q[k])), axis=1)) < IK_MATCH_ATOL)
    assert hits >= 0.95 * POSES


def test_continuation_follows_a_joint_path_without_jumps(arm) -> None:
    s = np.linspace(0.0, 1.0, 40)[:, None]
    lim = arm.params.limits
    mid = 0.5 * (np.maximum(lim[:, 0], -2.0) + np.minimum(lim[:, 1], 2.0))
    q = mid + 0.3 + s * np.array([0.6, -0.4, 0.5, 0.7, -0.5, 0.9])
    q[:, 4] = 0.8 + 0.4 * s[:, 0]  # the wrist stays away from sin q5 = 0
    T = arm.fk(q)
    got, resid = follow(arm.kinematics(), T, q[:1])
    assert np.all(resid == 0.0)
    np.testing.assert_allclose(got[0], q, atol=IK_MATCH_ATOL)


def test_cli_ik_on_a_urdf_arm(capsys, arm) -> None:
    lim = arm.params.limits
    q = 0.5 * (np.maximum(lim[:, 0], -2.0) + np.minimum(lim[:, 1], 2.0)) + 0.3
    T = arm.fk(q)
    rc, out, err = run(capsys, "ik", "--robot", str(arm.params.source), "--json", "--pose",
                       *[str(x) for x in T.ravel()])
    assert rc == 0, err
    data = json.loads(out)
    assert data["ik_method"] == "numeric" and max(data["fk_residual"]) < IK_FK_TOL_M
    sols = np.array(data["solutions_rad"])
    assert np.min(np.max(np.abs(wrap_angle(sols - q)), axis=1)) < IK_MATCH_ATOL


@pytest.mark.filterwarnings("ignore::spraybench.models.exceptions.LimitWarning")
def test_teach_through_knots_of_a_joint_path(arm) -> None:
    """Knots placed by FK along a joint path: teach-in on that path's branch gives its angles."""
    from spraybench.models.paths.knots import KnotSet
    from spraybench.models.paths.teach import TeachOptions, teach_trajectory
    from spraybench.models.robot.ik import ALL_BRANCHES
    from spraybench.models.robot.ik.numeric import branch_labels

    lim = arm.params.limits
    s = np.linspace(0.0, 1.0, 6)[:, None]
    q = 0.5 * (np.maximum(lim[:, 0], -2.0) + np.minimum(lim[:, 1], 2.0)) + 0.3 + s * np.array(
        [0.5, -0.3, 0.4, 0.5, 0.0, 0.6])
    q[:, 4] = 0.9 + 0.3 * s[:, 0]
    q[:, 2] = q[0, 2] * (1.0 + s[:, 0])  # away from sin q3 = 0, where the margins stop a path
    T = arm.fk(q)
    opt = TeachOptions(speed=0.2)
    n, t = T[:, :3, 2], T[:, :3, 0]
    knots = KnotSet("joint-path", T[:, :3, 3] + opt.lever(arm) * n, t, n)
    tr = teach_trajectory(arm, knots, opt)  # branch "auto"
    pos, rot = pose_residuals(arm.fk(tr.knot_q), T)
    assert pos.max() <= IK_FK_TOL_M and rot.max() <= IK_FK_TOL_RAD
    labels = branch_labels(arm.ik(T[0], respect_limits=False), T[0])
    assert len(set(labels.tolist())) == len(labels)  # the branches are told apart
    first = arm.ik(T[0], respect_limits=False)
    br = ALL_BRANCHES[int(labels[np.argmin(np.max(np.abs(wrap_angle(first - q[0])), axis=1))])]
    tr = teach_trajectory(arm, knots, TeachOptions(speed=0.2, branch=br))
    np.testing.assert_allclose(wrap_angle(tr.knot_q - q), 0.0, atol=IK_MATCH_ATOL)
