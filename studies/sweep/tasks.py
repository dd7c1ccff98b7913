"""Tasks of a sweep: batches of runs, their keys, and their evaluation on a worker.

A task is a batch of runs that share the compiled loop (the base, the robot, the controller
rate and the run length); its key is a hash of everything it computes from, so that a stored
result is found again by any later invocation of the same sweep. A worker evaluates a task
with one :meth:`ocp.control.simulate.Simulator.run_batch` (one compiled call per chunk of
steps for the whole batch) and returns one row per run; a diverged run is a row with
``status = "failed"`` and its reason.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError, SprayBenchError
from spraybench.models.robot.model import Robot
from spraybench.models.validate import DEFAULT_MAX_SAMPLES
from spraybench.ocp.control.simulate import SimConfig, SimResult
from spraybench.studies.sweep.spec import RunParams, SweepSpec

#: Bumped when a row's meaning changes: stored results of older code are not reused.
STORE_VERSION = 2
#: The wall time a task aims at [s]: long against Dask's per-task cost (a few ms).
TASK_TARGET_S = 1.0
#: A rough cost of one controller step of one run [s] (RK4 with the seed robot, generated C).
STEP_COST_S = 3e-6
#: Tasks per group at least (so that every worker of a small cluster gets work).
MIN_TASKS = 8
#: The defaults of every run: those of :class:`ocp.control.simulate.SimConfig`.
SIM = SimConfig()
#: Metrics that are timings, not results: left out of the rows.
TIMINGS = ("wall_s", "real_time_factor", "build_s")


@dataclass(frozen=True)
class Task:
    """A batch of runs evaluated in one call on one worker.

    Attributes:
        key: hash of the inputs (:func:`task_key`).
        base: the scenario.
        robot: the robot file, or ``None`` for the seed robot.
        rate_hz: controller rate [Hz].
        duration_s: run length [s], or ``None`` for the base's.
        runs: the runs.
    """

    key: str
    base: str
    robot: str | None
    rate_hz: float
    duration_s: float | None
    runs: tuple[RunParams, ...]


def _file_digest(path: str | None) -> str | None:
    if path is None:
        return None
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError as e:
        raise InputError(str(path), f"cannot read the file: {e.strerror or e}") from e


def task_key(base: str, robot_digest: str | None, rate_hz: float, duration_s: float | None,
             runs: tuple[RunParams, ...]) -> str:
    """The hash of a task's inputs (24 hex digits)."""
    data = {"version": STORE_VERSION, "base": base, "robot": robot_digest, "rate_hz": rate_hz,
            "duration_s": duration_s,
            "runs": [[r.run, r.sample, [list(v) for v in r.values], r.noise_seed] for r in runs]}
    text = json.dumps(data, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def batch_size(group_runs: int, steps: int) -> int:
    """Runs per task: about :data:`TASK_TARGET_S` of work, within the memory budget.

    At least :data:`MIN_TASKS` tasks per group. Depends on the spec only (never on the
    cluster), so that the tasks and their keys are the same on any cluster.
    """
    by_time = max(1, round(TASK_TARGET_S / (max(1, steps) * STEP_COST_S)))
    by_memory = max(1, DEFAULT_MAX_SAMPLES // max(1, steps))
    spread = max(1, math.ceil(group_runs / MIN_TASKS))
    return min(by_time, by_memory, spread)


def make_tasks(spec: SweepSpec, runs: list[RunParams], base_duration_s: float) -> list[Task]:
    """Group the runs by rate and run length and cut every group into batches.

    Args:
        spec: the sweep.
        runs: :func:`studies.sweep.spec.expand` of it.
        base_duration_s: the base's own duration [s] (for the step count).
    """
    from spraybench.studies.jobs.inputs import is_file_input

    digest = _file_digest(spec.robot)
    if is_file_input(spec.base):  # a job, knot or trajectory file: its content is an input
        digest = f"{digest}+{_file_digest(spec.base)}"
    groups: dict[tuple[float, float | None], list[RunParams]] = {}
    for r in runs:
        rate = r.get("rate_hz", SIM.rate_hz)
        assert rate is not None
        groups.setdefault((rate, r.get("duration_s")), []).append(r)
    tasks = []
    for (rate, dur), group in groups.items():
        steps = round((base_duration_s if dur is None else dur) * rate)
        size = spec.batch or batch_size(len(group), steps)
        for i in range(0, len(group), size):
            chunk = tuple(group[i:i + size])
            tasks.append(Task(task_key(spec.base, digest, rate, dur, chunk), spec.base,
                              spec.robot, rate, dur, chunk))
    return tasks


def run_config(r: RunParams, rate_hz: float) -> SimConfig:
    """The :class:`SimConfig` of one run (the spec's values, else the defaults)."""
    def value(name: str, default: float) -> float:
        v = r.get(name, default)
        return default if v is None else v

    return SimConfig(horizon_s=value("horizon_s", SIM.horizon_s), rate_hz=rate_hz,
                     noise_q_rad=value("noise_std_rad", SIM.noise_q_rad), seed=r.noise_seed,
                     mass_scale=value("mass_scale", SIM.mass_scale))


def nozzle_metrics(robot: Robot, res: SimResult, reference: np.ndarray | None = None
                   ) -> dict[str, float]:
    """The nozzle's distance from its reference [mm]: largest, and largest in the last 10 %.

    Evaluated with generated C code (``robot`` is compiled if it is not), so that a sweep
    and ``simulate`` print the same digits. ``reference``: the reference nozzle positions
    (:func:`reference_nozzle`, shared by the runs of a batch; default: this run's).
    """
    fast = _compiled(robot)
    ref = reference_nozzle(fast, res) if reference is None else reference
    e = 1e3 * np.linalg.norm(fast.fk_nozzle(res.q)[:, :3, 3] - ref, axis=1)
    return {"max_nozzle_error_mm": float(e.max()),
            "final_nozzle_error_mm": float(e[-res.tail_samples:].max())}


def reference_nozzle(robot: Robot, res: SimResult) -> np.ndarray:
    """The nozzle positions along a run's reference (N+1, 3) [m], with generated C code."""
    return _compiled(robot).fk_nozzle(res.q_ref)[:, :3, 3]


def _compiled(robot: Robot) -> Robot:
    return robot if robot.codegen else Robot(robot.params, codegen=True)


def result_row(res: SimResult, scenario: str, robot: Robot,
               reference: np.ndarray | None = None) -> dict[str, Any]:
    """The numbers ``spraybench simulate --json`` prints for a run (without the timings).

    The metrics of :meth:`ocp.control.simulate.SimResult.metrics`, the nozzle errors
    (:func:`nozzle_metrics`, ``robot`` the controller's) and the settings that reproduce
    the run: ``scenario``, ``horizon_s``, ``horizon_mode``, ``policy``, ``rate_hz``,
    ``duration_s``, ``integrator``, ``mass_scale``, ``noise_std_rad``.
    """
    cfg = res.config
    m = {k: v for k, v in res.metrics().items() if k not in TIMINGS}
    m.update(nozzle_metrics(robot, res, reference))
    m.update({"scenario": scenario, "horizon_s": cfg.horizon_s,
              "horizon_mode": cfg.horizon_mode, "policy": cfg.policy, "rate_hz": cfg.rate_hz,
              "duration_s": float(res.t[-1]), "integrator": cfg.integrator,
              "mass_scale": cfg.mass_scale, "noise_std_rad": cfg.noise_q_rad})
    return m


@functools.lru_cache(maxsize=8)
def _simulator(base: str, robot: str | None, rate_hz: float) -> tuple[Robot, Any, Any]:
    """The robot (compiled, for the nozzle), the reference and the built simulator of a group.

    Cached per worker process.
    """
    from spraybench.ocp.control.simulate import Simulator

    rob, ref = base_reference(base, robot)  # as simulate builds them, digit for digit
    return (Robot(rob.params, codegen=True), ref, Simulator(rob, SimConfig(rate_hz=rate_hz)))


@functools.lru_cache(maxsize=8)
def base_reference(base: str, robot: str | None) -> tuple[Robot, Any]:
    """The robot and the joint reference of a base, as ``simulate BASE`` builds them.

    A built-in scenario, or a job file (its robot and its taught path), a knot CSV (taught) or
    a trajectory.csv (replayed), read by :func:`studies.jobs.inputs.motion_input`.

    Raises:
        InputError: an unknown scenario, an unreadable file, or a robot with a job file.
    """
    from spraybench.models.paths.scenarios import reference_trajectory, scenario_names
    from spraybench.models.robot.model import load_robot
    from spraybench.studies.jobs.inputs import is_file_input, motion_input

    if is_file_input(base):
        given = motion_input(base, robot)
        return given.robot, given.reference
    if base not in scenario_names():
        raise InputError(f"sweep base {base!r}", "unknown scenario; choose one of "
                         + ", ".join(scenario_names()) + ", or give a job, knot or trajectory "
                         "file")
    rob = load_robot(robot)
    return rob, reference_trajectory(base, rob)


def base_duration(base: str, robot: str | None) -> float:
    """The base's own duration [s] (builds its reference)."""
    return float(base_reference(base, robot)[1].duration)


def _identity(r: RunParams) -> dict[str, Any]:
    return {"run": r.run, "sample": r.sample, "noise_seed": r.noise_seed}


def failed_rows(task: Task, reason: str) -> list[dict[str, Any]]:
    """Every run of ``task`` as failed with ``reason``."""
    return [{**_identity(r), **dict(r.values), "status": "failed", "reason": reason}
            for r in task.runs]


def evaluate(task: Task) -> list[dict[str, Any]]:
    """Evaluate a task (on a worker): one row per run, in run order.

    A diverged run is a failed row with its reason; an input error of the whole batch makes
    every run failed. Nothing else is caught (the engine records it, and retries it on the
    next invocation).
    """
    try:
        rob, traj, sim = _simulator(task.base, task.robot, task.rate_hz)
        configs = [run_config(r, task.rate_hz) for r in task.runs]
        results = sim.run_batch(traj, configs, duration_s=task.duration_s)
    except SprayBenchError as e:
        return failed_rows(task, str(e))
    rows = []
    ref = None  # the runs share the reference: its nozzle positions once
    for r, res in zip(task.runs, results, strict=True):
        if isinstance(res, SimResult):
            ref = reference_nozzle(rob, res) if ref is None else ref
            rows.append({**_identity(r), **result_row(res, task.base, rob, ref),
                         "status": "ok", "reason": ""})
        else:
            rows.append({**_identity(r), **dict(r.values), "status": "failed",
                         "reason": str(res)})
    return rows
