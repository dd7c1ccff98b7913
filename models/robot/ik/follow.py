"""Numerical IK along a sequence of poses: one branch, continued from sample to sample.

A motion (a path's samples, the taught knots, the points along their chords) keeps one IK
branch. For a robot without the closed form, :meth:`BranchFollower.branch` gives the same
record as :func:`models.robot.ik.closed_form.branch_solution`, so that
:mod:`models.paths.branch_choice` checks the same margins, applies the same joint-limit
handling and picks branches by the same rule:

1. at the first pose, the multi-start search (:func:`models.robot.ik.numeric.all_solutions`,
   limits not applied, as the closed form's branches) gives every solution; the branch's is
   the first one whose shoulder/elbow/wrist signs (:func:`models.robot.ik.numeric.branch_labels`)
   are the branch's;
2. every later pose is solved by Levenberg–Marquardt from the previous sample's solution
   (:func:`follow`). Where two poses are more than :data:`FOLLOW_STEP_M` or
   :data:`FOLLOW_STEP_RAD` apart (coarse samples, knots), the step is walked through poses
   interpolated between them (:func:`models.robot.ik.se3.interpolate_pose`), so the solution
   moves continuously and does not jump to another branch.

Where a pose is not reached (a residual above :data:`models.tolerances.IK_FK_TOL_M` or
:data:`models.tolerances.IK_FK_TOL_RAD`), ``outside_m`` is the residual (position [m] or
rotation [rad] × 1 m, the larger) from there on, and the margin checks report the first such
sample as out of reach; where no start reaches the first pose, ``outside_m`` is the closest
start's position error on every branch; where only this branch has no solution there, it is
infinite.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from spraybench.models.exceptions import UnreachablePose
from spraybench.models.robot.ik.closed_form import (
    ALL_BRANCHES,
    shift_into_limits_batch,
    wrap_angle,
)
from spraybench.models.robot.ik.numeric import Kinematics, all_solutions, branch_labels, solve_from
from spraybench.models.robot.ik.se3 import interpolate_pose, pose_error
from spraybench.models.tolerances import IK_FK_TOL_M, IK_FK_TOL_RAD, WRAP_LIMIT_SLACK_RAD

#: Largest position step between two poses the continuation solves directly [m].
FOLLOW_STEP_M = 0.05
#: Largest rotation step between two poses the continuation solves directly [rad].
FOLLOW_STEP_RAD = 0.1
#: Iterations for an interpolated pose on the way (it needs no polish, only to stay near).
WAYPOINT_ITERATIONS = 8
#: The first step's damping from the previous sample [-]: that start is near the solution, so
#: the first steps are (nearly) Newton steps; a step that does not lower the error is rejected
#: and the damping grows (models/robot/ik/numeric.py).
FOLLOW_DAMPING = 1e-9


def follow(kin: Kinematics, T: np.ndarray, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve poses ``T`` (N, 4, 4) in order, each from the previous solution, the first from ``q0``.

    Args:
        kin: batched FK and Jacobian.
        T: the poses, in the order of the motion.
        q0: B starts (B, 6) [rad], followed together (one batched solve per sample).

    Returns:
        ``q`` (B, N, 6), continuous (not wrapped), and the residual (B, N): 0 where the pose
        is reached, else the larger of the position error [m] and the rotation error [rad] ×
        1 m (and that of the first miss for every later sample: that start stops there).
    """
    n, B = len(T), len(q0)
    q = np.empty((B, n, 6))
    resid = np.zeros((B, n))
    cur = np.array(q0, dtype=float)
    live = np.arange(B)
    seg = pose_error(T[:-1], T[1:])  # pose k-1 to pose k, all at once
    for k in range(n):
        if k:
            e = seg[k - 1]
            steps = math.ceil(max(np.linalg.norm(e[:3]) / FOLLOW_STEP_M,
                                  np.linalg.norm(e[3:]) / FOLLOW_STEP_RAD))
            for W in interpolate_pose(T[k - 1], T[k], np.arange(1, steps) / steps):
                cur[live] = solve_from(kin, np.broadcast_to(W, (len(live), 4, 4)), cur[live],
                                       WAYPOINT_ITERATIONS, FOLLOW_DAMPING)[0]
        x, pos, rot = solve_from(kin, np.broadcast_to(T[k], (len(live), 4, 4)), cur[live],
                                 damping=FOLLOW_DAMPING)
        ok = (pos <= IK_FK_TOL_M) & (rot <= IK_FK_TOL_RAD)
        for i, b in enumerate(live[~ok]):
            q[b, k:] = cur[b]
            resid[b, k:] = max(float(pos[~ok][i]), float(rot[~ok][i]) * 1.0)
        live = live[ok]
        cur[live] = x[ok]
        q[live, k] = x[ok]
        if not len(live):
            break
    return q, resid


