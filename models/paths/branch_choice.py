"""The IK branch of a joint motion: its checks, its choice, each joint's 2π representative.

**Checks.** :func:`check_branch` solves one branch at a batch of poses and collects its
margins (:class:`BranchCheck`); :func:`raise_margin_error` and :func:`knot_problem` make the
error of a violated one.

**Branch.** A joint motion along poses (a path, or the chords between taught knots) keeps one
closed-form IK branch (:class:`models.robot.ik.Branch`). The options name it, or say
``"auto"`` (the default, :data:`models.robot.ik.AUTO_BRANCH`): then every branch of
:data:`models.robot.ik.ALL_BRANCHES` is planned, the feasible ones are kept (reachable, away
from the singularities by the options' tolerances, inside the joint limits) and one is picked by
the rule :data:`BRANCH_RULE`:

1. the largest smallest singularity margin ``min(|sin q5|, |sin q3|)`` over the checked samples
   (the wrist and the elbow margins that the tolerances bound);
2. among the branches within :data:`TIE_TOL` of that best margin, the smallest joint travel
   ``Σ_j Σ_k |q_j,k+1 − q_j,k|`` [rad] over the same samples;
3. among those within :data:`TIE_TOL` [rad] of that least travel, the first in the order of
   :data:`models.robot.ik.ALL_BRANCHES` (front before back, elbow+ before elbow−, wrist+ before
   wrist−).

For the seed's wrist ``|sin q5|`` is the same on every branch (``q1`` and ``q1 + π`` give ``cos
q5`` of opposite sign), so step 1 is decided by the elbow margin ``|sin q3|``. When no branch is
feasible, one :class:`models.exceptions.InputError` lists every branch with its reason.

For a robot without the closed form (docs/ik.md) a branch is the numerical solution with the
branch's signs at the first pose, continued from sample to sample
(:mod:`models.robot.ik.follow`): ``robot.ik_branch`` gives the same record, so the checks, the
rule and the limit handling here apply unchanged.

**2π representative.** After unwrapping, each joint's whole history is shifted by the multiple
of 2π that brings it into the joint's limits, if one does (:func:`fit_limits`): a continuous
motion that fits the limits somewhere is placed there, whichever way it crosses ±180°.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from spraybench.models.exceptions import (
    InputError,
    ShoulderSingularity,
    UnreachablePose,
    WristSingularity,
)
from spraybench.models.robot.ik import (
    ALL_BRANCHES,
    AUTO_BRANCH,
    REACH_TOL_M,
    Branch,
    BranchChoice,
)
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import JOINT_LIMIT_TOL, WRAP_TURN_SLACK

#: The selection rule of ``branch = "auto"``, as reported (``branch_rule`` in the JSON).
BRANCH_RULE = ("auto: every branch is tried and, of the feasible ones, the one with the largest "
               "smallest singularity margin min(|sin q5|, |sin q3|) is kept, then the one with "
               "the smallest joint travel sum |dq| [rad], then the first in the order "
               "front/back, elbow+/elbow-, wrist+/wrist-")
#: The rule reported for a branch the options name (``--branch``, a built-in scenario's own).
EXPLICIT_RULE = "named: the branch given, not chosen"
#: Margins [-] and travels [rad] within this of the best count as equal (round-off).
TIE_TOL = 1e-9
#: The errors that make one branch infeasible (others, such as an unsupported robot, are not
#: about the branch and propagate at once).
BRANCH_ERRORS = (InputError, UnreachablePose, WristSingularity, ShoulderSingularity)

R = TypeVar("R")


def fit_limits(q: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, int | None]:
    """Shift each joint's whole history by a multiple of 2π into its limits.

    The smallest shift that lifts the history's minimum to the lower limit is the only
    candidate: any larger shift raises the maximum further, any smaller one leaves the
    minimum below the limit.

    Args:
        q: unwrapped joint histories (N, 6) [rad].
        limits: (6, 2) lower and upper limits [rad].

    Returns:
        The shifted histories and ``None``, or the unshifted input and the index of the first
        joint whose history does not fit its limits.
    """
    out = q.copy()
    for j in range(6):
        lo, hi = limits[j]
        k = math.ceil((lo - out[:, j].min()) / (2.0 * math.pi) - WRAP_TURN_SLACK)
        shifted = out[:, j] + 2.0 * math.pi * k
        if shifted.max() > hi + JOINT_LIMIT_TOL:
            return q, j
        out[:, j] = shifted
    return out, None


@dataclass(frozen=True)
class BranchCheck:
    """Margins of one IK branch at a batch of poses (from :func:`models.robot.ik.branch_solution`).

    Attributes:
        q: wrapped joint angles (N, 6) [rad].
        sin_q5: signed ``sin q5``, (N,).
        sin_q3: ``|sin q3|``, (N,) (0 outside the workspace).
        outside_m: distance outside the reachable annulus [m] (<= 0 inside), (N,); ``inf``
            where the numerical IK has no solution on this branch (:attr:`no_solution`).
        radius_m: wrist point distance from the base axis [m], (N,).
        inner: the wrist point lies in the annulus's inner void (too near), (N,) bool.
    """

    q: np.ndarray
    sin_q5: np.ndarray
    sin_q3: np.ndarray
    outside_m: np.ndarray
    radius_m: np.ndarray
    inner: np.ndarray | None = None

    @property
    def no_solution(self) -> np.ndarray:
        """Boolean (N,): the numerical IK finds no solution on this branch there."""
        return np.isinf(self.outside_m)

    def failures(self, sin_q5_tol: float, sin_q3_tol: float, axis_tol: float) -> np.ndarray:
        """Boolean (N,): the sample violates a margin."""
        return ((self.outside_m > REACH_TOL_M) | (np.abs(self.sin_q5) < sin_q5_tol)
                | (self.sin_q3 < sin_q3_tol) | (self.radius_m < axis_tol))


def check_branch(robot: Robot, T: np.ndarray, branch: Branch) -> BranchCheck:
    """Solve one branch at a batch of frame-6 poses and collect its margins."""
    res = robot.ik_branch(T, branch)
    c3 = res["cos_q3"]
    s3 = np.sqrt(np.maximum(0.0, 1.0 - np.minimum(c3 * c3, 1.0)))
    return BranchCheck(res["q"], res["sin_q5"], s3, res["outside_m"], res["radius_m"], c3 < -1.0)


def raise_margin_error(chk: BranchCheck, k: int, where: str, sin_q5_tol: float,
                       sin_q3_tol: float, axis_tol: float) -> None:
    """Raise the error for the first violated margin of sample ``k``.

    Raises:
        UnreachablePose, WristSingularity, ShoulderSingularity: always.
    """
    if chk.no_solution[k]:  # numerical IK: the branch has no solution at the start
        raise InputError(where, "the numerical IK finds no solution on this branch at the start")
    if chk.outside_m[k] > REACH_TOL_M:
        far = float(chk.outside_m.max())
        raise UnreachablePose(float(chk.outside_m[k]), where,
                              f"the path leaves the workspace here; it goes up to "
                              f"{far * 1000:.1f} mm outside",
                              inner=chk.inner is not None and bool(chk.inner[k]))
    if chk.radius_m[k] < axis_tol:
        raise ShoulderSingularity(float(chk.radius_m[k]), where)
    if abs(chk.sin_q5[k]) < sin_q5_tol:
        raise WristSingularity(float(chk.sin_q5[k]), sin_q5_tol, where)
    raise UnreachablePose(0.0, where, f"it reaches the boundary: the elbow is within tolerance "
                                      f"of stretched or folded, |sin q3| = {chk.sin_q3[k]:.3g} "
                                      f"< {sin_q3_tol:.3g}")


def knot_problem(robot: Robot, T: np.ndarray, branch: Branch, tols: tuple[float, float, float],
                 where: str, hint: bool) -> InputError:
    """The one-line error for a taught knot's frame-6 pose ``T`` (4, 4) failing on ``branch``.

    Args:
        robot: the robot.
        T: the knot's frame-6 pose.
        branch: the branch it fails on.
        tols: ``(sin_q5_tol, sin_q3_tol, axis_tol)``.
        where: the file and the row.
        hint: name another branch that reaches the knot (when the options named this one).
    """
    chk = check_branch(robot, T[None], branch)
    sin_q5_tol, sin_q3_tol, axis_tol = tols
    if chk.no_solution[0]:
        msg = f"the numerical IK finds no solution on branch {branch.label} at this knot"
    elif chk.outside_m[0] > REACH_TOL_M:
        msg = (f"knot out of reach on branch {branch.label}: its wrist point is "
               f"{chk.outside_m[0] * 1000:.1f} mm outside the workspace")
    elif chk.radius_m[0] < axis_tol:
        msg = (f"knot puts the wrist point {chk.radius_m[0] * 1000:.3g} mm from the base axis "
               f"(q1 undetermined)")
    elif abs(chk.sin_q5[0]) < sin_q5_tol:
        msg = (f"knot at the wrist singularity: |sin q5| = {abs(chk.sin_q5[0]):.3g} < "
               f"{sin_q5_tol:g}; tilt its gun axis")
    else:
        msg = (f"knot at the elbow boundary on branch {branch.label}: |sin q3| = "
               f"{chk.sin_q3[0]:.3g} < {sin_q3_tol:g}")
    if not hint:
        return InputError(where, msg)
    others = [br.label for br in ALL_BRANCHES if br != branch
              and not check_branch(robot, T[None], br).failures(*tols)[0]]
    advice = (f"; branch {others[0]} reaches it (choose it for all knots)" if others
              else "; move the knot closer to the robot or reduce the standoff")
    return InputError(where, msg + advice)


@dataclass(frozen=True)
class BranchOutcome:
    """How one branch fared.

    Attributes:
        branch: the branch.
        reason: why it is infeasible (one line), ``None`` when feasible.
        min_margin: smallest ``min(|sin q5|, |sin q3|)`` over the checked samples (feasible).
        travel_rad: joint travel ``Σ_j Σ_k |Δq|`` over the checked samples [rad] (feasible).
    """

    branch: Branch
    reason: str | None = None
    min_margin: float | None = None
    travel_rad: float | None = None

    @property
    def feasible(self) -> bool:
        """The branch follows the whole motion."""
        return self.reason is None

    def as_dict(self) -> dict[str, Any]:
        """JSON form: ``branch``, ``feasible``, ``min_margin``, ``joint_travel_rad``, ``reason``."""
        return {"branch": self.branch.label, "feasible": self.feasible,
                "min_margin": self.min_margin, "joint_travel_rad": self.travel_rad,
                "reason": self.reason}


@dataclass(frozen=True)
class BranchSelection:
    """The branch a motion was planned on, and why.

    Attributes:
        branch: the chosen branch.
        rule: :data:`BRANCH_RULE` or :data:`EXPLICIT_RULE`.
        tried: every branch tried, in the order tried.
    """

    branch: Branch
    rule: str
    tried: tuple[BranchOutcome, ...]

    def summary(self) -> dict[str, Any]:
        """JSON keys ``branch``, ``branch_rule`` and ``branches_tried``."""
        return {"branch": self.branch.label, "branch_rule": self.rule,
                "branches_tried": [o.as_dict() for o in self.tried]}


def motion_scores(q: np.ndarray) -> tuple[float, float]:
    """``(min_margin, travel_rad)`` of joint samples ``q`` (N, 6) [rad] (the rule's keys)."""
    margin = float(np.minimum(np.abs(np.sin(q[:, 4])), np.abs(np.sin(q[:, 2]))).min())
    return margin, float(np.abs(np.diff(q, axis=0)).sum())


def best_outcome(outcomes: tuple[BranchOutcome, ...]) -> BranchOutcome:
    """The feasible outcome :data:`BRANCH_RULE` picks (``outcomes`` in the tie-break order).

    Raises:
        InputError: no outcome is feasible.
    """
    ok = [o for o in outcomes if o.feasible]
    if not ok:
        raise InputError("branch", "no feasible branch to choose from")
    margin = max(float(o.min_margin or 0.0) for o in ok)
    ok = [o for o in ok if float(o.min_margin or 0.0) >= margin - TIE_TOL]
    travel = min(float(o.travel_rad or 0.0) for o in ok)
    return next(o for o in ok if float(o.travel_rad or 0.0) <= travel + TIE_TOL)


def _reason(err: Exception, where: str) -> str:
    text = str(err)
    return text[len(where) + 2:] if where and text.startswith(where + ": ") else text


def failure_list(outcomes: tuple[BranchOutcome, ...]) -> str:
    """Each failed branch's reason, ``"A: reason; B, C: reason"``, in the order of ``outcomes``.

    Branches with the same reason are listed together; ``"every branch: reason"`` if all share
    one.
    """
    groups: dict[str, list[str]] = {}
    for o in outcomes:
        if o.reason is not None:
            groups.setdefault(o.reason, []).append(o.branch.label)
    if len(groups) == 1 and len(next(iter(groups.values()))) == len(ALL_BRANCHES):
        return f"every branch: {next(iter(groups))}"
    return "; ".join(f"{', '.join(labels)}: {reason}" for reason, labels in groups.items())


def select_branch(choice: BranchChoice, attempt: Callable[[Branch], tuple[R, np.ndarray]],
                  where: str) -> tuple[R, BranchSelection]:
    """Plan a motion on the branch the options name, or on the best of all (``"auto"``).

    Args:
        choice: a :class:`Branch`, or :data:`models.robot.ik.AUTO_BRANCH`.
        attempt: plans the motion on one branch and returns the result and the joint samples
            (N, 6) [rad] the rule scores; raises one of :data:`BRANCH_ERRORS` when the branch
            cannot follow the motion.
        where: what the motion is (a knot file, a path), for the error.

    Returns:
        The chosen branch's result and the :class:`BranchSelection`.

    Raises:
        InputError: ``"auto"`` and no branch is feasible: one line listing each branch and its
            reason.
        UnreachablePose, WristSingularity, ShoulderSingularity, InputError: the named branch
            fails (its own error, unchanged).
    """
    if isinstance(choice, Branch):
        result, q = attempt(choice)
        margin, travel = motion_scores(q)
        return result, BranchSelection(choice, EXPLICIT_RULE,
                                       (BranchOutcome(choice, None, margin, travel),))
    if choice != AUTO_BRANCH:
        raise InputError("branch", f"must be a Branch or {AUTO_BRANCH!r}, got {choice!r}")
    outcomes: list[BranchOutcome] = []
    results: dict[Branch, R] = {}
    for br in ALL_BRANCHES:
        try:
            result, q = attempt(br)
        except BRANCH_ERRORS as e:
            outcomes.append(BranchOutcome(br, _reason(e, where)))
            continue
        results[br] = result
        outcomes.append(BranchOutcome(br, None, *motion_scores(q)))
    tried = tuple(outcomes)
    if not results:
        raise InputError(where, "no IK branch is feasible: " + failure_list(tried))
    best = best_outcome(tried)
    return results[best.branch], BranchSelection(best.branch, BRANCH_RULE, tried)


__all__ = [
    "BRANCH_RULE",
    "EXPLICIT_RULE",
    "TIE_TOL",
    "BranchCheck",
    "BranchOutcome",
    "BranchSelection",
    "best_outcome",
    "check_branch",
    "failure_list",
    "fit_limits",
    "knot_problem",
    "motion_scores",
    "raise_margin_error",
    "select_branch",
]
