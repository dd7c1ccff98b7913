"""Reach before planning: every sample of a job's path on every IK branch, failures named.

The path is sampled every :data:`REACH_STEP_M` along its arc length (a raster: the polyline;
a knot file: the straight chords between its knots) and every closed-form IK branch is solved
at every sample with the teach-in's tolerances
(:func:`models.paths.branch_choice.check_branch`). When one branch reaches every sample the
teach-in goes on and picks the branch by :data:`models.paths.branch_choice.BRANCH_RULE`; when
none does, the error names the unreachable stretches of the branch that fails least: which
pass, from which to which metre, and why (out of reach by how many mm, or which singularity)
— instead of a bare failure at the first bad knot.
"""

from __future__ import annotations

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.branch_choice import BranchCheck, check_branch
from spraybench.models.paths.path_trajectory import IKOptions, poses
from spraybench.models.paths.teach import chord_samples
from spraybench.models.robot.ik import ALL_BRANCHES, REACH_TOL_M
from spraybench.models.robot.model import Robot
from spraybench.studies.jobs.geometry import JobPath

#: Arc-length step of the reach scan [m].
REACH_STEP_M = 0.005
#: At most this many stretches are named in the error.
MAX_STRETCHES = 4


def path_samples(jp: JobPath) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(s, p, t, n)``: arc lengths (M,) [m] and the surface points and tool frames (M, 3)."""
    if jp.polyline is not None:
        length = jp.polyline.length
        s = np.linspace(0.0, length, max(2, int(np.ceil(length / REACH_STEP_M)) + 1))
        fr = jp.polyline.frame(s)
        return s, fr.p, fr.t, fr.n
    chords = np.linalg.norm(np.diff(jp.knots.points, axis=0), axis=1)
    per = max(1, int(np.ceil(chords.max() / REACH_STEP_M)))
    p, t, n = chord_samples(jp.knots, per)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    return s, p, t, n


def _reason(chk: BranchCheck, idx: np.ndarray, tols: tuple[float, float, float]) -> str:
    """Why the samples ``idx`` fail (the first failing margin)."""
    sin_q5_tol, sin_q3_tol, axis_tol = tols
    out = chk.outside_m[idx]
    if (out > REACH_TOL_M).any():
        return f"out of reach (up to {out.max() * 1e3:.0f} mm outside the workspace)"
    if (chk.radius_m[idx] < axis_tol).any():
        return "wrist point on the base axis (shoulder singularity)"
    if (np.abs(chk.sin_q5[idx]) < sin_q5_tol).any():
        return (f"wrist singularity (|sin q5| down to {np.abs(chk.sin_q5[idx]).min():.3f} < "
                f"{sin_q5_tol:g})")
    return f"elbow stretched or folded (|sin q3| < {sin_q3_tol:g})"


def stretches(jp: JobPath, s: np.ndarray, bad: np.ndarray) -> list[tuple[int, int]]:
    """Runs of consecutive failing samples ``(first, last)`` split at pass boundaries."""
    runs: list[tuple[int, int]] = []
    k = 0
    while k < bad.size:
        if not bad[k]:
            k += 1
            continue
        j = k
        where = jp.describe(float(s[k])).split(" at ")[0]
        while j + 1 < bad.size and bad[j + 1] and jp.describe(float(s[j + 1])).split(
                " at ")[0] == where:
            j += 1
        runs.append((k, j))
        k = j + 1
    return runs


def name_stretch(jp: JobPath, s: np.ndarray, first: int, last: int) -> str:
    """``"pass 2 from 0.100 to 0.250 m"`` (metres from the pass start)."""
    a, b = float(s[first]), float(s[last])
    for i, (p0, p1) in enumerate(jp.passes):
        if p0 - 1e-9 <= a <= p1 + 1e-9:
            return f"pass {i + 1} from {a - p0:.3f} to {b - p0:.3f} m"
    return f"the turnaround at {a:.3f}-{b:.3f} m along the path (gun off)"


def check_reach(robot: Robot, jp: JobPath, options: IKOptions) -> dict[str, object]:
    """Scan the path on every branch; raise naming the unreachable stretches if none fits.

    Returns:
        ``reach_samples`` and, per branch, its failing samples (``reach_by_branch``).

    Raises:
        InputError: no branch reaches every sample; names up to :data:`MAX_STRETCHES`
            stretches of the branch with the fewest failures.
    """
    s, p, t, n = path_samples(jp)
    lever = options.lever(robot)
    T = poses(p - lever * n, t, np.cross(n, t), n)
    tols = options.tolerances
    fails = {}
    checks = {}
    for br in ALL_BRANCHES:
        chk = check_branch(robot, T, br)
        checks[br] = chk
        fails[br] = chk.failures(*tols)
    counts = {br.label: int(f.sum()) for br, f in fails.items()}
    if min(counts.values()) == 0:
        return {"reach_samples": int(s.size), "reach_failures_by_branch": counts}
    best = min(ALL_BRANCHES, key=lambda br: int(fails[br].sum()))
    runs = stretches(jp, s, fails[best])
    names = [f"{name_stretch(jp, s, a, b)}: "
             f"{_reason(checks[best], np.arange(a, b + 1), tols)}" for a, b in runs[:MAX_STRETCHES]]
    more = f" and {len(runs) - MAX_STRETCHES} more" if len(runs) > MAX_STRETCHES else ""
    raise InputError(jp.knots.label(), f"no IK branch reaches the whole path; on "
                     f"{best.label} (the closest) unreachable: " + "; ".join(names) + more
                     + "; move the part (position) closer or change the standoff")


__all__ = ["MAX_STRETCHES", "REACH_STEP_M", "check_reach", "name_stretch", "path_samples",
           "stretches"]
