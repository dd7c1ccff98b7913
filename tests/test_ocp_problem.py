"""OCP problem data and its checks before any solve (ocp/nlp/problem.py, ocp/robot/forms.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.trajectory import PolynomialTrajectory
from spraybench.ocp.nlp.problem import JointState, MotorModel, OCPProblem
from spraybench.ocp.robot.forms import build_stage_model
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    default_reference,
    solve_transfer,
    transfer_problem,
)

Q0 = np.array([0.3, 0.8, -1.2, 0.4, 1.0, 0.2])


@pytest.fixture(scope="module")
def base(seed_robot):
    return dict(robot=seed_robot, horizon=0.3, intervals=10, initial=JointState(Q0, np.zeros(6)),
                terminal=JointState(Q0 + 0.01, np.zeros(6)))


@pytest.fixture(scope="module")
def gravity_q0(seed_robot):
    return np.abs(seed_robot.gravity(Q0))


FAILURES = [
    ({"horizon": 0.0}, "horizon"),
    ({"horizon": math.inf}, "horizon"),
    ({"intervals": 0}, "intervals"),
    ({"intervals": 2.5}, "intervals"),
    ({"objective": "jerk"}, "objective"),
    ({"dynamics": "implicit"}, "dynamics"),
    ({"hold": "cubic"}, "hold"),
    ({"objective": "electrical"}, "MotorModel"),
    ({"torque_limits": [100.0] * 5}, "6 entries"),
    ({"torque_limits": [-1.0] * 6}, "> 0"),
    ({"rate_limits": [np.nan] * 6}, "> 0"),
    ({"initial": JointState(Q0 + np.array([0, 0, 0, 0, 0, 4.0]), np.zeros(6))},
     "q6 = .* outside the joint limits"),
    ({"terminal": JointState(Q0 - np.array([0, 0, 2.0, 0, 0, 0]), np.zeros(6))},
     "terminal state: q3"),
    ({"rate_limits": [1.0] * 6, "terminal": JointState(Q0, [0, 0, 1.5, 0, 0, 0])},
     "qd3.* exceeds the rate limit"),
    ({"reference": PolynomialTrajectory("short", np.array([Q0]), 0.1)}, "leaves the reference"),
    ({"reference_t0": -0.1, "reference": PolynomialTrajectory("r", np.array([Q0]), 1.0)},
     "leaves the reference"),
]


@pytest.mark.parametrize(("changes", "match"), FAILURES)
def test_contradictory_inputs_are_rejected(base, changes, match):
    with pytest.raises(InputError, match=match):
        OCPProblem(**{**base, **changes})


def test_torque_limit_below_gravity_is_rejected_before_solving(base, gravity_q0):
    """Holding the arm at rest at q(0) takes τ = g(q0); a lower limit is a contradiction."""
    lim = np.full(6, 1e4)
    lim[1] = 0.9 * gravity_q0[1]
    with pytest.raises(InputError, match=r"initial state: holding the arm at rest .*tau2"):
        OCPProblem(**{**base, "torque_limits": lim})
    lim[1] = 1.01 * gravity_q0[1]  # just above: accepted
    OCPProblem(**{**base, "torque_limits": lim})


def test_transfer_rejects_before_any_solve(seed_robot, monkeypatch):
    """solve_transfer validates first: the solver is never reached."""
    import spraybench.ocp.robot.transfer as transfer

    def no_solve(*args, **kwargs):  # pragma: no cover - must not run
        raise AssertionError("a solve was attempted")

    monkeypatch.setattr(transfer, "solve", no_solve)
    with pytest.raises(InputError, match="tau2"):
        solve_transfer(seed_robot, None, TransferConfig(intervals=5, torque_limits=np.full(6, 50.)))
    with pytest.raises(InputError, match="horizon"):
        solve_transfer(seed_robot, None, TransferConfig(horizon_s=3.0, intervals=5))


@pytest.mark.parametrize(("dynamics", "hold", "nx", "state0", "control"), [
    ("inverse", "foh", 18, "e1", "udot1"), ("inverse", "zoh", 12, "e1", "u1"),
    ("forward", "foh", 18, "q1", "taudot1"), ("forward", "zoh", 12, "q1", "tau1")])
def test_stage_model_layouts(seed_robot, dynamics, hold, nx, state0, control):
    p = transfer_problem(seed_robot, default_reference(),
                         TransferConfig(intervals=4, dynamics=dynamics, hold=hold,
                                        torque_limits=np.full(6, 1e3)))
    m = build_stage_model(p)
    assert (m.nx, m.nw, m.nr) == (nx, 6, 18)
    assert m.state_names[0] == state0 and m.control_names[0] == control
    names = [pc.name for pc in m.path]
    assert names == ["torque limit", "joint limit", "rate limit"]
    torque = m.path[0]
    # a torque that is the held control (forward, zoh) is not imposed at the last node
    # (under inverse dynamics and zoh the torque depends on the held control too)
    assert torque.uses_control == (hold == "zoh")


def test_motor_model_weights():
    m = MotorModel(gear_ratio=[100] * 6, torque_constant=[0.5] * 6, resistance=[2.0] * 6)
    np.testing.assert_allclose(m.copper_weight, 2.0 / 50.0 ** 2)
    with pytest.raises(InputError, match="resistance"):
        MotorModel(gear_ratio=[100] * 6, torque_constant=[0.5] * 6, resistance=[0.0] * 6)
