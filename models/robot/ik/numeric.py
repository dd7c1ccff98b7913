"""Numerical inverse kinematics of any 6R arm: a batched multi-start Levenberg–Marquardt search.

**Error and step.** A start ``q`` is driven to the target pose by damped Newton steps on the
SE(3) error ``e = [p* − p; log(R* Rᵀ)]`` (:func:`models.robot.ik.se3.pose_error`) with the
geometric Jacobian ``J``::

    dq = (JᵀJ + λ I)⁻¹ Jᵀ e,

capped at :data:`MAX_STEP_RAD` per joint, with one damping λ per start, adapted as
Levenberg–Marquardt does: it begins at :data:`DAMPING_START`; a step that lowers ``|e|²`` is
taken and λ shrinks by :data:`DAMPING_DOWN` (not below :data:`DAMPING_MIN`, so the last steps
are Newton steps and converge quadratically); a step that does not is rejected and λ grows by
:data:`DAMPING_UP` (a shorter, more gradient-like step). At or near a singular Jacobian λ keeps
the step finite (the least-squares solution of the damped system, not a division by a
vanishing singular value). A start whose λ passes :data:`DAMPING_MAX` has stalled and stops;
a start also stops when both errors are below :data:`models.tolerances.IK_POLISH_TOL`, or after
:data:`MAX_ITERATIONS` iterations.

**Starts.** :func:`halton_starts` is a fixed, unscrambled Halton sequence (bases 2, 3, 5, 7,
11, 13) over ``[−π, π)⁶``: deterministic, quasi-uniform over every joint's full turn, the
same for every pose. :data:`DEFAULT_STARTS` of them are run, all at once: every iteration is
one batched FK and Jacobian evaluation (:mod:`models.evaluation.batch`) of all the starts of
all the poses still moving, and NumPy linear algebra over the batch.

**Solutions.** A start that converges counts only if FK reproduces the pose to
:data:`models.tolerances.IK_FK_TOL_M` and :data:`models.tolerances.IK_FK_TOL_RAD`; angles are
wrapped to (−π, π] (or, respecting the limits, shifted by 2π into them as the closed form
does, :func:`models.robot.ik.closed_form.shift_into_limits`), duplicates within
:data:`models.tolerances.IK_NUMERIC_DUPLICATE_TOL_RAD` are dropped, and the rest are sorted by
their branch (:func:`branch_labels`: the seed's shoulder/elbow/wrist signs, which also name
the branches of other arms) and then by their angles.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.exceptions import UnreachablePose
from spraybench.models.robot.ik.closed_form import (
    ALL_BRANCHES,
    shift_into_limits_batch,
    wrap_angle,
)
from spraybench.models.robot.ik.se3 import pose_error
from spraybench.models.tolerances import (
    IK_FK_TOL_M,
    IK_FK_TOL_RAD,
    IK_NUMERIC_DUPLICATE_TOL_RAD,
    IK_POLISH_TOL,
)

#: FK and geometric Jacobian of a batch: ``q`` (M, 6) -> ``T`` (M, 4, 4), ``J`` (M, 6, 6).
Kinematics = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]

#: Number of starts of the multi-start search (a fixed Halton set, :func:`halton_starts`).
DEFAULT_STARTS = 64
#: Iterations per start at most.
MAX_ITERATIONS = 60
#: The damping λ of a start's first step [-] (JᵀJ is O(1) for a metre-sized arm).
DAMPING_START = 1e-3
#: λ is multiplied by this after a step that lowers the error [-] ...
DAMPING_DOWN = 0.2
#: ... but not below this [-]: the last steps are Newton steps.
DAMPING_MIN = 1e-12
#: ... and by this after a step that does not (the step is rejected) [-].
DAMPING_UP = 4.0
#: A start whose damping grows past this has stalled (a local minimum of |e|) and stops [-].
DAMPING_MAX = 1e6
#: Largest change of one joint in one step [rad]: keeps a start in its basin.
MAX_STEP_RAD = 0.5
#: Poses solved together in one batch of the multi-start search (bounds the memory).
POSES_PER_BATCH = 64
_PRIMES = (2, 3, 5, 7, 11, 13)


def batched_kinematics(functions: dict[str, ca.Function], compiled: bool = False) -> Kinematics:
    """One batched evaluator of the model's ``fk`` and ``jacobian`` (one ``map`` call per batch).

    Args:
        functions: the robot's symbolic functions (``Robot.functions``).
        compiled: evaluate through generated C code (:mod:`models.evaluation.batch`).
    """
    q = ca.SX.sym("q", 6)
    ev = BatchEvaluator(ca.Function("fk_jacobian", [q],
                                    [functions["fk"](q), functions["jacobian"](q)],
                                    ["q"], ["T", "J"]), compiled=compiled)

    def kin(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        T, J = ev(x)
        return T, J

    return kin


def halton_starts(n: int) -> np.ndarray:
    """The first ``n`` points (after the origin) of the Halton sequence, scaled to [−π, π)⁶."""
    idx = np.arange(1, n + 1)
    out = np.zeros((n, 6))
    for j, base in enumerate(_PRIMES):
        k, f = idx.copy(), np.ones(n)
        while np.any(k > 0):
            f = f / base
            out[:, j] += f * (k % base)
            k = k // base
    return 2.0 * np.pi * out - np.pi


def pose_residuals(T: np.ndarray, T_target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and rotation [rad] errors of poses ``T`` against ``T_target`` (N,), (N,)."""
    e = pose_error(T, T_target)
    return np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)


