"""Named state layouts: the slices the OCPs use, checked against the models' own state names."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.layout import (
    HELD,
    JERK_STATE,
    POSITION,
    RATE,
    SIGNAL,
    StateLayout,
    paint_state_layout,
    robot_state_layout,
)
from spraybench.ocp.nlp.problem import JointState, OCPProblem
from spraybench.ocp.robot.forms import build_stage_model


def test_layout_slices_and_indices() -> None:
    lay = StateLayout.joints("a", "b").then("c").then("d", 3)
    assert lay.size == 6 + 6 + 1 + 3
    assert lay["a"] == slice(0, 6) and lay["b"] == slice(6, 12)
    assert lay.index("c") == 12 and lay["d"] == slice(13, 16)
    assert lay.span("a", "b") == slice(0, 12)
    x = np.arange(lay.size)
    np.testing.assert_array_equal(np.concatenate([x[lay[n]] for n in lay.names]), x)
    with pytest.raises(InputError, match="no entry"):
        lay.start("zz")
    with pytest.raises(InputError, match="not a scalar"):
        lay.index("a")
    with pytest.raises(InputError, match="unique"):
        StateLayout((("a", 1), ("a", 2)))


def test_paint_layout_has_the_progress_after_the_jerk_state() -> None:
    assert JERK_STATE.size == 18 and SIGNAL.size == 18
    for free in (0, 1, 3):
        lay = paint_state_layout(free)
        assert lay.size == 19 + free
        assert lay.index("u") == JERK_STATE.size
        assert lay["durations"] == slice(19, 19 + free)


@pytest.mark.parametrize("dynamics", ["inverse", "forward"])
@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_robot_layout_names_the_stage_models_states(seed_robot, dynamics, hold) -> None:
    """The layout's blocks are where the stage model names e/ė/u or q/q̇/τ."""
    q0 = np.array([0.3, 0.8, -1.2, 0.4, 1.0, 0.2])
    problem = OCPProblem(robot=seed_robot, horizon=0.3, intervals=4,
                         initial=JointState(q0, np.zeros(6)), terminal=JointState(q0, np.zeros(6)),
                         dynamics=dynamics, hold=hold, objective="u" if dynamics == "inverse"
                         else "tau")
    model = build_stage_model(problem)
    lay = robot_state_layout(dynamics, hold)
    assert lay.size == model.nx
    prefixes = {"inverse": ("e", "edot", "u"), "forward": ("q", "qd", "tau")}[dynamics]
    blocks = (POSITION, RATE, HELD)[:len(lay.names)]
    for block, prefix in zip(blocks, prefixes, strict=False):
        assert model.state_names[lay[block]] == tuple(f"{prefix}{i + 1}" for i in range(6))
    with pytest.raises(InputError, match="unknown form"):
        robot_state_layout(dynamics, "cubic")