class BranchFollower:
    """Every branch of a motion continued at once, and remembered for the next branch asked.

    :func:`models.paths.branch_choice.select_branch` asks for one branch after another at the
    same poses; the first request follows all the branches found at the first pose together
    (one batched solve per sample for all of them) and keeps the result for the others.

    Args:
        kin: batched FK and Jacobian.
        limits: joint limits (6, 2) [rad] (not applied: branches are followed as the closed
            form's are, the limits are handled by the caller).
    """

    #: Motions remembered (the most recent ones).
    CACHE = 4

    def __init__(self, kin: Kinematics, limits: np.ndarray) -> None:
        self.kin = kin
        self.limits = limits
        self._cache: OrderedDict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = (
            OrderedDict())

    def _followed(self, T: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        key = np.ascontiguousarray(T).tobytes()
        hit = self._cache.get(key)
        if hit is None:
            sols, best = all_solutions(self.kin, T[:1], self.limits, respect_limits=False)
            first = sols[0]
            if len(first):
                hit = (branch_labels(first, T[0]), *follow(self.kin, T, first))
            else:  # the first pose is out of reach: every branch is, by the best residual
                hit = (np.arange(len(ALL_BRANCHES)), np.zeros((len(ALL_BRANCHES), len(T), 6)),
                       np.full((len(ALL_BRANCHES), len(T)), float(best[0])))
            self._cache[key] = hit
            if len(self._cache) > self.CACHE:
                self._cache.popitem(last=False)
        return hit

    def branch(self, T: np.ndarray, branch: int) -> dict[str, np.ndarray]:
        """The record of :func:`models.robot.ik.closed_form.branch_solution` by continuation.

        Args:
            T: frame-6 poses (N, 4, 4), in the order of the motion.
            branch: index into :data:`models.robot.ik.ALL_BRANCHES`.

        Returns:
            ``q`` (N, 6) wrapped to (−π, π], ``sin_q5``, ``cos_q3``, ``outside_m`` (the
            residual of :func:`follow`, ``inf`` where the branch has no solution at the first
            pose) and ``radius_m`` (distance of the frame-6 origin from the base axis).
        """
        idx, qs, resid = self._followed(T)
        mine = np.flatnonzero(idx == branch)
        if len(mine):
            q, out = wrap_angle(qs[mine[0]]), resid[mine[0]]
        else:
            q, out = np.zeros((len(T), 6)), np.full(len(T), np.inf)
        return {"q": q, "sin_q5": np.sin(q[:, 4]), "cos_q3": np.cos(q[:, 2]), "outside_m": out,
                "radius_m": np.hypot(T[:, 0, 3], T[:, 1, 3])}


def solve_near(kin: Kinematics, T: np.ndarray, q0: np.ndarray, limits: np.ndarray,
               respect_limits: bool) -> tuple[np.ndarray, np.ndarray]:
    """The solution reached from ``q0[i]`` for each pose ``T[i]`` (one start each, batched).

    Args:
        kin: batched FK and Jacobian.
        T: frame-6 poses (N, 4, 4).
        q0: starts (N, 6) [rad].
        limits: joint limits (6, 2) [rad].
        respect_limits: a solution outside the limits is shifted by 2π into them if it can be
            (as the closed form does), else dropped.

    Returns:
        ``q`` (N, 6), continuous from ``q0`` where inside the limits, NaN where the pose is not
        reached or (respecting the limits) cannot be placed in them; and a boolean (N,):
        the pose was reached (so a NaN with ``True`` is a limit violation).
    """
    q, pos, rot = solve_from(kin, T, q0)
    reached = (pos <= IK_FK_TOL_M) & (rot <= IK_FK_TOL_RAD)
    out = np.where(reached[:, None], q, np.nan)
    if respect_limits:
        inside = np.all((q >= limits[:, 0] - WRAP_LIMIT_SLACK_RAD)
                        & (q <= limits[:, 1] + WRAP_LIMIT_SLACK_RAD), axis=1)
        fix = reached & ~inside
        fitted, ok = shift_into_limits_batch(q[fix], limits)
        out[fix] = np.where(ok[:, None], fitted, np.nan)
    return out, reached


def ik_near(kin: Kinematics, T: np.ndarray, q0: np.ndarray, limits: np.ndarray,
            respect_limits: bool, where: str) -> np.ndarray:
    """``Robot.ik(T, near=q0)``: one pose (4, 4) -> (6,), or a batch (N, 4, 4) -> (N, 6).

    Args:
        kin: batched FK and Jacobian.
        T: checked pose(s).
        q0: checked start(s), (6,) or (N, 6) [rad].
        limits: joint limits (6, 2) [rad].
        respect_limits: see :func:`solve_near`.
        where: context for the errors (one pose).

    Raises:
        UnreachablePose: one pose only: not reached from ``q0``, or (respecting the limits)
            the solution reached cannot be placed in them.
    """
    TT = T[None] if T.ndim == 2 else T
    q, reached = solve_near(kin, TT, np.broadcast_to(q0, (len(TT), 6)), limits, respect_limits)
    if T.ndim == 3:
        return q
    if not reached[0]:
        raise UnreachablePose(0.0, where, "the numerical IK from the given start does not reach "
                                          "the pose")
    if np.isnan(q[0, 0]):
        raise UnreachablePose(0.0, where, "the solution reached violates the joint limits")
    return q[0]


__all__ = ["FOLLOW_STEP_M", "FOLLOW_STEP_RAD", "BranchFollower", "follow", "ik_near",
           "solve_near"]
