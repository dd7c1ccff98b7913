"""Reach before planning: every sample of a job's path on every IK branch, failures named.

The path's dense samples (a raster: its samples every few mm; a knot file: the straight
chords between its knots, :class:`studies.jobs.geometry.JobPath`): every closed-form IK branch
is solved at every sample with the teach-in's tolerances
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
from spraybench.models.robot.ik import ALL_BRANCHES, REACH_TOL_M
from spraybench.models.robot.model import Robot
from spraybench.studies.jobs.geometry import JobPath

#: At most this many stretches are named in the error.
MAX_STRETCHES = 4


def _reason(chk: BranchCheck, idx: np.ndarray, tols: tuple[float, float, float]) -> str:
    """Why the samples ``idx`` fail (the first failing margin)."""
    sin_q5_tol, sin_q3_tol, axis_tol = tols
    out = chk.outside_m[idx]
    if chk.no_solution[idx].all():
        return "no numerical IK solution on this branch"
    out = out[~chk.no_solution[idx]]
    if (out > REACH_TOL_M).any():
        return f"out of reach (up to {out.max() * 1e3:.0f} mm outside the workspace)"
    if (chk.radius_m[idx] < axis_tol).any():
        return "wrist point on the base axis (shoulder singularity)"
    if (np.abs(chk.sin_q5[idx]) < sin_q5_tol).any():
        return (f"wrist singularity (|sin q5| down to {np.abs(chk.sin_q5[idx]).min():.3f} < "
                f"{sin_q5_tol:g})")
    return f"elbow stretched or folded (|sin q3| < {sin_q3_tol:g})"


def stretches(jp: JobPath, bad: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``(first, last)`` of consecutive failing samples within one pass or turnaround."""
    runs: list[tuple[int, int]] = []
    k = 0
    while k < bad.size:
        if not bad[k]:
            k += 1
            continue
        j = k
        while j + 1 < bad.size and bad[j + 1] and jp.pass_index[j + 1] == jp.pass_index[k]:
            j += 1
        runs.append((k, j))
        k = j + 1
    return runs


def name_stretch(jp: JobPath, first: int, last: int) -> str:
    """``"pass 2 from 0.100 to 0.250 m"`` (metres from the pass start) or a turnaround."""
    i = int(jp.pass_index[first])
    if i < 0:
        before = int(jp.pass_index[:first][jp.pass_index[:first] >= 0][-1]) + 1
        return f"the turnaround after pass {before} (gun off)"
    what = f"pass {i + 1}" if jp.raster is not None else "the knot path"
    return f"{what} from {jp.pass_s[first]:.3f} to {jp.pass_s[last]:.3f} m"


def check_reach(robot: Robot, jp: JobPath, options: IKOptions) -> dict[str, object]:
    """Scan the path on every branch; raise naming the unreachable stretches if none fits.

    Returns:
        ``reach_samples`` and, per branch, its failing samples (``reach_by_branch``).

    Raises:
        InputError: no branch reaches every sample; names up to :data:`MAX_STRETCHES`
            stretches of the branch with the fewest failures.
    """
    p, t, n = jp.points, jp.tangents, jp.normals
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
        return {"reach_samples": int(p.shape[0]), "reach_failures_by_branch": counts}
    best = min(ALL_BRANCHES, key=lambda br: int(fails[br].sum()))
    runs = stretches(jp, fails[best])
    names = [f"{name_stretch(jp, a, b)}: "
             f"{_reason(checks[best], np.arange(a, b + 1), tols)}" for a, b in runs[:MAX_STRETCHES]]
    more = f" and {len(runs) - MAX_STRETCHES} more" if len(runs) > MAX_STRETCHES else ""
    raise InputError(jp.knots.label(), f"no IK branch reaches the whole path; on "
                     f"{best.label} (the closest) unreachable: " + "; ".join(names) + more
                     + "; move the part (position) closer or change the standoff")


__all__ = ["MAX_STRETCHES", "check_reach", "name_stretch", "stretches"]
