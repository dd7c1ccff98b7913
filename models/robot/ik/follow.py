"""Numerical IK along a sequence of poses: one branch, continued from sample to sample.

A motion (a path's samples, the taught knots, the points along their chords) keeps one IK
branch. For a robot without the closed form, :func:`numeric_branch` gives the same record as
:func:`models.robot.ik.closed_form.branch_solution`, so that :mod:`models.paths.branch_choice`
checks the same margins, applies the same joint-limit handling and picks branches by the same
rule:

1. at the first pose, the multi-start search (:func:`models.robot.ik.numeric.all_solutions`,
   limits not applied, as the closed form's branches) gives every solution; the branch's is
   the first one whose shoulder/elbow/wrist signs (:func:`models.robot.ik.numeric.branch_index`)
   are the branch's;
2. every later pose is solved by Levenberg–Marquardt from the previous sample's solution
   (:func:`follow`). Where two poses are more than :data:`FOLLOW_STEP_M` or
   :data:`FOLLOW_STEP_RAD` apart (coarse samples, knots), the step is walked through poses
   interpolated between them (:func:`models.robot.ik.se3.interpolate_pose`), so the solution
   moves continuously and does not jump to another branch.

Where a pose is not reached (a residual above :data:`models.tolerances.IK_FK_TOL_M` or
:data:`models.tolerances.IK_FK_TOL_RAD`), ``outside_m`` is the residual (position [m] or
rotation [rad] × 1 m, the larger) from there on, and the margin checks report the first such
sample as out of reach; where the branch has no solution at the first pose, ``outside_m`` is
infinite.
"""

from __future__ import annotations

import math

import numpy as np

from spraybench.models.robot.ik.closed_form import shift_into_limits, wrap_angle
from spraybench.models.robot.ik.numeric import Kinematics, all_solutions, branch_index, solve_from
from spraybench.models.robot.ik.se3 import interpolate_pose, pose_error
from spraybench.models.tolerances import IK_FK_TOL_M, IK_FK_TOL_RAD, WRAP_LIMIT_SLACK_RAD

#: Largest position step between two poses the continuation solves directly [m].
FOLLOW_STEP_M = 0.05
#: Largest rotation step between two poses the continuation solves directly [rad].
FOLLOW_STEP_RAD = 0.1
#: Iterations for an interpolated pose on the way (it needs no polish, only to stay near).
WAYPOINT_ITERATIONS = 8


def _reached(pos: float, rot: float) -> bool:
    return pos <= IK_FK_TOL_M and rot <= IK_FK_TOL_RAD


def follow(kin: Kinematics, T: np.ndarray, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve poses ``T`` (N, 4, 4) in order, each from the previous solution, the first from ``q0``.

    Returns:
        ``q`` (N, 6), continuous (not wrapped), and the residual (N,): 0 where the pose is
        reached, else the larger of the position error [m] and the rotation error [rad] × 1 m
        (and that of the first miss for every later sample: the continuation stops there).
    """
    n = len(T)
    q = np.empty((n, 6))
    resid = np.zeros(n)
    cur = np.asarray(q0, dtype=float)
    for k in range(n):
        if k:
            e = pose_error(T[k - 1][None], T[k][None])[0]
            steps = math.ceil(max(np.linalg.norm(e[:3]) / FOLLOW_STEP_M,
                                  np.linalg.norm(e[3:]) / FOLLOW_STEP_RAD))
            if steps > 1:
                way = interpolate_pose(T[k - 1], T[k], np.arange(1, steps) / steps)
                for W in way:
                    cur = solve_from(kin, W[None], cur[None], WAYPOINT_ITERATIONS)[0][0]
        x, pos, rot = solve_from(kin, T[k][None], cur[None])
        if not _reached(float(pos[0]), float(rot[0])):
            q[k:] = cur
            resid[k:] = max(float(pos[0]), float(rot[0]) * 1.0)
            break
        q[k] = cur = x[0]
    return q, resid


def numeric_branch(kin: Kinematics, T: np.ndarray, branch: int,
                   limits: np.ndarray) -> dict[str, np.ndarray]:
    """The record of :func:`models.robot.ik.closed_form.branch_solution` by continuation.

    Args:
        kin: batched FK and Jacobian.
        T: frame-6 poses (N, 4, 4), in the order of the motion.
        branch: index into :data:`models.robot.ik.ALL_BRANCHES`.
        limits: joint limits (6, 2) [rad] (the multi-start's box; not applied).

    Returns:
        ``q`` (N, 6) wrapped to (−π, π], ``sin_q5``, ``cos_q3``, ``outside_m`` (the residual
        of :func:`follow`, ``inf`` where the branch has no solution at the first pose) and
        ``radius_m`` (distance of the frame-6 origin from the base axis).
    """
    first = all_solutions(kin, T[:1], limits, respect_limits=False)[0][0]
    mine = first[branch_index(first, T[0]) == branch]
    if len(mine):
        q, resid = follow(kin, T, mine[0])
    else:
        q, resid = np.zeros((len(T), 6)), np.full(len(T), np.inf)
    q = wrap_angle(q)
    return {"q": q, "sin_q5": np.sin(q[:, 4]), "cos_q3": np.cos(q[:, 2]), "outside_m": resid,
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
        for i in np.flatnonzero(reached & ~inside):
            fitted = shift_into_limits(q[i], limits)
            out[i] = np.nan if fitted is None else fitted
    return out, reached


__all__ = ["FOLLOW_STEP_M", "FOLLOW_STEP_RAD", "follow", "numeric_branch", "solve_near"]