def solve_from(kin: Kinematics, T_target: np.ndarray, q0: np.ndarray,
               max_iterations: int = MAX_ITERATIONS,
               damping: float = DAMPING_START) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the Levenberg–Marquardt iterations from each start ``q0[i]`` towards ``T_target[i]``.

    Args:
        kin: batched FK and Jacobian.
        T_target: target frame-6 poses (M, 4, 4).
        q0: starts (M, 6) [rad].
        max_iterations: iterations at most.
        damping: the first step's λ (small for a start known to be near a solution).

    Returns:
        ``q`` (M, 6) (unwrapped, continuous from the start) and the FK position [m] and
        rotation [rad] errors (M,) of that ``q`` (exact, not estimated).
    """
    q = np.array(q0, dtype=float)
    T, J = kin(q)
    e = pose_error(T, T_target)
    cost = np.einsum("ij,ij->i", e, e)
    lam = np.full(len(q), damping)
    active = np.arange(len(q))
    for _ in range(max_iterations):
        a = active
        moving = ((np.linalg.norm(e[a, :3], axis=1) > IK_POLISH_TOL)
                  | (np.linalg.norm(e[a, 3:], axis=1) > IK_POLISH_TOL)) & (lam[a] < DAMPING_MAX)
        active = a = a[moving]
        if not len(a):
            break
        Jt = np.swapaxes(J[a], 1, 2)
        A = Jt @ J[a] + lam[a, None, None] * np.eye(6)
        dq = np.linalg.solve(A, Jt @ e[a, :, None])[:, :, 0]
        big = np.max(np.abs(dq), axis=1)
        dq *= (MAX_STEP_RAD / np.maximum(big, MAX_STEP_RAD))[:, None]
        Tn, Jn = kin(q[a] + dq)
        en = pose_error(Tn, T_target[a])
        cn = np.einsum("ij,ij->i", en, en)
        better = cn < cost[a]
        b = a[better]
        q[b] += dq[better]
        e[b], J[b], cost[b] = en[better], Jn[better], cn[better]
        lam[b] = np.maximum(lam[b] * DAMPING_DOWN, DAMPING_MIN)
        lam[a[~better]] *= DAMPING_UP
    return q, np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)


def branch_index(q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Index into :data:`models.robot.ik.ALL_BRANCHES` of solutions ``q`` (..., 6) of poses ``T``.

    Shoulder: 0 (front) when ``cos(q1 − atan2(Py, Px)) >= 0`` for the frame-6 origin P, else
    1; elbow: the sign of ``sin q3``; wrist: the sign of ``sin q5``. For the seed's structure
    these are exactly the closed form's branches.
    """
    P = np.asarray(T)[..., :3, 3]
    back = np.cos(q[..., 0] - np.arctan2(P[..., 1], P[..., 0])) < 0.0
    return 4 * back + 2 * (np.sin(q[..., 2]) < 0.0) + (np.sin(q[..., 4]) < 0.0)


