"""Joint trajectories along a smooth paint path at constant speed (seed 3.36, 5.2, 7.2–7.4).

The spray spot (the surface point of the path) moves at the constant speed ``S``, so the arc
length is ``s = S·t`` (5.14). At every sample:

1. the path gives the surface point ``p``, the hand frame ``R = [t b n]`` and the wrist point
   ``P_w = p − (standoff + tool length)·n``
   (:meth:`models.paths.geometry.paint_path.CurvePath.kinematics`, all derivatives by CasADi AD);
2. the closed-form IK of one **fixed branch** gives ``q`` (vectorised over the samples); angles
   are unwrapped along the path and each joint's history is shifted by a multiple of 2π into
   its limits where one fits;
3. joint velocities ``θ̇ = J⁻¹ V`` (3.36 with erratum 7), where ``J`` is the geometric Jacobian
   of the **wrist point** (frame-6 origin) and ``V = [v_w; ω]``:

   - ``ω = S ω_s`` with ``ω_s = ½ (t × t' + b × b' + n × n')`` the axial vector of
     ``R' Rᵀ`` (``'`` = d/ds). For a Frenet hand frame (``n = ±N``) this is the Darboux vector
     ``ω = S(τ T + κ B)``; for a fixed frame (the line) ``ω = 0``;
   - ``v_w = S dP_w/ds = S (T − lever · n') = v_spot + ω × (P_w − p)``: the velocity the path
     prescribes is the spot's, ``S·T``, and the wrist point sits ``lever`` behind it along
     ``n``, so it also moves with the frame's rotation;

4. joint accelerations ``θ̈ = J⁻¹ (A − J̇ θ̇)`` with ``A = S² [d²P_w/ds²; dω_s/ds]`` (``s̈ = 0``)
   and ``J̇ θ̇`` the directional derivative of ``J(q) θ̇`` along ``θ̇`` (CasADi AD).

**Branch continuity.** One branch is kept for the whole path: the one the options name, or by
default (``"auto"``) the best feasible one by the rule of :mod:`models.paths.branch_choice`
(:data:`models.paths.branch_choice.BRANCH_RULE`). On a fixed branch the closed-form solution is
continuous except where the path would have to change branch: ``sin q5 = 0`` (the wrist flips
``q4``, ``q6`` by π), ``sin q3 = 0`` (elbow stretched or folded, the workspace boundary), the
wrist point on the base axis (``q1`` undetermined), or outside the workspace. Each of these is
checked at every sample against the options' tolerances and raises an error naming the arc
length of the first offending point (refined by bisection between samples). As a safety net,
every sample step must also agree with the velocities, ``|Δq − ½(θ̇_k + θ̇_{k+1})Δt|`` below
``jump_tol``, so a jump between samples cannot pass unnoticed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.exceptions import (
    InputError,
)
from spraybench.models.paths.branch_choice import (
    BranchSelection,
    check_branch,
    fit_limits,
    raise_margin_error,
    select_branch,
)
from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath, PathKinematics
from spraybench.models.paths.trajectory_info import PathInfo
from spraybench.models.robot.ik import AUTO_BRANCH, Branch, BranchChoice
from spraybench.models.robot.model import Robot
from spraybench.models.tolerances import ROUNDOFF_REL
from spraybench.models.trajectory import SampledTrajectory
from spraybench.models.validate import PATH_SAMPLE_BYTES, positive, sample_budget

#: The seed's IK branch: arm facing the target (q1 = atan2(Py, Px)), elbow up, sin q5 > 0
#: (the built-in scenarios' branch, except the parabola's). The options' default is ``"auto"``.
SEED_BRANCH = Branch(shoulder=0, elbow=-1, wrist=1)
#: Default constant spot speed [m/s] (the seed's plate speed, 7.6).
DEFAULT_SPEED = 0.5
#: Default sample interval [s].
DEFAULT_DT = 0.01
#: Default tolerance on |sin q5|: at 0.02 the wrist rates reach 50 times the frame's rate.
DEFAULT_SIN_Q5_TOL = 0.02
#: Default tolerance on |sin q3| (elbow stretched or folded).
DEFAULT_SIN_Q3_TOL = 0.02
#: Default minimum distance of the wrist point from the base axis [m].
DEFAULT_AXIS_TOL_M = 1e-3
#: Largest accepted disagreement between a sample step and the integrated velocities [rad].
DEFAULT_JUMP_TOL = 0.05
#: Refinement of the first offending arc length between two samples: passes of a vectorised
#: grid search with this many points each (3 passes of 33 points: 1/32768 of a sample step).
REFINE_POINTS = 33
REFINE_PASSES = 3


@dataclass(frozen=True, kw_only=True)
class IKOptions:
    """The inverse-kinematics settings of a joint motion along poses (keyword-only).

    Shared by :class:`PathTrajectoryOptions` and
    :class:`models.paths.teach.TeachOptions`: the branch, the tool's geometry and the
    singularity tolerances.

    Attributes:
        branch: IK branch kept along the whole motion, or ``"auto"`` (default): the best
            feasible branch by :data:`models.paths.branch_choice.BRANCH_RULE`.
        standoff: nozzle-to-surface distance [m]; ``None``: the robot file's.
        tool_length: wrist-to-nozzle distance [m]; ``None``: the robot file's.
        sin_q5_tol: ``|sin q5|`` below this raises :class:`WristSingularity`.
        sin_q3_tol: ``|sin q3|`` below this raises :class:`UnreachablePose` (elbow stretched
            or folded).
        axis_tol: wrist point closer than this to the base axis raises
            :class:`ShoulderSingularity` [m].
    """

    branch: BranchChoice = AUTO_BRANCH
    standoff: float | None = None
    tool_length: float | None = None
    sin_q5_tol: float = DEFAULT_SIN_Q5_TOL
    sin_q3_tol: float = DEFAULT_SIN_Q3_TOL
    axis_tol: float = DEFAULT_AXIS_TOL_M

    def __post_init__(self) -> None:
        for name in ("sin_q5_tol", "sin_q3_tol", "axis_tol"):
            positive(getattr(self, name), name)
        for name in ("standoff", "tool_length"):
            v = getattr(self, name)
            if v is not None:
                positive(v, name, allow_zero=True)
        if not isinstance(self.branch, Branch) and self.branch != AUTO_BRANCH:
            raise InputError("branch", f"must be a Branch or {AUTO_BRANCH!r}, got "
                                       f"{self.branch!r}")

    @property
    def tolerances(self) -> tuple[float, float, float]:
        """``(sin_q5_tol, sin_q3_tol, axis_tol)``, in the order of the branch checks."""
        return self.sin_q5_tol, self.sin_q3_tol, self.axis_tol

    def lever(self, robot: Robot) -> float:
        """Surface point to wrist point distance ``standoff + tool length`` [m]."""
        return self.standoff_for(robot) + self.tool_length_for(robot)

    def standoff_for(self, robot: Robot) -> float:
        """The standoff in use [m]."""
        return robot.params.tool.standoff if self.standoff is None else float(self.standoff)

    def tool_length_for(self, robot: Robot) -> float:
        """The tool length in use [m]."""
        return robot.params.tool.length if self.tool_length is None else float(self.tool_length)


@dataclass(frozen=True)
class PathTrajectoryOptions(IKOptions):
    """Options of :func:`path_trajectory`.

    The IK settings are those of :class:`IKOptions` (keywords); besides them:

    Attributes:
        speed: constant speed ``S`` of the spray spot along the path [m/s].
        dt: sample interval [s] (the last sample is at the end of the path).
        jump_tol: largest accepted step disagreement (see the module docstring) [rad].
    """

    speed: float = DEFAULT_SPEED
    dt: float = DEFAULT_DT
    jump_tol: float = DEFAULT_JUMP_TOL

    def __post_init__(self) -> None:
        positive(self.speed, "speed")
        positive(self.dt, "dt")
        super().__post_init__()
        positive(self.jump_tol, "jump_tol")


def time_grid(duration: float, dt: float) -> np.ndarray:
    """Sample times ``0, dt, 2dt, …`` and the end ``duration`` [s] (no step below dt/1000)."""
    n = math.floor(duration / dt * (1.0 + ROUNDOFF_REL))
    t = np.arange(n + 1) * dt
    if duration - t[-1] > 1e-3 * dt:
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t


def poses(p_wrist: np.ndarray, t: np.ndarray, b: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Homogeneous frame-6 poses ``[t b n P_w]``, (N, 4, 4)."""
    T = np.zeros((len(p_wrist), 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3] = t, b, n, p_wrist
    T[:, 3, 3] = 1.0
    return T


def locate_first_failure(fails_at: Callable[[np.ndarray], np.ndarray], lo: float, hi: float
                         ) -> float:
    """The first parameter in ``(lo, hi]`` at which ``fails_at`` is true, by repeated grids.

    Each pass evaluates :data:`REFINE_POINTS` points of the current bracket in one vectorised
    call and keeps the sub-interval before the first failing point.

    Args:
        fails_at: vectorised predicate (true = a margin is violated); false at ``lo`` and true
            at ``hi``.
        lo: a passing parameter.
        hi: a failing parameter.
    """
    for _ in range(REFINE_PASSES):
        grid = np.linspace(lo, hi, REFINE_POINTS)
        bad = fails_at(grid)
        bad[-1] = True
        k = int(np.argmax(bad))
        if k == 0:  # pragma: no cover - lo passes by construction
            return float(grid[0])
        lo, hi = float(grid[k - 1]), float(grid[k])
    return hi


def jdot_qd_function(robot: Robot) -> ca.Function:
    """``(q, qd) -> J̇(q, qd) qd`` of the wrist-point Jacobian, by CasADi AD (6,)."""
    q = ca.SX.sym("q", 6)
    qd = ca.SX.sym("qd", 6)
    J = robot.functions["jacobian"](q)
    return ca.Function("jdot_qd", [q, qd], [ca.jtimes(J @ qd, q, qd)], ["q", "qd"], ["Jdot_qd"])


def joint_rates(robot: Robot, q: np.ndarray, V: np.ndarray, A: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``θ̇ = J⁻¹ V`` and ``θ̈ = J⁻¹ (A − J̇ θ̇)`` for a batch (3.36, erratum 7).

    Args:
        robot: the robot.
        q: joint angles (N, 6) [rad].
        V: wrist-point twist ``[v; ω]`` (N, 6) [m/s, rad/s], base frame.
        A: its time derivative ``[a; α]`` (N, 6) [m/s², rad/s²].

    Returns:
        ``(qd, qdd, J)``: (N, 6), (N, 6) and the Jacobians (N, 6, 6).
    """
    J = robot.jacobian(q)
    qd = np.linalg.solve(J, V[:, :, None])[:, :, 0]
    jdq = BatchEvaluator(jdot_qd_function(robot))(q, qd)[0]
    qdd = np.linalg.solve(J, (A - jdq)[:, :, None])[:, :, 0]
    return qd, qdd, J


@dataclass(frozen=True)
class PathMargins:
    """Singularity margins along a trajectory.

    Attributes:
        min_abs_sin_q5: smallest ``|sin q5|``.
        s_at_min_abs_sin_q5: where [m].
        min_abs_sin_q3: smallest ``|sin q3|``.
        max_cond_jacobian: largest 2-norm condition number of the wrist-point Jacobian (its
            rows mix [m/s] and [rad/s], so the number depends on the unit of length: metres).
        s_at_max_cond: where [m].
    """

    min_abs_sin_q5: float
    s_at_min_abs_sin_q5: float
    min_abs_sin_q3: float
    max_cond_jacobian: float
    s_at_max_cond: float


def margins(q: np.ndarray, cond: np.ndarray, s: np.ndarray) -> PathMargins:
    """Margins from joint histories (N, 6), Jacobian condition numbers (N,) and arc lengths."""
    s5 = np.abs(np.sin(q[:, 4]))
    s3 = np.abs(np.sin(q[:, 2]))
    k5, kc = int(np.argmin(s5)), int(np.argmax(cond))
    return PathMargins(float(s5[k5]), float(s[k5]), float(s3.min()), float(cond[kc]),
                       float(s[kc]))


def _where(s: float) -> str:
    return f"arc length s = {s:.3f} m"


def path_trajectory(robot: Robot, path: PaintPath,
                    options: PathTrajectoryOptions | None = None) -> SampledTrajectory:
    """The joint trajectory that moves the spray spot along ``path`` at constant speed.

    Args:
        robot: the robot (closed-form IK structure).
        path: a smooth paint path (:class:`models.paths.geometry.paint_path.CurvePath`).
        options: speed, sampling, branch (default ``"auto"``), tool geometry and tolerances.

    Returns:
        A :class:`SampledTrajectory` named after the path, its ``meta`` the
        :class:`models.paths.trajectory_info.PathInfo` (margins, per-sample surface points,
        tool frames and wrist points, and the path). :func:`path_trajectory_and_branch` also
        says which branch was chosen and why.

    Raises:
        InputError: the path has corners (a polyline: use teach-in), a joint would have to
            leave its limits, or the branch jumps between samples (names the arc length);
            with ``"auto"``, no branch is feasible (lists each branch's reason).
        UnreachablePose: the path leaves the workspace or the elbow meets its boundary
            (``where`` names the arc length).
        WristSingularity: ``|sin q5|`` drops below the tolerance (``where`` names the arc
            length).
        ShoulderSingularity: the wrist point comes too close to the base axis.
    """
    return path_trajectory_and_branch(robot, path, options)[0]


def path_trajectory_and_branch(robot: Robot, path: PaintPath,
                               options: PathTrajectoryOptions | None = None
                               ) -> tuple[SampledTrajectory, BranchSelection]:
    """:func:`path_trajectory` and the :class:`models.paths.branch_choice.BranchSelection`.

    Raises:
        InputError, UnreachablePose, WristSingularity, ShoulderSingularity: as
        :func:`path_trajectory`.
    """
    opt = PathTrajectoryOptions() if options is None else options
    if not path.smooth or not isinstance(path, CurvePath):
        raise InputError(f"path {path.name!r}",
                         "has corners (a polyline): a constant-speed trajectory would need "
                         "infinite acceleration; plan it by teach-in "
                          "(spraybench.models.paths.teach) instead")
    curve = path
    duration = curve.length / float(opt.speed)
    sample_budget(duration / opt.dt, "dt", per_sample_bytes=PATH_SAMPLE_BYTES,
                  what="path samples", hint="raise dt or the speed")
    t = time_grid(duration, opt.dt)
    kin = curve.kinematics(np.minimum(float(opt.speed) * t, curve.length), opt.lever(robot))

    explicit = isinstance(opt.branch, Branch)  # advise another branch only then

    def attempt(branch: Branch) -> tuple[SampledTrajectory, np.ndarray]:
        tr = _trajectory_on_branch(robot, curve, opt, branch, t, kin, explicit)
        return tr, tr.q

    return select_branch(opt.branch, attempt, f"path {path.name!r}")


def _trajectory_on_branch(robot: Robot, path: CurvePath, opt: PathTrajectoryOptions,
                          branch: Branch, t: np.ndarray, kin: PathKinematics,
                          explicit: bool) -> SampledTrajectory:
    """The trajectory on one branch at sample times ``t`` with the path's kinematics ``kin``.

    ``explicit``: the options named the branch (the errors advise another one).
    """
    lever = opt.lever(robot)
    S = float(opt.speed)
    s = np.minimum(S * t, path.length)
    T6 = poses(kin.wrist, kin.t, kin.b, kin.n)
    chk = check_branch(robot, T6, branch)
    tols = opt.tolerances

    def fails_at(ss: np.ndarray) -> np.ndarray:
        k = path.kinematics(ss, lever)
        return check_branch(robot, poses(k.wrist, k.t, k.b, k.n), branch).failures(*tols)

    bad = chk.failures(*tols)
    if bad.any():
        k = int(np.argmax(bad))
        s_fail = 0.0 if k == 0 else locate_first_failure(fails_at, float(s[k - 1]), float(s[k]))
        # the kind of failure is the first failing sample's; the place is refined
        raise_margin_error(chk, k, _where(s_fail), *tols)

    q = np.unwrap(chk.q, axis=0)
    q, bad_joint = fit_limits(q, robot.params.limits)
    if bad_joint is not None:
        lo, hi = np.degrees(robot.params.limits[bad_joint])
        j = bad_joint
        span = np.degrees(q[:, j].max() - q[:, j].min())
        k = int(np.argmax(q[:, j])) if q[:, j].max() > hi else int(np.argmin(q[:, j]))
        raise InputError(_where(float(s[k])),
                         f"joint {j + 1} sweeps {span:.1f} deg on branch {branch.label} "
                         f"and cannot stay within its limits [{lo:g}, {hi:g}] deg; "
                         + ("choose another branch or " if explicit else "")
                         + "widen the limits in the robot file")
    V = S * np.concatenate([kin.wrist_s, kin.omega_s], axis=1)
    A = S * S * np.concatenate([kin.wrist_ss, kin.omega_ss], axis=1)
    qd, qdd, J = joint_rates(robot, q, V, A)
    dt = np.diff(t)[:, None]
    resid = np.abs(np.diff(q, axis=0) - 0.5 * (qd[1:] + qd[:-1]) * dt).max(axis=1)
    if resid.max() > opt.jump_tol:
        k = int(np.argmax(resid > opt.jump_tol))
        raise InputError(_where(float(s[k])),
                         f"the IK branch {branch.label} jumps between samples (the step "
                         f"disagrees with the joint rates by {resid[k]:.3g} rad > "
                         f"{opt.jump_tol:g}); reduce dt"
                         + (" or choose another branch" if explicit else ""))
    cond = np.linalg.cond(J)
    m = margins(q, cond, s)
    meta = PathInfo(
        arc_length_m=path.length,
        duration_s=path.length / S,
        speed_m_s=S,
        dt_s=opt.dt,
        branch=branch.label,
        standoff_m=opt.standoff_for(robot),
        tool_length_m=opt.tool_length_for(robot),
        min_abs_sin_q5=m.min_abs_sin_q5,
        s_at_min_abs_sin_q5_m=m.s_at_min_abs_sin_q5,
        min_abs_sin_q3=m.min_abs_sin_q3,
        max_cond_jacobian=m.max_cond_jacobian,
        s_at_max_cond_m=m.s_at_max_cond,
        s=s,
        u=kin.u,
        points=kin.p,
        tangents=kin.t,
        binormals=kin.b,
        normals=kin.n,
        wrist_points=kin.wrist,
        sin_q5=np.sin(q[:, 4]),
        cond_jacobian=cond,
        path=path,
    )
    return SampledTrajectory(path.name, t, q, qd, qdd, meta)


__all__ = [
    "SEED_BRANCH",
    "PathMargins",
    "PathTrajectoryOptions",
    "jdot_qd_function",
    "joint_rates",
    "margins",
    "path_trajectory",
    "path_trajectory_and_branch",
    "poses",
    "time_grid",
]
