"""Numerical IK (models/robot/ik/numeric.py, follow.py, se3.py) against the closed form and FK.

The seed robot has the closed form; with ``ik_method="numeric"`` the same robot is solved by
the multi-start search, so every closed-form solution is an independent reference.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from spraybench.models import IKUnsupported, UnreachablePose
from spraybench.models.exceptions import InputError, LimitWarning
from spraybench.models.robot.ik import ALL_BRANCHES, wrap_angle
from spraybench.models.robot.ik.numeric import halton_starts, pose_residuals
from spraybench.models.robot.ik.se3 import interpolate_pose, rotation_exp, rotation_log
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.tolerances import IK_FK_TOL_M, IK_FK_TOL_RAD
from tests.tolerances import IK_MATCH_ATOL, IK_NONSINGULAR_MARGIN, KIN_ATOL

POSES = 150


@pytest.fixture(scope="module")
def numeric_seed(seed_robot: Robot) -> Robot:
    return Robot(seed_robot.params, ik_method="numeric")


def _contains(sols: np.ndarray, q: np.ndarray) -> bool:
    return bool(len(sols)) and bool(
        np.min(np.max(np.abs(wrap_angle(sols - q)), axis=1)) < IK_MATCH_ATOL)


def _random_poses(robot: Robot, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    lim = robot.params.limits
    q = rng.uniform(lim[:, 0], lim[:, 1], (n, 6))
    return q, robot.fk(q)


def _nonsingular(sols: np.ndarray, T: np.ndarray) -> bool:
    return bool(np.all(np.abs(np.sin(sols[:, 4])) > IK_NONSINGULAR_MARGIN)
                and np.all(np.abs(np.sin(sols[:, 2])) > IK_NONSINGULAR_MARGIN)
                and np.hypot(T[0, 3], T[1, 3]) > IK_NONSINGULAR_MARGIN)


def test_rotation_log_matches_scipy_up_to_pi(rng) -> None:
    rv = Rotation.random(400, random_state=1).as_rotvec()
    near_pi = rv / np.linalg.norm(rv, axis=1, keepdims=True) * (np.pi - 10.0 ** -rng.uniform(
        1, 12, (400, 1)))
    small = rv * 10.0 ** -rng.uniform(3, 12, (400, 1))
    for phi in (rv, near_pi, small):
        R = Rotation.from_rotvec(phi).as_matrix()
        np.testing.assert_allclose(rotation_log(R), phi, atol=1e-9)
        np.testing.assert_allclose(rotation_exp(phi), R, atol=KIN_ATOL)


def test_interpolated_poses_are_rigid_and_end_at_the_ends(seed_robot) -> None:
    T0, T1 = seed_robot.fk(np.zeros(6) + 0.1), seed_robot.fk(np.array([1, -1, 2, 0.5, 2, 3.0]))
    W = interpolate_pose(T0, T1, np.linspace(0.0, 1.0, 7))
    np.testing.assert_allclose(W[0], T0, atol=KIN_ATOL)
    np.testing.assert_allclose(W[-1], T1, atol=KIN_ATOL)
    R = W[:, :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape),
                               atol=KIN_ATOL)


def test_halton_starts_are_fixed_and_cover_every_turn() -> None:
    s = halton_starts(64)
    np.testing.assert_array_equal(s, halton_starts(64))
    assert s.shape == (64, 6) and np.all(s >= -np.pi) and np.all(s < np.pi)
    for j in range(6):  # every joint's starts spread over the whole turn
        assert np.histogram(s[:, j], bins=4, range=(-np.pi, np.pi))[0].min() >= 8


def test_numeric_ik_includes_every_closed_form_solution(seed_robot, numeric_seed, rng) -> None:
    q, T = _random_poses(seed_robot, rng, POSES)
    checked = 0
    for k in range(POSES):
        closed = seed_robot.ik(T[k])
        if not _nonsingular(closed, T[k]):
            continue
        checked += 1
        found = numeric_seed.ik(T[k])
        for x in closed:
            assert _contains(found, x), (k, x, found)
        for x in found:  # and nothing else: every numerical solution is a closed-form one
            assert _contains(closed, x), (k, x, closed)
        pos, rot = pose_residuals(seed_robot.fk(found), np.broadcast_to(T[k], (len(found), 4, 4)))
        assert pos.max() <= IK_FK_TOL_M and rot.max() <= IK_FK_TOL_RAD
        assert _contains(found, q[k])  # the round trip
    assert checked >= 0.8 * POSES


def test_numeric_batch_matches_closed_form_batch(seed_robot, numeric_seed, rng) -> None:
    _, T = _random_poses(seed_robot, rng, 40)
    closed, found = seed_robot.ik(T), numeric_seed.ik(T)
    assert found.shape == closed.shape == (40, len(ALL_BRANCHES), 6)
    checked = 0
    for k in range(40):
        c = closed[k][~np.isnan(closed[k, :, 0])]
        if not _nonsingular(c, T[k]):
            continue
        np.testing.assert_array_equal(np.isnan(found[k, :, 0]), np.isnan(closed[k, :, 0]))
        ok = ~np.isnan(closed[k, :, 0])
        assert np.max(np.abs(wrap_angle(found[k, ok] - closed[k, ok]))) < IK_MATCH_ATOL
        checked += 1
    assert checked >= 0.8 * 40  # 40 of 40 now: the nonsingular poses are compared


def test_respect_limits_drops_what_the_closed_form_drops(seed_robot, rng) -> None:
    doc_limits = seed_robot.params.limits.copy()
    doc_limits[1] = np.radians([-60.0, 100.0])
    from dataclasses import replace

    links = tuple(replace(lk, limits=tuple(doc_limits[i])) for i, lk in
                  enumerate(seed_robot.params.links))
    params = replace(seed_robot.params, links=links)
    closed, numeric = Robot(params), Robot(params, ik_method="numeric")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        _, T = _random_poses(seed_robot, rng, 30)
    for k in range(30):
        try:
            c = closed.ik(T[k])
        except UnreachablePose:
            with pytest.raises(UnreachablePose, match="violates the joint limits"):
                numeric.ik(T[k])
            continue
        if not _nonsingular(c, T[k]):
            continue
        n = numeric.ik(T[k])
        assert len(n) == len(c) and all(_contains(n, x) for x in c)
        assert np.all(n >= params.limits[:, 0]) and np.all(n <= params.limits[:, 1])


def test_near_returns_the_solution_reached_from_the_start(seed_robot, numeric_seed, rng) -> None:
    q, T = _random_poses(seed_robot, rng, 20)
    for robot in (seed_robot, numeric_seed):
        got = robot.ik(T, near=q + 0.01)
        np.testing.assert_allclose(got, q, atol=IK_MATCH_ATOL)
        np.testing.assert_allclose(robot.ik(T[3], near=q[3] - 0.02), q[3], atol=IK_MATCH_ATOL)
    far = seed_robot.fk(np.zeros(6))
    far[:3, 3] = [10.0, 0.0, 0.0]
    with pytest.raises(UnreachablePose, match="does not reach"):
        numeric_seed.ik(far, near=np.zeros(6))
    with pytest.raises(UnreachablePose, match="none of its 64 starts"):
        numeric_seed.ik(far)


def test_ik_branch_continues_the_closed_form_branch(seed_robot, numeric_seed) -> None:
    """A joint path on one branch: the numerical continuation follows the closed form's."""
    s = np.linspace(0.0, 1.0, 60)[:, None]
    q = np.array([0.3, -0.6, 1.1, 0.2, 0.8, -1.0]) + s * np.array([1.5, 0.8, 0.6, -1.0, 1.2, 2.0])
    T = seed_robot.fk(q)
    whole = 0
    for br in ALL_BRANCHES:
        closed, num = seed_robot.ik_branch(T, br), numeric_seed.ik_branch(T, br)
        ok = closed["outside_m"] <= 0.0
        if not ok.all():  # the branch leaves the workspace: the continuation stops there too
            assert num["outside_m"][~ok].min() > IK_FK_TOL_M
            continue
        assert np.all(num["outside_m"] == 0.0)
        np.testing.assert_allclose(wrap_angle(num["q"] - closed["q"]), 0.0, atol=IK_MATCH_ATOL)
        np.testing.assert_allclose(num["sin_q5"], closed["sin_q5"], atol=IK_MATCH_ATOL)
        whole += 1
    assert whole >= len(ALL_BRANCHES) // 2  # 4 of 8 now stay in the workspace all along


