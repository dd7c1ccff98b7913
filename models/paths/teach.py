"""Teach-in with off-line planning: knots → IK → chord-length timing → cubics (seed 5.3–5.5).

The steps of the seed (Fig. 5.3), with the decisions it leaves open:

1. **Knots** (:class:`models.paths.knots.KnotSet`): surface points with a tool frame ``[t b n]``.
2. **IK at every knot** on one fixed branch (:func:`knot_joint_angles`): the one the options
   name, or by default (``"auto"``) the best feasible one by the rule of
   :mod:`models.paths.branch_choice` (:data:`models.paths.branch_choice.BRANCH_RULE`). Branch
   continuity is checked not only at the knots but along the straight chords between them
   (positions interpolated linearly, frames normalised-linearly, ``chord_checks`` points per
   interval), and the joint angles are unwrapped along that dense sequence, so consecutive
   knots never land on different sheets of the IK; each joint's history is then shifted by a
   multiple of 2π into its limits where one fits.
3. **Chord-length parameter** (5.11–5.13) and **time normalisation** (5.15–5.16) by a given
   total time or a given average speed (:func:`models.paths.knots.knot_times`).
4. **Joint-space interpolation** of each joint through its knot values
   (:mod:`models.paths.joint_splines`): the overlapped cubics (5.17–5.18) joined by the quintic
   blend of erratum 8 (**default**), or a C2 not-a-knot cubic spline.

Why the overlapped cubics are the default: they are what the seed describes (with the joining
rule made exact), they are C2 — in fact C3 — with junction jumps at round-off level, and they
are local (a knot changes the result only on the three intervals either side), which suits
teach-in, where a programmer edits single knots, and keeps the disturbance of a sharp corner
local. The C2 spline is global: its third derivative jumps at every knot and a corner rings on
along the whole pass. On the smooth helix the two are equally accurate. Measured by the paths
study (seed robot, 0.5 m/s, dt-independent):

| quantity                                        | overlapped (default) | C2 spline (not-a-knot) |
|-------------------------------------------------|----------------------|------------------------|
| teach-helix: joint error at the same point      | 2.4e-4 rad           | 2.1e-4 rad             |
| teach-helix: max distance of the spot from it   | 0.25 mm              | 0.22 mm                |
| teach-helix: max spot speed error               | 0.44 %               | 0.41 %                 |
| teach-plate: distance from the raster, >= 10 cm | 0.0018 mm            | 0.24 mm                |
| from the corners                                |                      |                        |
| junction jumps, position/velocity/acceleration  | <= 1e-14, round-off  | <= 1e-13, round-off    |
| junction jumps, jerk [rad/s³], helix / plate    | round-off            | 0.32 / 4.8e3           |

The result is a :class:`TaughtTrajectory` (a :class:`models.trajectory.JointTrajectory`,
evaluated exactly from the interpolant) with :meth:`TaughtTrajectory.sampled` giving the
:class:`models.trajectory.SampledTrajectory` that the other modules consume.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

from spraybench.models.exceptions import InputError, UnreachablePose, WristSingularity
from spraybench.models.paths.branch_choice import (
    BranchSelection,
    check_branch,
    fit_limits,
    knot_problem,
    raise_margin_error,
    select_branch,
)
from spraybench.models.paths.geometry.paint_path import PaintPath
from spraybench.models.paths.joint_splines import (
    CubicSplineC2,
    OverlappedCubics,
    PiecewiseInterpolant,
)
from spraybench.models.paths.knots import KnotSet, knot_times, orthonormalise
from spraybench.models.paths.path_trajectory import (
    DEFAULT_DT,
    IKOptions,
    poses,
    time_grid,
)
from spraybench.models.paths.trajectory_info import TrajectoryInfo, info_of
from spraybench.models.robot.ik import Branch
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.models.validate import PATH_SAMPLE_BYTES, positive, sample_budget

Scheme = Literal["overlapped", "spline"]
#: Interpolation schemes by name (the first is the default).
SCHEMES: tuple[str, ...] = ("overlapped", "spline")
#: Default number of sub-intervals per knot interval for the branch checks along the chords.
DEFAULT_CHORD_CHECKS = 16


@dataclass(frozen=True)
class TeachOptions(IKOptions):
    """Options of :func:`teach_trajectory`.

    Give exactly one of ``speed`` and ``total_time``. The IK settings (branch for every knot,
    tool geometry, singularity tolerances at a knot, along a chord or along the result) are
    those of :class:`models.paths.path_trajectory.IKOptions` (keywords); besides them:

    Attributes:
        speed: average speed ``S`` over the chord length [m/s] (5.16).
        total_time: task time ``T`` [s] (5.15).
        dt: sample interval of :meth:`TaughtTrajectory.sampled` [s].
        scheme: ``"overlapped"`` (default) or ``"spline"``.
        chord_checks: sub-intervals per knot interval checked along the chord (>= 1).
    """

    speed: float | None = None
    total_time: float | None = None
    dt: float = DEFAULT_DT
    scheme: Scheme = "overlapped"
    chord_checks: int = DEFAULT_CHORD_CHECKS

    def __post_init__(self) -> None:
        if (self.speed is None) == (self.total_time is None):
            raise InputError("teach-in timing", "give exactly one of speed and total time")
        for name in ("speed", "total_time", "dt"):
            v = getattr(self, name)
            if v is not None:
                positive(v, name)
        super().__post_init__()
        if self.scheme not in SCHEMES:
            raise InputError("scheme", f"must be one of {', '.join(SCHEMES)}, got "
                                       f"{self.scheme!r}")
        if not isinstance(self.chord_checks, int) or self.chord_checks < 1:
            raise InputError("chord_checks", f"must be an integer >= 1, got "
                                             f"{self.chord_checks!r}")


def chord_samples(knots: KnotSet, per_interval: int) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """Points and frames along the straight chords between knots.

    Args:
        knots: the knots.
        per_interval: sub-intervals per knot interval (knot ``k`` is sample
            ``k * per_interval``).

    Returns:
        ``(p, t, n)``, each (per_interval·(N−1) + 1, 3).
    """
    m = per_interval
    f = np.arange(m) / m
    def lerp(a: np.ndarray) -> np.ndarray:
        out = (a[:-1, None, :] * (1.0 - f)[None, :, None] + a[1:, None, :] * f[None, :, None])
        return np.concatenate([out.reshape(-1, 3), a[-1:]], axis=0)
    t, n = orthonormalise(lerp(knots.tangents), lerp(knots.normals))
    return lerp(knots.points), t, n


def knot_joint_angles(robot: Robot, knots: KnotSet, options: TeachOptions) -> np.ndarray:
    """IK at every knot on one branch, continuous along the chords, unwrapped (seed Fig. 5.3).

    Args:
        robot: the robot.
        knots: the knots.
        options: branch (or ``"auto"``), tool geometry, tolerances, ``chord_checks``.

    Returns:
        Joint angles at the knots (N, 6) [rad], unwrapped and shifted into the limits.

    Raises:
        InputError: a knot is out of reach (says by how many mm), singular, or a joint must
            leave its limits; names the file and the row. With ``"auto"``: no branch is
            feasible (lists each branch's reason).
        UnreachablePose, WristSingularity, ShoulderSingularity: a chord between two knots
            leaves the workspace or meets a singularity (names the two rows).
    """
    hint = isinstance(options.branch, Branch)

    def attempt(branch: Branch) -> tuple[np.ndarray, np.ndarray]:
        q = _chord_motion(robot, knots, options, branch, hint)
        return q, q

    q = select_branch(options.branch, attempt, knots.label())[0]
    return q[::options.chord_checks]


def _chord_motion(robot: Robot, knots: KnotSet, options: TeachOptions, br: Branch,
                  hint: bool) -> np.ndarray:
    """IK on branch ``br`` at the knots and along the chords ((N−1)·chord_checks + 1, 6) [rad].

    Unwrapped along the chords and shifted into the limits (see :func:`knot_joint_angles`).
    """
    lever = options.lever(robot)
    tols = options.tolerances
    b = np.cross(knots.normals, knots.tangents)
    T_knots = poses(knots.points - lever * knots.normals, knots.tangents, b, knots.normals)
    bad = check_branch(robot, T_knots, br).failures(*tols)
    if bad.any():
        k = int(np.argmax(bad))
        raise knot_problem(robot, T_knots[k], br, tols, knots.where(k), hint)
    m = options.chord_checks
    p, t, n = chord_samples(knots, m)
    T = poses(p - lever * n, t, np.cross(n, t), n)
    chk = check_branch(robot, T, br)
    bad = chk.failures(*tols)
    if bad.any():
        k = int(np.argmax(bad))
        i = k // m
        where = f"{knots.label()}: on the chord between knots {i + 1} and {i + 2}"
        if knots.lines:
            where += f" (rows {i + 1}-{i + 2})"
        raise_margin_error(chk, k, where, *tols)
    q = np.unwrap(chk.q, axis=0)
    q, bad_joint = fit_limits(q, robot.params.limits)
    if bad_joint is not None:
        lo, hi = np.degrees(robot.params.limits[bad_joint])
        raise InputError(knots.label(), f"joint {bad_joint + 1} cannot stay within its limits "
                                        f"[{lo:g}, {hi:g}] deg over the knots on branch "
                                        f"{br.label}" + ("; choose another branch" if hint
                                                         else ""))
    return q


def _interpolant(t: np.ndarray, q: np.ndarray, scheme: str) -> PiecewiseInterpolant:
    if scheme == "overlapped":
        return OverlappedCubics(t, q)
    return CubicSplineC2(t, q)


@dataclass(frozen=True)
class TaughtTrajectory:
    """A teach-in joint trajectory, evaluated exactly from its interpolant.

    Attributes:
        name: identifier (the knot set's name).
        knots: the taught knots.
        chord: chord-length parameter of the knots (N,) [m] (5.11–5.13).
        knot_times: knot times (N,) [s] (5.15–5.16).
        knot_q: joint angles at the knots (N, 6) [rad].
        interpolant: the joint-space interpolant (columns = joints).
        options: the options used, with the chosen branch in place of ``"auto"``.
        lever: surface point to wrist point distance [m].
        standoff: nozzle-to-surface distance [m].
        selection: which branch was chosen and why (``None`` before the choice).
    """

    name: str
    knots: KnotSet
    chord: np.ndarray
    knot_times: np.ndarray
    knot_q: np.ndarray
    interpolant: PiecewiseInterpolant
    options: TeachOptions
    lever: float
    standoff: float
    selection: BranchSelection | None = None

    @property
    def branch(self) -> Branch:
        """The IK branch the knots were solved on."""
        br = self.options.branch
        if not isinstance(br, Branch):  # pragma: no cover - teach_trajectory resolves "auto"
            raise InputError("branch", f"the trajectory was not planned on one branch: {br!r}")
        return br

    @property
    def duration(self) -> float:
        """Task time [s]."""
        return float(self.knot_times[-1])

    @property
    def path_length(self) -> float:
        """Total chord length [m] (5.16)."""
        return float(self.chord[-1])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at times ``t`` [s] (clipped to ``[0, duration]``), each (N, 6)."""
        d = self.interpolant.derivatives(t)
        return d[0], d[1], d[2]

    def jerk(self, t: np.ndarray) -> np.ndarray:
        """Third time derivative at ``t`` [rad/s³], (N, 6)."""
        return self.interpolant.derivatives(t)[3]

    def junction_jumps(self) -> dict[str, float]:
        """Largest jumps at the interior knots, by derivative.

        Returns:
            ``position`` [rad], ``velocity`` [rad/s], ``acceleration`` [rad/s²] and ``jerk``
            [rad/s³].
        """
        j = self.interpolant.junction_jumps()
        return {"position": float(j[0]), "velocity": float(j[1]),
                "acceleration": float(j[2]), "jerk": float(j[3])}

    def time_grid(self, dt: float | None = None) -> np.ndarray:
        """Uniform sample times ``0, dt, …`` and the end [s]."""
        step = self.options.dt if dt is None else dt
        sample_budget(self.duration / step, "dt", what="teach-in samples",
                      per_sample_bytes=PATH_SAMPLE_BYTES + 16 * len(self.knot_times),
                      hint="raise dt or the speed")
        return time_grid(self.duration, step)

    def sampled(self, robot: Robot, dt: float | None = None, path: PaintPath | None = None
                ) -> SampledTrajectory:
        """Samples on the uniform grid merged with the knot times (exact at the knots).

        Args:
            robot: the robot (for the margins and the tool frames by FK).
            dt: sample interval [s] (default: the options').
            path: the path the knots came from, recorded in the info (default: none).

        Returns:
            The samples, with the :class:`TeachInfo` as ``meta``.
        """
        step = self.options.dt if dt is None else dt
        grid = self.time_grid(step)
        near = np.min(np.abs(grid[:, None] - self.knot_times[None, :]), axis=1) < 1e-3 * step
        t = np.union1d(grid[~near], self.knot_times)
        q, qd, qdd = self.sample(t)
        return SampledTrajectory(self.name, t, q, qd, qdd, self.info(robot, q, path))

    def info(self, robot: Robot, q: np.ndarray, path: PaintPath | None = None) -> TeachInfo:
        """Summary and per-sample FK data at joint samples ``q`` (N, 6) (see :meth:`sampled`)."""
        T6 = robot.fk(q)
        J = robot.jacobian(q)
        cond = np.linalg.cond(J)
        n = T6[:, :3, 2]
        return TeachInfo(
            duration_s=self.duration,
            path_length_m=self.path_length,
            knot_times_s=self.knot_times.copy(),
            max_junction_jump=self.junction_jumps(),
            scheme=self.options.scheme,
            branch=self.branch.label,
            speed_m_s=self.path_length / self.duration,
            standoff_m=self.standoff,
            min_abs_sin_q5=float(np.abs(np.sin(q[:, 4])).min()),
            min_abs_sin_q3=float(np.abs(np.sin(q[:, 2])).min()),
            max_cond_jacobian=float(cond.max()),
            knots=self.knots,
            knot_q=self.knot_q.copy(),
            points=T6[:, :3, 3] + self.lever * n,
            tangents=T6[:, :3, 0],
            binormals=T6[:, :3, 1],
            normals=n,
            sin_q5=np.sin(q[:, 4]),
            cond_jacobian=cond,
            path=path,
            teach=self,
        )


@dataclass(frozen=True, kw_only=True, eq=False)
class TeachInfo(TrajectoryInfo):
    """A teach-in trajectory's summary and per-sample FK data (the spot by FK, not the path).

    Attributes:
        path_length_m: chord length of the knots [m] (5.16).
        knot_times_s: knot times (K,) [s].
        max_junction_jump: largest jumps at the interior knots by derivative
            (:meth:`TaughtTrajectory.junction_jumps`).
        scheme: the interpolation scheme (:data:`SCHEMES`).
        knots: the taught knots.
        knot_q: joint angles at the knots (K, 6) [rad].
        teach: the exact teach-in trajectory the samples were taken from.
    """

    path_length_m: float
    knot_times_s: np.ndarray
    max_junction_jump: dict[str, float]
    scheme: str
    knots: KnotSet
    knot_q: np.ndarray
    teach: TaughtTrajectory

    @property
    def length_m(self) -> float:
        """The chord length [m]."""
        return self.path_length_m


def teach_info(traj: Any) -> TeachInfo:
    """The info of a teach-in trajectory (its ``meta``).

    Raises:
        InputError: the trajectory was not planned by teach-in.
    """
    return info_of(traj, TeachInfo, "was not planned by teach-in")


def teach_trajectory(robot: Robot, knots: KnotSet, options: TeachOptions) -> TaughtTrajectory:
    """Plan the joint trajectory through taught knots (seed 5.3–5.5).

    Args:
        robot: the robot (closed-form IK structure).
        knots: the knots (at least 2).
        options: timing (speed or total time), scheme, branch (default ``"auto"``), tool
            geometry, tolerances.

    Returns:
        The :class:`TaughtTrajectory`, with the chosen branch in its options and why in its
        ``selection``.

    Raises:
        InputError: a knot is unreachable or singular (names the row), or bad options; with
            ``"auto"``, no branch is feasible (lists each branch's reason).
        UnreachablePose, WristSingularity: a chord between knots, or the interpolated joint
            trajectory itself, meets a singularity (names where).
    """
    hint = isinstance(options.branch, Branch)

    def attempt(branch: Branch) -> tuple[TaughtTrajectory, np.ndarray]:
        # mypy misses the keyword-only fields inherited from IKOptions in replace()
        opt = replace(options, branch=branch)  # type: ignore[call-arg]
        return _plan_on_branch(robot, knots, opt, hint)

    traj, selection = select_branch(options.branch, attempt, knots.label())
    return replace(traj, selection=selection)


def _plan_on_branch(robot: Robot, knots: KnotSet, options: TeachOptions, hint: bool
                    ) -> tuple[TaughtTrajectory, np.ndarray]:
    """The trajectory on ``options.branch`` and its joint samples along the chords (scored)."""
    br = options.branch
    if not isinstance(br, Branch):  # pragma: no cover - teach_trajectory passes one branch
        raise InputError("branch", f"must be one branch here, got {br!r}")
    q_chords = _chord_motion(robot, knots, options, br, hint)
    q_knots = q_chords[::options.chord_checks]
    u = knots.chord_parameter()
    tk = knot_times(u, total_time=options.total_time, speed=options.speed)
    interp = _interpolant(tk, q_knots, options.scheme)
    traj = TaughtTrajectory(knots.name, knots, u, tk, q_knots, interp, options,
                            options.lever(robot), options.standoff_for(robot))
    # the executed joint path must keep the branch too (it deviates slightly from the chords)
    tt = np.union1d(traj.time_grid(min(options.dt, traj.duration / 200.0)), tk)
    q = traj.sample(tt)[0]
    s5 = np.sin(q[:, 4]) * br.wrist
    s3 = np.abs(np.sin(q[:, 2]))
    bad = (s5 < options.sin_q5_tol) | (s3 < options.sin_q3_tol)
    if bad.any():
        k = int(np.argmax(bad))
        where = f"{knots.label()}: interpolated trajectory at t = {tt[k]:.3f} s"
        if s5[k] < options.sin_q5_tol:
            raise WristSingularity(float(s5[k]), options.sin_q5_tol, where)
        raise UnreachablePose(0.0, where, f"the elbow comes within tolerance of stretched or "
                                          f"folded, |sin q3| = {s3[k]:.3g}")
    return traj, q_chords


__all__ = [
    "SCHEMES",
    "TaughtTrajectory",
    "TeachInfo",
    "TeachOptions",
    "chord_samples",
    "knot_joint_angles",
    "teach_info",
    "teach_trajectory",
]
