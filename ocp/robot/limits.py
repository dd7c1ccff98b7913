"""The NLP path-constraint rows of the robot's limits, one builder for every problem.

:func:`limit_rows` turns a :class:`models.robot.limits.Limits` into the rows
``lower ≤ c(x, w, r) ≤ upper`` of :class:`ocp.nlp.stage_model.PathConstraint`, from the
problem's expressions of q, q̇ and τ in its own state layout: the transfer and NMPC forms
(:mod:`ocp.robot.forms`) and the painting OCP (:mod:`ocp.paint.model`) call it alike.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from spraybench.models.robot.limits import N_JOINTS, Limits
from spraybench.ocp.nlp.stage_model import PathConstraint


def joint_labels() -> tuple[str, ...]:
    """The row labels ``"joint 1"`` … ``"joint 6"``."""
    return tuple(f"joint {i + 1}" for i in range(N_JOINTS))


def _rows(x: ca.SX, w: ca.SX, r: ca.SX, expr: ca.SX, lower: np.ndarray, upper: np.ndarray,
          scale: np.ndarray, name: str, unit: str) -> PathConstraint | None:
    """The rows of ``expr`` that have a finite bound; ``None`` if none has."""
    keep = [i for i in range(N_JOINTS) if np.isfinite(lower[i]) or np.isfinite(upper[i])]
    if not keep:
        return None
    fn = ca.Function(f"{name.replace(' ', '_')}", [x, w, r], [expr[keep]], ["x", "w", "r"], ["c"])
    labels = joint_labels()
    return PathConstraint(name=name, function=fn, lower=lower[keep].copy(),
                          upper=upper[keep].copy(), labels=tuple(labels[i] for i in keep),
                          unit=unit, scale=scale[keep].copy())


def limit_rows(limits: Limits, x: ca.SX, w: ca.SX, r: ca.SX, *, q: ca.SX, qd: ca.SX,
               tau: ca.SX) -> tuple[PathConstraint, ...]:
    """The path constraints of the limits, in the order torque, joint position, rate.

    The rows are the bounds of :meth:`models.robot.limits.Limits.bounds`. A joint whose
    limit is infinite on both sides gets no row; a kind of limit that is ``None`` or infinite
    for every joint gets no constraint. Each row is scaled by its limit (a position row by
    half the joint's range, at least
    :data:`models.robot.limits.JOINT_SCALE_FLOOR_RAD`).

    Args:
        limits: the limits.
        x: the state symbol of the stage model.
        w: the control symbol.
        r: the stage-data (signal) symbol.
        q: joint positions as an expression of (x, w, r) (6,) [rad].
        qd: joint rates (6,) [rad/s].
        tau: joint torques (6,) [N m].

    Returns:
        The constraints ``"torque limit"`` [N m], ``"joint limit"`` [rad] and
        ``"rate limit"`` [rad/s] that apply, imposed at every node (and inside the intervals
        when the transcription asks for it).
    """
    exprs = {"q": q, "qd": qd, "tau": tau}
    rows = (_rows(x, w, r, exprs[b.quantity], b.lower, b.upper, b.scale, b.name, b.unit)
            for b in limits.bounds())
    return tuple(pc for pc in rows if pc is not None)


__all__ = ["joint_labels", "limit_rows"]