def test_method_switch_and_a_robot_without_closed_form(tmp_path, seed_robot, rng) -> None:
    from dataclasses import replace

    with pytest.raises(InputError, match="ik_method"):
        Robot(seed_robot.params, ik_method="newton")
    links = list(seed_robot.params.links)
    links[1] = replace(links[1], d=0.12)  # a shoulder offset the closed form does not handle
    params = replace(seed_robot.params, links=tuple(links))
    auto = Robot(params)
    assert not auto.closed_form and auto.summary()["ik_method"] == "numeric"
    with pytest.raises(IKUnsupported):
        Robot(params, ik_method="closed-form").ik(auto.fk(np.full(6, 0.4)))
    q, T = _random_poses(auto, rng, 20)
    for k in range(20):
        sols = auto.ik(T[k])
        assert _contains(sols, q[k]) or not _nonsingular(sols, T[k])
        pos, rot = pose_residuals(auto.fk(sols), np.broadcast_to(T[k], (len(sols), 4, 4)))
        assert pos.max() <= IK_FK_TOL_M and rot.max() <= IK_FK_TOL_RAD
    assert load_robot(ik_method="numeric").summary()["ik_method"] == "numeric"


def test_bench_round_trip_counts(numeric_seed) -> None:
    """The benchmark's round trip (studies/bench/robot/ik.py) on a few poses: sane counts."""
    from spraybench.studies.bench.robot.ik import _closed_form_share, _round_trip

    r = _round_trip(numeric_seed, 24, np.random.default_rng(3))
    assert r["checked"] == 1.0 and r["success"] >= 0.9 and 1.0 <= r["per_pose"] <= 8.0
    assert r["per_pose"] == sum(len(s) for s in r["sols"]) / 24
    assert _closed_form_share(r["T"], r["sols"]) >= 0.9
