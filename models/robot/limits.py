"""The robot's joint limits, position, rate and torque, as data that checks a given state.

One :class:`Limits` serves every problem: the OCPs build it with :meth:`Limits.from_robot`
(the robot file's joint-position limits, the problem's optional rate and torque limits), check
their boundary states with :meth:`Limits.check_state` before any solve, and impose it on the
motion with :func:`ocp.robot.limits.limit_rows`.

This module imports nothing of :mod:`models.robot.model` (the robot file may carry rate and
torque limits later and build its :class:`Limits` itself); the robot is used by duck typing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.tolerances import LIMIT_SLACK
from spraybench.models.validate import joint_vector

if TYPE_CHECKING:  # pragma: no cover - typing only
    from spraybench.models.robot.model import Robot

#: Joints of the robot.
N_JOINTS = 6
#: Smallest scale of a joint-position limit [rad]: half the joint's range, but never below
#: this (a nearly fixed joint would otherwise give a huge scaled row or violation).
JOINT_SCALE_FLOOR_RAD = 1e-3


@dataclass(frozen=True)
class LimitBounds:
    """One kind of limit as bounds on one quantity, per joint.

    Attributes:
        name: the family name in constraints and violations (``"torque limit"``).
        quantity: the bounded quantity, ``"q"``, ``"qd"`` or ``"tau"``.
        lower: lower bounds (6,) (``-inf``: none).
        upper: upper bounds (6,) (``inf``: none).
        scale: a typical magnitude per joint (the limit; half the range for a position).
        unit: the unit of the quantity.
    """

    name: str
    quantity: str
    lower: np.ndarray
    upper: np.ndarray
    scale: np.ndarray
    unit: str


@dataclass(frozen=True)
class Limits:
    """Per-joint limits of the robot, SI units; ``None`` for a kind of limit not imposed.

    Attributes:
        position: lower and upper joint positions (6, 2) [rad], or ``None``.
        rate: symmetric joint-rate limits |q̇_i| ≤ rate_i (6,) [rad/s] (``inf``: none), or
            ``None``.
        torque: symmetric actuator limits |τ_i| ≤ torque_i (6,) [N m] (``inf``: none), or
            ``None``.
        source: what the position limits belong to, for messages (``"robot 'paint6r'"``).

    Raises:
        InputError: a limit of the wrong shape, a NaN, a rate or torque limit <= 0, or a lower
            position limit above the upper one.
    """

    position: np.ndarray | None = None
    rate: np.ndarray | None = None
    torque: np.ndarray | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if self.position is not None:
            pos = np.asarray(self.position, dtype=float)
            if pos.shape != (N_JOINTS, 2) or np.any(np.isnan(pos)):
                raise InputError("Limits.position [rad]", f"must be {N_JOINTS} (lower, upper) "
                                 f"pairs, got shape {pos.shape}")
            if np.any(pos[:, 0] > pos[:, 1]):
                raise InputError("Limits.position [rad]", "every lower limit must be <= its "
                                 "upper limit")
            object.__setattr__(self, "position", pos)
        if self.rate is not None:
            object.__setattr__(self, "rate", joint_vector(self.rate, "Limits.rate [rad/s]",
                                                          N_JOINTS, positive=True))
        if self.torque is not None:
            object.__setattr__(self, "torque", joint_vector(self.torque, "Limits.torque [N m]",
                                                            N_JOINTS, positive=True))

    @classmethod
    def from_robot(cls, robot: Robot, *, rate: np.ndarray | None = None,
                   torque: np.ndarray | None = None, position: bool = True) -> Limits:
        """The robot file's joint-position limits, with optional rate and torque limits.

        Args:
            robot: the robot (its ``params.limits`` (6, 2) [rad] and ``name``).
            rate: |q̇| limits (6,) [rad/s], or ``None``.
            torque: |τ| limits (6,) [N m], or ``None``.
            position: impose the robot file's joint-position limits.

        Returns:
            The limits, with ``source`` naming the robot.
        """
        return cls(position=np.asarray(robot.params.limits, dtype=float) if position else None,
                   rate=rate, torque=torque, source=f"robot '{robot.name}'")

    def bounds(self) -> tuple[LimitBounds, ...]:
        """The limits imposed, as bounds, in the order torque, joint position, rate."""
        out: list[LimitBounds] = []
        if self.torque is not None:
            lim = self.torque
            out.append(LimitBounds("torque limit", "tau", -lim, lim.copy(),
                                   np.where(np.isfinite(lim), lim, 1.0), "N m"))
        if self.position is not None:
            lo, hi = self.position[:, 0].copy(), self.position[:, 1].copy()
            out.append(LimitBounds("joint limit", "q", lo, hi,
                                   np.maximum(0.5 * (hi - lo), JOINT_SCALE_FLOOR_RAD), "rad"))
        if self.rate is not None:
            lim = self.rate
            out.append(LimitBounds("rate limit", "qd", -lim, lim.copy(),
                                   np.where(np.isfinite(lim), lim, 1.0), "rad/s"))
        return tuple(out)

    def check_state(self, q: np.ndarray, qd: np.ndarray, *, where: str, which: str,
                    holding_torque: Callable[[np.ndarray], np.ndarray] | None = None) -> None:
        """Check that a given state lies within the limits (each up to :data:`LIMIT_SLACK`).

        The position is checked against the position limits, the rate against the rate
        limits and, for a state at rest (q̇ = 0), the torque that holds the arm there against
        the torque limits. The first joint out of a limit is named.

        Args:
            q: joint positions (6,) [rad].
            qd: joint rates (6,) [rad/s].
            where: the state, for the message (``"OCP 'transfer': initial state"``).
            which: the state in the fix, ``"initial"`` or ``"terminal"``.
            holding_torque: ``q -> τ`` (6,) [N m], the torque that holds the arm at rest at q
                (gravity and the tool's load); without it the torque is not checked.

        Raises:
            InputError: one line naming the joint, its value, the limit and how to fix it.
        """
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        if self.position is not None:
            lo, hi = self.position[:, 0], self.position[:, 1]
            slack = LIMIT_SLACK * (hi - lo)
            out = np.flatnonzero(~((lo - slack <= q) & (q <= hi + slack)))
            if out.size:
                i = int(out[0])
                of = f" of {self.source}" if self.source else ""
                raise InputError(
                    where, f"q{i + 1} = {math.degrees(q[i]):.6g} deg lies outside the joint "
                    f"limits [{math.degrees(lo[i]):.6g}, {math.degrees(hi[i]):.6g}] deg{of}; "
                    f"move the {which} state or widen the limits")
        if self.rate is not None:
            out = np.flatnonzero(np.abs(qd) > self.rate * (1 + LIMIT_SLACK))
            if out.size:
                i = int(out[0])
                raise InputError(
                    where, f"|qd{i + 1}| = {abs(qd[i]):.6g} rad/s exceeds the rate limit "
                    f"{self.rate[i]:.6g} rad/s; raise the limit or change the {which} state")
        if self.torque is not None and holding_torque is not None and np.all(qd == 0.0):
            hold = np.asarray(holding_torque(q), dtype=float).reshape(-1)
            out = np.flatnonzero(np.abs(hold) > self.torque * (1 + LIMIT_SLACK))
            if out.size:
                i = int(out[0])
                raise InputError(
                    where, f"holding the arm at rest takes |tau{i + 1}| = {abs(hold[i]):.6g} "
                    f"N m (gravity and paint thrust), above the torque limit "
                    f"{self.torque[i]:.6g} N m; raise the limit to at least that or move the "
                    f"{which} state")


__all__ = ["JOINT_SCALE_FLOOR_RAD", "N_JOINTS", "LimitBounds", "Limits"]
