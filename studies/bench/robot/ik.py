"""Benchmark rows of the numerical IK (group ``ik``): a round trip over random reachable poses.

Per arm: random joint vectors within the limits (a fixed seed), their FK poses, the
numerical IK of every pose (:func:`models.robot.ik.numeric.all_solutions`, the fixed
:data:`models.robot.ik.numeric.DEFAULT_STARTS` starts, batched over
:data:`models.robot.ik.numeric.POSES_PER_BATCH` poses), and then:

- **success**: the share of poses whose original joint vector is among the solutions (the
  same angles up to whole turns, within :data:`models.tolerances.IK_NUMERIC_DUPLICATE_TOL_RAD`);
- **FK-checked**: the share of all returned solutions whose FK reproduces the pose to
  :data:`models.tolerances.IK_FK_TOL_M` and :data:`models.tolerances.IK_FK_TOL_RAD`,
  recomputed here through :meth:`Robot.fk`;
- **solutions per pose**, and for an arm that also has the closed form the share of its
  closed-form solutions that the search finds;
- **time per solve**: wall time of the batched search divided by the poses, and of one
  unbatched ``robot.ik(T)`` call (the closed form's, for the seed, side by side).

Arms: the seed robot with its closed form switched off, the seed with a 0.12 m shoulder
offset ``d2`` (no closed form), and every other robot file shipped in ``models/data`` (the
URDF arms once they are there).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from spraybench.studies.bench.timing import BenchRow, bound, interleaved

if TYPE_CHECKING:
    from spraybench.models.robot.model import Robot

#: The shipped robot files that are the seed's structure (its closed-form arm is benchmarked
#: once, as "seed (closed form off)").
SEED_VARIANTS = ("paint6r.toml", "heavy_wrist.toml")


def _arms() -> list[tuple[str, Robot]]:
    from spraybench.models.exceptions import SprayBenchError
    from spraybench.models.robot.model import Robot, load_robot
    from spraybench.models.robot.robot_file import read_robot_file, seed_robot_path

    seed = load_robot()
    links = list(seed.params.links)
    links[1] = replace(links[1], d=0.12)
    arms: list[tuple[str, Robot]] = [
        ("seed (closed form off)", Robot(seed.params, ik_method="numeric")),
        ("seed + 0.12 m shoulder offset", Robot(replace(seed.params, links=tuple(links)))),
    ]
    for f in sorted(seed_robot_path().parent.glob("*.toml")):
        if f.name in SEED_VARIANTS:
            continue
        try:
            params = read_robot_file(f)
        except SprayBenchError:  # a data file that is not a robot file is skipped
            continue
        arms.append((params.name, Robot(params, ik_method="numeric")))
    return arms


def _contains(sols: np.ndarray, q: np.ndarray) -> bool:
    """Whether a pose's solutions (k, 6) hold ``q`` (wrapped, to the duplicate tolerance)."""
    from spraybench.models.robot.ik import wrap_angle
    from spraybench.models.tolerances import IK_NUMERIC_DUPLICATE_TOL_RAD

    return bool(len(sols)) and bool(np.min(np.max(np.abs(wrap_angle(sols - q)), axis=1)) < (
        IK_NUMERIC_DUPLICATE_TOL_RAD))


def _round_trip(robot: Robot, n: int, rng: np.random.Generator) -> dict[str, Any]:
    from spraybench.models.robot.ik.numeric import all_solutions, pose_residuals
    from spraybench.models.tolerances import IK_FK_TOL_M, IK_FK_TOL_RAD

    lim = robot.params.limits
    q = rng.uniform(lim[:, 0], lim[:, 1], (n, 6))
    T = robot.fk(q)
    t0 = time.perf_counter()
    sols, _ = all_solutions(robot.kinematics(), T, lim)
    wall = time.perf_counter() - t0
    found = sum(_contains(s, q[k]) for k, s in enumerate(sols))
    total = sum(len(s) for s in sols)
    checked = 0
    if total:  # every solution's FK against its pose, in one batch
        idx = np.repeat(np.arange(n), [len(s) for s in sols])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pos, rot = pose_residuals(robot.fk(np.concatenate([s for s in sols if len(s)])),
                                      T[idx])
        checked = int(np.sum((pos <= IK_FK_TOL_M) & (rot <= IK_FK_TOL_RAD)))
    out = {"success": found / n, "per_pose": total / n, "checked": checked / max(total, 1),
           "ms_batched": wall / n * 1e3, "T": T, "sols": sols}
    return out


def _closed_form_share(T: np.ndarray, sols: list[np.ndarray]) -> float:
    """Share of the seed's closed-form solutions (limits respected) that the search found."""
    from spraybench.models.robot.model import load_robot

    closed = load_robot().ik(T)
    hit = tot = 0
    for k in range(len(T)):
        c = closed[k][~np.isnan(closed[k, :, 0])]
        tot += len(c)
        hit += sum(_contains(sols[k], x) for x in c)
    return hit / max(tot, 1)


def _solve_each(robot: Robot, T: np.ndarray) -> list[np.ndarray]:
    return [robot.ik(t) for t in T]


def bench_ik(n_poses: int = 10_000, quick: bool = False) -> list[BenchRow]:
    """The IK round trip per arm: success, solutions per pose, FK check, time per solve."""
    from spraybench.models.robot.ik.numeric import DEFAULT_STARTS, POSES_PER_BATCH
    from spraybench.models.robot.model import load_robot

    n = 1000 if quick else n_poses
    rows: list[BenchRow] = []
    for name, robot in _arms():
        rng = np.random.default_rng(0)
        r = _round_trip(robot, n, rng)
        case = f"{name}: round trip over {n} random poses"
        note = (f"{DEFAULT_STARTS} fixed Halton starts; success = original q among the "
                f"solutions; {100 * r['checked']:.3g}% of solutions FK-checked to 1e-9 m/rad")
        if name.startswith("seed (closed form off)"):
            note += (f"; finds {100 * _closed_form_share(r['T'], r['sols']):.4g}% of the "
                     f"closed-form solutions")
        rows += [
            BenchRow("ik", case, "numeric: success", 100 * r["success"], "%", None, note),
            BenchRow("ik", case, "numeric: solutions per pose", r["per_pose"], "solutions"),
        ]
        T1 = r["T"][:20]
        funcs: dict[str, Callable[[], object]] = {"numeric, one pose per call": bound(
            _solve_each, (robot, T1))}
        if name.startswith("seed (closed form off)"):
            funcs["closed form, one pose per call"] = bound(_solve_each, (load_robot(), T1))
        times = interleaved(funcs, rounds=3 if quick else 5, min_time=0.0)
        ref = times["numeric, one pose per call"] / len(T1) * 1e3
        rows.append(BenchRow("ik", case, f"numeric, batched by {POSES_PER_BATCH} poses",
                             r["ms_batched"], "ms/pose", r["ms_batched"] / ref,
                             "ratio to one pose per call"))
        for impl, v in times.items():
            ms = v / len(T1) * 1e3
            rows.append(BenchRow("ik", case, impl, ms, "ms/pose",
                                 None if impl.startswith("numeric") else ms / ref))
    return rows


__all__ = ["bench_ik"]
