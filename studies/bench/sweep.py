"""Benchmark of the sweep engine: runs per second on 1 and 2 workers, scheduling overhead.

Group ``sweep`` (part of ``spraybench bench``): one Monte Carlo sweep of the helix (mass
scale and sensor noise drawn per run, the seed's T = 0.05 s at 1 kHz) evaluated three ways
side by side: every task in this process one after the other (no Dask: the pure compute),
then on a local cluster of 1 and of 2 worker processes. The rates exclude the cluster's start
(reported on its own row); the scheduling overhead is the share of the workers' time that
is not the pure compute: 1 − (the tasks' compute time) / (workers × wall), from Dask's task
stream; the tasks' compute time against the same tasks in-process shows the rest (each
worker's first build of the simulator, a busy machine).

Group ``sweep-10k`` (on request: ``spraybench bench --group sweep-10k``, a few minutes):
10,000 runs of 10 s at 1 kHz on a local cluster of 2 workers; the goal is at most 3 minutes.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from spraybench.studies.bench.timing import BenchRow
from spraybench.studies.sweep.engine import cluster
from spraybench.studies.sweep.run import SweepOutcome, run_sweep
from spraybench.studies.sweep.spec import SweepSpec, expand, parse_spec
from spraybench.studies.sweep.tasks import base_duration, evaluate, make_tasks

GROUP = "sweep"
#: The goal of the 10,000-run case [s].
GOAL_10K_S = 180.0


def bench_spec(samples: int, duration_s: float | None = None) -> SweepSpec:
    """The benchmark's sweep: the helix, mass scale U[0.8, 1.2], noise 0 or 1e-4 rad."""
    params: dict[str, dict[str, list[float]]] = {
        "mass_scale": {"uniform": [0.8, 1.2]}, "noise_std_rad": {"values": [0.0, 1e-4]}}
    if duration_s is not None:
        params["duration_s"] = {"values": [duration_s]}
    return parse_spec({"base": "helix", "samples": samples, "seed": 1, "params": params},
                      source="bench")


def _serial_s(spec: SweepSpec) -> float:
    """Every task of ``spec`` evaluated in this process, one after the other [s]."""
    tasks = make_tasks(spec, expand(spec), base_duration(spec.base, spec.robot))
    evaluate(tasks[0])  # builds the simulator (cached), as a worker's first task does
    t0 = time.perf_counter()
    for task in tasks:
        evaluate(task)
    return time.perf_counter() - t0


def _on_cluster(spec: SweepSpec, workers: int) -> tuple[SweepOutcome, float, float]:
    """The sweep on a new local cluster.

    Returns:
        The outcome, the workers' summed task compute time [s] and the cluster's start [s].
    """
    from distributed import get_task_stream

    t0 = time.perf_counter()
    with (tempfile.TemporaryDirectory(prefix="spraybench-bench-sweep-") as tmp,
          cluster(workers=workers) as conn):
        start = time.perf_counter() - t0
        with get_task_stream(conn.client) as stream:
            out = run_sweep(spec, Path(tmp), progress=False, figures=False, connection=conn)
    busy = sum(ss["stop"] - ss["start"] for task in stream.data
               for ss in task["startstops"] if ss["action"] == "compute")
    return out, busy, start


def bench_sweep(*, quick: bool = False) -> list[BenchRow]:
    """Runs per second in one process and on 1 and 2 workers; overhead; cluster start."""
    spec = bench_spec(100 if quick else 300)
    serial = _serial_s(spec)
    n = spec.samples
    rows = [BenchRow(GROUP, f"{n} helix runs (2.7 s at 1 kHz)", "in-process, no Dask",
                     n / serial, "runs/s", None, "pure compute: the tasks one after another")]
    rates = {}
    for w in (1, 2):
        out, busy, start = _on_cluster(spec, w)
        rates[w] = n / out.compute_s
        rows.append(BenchRow(GROUP, f"{n} helix runs (2.7 s at 1 kHz)", f"Dask, {w} worker(s)",
                             rates[w], "runs/s", rates[w] * serial / n,
                             f"{out.tasks} tasks; cluster start {start:.1f} s not "
                             "counted; ratio: against in-process"))
        rows.append(BenchRow(GROUP, f"scheduling overhead, {w} worker(s)", "Dask",
                             100.0 * max(0.0, 1.0 - busy / (w * out.compute_s)), "%", None,
                             "1 − (tasks' compute time) / (workers × wall): idle workers, "
                             "transfers, storing"))
        rows.append(BenchRow(GROUP, f"worker compute against in-process, {w} worker(s)",
                             "Dask", busy / serial, "x", None,
                             "the tasks' summed compute time / the same tasks in-process "
                             "(> 1: each worker's first simulator build, a busy machine)"))
    rows.append(BenchRow(GROUP, "speedup 2 workers / 1 worker", "Dask", rates[2] / rates[1],
                         "x", None, "goal >= 1.7 (2 cores, shared)"))
    return rows


def bench_sweep_10k(*, quick: bool = False) -> list[BenchRow]:
    """10,000 runs of 10 s at 1 kHz on 2 workers (``quick``: 500 runs, extrapolated)."""
    n = 500 if quick else 10_000
    out, _, start = _on_cluster(bench_spec(n, duration_s=10.0), 2)
    wall = out.wall_s + start
    wall_10k = wall * 10_000 / n
    return [BenchRow("sweep-10k", f"{n} runs of 10 s at 1 kHz", "Dask, 2 workers", wall,
                     "s", None, f"{out.runs_per_s:.1f} runs/s, {out.failed} failed"),
            BenchRow("sweep-10k", "10,000 runs of 10 s at 1 kHz", "Dask, 2 workers", wall_10k,
                     "s", wall_10k / GOAL_10K_S,
                     "ratio = time / the 3-minute goal" + (" (extrapolated)" if quick else ""))]
