"""Closed-form inverse kinematics of the seed's 6R structure (seed 3.4–3.25, with errata).

The order of solution is q1, q5, q234, q3, q2, q4, q6 (seed p. 3.2.2). Errata applied:

- (3.14) must read ``Pz - d1 = s234 l4 + s23 l3 + s2 l2`` (the printed form omits the base
  height, erratum 1);
- (3.11) and (3.25) divide by ``s5``: both atan2 arguments are divided by ``s5`` so that the
  ``s5 < 0`` branch is right too.

Branches: q1 (``shoulder`` 0: ``atan2(Py, Px)``, 1: that + pi) x sign of ``sin q5`` (``wrist``
+1/-1) x elbow (``elbow`` +1/-1, the sign of q3): up to 8 solutions.

Everything here is NumPy and vectorised over poses: arrays of shape (N, 4, 4).
"""

from __future__ import annotations

import itertools
from typing import Literal, NamedTuple

import numpy as np

from spraybench.models.exceptions import (
    IKUnsupported,
    InputError,
    ShoulderSingularity,
    UnreachablePose,
    WristSingularity,
)
from spraybench.models.robot.robot_file import RobotParams
from spraybench.models.tolerances import IK_DUPLICATE_TOL_RAD, WRAP_LIMIT_SLACK_RAD, WRAP_TURN_SLACK

DEFAULT_SIN_Q5_TOL = 1e-9
DEFAULT_SHOULDER_TOL = 1e-9
#: A wrist point at most this far outside the reachable annulus counts as reachable [m]. Not
#: 0: near the wrist singularity q234 carries a round-off of eps/|sin q5|, which moves the
#: arm-plane point by l4·eps/|sin q5| (5e-11 m at |sin q5| = 1e-6), so a configuration's own
#: pose can come out a few 1e-11 m "outside" when its elbow is also nearly stretched or folded.
REACH_TOL_M = 1e-9


class Branch(NamedTuple):
    """One IK branch.

    Attributes:
        shoulder: 0 for ``q1 = atan2(Py, Px)`` (arm faces the wrist point), 1 for ``q1 + pi``.
        elbow: sign of q3 (+1 or -1). For ``shoulder = 0``, -1 is elbow-up.
        wrist: sign of ``sin q5`` (+1 or -1).
    """

    shoulder: int
    elbow: int
    wrist: int

    @property
    def label(self) -> str:
        """A short readable name, e.g. ``front/elbow-/wrist+``."""
        return (f"{'front' if self.shoulder == 0 else 'back'}/elbow{'+' if self.elbow > 0 else '-'}"
                f"/wrist{'+' if self.wrist > 0 else '-'}")

    @staticmethod
    def parse(text: str) -> Branch:
        """Parse ``"front/elbow-/wrist+"`` (or ``"0,-1,1"``) into a :class:`Branch`."""
        t = text.strip().lower()
        if "," in t:
            try:
                s, e, w = (int(x) for x in t.split(","))
            except ValueError:
                raise InputError("branch", f"must look like '0,-1,1' (shoulder, elbow, wrist), "
                                           f"got {text!r}") from None
            return Branch(s, e, w)
        parts = t.split("/")
        if len(parts) != 3 or parts[0] not in ("front", "back") or parts[1] not in (
            "elbow+", "elbow-") or parts[2] not in ("wrist+", "wrist-"):
            raise InputError("branch", f"must look like 'front/elbow-/wrist+', got {text!r}")
        return Branch(0 if parts[0] == "front" else 1, 1 if parts[1] == "elbow+" else -1,
                      1 if parts[2] == "wrist+" else -1)


ALL_BRANCHES: tuple[Branch, ...] = tuple(
    Branch(s, e, w) for s, e, w in itertools.product((0, 1), (1, -1), (1, -1))
)
#: The branch choice that tries every branch and keeps the best feasible one
#: (:mod:`models.paths.branch_choice`).
AUTO_BRANCH: Literal["auto"] = "auto"
#: A branch choice: one branch, or :data:`AUTO_BRANCH`.
BranchChoice = Branch | Literal["auto"]


