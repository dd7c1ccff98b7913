"""Paths, taught knots and the CLI on a robot solved by the numerical IK.

The seed robot with ``ik_method="numeric"`` must plan every motion as the closed form does:
the same branch chosen by the same rule, the same joint samples, and the same errors (kind and
place) at the singularity margins and the joint limits, because the numerical branch is
continued from sample to sample (models/robot/ik/follow.py).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from spraybench.models import UnreachablePose, WristSingularity
from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.seed_curves import seed_parabola
from spraybench.models.paths.path_trajectory import (
    SEED_BRANCH,
    PathTrajectoryOptions,
    path_trajectory,
    path_trajectory_and_branch,
)
from spraybench.models.paths.scenarios import paint_path, scenario_knots
from spraybench.models.paths.teach import TeachOptions, teach_trajectory
from spraybench.models.robot.model import Robot
from tests.test_path_cli import run
from tests.test_path_trajectory import _radial_line
from tests.tolerances import IK_MATCH_ATOL


@pytest.fixture(scope="module")
def numeric_seed(seed_robot: Robot) -> Robot:
    return Robot(seed_robot.params, ik_method="numeric")


@pytest.mark.parametrize("name", ["line", "helix"])
def test_path_on_numeric_robot_is_the_closed_forms(seed_robot, numeric_seed, name) -> None:
    opt = PathTrajectoryOptions(dt=0.02)
    a, sel_a = path_trajectory_and_branch(seed_robot, paint_path(name), opt)
    b, sel_b = path_trajectory_and_branch(numeric_seed, paint_path(name), opt)
    assert sel_a.branch == sel_b.branch
    assert [o.feasible for o in sel_a.tried] == [o.feasible for o in sel_b.tried]
    np.testing.assert_allclose(b.q, a.q, atol=IK_MATCH_ATOL)
    np.testing.assert_allclose(b.qd, a.qd, atol=IK_MATCH_ATOL)


def test_wrist_singularity_is_met_at_the_same_arc_length(seed_robot, numeric_seed) -> None:
    opt = PathTrajectoryOptions(branch=SEED_BRANCH)
    errs = []
    for robot in (seed_robot, numeric_seed):
        with pytest.raises(WristSingularity) as exc:
            path_trajectory(robot, seed_parabola(0.0), opt)
        errs.append(exc.value.where)
    assert errs[0] == errs[1]


def test_elbow_boundary_is_met_at_the_same_arc_length(seed_robot, numeric_seed) -> None:
    errs, opt = [], PathTrajectoryOptions(branch=SEED_BRANCH)
    for robot in (seed_robot, numeric_seed):
        with pytest.raises(UnreachablePose) as exc:
            path_trajectory(robot, _radial_line(1.0, 2.5), opt)
        errs.append(exc.value.where)
    assert errs[0] == errs[1]


def test_joint_limits_are_enforced_on_the_numeric_robot(seed_robot) -> None:
    p = seed_robot.params
    links = list(p.links)
    links[0] = dataclasses.replace(links[0], limits=(-0.1, 0.6))  # helix q1 runs 0.45 → 0.89
    robot = Robot(dataclasses.replace(p, links=tuple(links)), ik_method="numeric")
    with pytest.raises(InputError, match="joint 1 sweeps"):
        path_trajectory(robot, paint_path("helix"))


@pytest.mark.parametrize("name", ["teach-helix", "teach-plate"])
def test_teach_on_numeric_robot_is_the_closed_forms(seed_robot, numeric_seed, name) -> None:
    a = teach_trajectory(seed_robot, scenario_knots(name), TeachOptions(speed=0.5))
    b = teach_trajectory(numeric_seed, scenario_knots(name), TeachOptions(speed=0.5))
    assert a.branch == b.branch
    np.testing.assert_allclose(b.knot_q, a.knot_q, atol=IK_MATCH_ATOL)


def test_cli_ik_path_teach_with_the_numeric_method(capsys, tmp_path) -> None:
    argv = ("ik", "--point", "1.5", "0.3", "0.8", "--tangent", "0", "1", "0", "--normal", "1",
            "0", "0", "--json")
    rc, out, err = run(capsys, *argv)
    closed = json.loads(out)
    rc2, out2, err2 = run(capsys, *argv, "--ik-method", "numeric")
    assert rc == rc2 == 0, err + err2
    numeric = json.loads(out2)
    assert closed["ik_method"] == "closed-form" and numeric["ik_method"] == "numeric"
    assert numeric["branches"] == closed["branches"]
    np.testing.assert_allclose(numeric["solutions_rad"], closed["solutions_rad"],
                               atol=IK_MATCH_ATOL)
    q0 = [str(x + 0.01) for x in closed["solutions_rad"][1]]
    rc, out, err = run(capsys, *argv, "--ik-method", "numeric", "--near", *q0)
    assert rc == 0, err
    np.testing.assert_allclose(json.loads(out)["solutions_rad"], [closed["solutions_rad"][1]],
                               atol=IK_MATCH_ATOL)
    rc, out, err = run(capsys, "path", "line", "--ik-method", "numeric", "--json")
    assert rc == 0, err
    assert json.loads(out)["branch"] == "front/elbow-/wrist+"
    rc, out, err = run(capsys, "teach", "--knots", "teach-helix", "--speed", "0.5",
                       "--ik-method", "numeric", "--out", str(tmp_path))
    assert rc == 0 and (tmp_path / "trajectory.csv").exists(), err
