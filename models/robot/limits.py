"""The robot's joint limits, position, rate and torque, as data that checks a given state.

One :class:`Limits` serves every problem: the OCPs and the closed loop build it with
:meth:`Limits.from_robot` (the robot file's joint-position limits and actuator limits
``max_speed_deg_s``, ``max_torque_Nm``, tightened by a problem's own rate and torque limits),
check their boundary states with :meth:`Limits.check_state` before any solve, and impose it on
the motion with :func:`ocp.robot.limits.limit_rows`. A built trajectory (teach-in, path) is
checked with :meth:`Limits.check_motion`; :func:`check_motion_limits` warns
(:class:`models.exceptions.LimitWarning`) or, strict, raises.

This module imports nothing of :mod:`models.robot.model`; the robot is used by duck typing.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from spraybench.models.exceptions import InputError, LimitWarning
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
class MotionViolation:
    """The largest excess of one joint over one limit along a trajectory.

    Attributes:
        name: the limit, ``"rate limit"`` or ``"torque limit"``.
        joint: the joint, 1 to 6.
        time: when the excess is largest [s].
        value: the quantity there, signed (q̇ [rad/s] or τ [N m]).
        limit: the limit (> 0, same unit).
        unit: ``"rad/s"`` or ``"N m"``.
    """

    name: str
    joint: int
    time: float
    value: float
    limit: float
    unit: str

    @property
    def ratio(self) -> float:
        """|value| / limit (> 1)."""
        return abs(self.value) / self.limit

    def message(self) -> str:
        """One line: joint, time, value against the limit."""
        sym = "qd" if self.unit == "rad/s" else "tau"
        return (f"joint {self.joint} exceeds its {self.name} at t = {self.time:.6g} s: "
                f"|{sym}{self.joint}| = {abs(self.value):.6g} {self.unit} > {self.limit:.6g} "
                f"{self.unit} ({self.ratio:.3g}x)")


def _tighter(given: np.ndarray | None, own: np.ndarray | None) -> np.ndarray | None:
    """Per joint, the smaller of two optional limit vectors (``None``: no limit)."""
    if given is None:
        return own
    if own is None:
        return given
    return np.minimum(np.asarray(given, dtype=float), own)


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
    def from_robot(cls, robot: Robot, *, rate: np.ndarray | Sequence[float] | None = None,
                   torque: np.ndarray | Sequence[float] | None = None,
                   position: bool = True) -> Limits:
        """The robot file's limits, tightened by a problem's own rate and torque limits.

        The rate and torque limits are the robot file's (``max_speed_deg_s``,
        ``max_torque_Nm``, ``inf`` for a joint without one) and the given ones, per joint the
        smaller: a problem may impose tighter limits than the actuators', never looser ones.
        For a robot file without actuator limits they are the given ones.

        Args:
            robot: the robot (its ``params.limits`` (6, 2) [rad], ``params.rate_limits``,
                ``params.torque_limits`` and ``name``).
            rate: |q̇| limits (6,) [rad/s], or ``None`` (only the file's).
            torque: |τ| limits (6,) [N m], or ``None`` (only the file's).
            position: impose the robot file's joint-position limits.

        Returns:
            The limits, with ``source`` naming the robot.
        """
        params = robot.params
        if rate is not None:
            rate = joint_vector(rate, "Limits.rate [rad/s]", N_JOINTS, positive=True)
        if torque is not None:
            torque = joint_vector(torque, "Limits.torque [N m]", N_JOINTS, positive=True)
        return cls(position=np.asarray(params.limits, dtype=float) if position else None,
                   rate=_tighter(rate, params.rate_limits),
                   torque=_tighter(torque, params.torque_limits),
                   source=f"robot '{robot.name}'")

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


    def check_motion(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                     tau: np.ndarray | None = None) -> list[MotionViolation]:
        """The rate and torque limits exceeded along a trajectory (each up to LIMIT_SLACK).

        The joint positions are not checked here (the trajectory builders keep them within
        the joint limits); ``q`` is taken for the shape.

        Args:
            t: sample times (n,) [s].
            q: joint positions (n, 6) [rad].
            qd: joint rates (n, 6) [rad/s].
            tau: joint torques (n, 6) [N m], or ``None`` (the torque is not checked).

        Returns:
            One violation per joint and limit exceeded, at its largest excess, rate limits
            first, by joint.
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        checks = [("rate limit", self.rate, qd, "rad/s")]
        if tau is not None:
            checks.append(("torque limit", self.torque, tau, "N m"))
        out: list[MotionViolation] = []
        for name, lim, values, unit in checks:
            if lim is None:
                continue
            v = np.asarray(values, dtype=float).reshape(t.size, np.shape(q)[-1])
            ratio = np.abs(v) / lim
            for i in np.flatnonzero(ratio.max(axis=0) > 1.0 + LIMIT_SLACK):
                k = int(np.argmax(ratio[:, i]))
                out.append(MotionViolation(name, int(i) + 1, float(t[k]), float(v[k, i]),
                                           float(lim[i]), unit))
        return out

    def max_ratios(self, qd: np.ndarray, tau: np.ndarray | None = None) -> dict[str, float]:
        """The largest |q̇_i| / rate_i and |τ_i| / torque_i over samples and joints.

        Returns:
            ``max_rate_ratio`` (if rate limits are imposed) and ``max_torque_ratio`` (if torque
            limits are imposed and ``tau`` is given) [-].
        """
        out: dict[str, float] = {}
        if self.rate is not None:
            out["max_rate_ratio"] = float((np.abs(qd) / self.rate).max())
        if self.torque is not None and tau is not None:
            out["max_torque_ratio"] = float((np.abs(tau) / self.torque).max())
        return out


def check_motion_limits(robot: Robot, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                        qdd: np.ndarray, *, strict: bool = False, where: str = "trajectory"
                        ) -> list[MotionViolation]:
    """Check a joint trajectory against the robot file's rate and torque limits.

    The torque is the inverse dynamics of the motion (``robot.rnea``, the file's paint
    thrust on the gun), computed only if the file gives torque limits. Nothing is checked
    for a robot file without actuator limits.

    Args:
        robot: the robot.
        t: sample times (n,) [s].
        q: joint positions (n, 6) [rad].
        qd: joint rates (n, 6) [rad/s].
        qdd: joint accelerations (n, 6) [rad/s²].
        strict: raise on the first violation instead of warning.
        where: the trajectory, for the messages.

    Returns:
        The violations (each also warned as a :class:`models.exceptions.LimitWarning`).

    Raises:
        InputError: ``strict`` and a limit is exceeded (the first violation, one line).
    """
    limits = Limits.from_robot(robot, position=False)
    if limits.rate is None and limits.torque is None:
        return []
    tau = None if limits.torque is None else np.asarray(robot.rnea(q, qd, qdd))
    found = limits.check_motion(t, q, qd, tau)
    if found and strict:
        more = f" ({len(found) - 1} more)" if len(found) > 1 else ""
        raise InputError(where, f"{found[0].message()}{more}; slow the motion down "
                         "or raise the robot file's limit")
    for v in found:
        warnings.warn(LimitWarning(f"{where}: {v.message()}"), stacklevel=2)
    return found


__all__ = ["JOINT_SCALE_FLOOR_RAD", "N_JOINTS", "LimitBounds", "Limits", "MotionViolation",
           "check_motion_limits"]
