"""Running a sweep: the missing tasks on a cluster, each stored as it finishes, then the table.

:func:`run_sweep` expands the spec into runs and tasks, skips the tasks the folder already
holds, evaluates the others on the cluster (:mod:`studies.sweep.engine`), stores each one as
it arrives (:mod:`studies.sweep.store`), and finally writes the per-run table, the summary
and the figures (:mod:`studies.sweep.outputs`). After an interrupt or a crash, the same
command computes only what is missing.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from spraybench.studies.progress import progress_callback
from spraybench.studies.sweep.engine import Connection, cluster, run_tasks
from spraybench.studies.sweep.outputs import RUNS_FILE, write_outputs
from spraybench.studies.sweep.spec import SweepSpec, expand
from spraybench.studies.sweep.store import ResultStore, rows_table
from spraybench.studies.sweep.tasks import Task, base_duration, evaluate, failed_rows, make_tasks


@contextmanager
def _connected(connection: Connection | None, scheduler: str | None, workers: int | None
               ) -> Iterator[Connection]:
    if connection is not None:
        yield connection
        return
    with cluster(scheduler, workers) as conn:
        yield conn


@dataclass
class SweepOutcome:
    """What a sweep did (the keys of ``spraybench sweep --json``).

    Attributes:
        tasks: tasks of the sweep.
        runs: runs of the sweep.
        completed: runs with a result.
        failed: runs recorded as failed.
        computed: runs computed by this invocation (not taken from stored results).
        wall_s: wall time of this invocation [s].
        runs_per_s: ``computed / wall_s`` [1/s].
        workers: workers of the cluster (0 if nothing was computed).
        results: the per-run table (Parquet).
        compute_s: time from the cluster's start to the last task's result [s].
        files: every file written, relative to the folder.
        table: the per-run table (pyarrow).
    """

    tasks: int
    runs: int
    completed: int
    failed: int
    computed: int
    wall_s: float
    runs_per_s: float
    workers: int
    results: str
    compute_s: float = 0.0
    files: list[str] = field(default_factory=list)
    table: Any = None

    def summary(self) -> dict[str, Any]:
        """The JSON of ``spraybench sweep --json``."""
        keys = ("tasks", "runs", "completed", "failed", "computed", "wall_s", "runs_per_s",
                "workers", "results", "files")
        return {k: getattr(self, k) for k in keys}


def _progress(total: int, done: int, enabled: bool) -> Callable[[int], None]:
    """``add(n)``: n more runs finished, on stderr by :func:`studies.progress.progress_callback`."""
    report = progress_callback("sweep", enabled=enabled)
    state = [done]

    def add(n: int) -> None:
        state[0] += n
        report(state[0], total)

    return add


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, scheduler: str | None = None,
              workers: int | None = None, progress: bool = True,
              on_stored: Callable[[Connection, int], None] | None = None,
              figures: bool = True, connection: Connection | None = None) -> SweepOutcome:
    """Run a sweep into ``out_dir`` (see the module docstring).

    Args:
        spec: the sweep.
        out_dir: the folder (the store, the table, the summary, the figures).
        scheduler: a Dask scheduler address, or ``None`` for a local cluster.
        workers: worker processes of the local cluster (default: one per core).
        progress: show progress on stderr.
        on_stored: called after each task is stored with the connection and the number of
            tasks stored so far (tests use it to kill a worker).
        figures: draw the figures.
        connection: an open connection to use (then ``scheduler`` and ``workers`` are
            ignored), e.g. to run several sweeps on one local cluster.

    Returns:
        The :class:`SweepOutcome`.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    runs = expand(spec)
    tasks = make_tasks(spec, runs, base_duration(spec.base, spec.robot))
    store = ResultStore(out)
    missing = [t for t in tasks if not store.has(t.key)]
    unstored: dict[str, list[dict[str, Any]]] = {}
    computed, n_workers, compute = 0, 0, 0.0
    add = _progress(len(runs), len(runs) - sum(len(t.runs) for t in missing), progress)
    if missing:
        with _connected(connection, scheduler, workers) as conn:
            n_workers = conn.workers
            stored = 0

            def stored_one(i: int, rows: list[dict[str, Any]]) -> None:
                nonlocal computed, stored
                store.write(missing[i].key, rows)
                computed += len(rows)
                stored += 1
                add(len(rows))
                if on_stored is not None:
                    on_stored(conn, stored)

            def failed_one(i: int, err: BaseException) -> None:
                task: Task = missing[i]
                unstored[task.key] = failed_rows(task, f"{type(err).__name__}: {err}")
                add(len(task.runs))

            t_tasks = time.perf_counter()
            run_tasks(conn, evaluate, missing, [f"sweep-{t.key}" for t in missing],
                      stored_one, failed_one)
            compute = time.perf_counter() - t_tasks
    import pyarrow as pa

    parts = [rows_table(unstored[t.key]) if t.key in unstored else store.read(t.key)
             for t in tasks]
    table = pa.concat_tables(parts, promote_options="default").sort_by("run")
    files = write_outputs(table, out, figures=figures)
    status = table.column("status").to_pylist()
    wall = time.perf_counter() - t0
    return SweepOutcome(tasks=len(tasks), runs=len(runs), completed=status.count("ok"),
                        failed=status.count("failed"), computed=computed, wall_s=wall,
                        runs_per_s=computed / wall if wall > 0 else 0.0, workers=n_workers,
                        results=str(out / RUNS_FILE), compute_s=compute,
                        files=files,
                        table=table)
