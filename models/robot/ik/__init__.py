"""Inverse kinematics: the seed's closed form and a numerical search for any 6R arm.

:mod:`models.robot.ik.closed_form` is the closed form of the seed's structure (its names are
re-exported here, so ``spraybench.models.robot.ik`` imports keep working);
:mod:`models.robot.ik.numeric` the batched multi-start Levenberg–Marquardt search;
:mod:`models.robot.ik.follow` the continuation along a sequence of poses;
:mod:`models.robot.ik.se3` the pose error it minimises. See docs/ik.md.
"""

from spraybench.models.robot.ik.closed_form import (
    ALL_BRANCHES,
    AUTO_BRANCH,
    DEFAULT_SHOULDER_TOL,
    DEFAULT_SIN_Q5_TOL,
    REACH_TOL_M,
    Branch,
    BranchChoice,
    branch_solution,
    ik_all,
    parse_branch_choice,
    shift_into_limits,
    shift_into_limits_batch,
    wrap_angle,
    wrist_pose_from_paint_point,
)

__all__ = [
    "ALL_BRANCHES",
    "AUTO_BRANCH",
    "DEFAULT_SHOULDER_TOL",
    "DEFAULT_SIN_Q5_TOL",
    "REACH_TOL_M",
    "Branch",
    "BranchChoice",
    "branch_solution",
    "ik_all",
    "parse_branch_choice",
    "shift_into_limits",
    "shift_into_limits_batch",
    "wrap_angle",
    "wrist_pose_from_paint_point",
]
