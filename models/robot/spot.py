"""The spray spot: a point at a lever along the z6 axis, its position and velocity by FK and J q̇.

The spot sits ``lever`` ahead of a point on the z6 axis (the gun axis): the frame-6 origin (the
wrist point; ``lever = tool length + standoff``) or the nozzle (``lever = standoff``). With the
twist ``[v_o; ω] = J(q) q̇`` of that origin and ``r = lever·z6``, the spot moves at
``v = v_o + ω × r``.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.robot.model import Robot

SpotOrigin = Literal["wrist", "nozzle"]


class SpotMotion(NamedTuple):
    """Spray-spot samples, each batched over N joint samples.

    Attributes:
        p: spot positions (N, 3) [m], base frame.
        v: spot velocities (N, 3) [m/s], base frame.
        R: hand rotations (N, 3, 3); the third column is the gun axis z6.
    """

    p: np.ndarray
    v: np.ndarray
    R: np.ndarray

    @property
    def axis(self) -> np.ndarray:
        """Gun axes z6 (N, 3), pointing at the surface."""
        return self.R[:, :, 2]


def spot_kinematics(robot: Robot, q: np.ndarray, qd: np.ndarray, lever: float, *,
                    origin: SpotOrigin = "wrist") -> SpotMotion:
    """Position and velocity of the point ``lever`` ahead of ``origin`` along z6.

    Args:
        robot: the robot.
        q: joint angles (N, 6) [rad].
        qd: joint rates (N, 6) [rad/s].
        lever: distance from ``origin`` to the spot along z6 [m].
        origin: ``"wrist"`` (the frame-6 origin, :meth:`Robot.fk`) or ``"nozzle"``
            (:meth:`Robot.fk_nozzle`, ``tool length`` further along z6).

    Returns:
        The spot's positions, velocities and the hand rotations.

    Raises:
        InputError: an unknown ``origin``.
    """
    if origin == "wrist":
        T, J = robot.fk(q), robot.jacobian(q)
    elif origin == "nozzle":
        T, J = robot.fk_nozzle(q), robot.jacobian_nozzle(q)
    else:
        raise InputError("spot origin", f"must be 'wrist' or 'nozzle', got {origin!r}")
    r = lever * T[:, :3, 2]
    twist = np.einsum("nij,nj->ni", J, qd)
    return SpotMotion(T[:, :3, 3] + r, twist[:, :3] + np.cross(twist[:, 3:], r), T[:, :3, :3])


__all__ = ["SpotMotion", "SpotOrigin", "spot_kinematics"]
