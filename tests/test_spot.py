"""The spray spot's kinematics: velocity against finite differences of the position."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.robot.model import Robot
from spraybench.models.robot.spot import SpotMotion, SpotOrigin, spot_kinematics
from tests.conftest import random_states
from tests.tolerances import FD_ATOL, FD_STEP, KIN_ATOL


@pytest.mark.parametrize("origin", ["wrist", "nozzle"])
def test_spot_velocity_is_the_derivative_of_its_position(any_robot: Robot,
                                                         rng: np.random.Generator,
                                                         origin: SpotOrigin) -> None:
    """``v`` equals the central difference of ``p`` along ``q + t·q̇``."""
    q, qd, _ = random_states(rng, 30)

    def spot_at(qq: np.ndarray, lever: float = 0.35) -> SpotMotion:
        return spot_kinematics(any_robot, qq, qd, lever, origin=origin)

    fd = (spot_at(q + FD_STEP * qd).p - spot_at(q - FD_STEP * qd).p) / (2.0 * FD_STEP)
    np.testing.assert_allclose(spot_at(q).v, fd, atol=FD_ATOL)
    # the lever matters: it adds ω × (lever·z6), so a wrong lever term cannot pass
    assert np.abs(spot_at(q).v - spot_at(q, 0.0).v).max() > 0.1


def test_the_spot_is_the_same_point_from_the_wrist_and_the_nozzle(seed_robot: Robot,
                                                                  rng: np.random.Generator
                                                                  ) -> None:
    q, qd, _ = random_states(rng, 30)
    tool = seed_robot.params.tool
    wrist = spot_kinematics(seed_robot, q, qd, tool.length + tool.standoff)
    nozzle = spot_kinematics(seed_robot, q, qd, tool.standoff, origin="nozzle")
    np.testing.assert_allclose(wrist.p, nozzle.p, atol=KIN_ATOL)
    np.testing.assert_allclose(wrist.v, nozzle.v, atol=KIN_ATOL)
    np.testing.assert_allclose(wrist.R, nozzle.R, atol=KIN_ATOL)
    np.testing.assert_allclose(np.linalg.norm(wrist.axis, axis=1), 1.0, atol=KIN_ATOL)
    # the spot lies on the gun axis, lever ahead of the frame-6 origin
    T = seed_robot.fk(q)
    np.testing.assert_allclose(np.sum((wrist.p - T[:, :3, 3]) * wrist.axis, axis=1),
                               tool.length + tool.standoff, atol=KIN_ATOL)


def test_an_unknown_origin_is_rejected(seed_robot: Robot) -> None:
    with pytest.raises(InputError, match="spot origin"):
        spot_kinematics(seed_robot, np.zeros((1, 6)), np.zeros((1, 6)), 0.2,
                        origin="tcp")  # type: ignore[arg-type]