def parse_branch_choice(text: str) -> BranchChoice:
    """Parse ``"auto"`` or a branch label (see :meth:`Branch.parse`).

    Raises:
        InputError: neither ``auto`` nor a branch label (names ``branch``).
    """
    if text.strip().lower() == AUTO_BRANCH:
        return AUTO_BRANCH
    try:
        return Branch.parse(text)
    except InputError:
        raise InputError("branch", f"must be 'auto' or look like 'front/elbow-/wrist+' (or "
                                   f"'0,-1,1'), got {text!r}") from None


def wrap_angle(x: np.ndarray) -> np.ndarray:
    """Wrap angles to ``(-pi, pi]``."""
    y = np.mod(np.asarray(x) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(y <= -np.pi, y + 2.0 * np.pi, y)


def _check_supported(params: RobotParams) -> None:
    reason = params.ik_unsupported_reason()
    if reason is not None:
        raise IKUnsupported(params.name, reason)


def branch_solution(params: RobotParams, T: np.ndarray, branch: Branch) -> dict[str, np.ndarray]:
    """Solve one branch for a batch of frame-6 poses, without raising.

    Args:
        params: robot parameters (closed-form structure required).
        T: frame-6 poses, shape (N, 4, 4) or (4, 4).
        branch: which branch to solve.

    Returns:
        A dict of arrays of length N: ``q`` (N, 6) wrapped to (-pi, pi], ``sin_q5``,
        ``cos_q3`` (the elbow cosine before clipping), ``outside_m`` (how far the wrist point
        lies outside this branch's reachable annulus, <= 0 when reachable) and ``radius_m``
        (distance of the wrist point from the base axis).
    """
    _check_supported(params)
    T = np.asarray(T, dtype=float)
    T = T[None] if T.ndim == 2 else T
    d1 = params.links[0].d
    l2, l3, l4 = params.links[1].a, params.links[2].a, params.links[3].a
    t, b, n, P = T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3]

    q1 = np.arctan2(P[:, 1], P[:, 0]) + (np.pi if branch.shoulder else 0.0)
    c1, s1 = np.cos(q1), np.sin(q1)
    c5 = np.clip(s1 * n[:, 0] - c1 * n[:, 1], -1.0, 1.0)  # (3.8)
    s5 = branch.wrist * np.sqrt(np.maximum(0.0, 1.0 - c5 * c5))
    q5 = np.arctan2(s5, c5)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv5 = 1.0 / s5
        q234 = np.arctan2(n[:, 2] * inv5, (c1 * n[:, 0] + s1 * n[:, 1]) * inv5)  # (3.11)
        q6 = np.arctan2((s1 * b[:, 0] - c1 * b[:, 1]) * inv5,
                        (c1 * t[:, 1] - s1 * t[:, 0]) * inv5)  # (3.25)
    c234, s234 = np.cos(q234), np.sin(q234)
    px = c1 * P[:, 0] + s1 * P[:, 1] - c234 * l4  # (3.15)
    py = P[:, 2] - d1 - s234 * l4  # (3.16), erratum 1
    r = np.hypot(px, py)
    c3 = (px * px + py * py - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)  # (3.19)
    q3 = branch.elbow * np.arccos(np.clip(c3, -1.0, 1.0))
    s3 = np.sin(q3)
    q2 = np.arctan2(py, px) - np.arctan2(l3 * s3, l2 + l3 * np.cos(q3))  # (3.20)
    q4 = q234 - q2 - q3  # (3.21)
    q = wrap_angle(np.stack([q1, q2, q3, q4, q5, q6], axis=1))
    outside = np.maximum(r - (l2 + l3), abs(l2 - l3) - r)
    return {"q": q, "sin_q5": s5, "cos_q3": c3, "outside_m": outside,
            "radius_m": np.hypot(P[:, 0], P[:, 1])}


