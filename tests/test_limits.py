"""The one set of limits: the state check, the NLP rows, and both problems using them alike."""

from __future__ import annotations

import math
import re

import casadi as ca
import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.robot.limits import JOINT_SCALE_FLOOR_RAD, Limits
from spraybench.models.robot.model import load_robot
from spraybench.ocp.nlp.problem import JointState, OCPProblem
from spraybench.ocp.paint.scenario import PaintConfig, paint_problem
from spraybench.ocp.robot.limits import limit_rows

POSITION = np.array([[-1.0, 1.0]] * 5 + [[-0.5, 2.0]])
RATE = np.array([1.0, 2.0, 3.0, 4.0, 5.0, math.inf])
TORQUE = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
LIMITS = Limits(position=POSITION, rate=RATE, torque=TORQUE, source="robot 'test'")
Z = np.zeros(6)


def _hold(tau: np.ndarray):
    return lambda q: tau


def _with(i: int, v: float, base: np.ndarray = Z) -> np.ndarray:
    out = base.copy()
    out[i] = v
    return out


# (q, qd, holding torque, expected message or None)
CASES = [
    (Z, Z, TORQUE, None),  # every limit exactly reached: inside
    (_with(5, 2.0), _with(2, -3.0), None, None),  # on the upper joint and on the rate limit
    (_with(5, -0.5), _with(5, 1e6), None, None),  # an infinite rate limit is no limit
    (_with(5, 2.001), Z, None,
     "state: q6 = 114.649 deg lies outside the joint limits [-28.6479, 114.592] deg of robot "
     "'test'; move the initial state or widen the limits"),
    (_with(0, -1.5), Z, None, "q1 = -85.9437 deg lies outside the joint limits [-57.2958, "
                              "57.2958] deg"),
    (Z, _with(1, -2.5), None,
     "state: |qd2| = 2.5 rad/s exceeds the rate limit 2 rad/s; raise the limit or change the "
     "initial state"),
    (Z, Z, _with(3, -41.0, TORQUE),
     "state: holding the arm at rest takes |tau4| = 41 N m (gravity and paint thrust), above "
     "the torque limit 40 N m; raise the limit to at least that or move the initial state"),
    (Z, _with(0, 0.5), 2 * TORQUE, None),  # moving: the holding torque is not the question
]


@pytest.mark.parametrize(("q", "qd", "tau", "message"), CASES)
def test_check_state_inside_and_outside_each_limit(q, qd, tau, message) -> None:
    hold = None if tau is None else _hold(tau)
    if message is None:
        LIMITS.check_state(q, qd, where="state", which="initial", holding_torque=hold)
        return
    with pytest.raises(InputError, match=re.escape(message)):
        LIMITS.check_state(q, qd, where="state", which="initial", holding_torque=hold)


def test_the_first_joint_out_of_a_limit_is_named() -> None:
    q = np.array([0.0, 5.0, -5.0, 0.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"q2 = "):
        LIMITS.check_state(q, Z, where="s", which="terminal")


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"position": np.zeros((5, 2))}, "Limits.position"),
    ({"position": np.array([[1.0, -1.0]] * 6)}, "lower limit"),
    ({"rate": [1.0] * 5}, "6 entries"),
    ({"torque": [0.0] * 6}, "> 0"),
    ({"rate": [math.nan] * 6}, "> 0"),
])
def test_bad_limits_are_rejected(kwargs, match) -> None:
    with pytest.raises(InputError, match=match):
        Limits(**kwargs)


def test_limits_from_robot_are_the_robot_files() -> None:
    robot = load_robot()
    lim = Limits.from_robot(robot, rate=np.full(6, 2.0))
    np.testing.assert_array_equal(lim.position, robot.params.limits)
    assert lim.torque is None and lim.source == f"robot '{robot.name}'"
    assert Limits.from_robot(robot, position=False).position is None