def branch_labels(q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Branch indices of the solutions ``q`` (k, 6) of one pose ``T`` (4, 4), told apart.

    :func:`branch_index` of each, except where two solutions of the same shoulder and wrist
    share the sign of ``sin q3`` (an arm whose elbow is not stretched at ``q3 = 0``, such as the
    PUMA 560): then the one with the larger ``sin q3`` is elbow+ and the other elbow−. For the
    seed's structure the two elbows always have opposite signs, so nothing changes.
    """
    idx = branch_index(q, T)
    s3 = np.sin(q[:, 2])
    for base in np.unique(idx & ~2):  # the index's bit 1 is the elbow's sign
        group = np.flatnonzero((idx & ~2) == base)
        if len(group) == 2 and idx[group[0]] == idx[group[1]]:
            up, down = group[np.argsort(-s3[group])]
            idx[up], idx[down] = base, base | 2
    return idx


def _distinct(q: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """Boolean (P, S): ``ok`` and not within the duplicate tolerance of an earlier ``ok`` one."""
    d = np.max(np.abs(wrap_angle(q[:, :, None, :] - q[:, None, :, :])), axis=-1)
    S = q.shape[1]
    earlier = np.tril(np.ones((S, S), dtype=bool), -1)  # [a, b]: b < a
    dup = np.any((d < IK_NUMERIC_DUPLICATE_TOL_RAD) & earlier & ok[:, None, :], axis=2)
    return ok & ~dup


def fit_into_limits(q: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Solutions ``q`` (k, 6) shifted by 2π into the limits; those that cannot be are dropped."""
    fitted, ok = shift_into_limits_batch(q, limits)
    return fitted[ok].reshape(-1, 6)


def all_solutions(kin: Kinematics, T: np.ndarray, limits: np.ndarray, *,
                  respect_limits: bool = True,
                  starts: np.ndarray | None = None) -> tuple[list[np.ndarray], np.ndarray]:
    """Every solution the multi-start search finds, for each of a batch of poses.

    Args:
        kin: batched FK and Jacobian.
        T: frame-6 poses (N, 4, 4).
        limits: joint limits (6, 2) [rad].
        respect_limits: shift each solution by 2π into the limits, drop it if it cannot be.
        starts: the starts (S, 6) [rad]; default :func:`halton_starts` of
            :data:`DEFAULT_STARTS`.

    Returns:
        Per pose, the distinct solutions (k, 6) sorted by branch then angles; and the best
        position error over the starts (N,) [m] (round-off where a solution was found).
    """
    starts = halton_starts(DEFAULT_STARTS) if starts is None else np.asarray(starts, float)
    S = len(starts)
    sols: list[np.ndarray] = []
    best = np.empty(len(T))
    for lo in range(0, len(T), POSES_PER_BATCH):
        Tb = T[lo:lo + POSES_PER_BATCH]
        P = len(Tb)
        q, pos, rot = solve_from(kin, np.repeat(Tb, S, axis=0), np.tile(starts, (P, 1)))
        q, pos, rot = wrap_angle(q).reshape(P, S, 6), pos.reshape(P, S), rot.reshape(P, S)
        best[lo:lo + P] = pos.min(axis=1)
        keep = _distinct(q, (pos <= IK_FK_TOL_M) & (rot <= IK_FK_TOL_RAD))
        if respect_limits:  # shift all at once; drop (after _distinct) what cannot be placed
            q, inside = shift_into_limits_batch(q, limits)
            keep &= inside
        for i in range(P):
            cand = q[i, keep[i]]
            sols.append(_by_branch(cand, Tb[i]))
    return sols, best


def _by_branch(q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Solutions ``q`` (k, 6) of one pose ``T``, by branch (:func:`branch_labels`), then angles."""
    return q[np.lexsort((*q.T[::-1], branch_labels(q, T)))]


def ik_numeric(kin: Kinematics, T: np.ndarray, limits: np.ndarray, *, respect_limits: bool = True,
               where: str = "") -> np.ndarray:
    """Every solution the multi-start search finds for one pose ``T`` (4, 4), or an error.

    Returns:
        (k, 6) [rad], sorted by branch then angles.

    Raises:
        UnreachablePose: no start reaches the pose (gives the best start's position error),
            or (respecting the limits) every solution violates them.
    """
    sols, best = all_solutions(kin, T[None], limits, respect_limits=False)
    found = sols[0]
    if not len(found):
        raise UnreachablePose(float(best[0]), where,
                              f"numerical IK: none of its {DEFAULT_STARTS} starts reaches the "
                              f"pose; the closest ends {best[0] * 1000:.3g} mm from it")
    if respect_limits:
        found = fit_into_limits(found, limits)
        if not len(found):
            raise UnreachablePose(0.0, where, "every solution violates the joint limits")
        found = _by_branch(found, T)
    return found


def solutions_by_branch(sols: list[np.ndarray], T: np.ndarray) -> np.ndarray:
    """The batch form (N, 8, 6): each pose's first solution of each branch, NaN where none."""
    out = np.full((len(sols), len(ALL_BRANCHES), 6), np.nan)
    for i, s in enumerate(sols):
        for x, k in zip(s[::-1], branch_labels(s, T[i])[::-1], strict=True):
            out[i, k] = x  # reversed: the first of a branch is written last
    return out


__all__ = [
    "DEFAULT_STARTS",
    "MAX_ITERATIONS",
    "Kinematics",
    "all_solutions",
    "batched_kinematics",
    "branch_index",
    "branch_labels",
    "fit_into_limits",
    "halton_starts",
    "ik_numeric",
    "pose_residuals",
    "solutions_by_branch",
    "solve_from",
]