def shift_into_limits_batch(q: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shift every joint by the multiple of 2 pi that puts it just above its lower limit.

    Args:
        q: joint vectors (..., 6) [rad].
        limits: joint limits (6, 2) [rad].

    Returns:
        The shifted ``q`` (..., 6), and a boolean (...): every joint then lies within its upper
        limit (plus :data:`models.tolerances.WRAP_LIMIT_SLACK_RAD`); False where it cannot be
        placed in the limits (or ``q`` is NaN).
    """
    turns = np.ceil((limits[:, 0] - q) / (2.0 * np.pi) - WRAP_TURN_SLACK)
    shifted = q + 2.0 * np.pi * turns
    return shifted, np.all(shifted <= limits[:, 1] + WRAP_LIMIT_SLACK_RAD, axis=-1)


def shift_into_limits(q: np.ndarray, limits: np.ndarray) -> np.ndarray | None:
    """One ``q`` (6,) shifted by 2 pi per joint into the limits; ``None`` if impossible.

    See :func:`shift_into_limits_batch`.
    """
    shifted, ok = shift_into_limits_batch(q, limits)
    return shifted if bool(ok) else None


def ik_all(params: RobotParams, T: np.ndarray, *, sin_q5_tol: float = DEFAULT_SIN_Q5_TOL,
           respect_limits: bool = True, where: str = "") -> np.ndarray:
    """All closed-form IK solutions of one frame-6 pose.

    Args:
        params: robot parameters.
        T: frame-6 pose (4, 4) in the base frame.
        sin_q5_tol: a pose with ``|sin q5| < sin_q5_tol`` raises :class:`WristSingularity`.
        respect_limits: drop solutions outside the joint limits (after shifting by 2 pi).
        where: context for error messages.

    Returns:
        Array (k, 6) of joint vectors [rad], k <= 8, duplicates removed, sorted by branch.

    Raises:
        UnreachablePose: no branch reaches the wrist point (gives the distance outside).
        WristSingularity: the orientation puts joint 5 at ``sin q5 = 0``.
        ShoulderSingularity: the wrist point lies on the base axis.
        IKUnsupported: the DH structure is not the seed's.
    """
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise InputError("ik_all: T", f"must be one (4, 4) pose, got shape {T.shape}")
    sols: list[np.ndarray] = []
    best_outside = np.inf
    inner = False  # the nearest branch's wrist point lies in the inner void, not beyond reach
    for br in ALL_BRANCHES:
        res = branch_solution(params, T, br)
        if res["radius_m"][0] < DEFAULT_SHOULDER_TOL:
            raise ShoulderSingularity(float(res["radius_m"][0]), where)
        if abs(res["sin_q5"][0]) < sin_q5_tol:
            raise WristSingularity(float(res["sin_q5"][0]), sin_q5_tol, where)
        outside = float(res["outside_m"][0])
        if outside < best_outside:
            best_outside, inner = outside, bool(res["cos_q3"][0] < -1.0)
        if outside > REACH_TOL_M:
            continue
        q = res["q"][0]
        if respect_limits:
            q = shift_into_limits(q, params.limits)
            if q is None:
                continue
        if not any(np.max(np.abs(wrap_angle(q - s))) < IK_DUPLICATE_TOL_RAD for s in sols):
            sols.append(q)
    if best_outside > REACH_TOL_M:
        raise UnreachablePose(best_outside, where, inner=inner)
    if not sols:
        raise UnreachablePose(0.0, where, "every solution violates the joint limits")
    return np.array(sols)


def wrist_pose_from_paint_point(params: RobotParams, point: np.ndarray, tangent: np.ndarray,
                                normal: np.ndarray, standoff: float | None = None,
                                tool_length: float | None = None) -> np.ndarray:
    """Frame-6 pose(s) that aim the gun at surface point(s), as in (3.4).

    The hand frame is ``[t b n]`` with ``b = n × t``; the wrist point is the surface point
    minus ``(standoff + tool length)`` along the gun axis ``n`` (which points at the surface).

    Args:
        params: robot parameters (defaults for standoff and tool length).
        point: surface point(s) (3,) or (N, 3) [m].
        tangent: stroke tangent(s), unit, orthogonal to ``normal``.
        normal: gun axis / hand normal(s), unit, pointing at the surface.
        standoff: nozzle-to-surface distance [m] (default: the robot file's).
        tool_length: wrist-to-nozzle distance [m] (default: the robot file's).

    Returns:
        Poses (4, 4) or (N, 4, 4).
    """
    single = np.ndim(point) == 1
    p = np.atleast_2d(np.asarray(point, dtype=float))
    t = np.atleast_2d(np.asarray(tangent, dtype=float))
    n = np.atleast_2d(np.asarray(normal, dtype=float))
    so = params.tool.standoff if standoff is None else float(standoff)
    tl = params.tool.length if tool_length is None else float(tool_length)
    b = np.cross(n, t)
    T = np.zeros((p.shape[0], 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2] = t, b, n
    T[:, :3, 3] = p - (so + tl) * n
    T[:, 3, 3] = 1.0
    return T[0] if single else T