def test_limit_rows_against_a_hand_built_case() -> None:
    """q = x[0:6], qd = x[6:12], tau = 2·x[0:6] + w: bounds, labels, scales and values."""
    x, w, r = ca.SX.sym("x", 12), ca.SX.sym("w", 6), ca.SX.sym("r", 0)
    torque = np.array([10.0, math.inf, 30.0, 40.0, 50.0, 60.0])
    position = np.array([[-1.0, 1.0]] * 5 + [[0.3, 0.3 + 1e-4]])
    lim = Limits(position=position, rate=np.full(6, math.inf), torque=torque)
    rows = limit_rows(lim, x, w, r, q=x[0:6], qd=x[6:12], tau=2 * x[0:6] + w)
    # an all-infinite rate limit gives no constraint; the order is torque, joint
    assert [pc.name for pc in rows] == ["torque limit", "joint limit"]
    tq, jq = rows
    assert tq.labels == ("joint 1", "joint 3", "joint 4", "joint 5", "joint 6")
    np.testing.assert_array_equal(tq.upper, [10.0, 30.0, 40.0, 50.0, 60.0])
    np.testing.assert_array_equal(tq.lower, -tq.upper)
    np.testing.assert_array_equal(tq.scale, tq.upper)
    assert tq.unit == "N m" and tq.uses_control
    xv, wv = np.arange(12.0), np.full(6, 0.5)
    c = np.asarray(tq.function(xv, wv, np.zeros(0))).ravel()
    np.testing.assert_allclose(c, [0.5, 4.5, 6.5, 8.5, 10.5])
    assert jq.labels == tuple(f"joint {i + 1}" for i in range(6)) and jq.unit == "rad"
    np.testing.assert_array_equal(jq.lower, position[:, 0])
    np.testing.assert_array_equal(jq.upper, position[:, 1])
    np.testing.assert_allclose(jq.scale, [1.0] * 5 + [JOINT_SCALE_FLOOR_RAD])
    np.testing.assert_allclose(np.asarray(jq.function(xv, wv, np.zeros(0))).ravel(), xv[0:6])
    assert limit_rows(Limits(), x, w, r, q=x[0:6], qd=x[6:12], tau=w) == ()


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def _reason(err: pytest.ExceptionInfo[InputError]) -> str:
    """The message after the problem's own name and the state's place."""
    return str(err.value).split("initial state: ", 1)[1]


@pytest.mark.parametrize("limits", [
    {"torque_limits": np.full(6, 1.0)},
    {"rate_limits": np.full(6, 1.0), "qd": np.array([0.0, 0.0, 1.5, 0.0, 0.0, 0.0])},
    {"q": np.array([0.0, 0.0, 0.0, 0.0, 0.0, 4.0])},
])
def test_both_problem_types_reject_the_same_bad_start_with_the_same_message(robot, limits):
    """The transfer OCP and the painting OCP check their start with the one check_state."""
    problem, _ = paint_problem("line", robot, PaintConfig(from_rest=False))
    q = problem.initial.q + limits.get("q", 0.0)
    qd = limits.get("qd", problem.initial.qd)
    lim = {k: v for k, v in limits.items() if k in ("torque_limits", "rate_limits")}
    if "torque_limits" in lim:
        qd = np.zeros(6)
    start = JointState(q, qd)
    with pytest.raises(InputError) as paint_err:
        problem.with_changes(initial=start, phases=problem.phases, **lim)
    with pytest.raises(InputError) as ocp_err:
        OCPProblem(robot=robot, horizon=1.0, intervals=4, initial=start, **lim)
    assert "painting OCP 'paint:line': initial state: " in str(paint_err.value)
    assert "OCP 'ocp': initial state: " in str(ocp_err.value)
    assert _reason(paint_err) == _reason(ocp_err)


# ------------------------------------------------------------------ one declaration of options
def test_paint_config_and_problem_share_the_formulation(robot) -> None:
    """Every formulation setting of a PaintConfig reaches the PaintProblem (none mirrored)."""
    from dataclasses import fields

    from spraybench.ocp.paint.problem import PaintFormulation, PaintProblem

    names = {f.name for f in fields(PaintFormulation)}
    assert len(names) == 12
    assert issubclass(PaintConfig, PaintFormulation) and issubclass(PaintProblem,
                                                                    PaintFormulation)
    cfg = PaintConfig(objective="qdd", axis_tol_deg=2.0, roll="path", roll_tol_deg=3.0,
                      speed_nodes="all", entry="speed", rate_limits=np.full(6, 50.0),
                      torque_limits=np.full(6, 1e4), joint_limits=False,
                      initial_acceleration=np.zeros(6), qdd_weight=0.5, position_tol_m=2e-5)
    problem, _ = paint_problem("line", robot, cfg)
    for name in names:
        np.testing.assert_array_equal(getattr(problem, name), getattr(cfg, name), err_msg=name)


def test_both_option_types_share_the_ik_settings() -> None:
    from spraybench.models.paths.path_trajectory import IKOptions, PathTrajectoryOptions
    from spraybench.models.paths.teach import TeachOptions

    assert issubclass(PathTrajectoryOptions, IKOptions) and issubclass(TeachOptions, IKOptions)
    for make in (PathTrajectoryOptions, lambda **k: TeachOptions(speed=0.5, **k)):
        with pytest.raises(InputError, match="sin_q5_tol: must be a finite number > 0, got 0"):
            make(sin_q5_tol=0.0)
        with pytest.raises(InputError, match="standoff: must be a finite number >= 0"):
            make(standoff=-0.1)
        assert make(sin_q3_tol=0.1, axis_tol=0.2).tolerances == (0.02, 0.1, 0.2)
