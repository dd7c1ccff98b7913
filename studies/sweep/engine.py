"""Running tasks on Dask: a local cluster, an existing scheduler, or the cluster we run in.

:func:`cluster` connects: inside a Dask task (a report study) it submits to the cluster that
runs it (``worker_client``, the task secedes while it waits); with a scheduler address it
submits there and starts nothing; otherwise it starts a ``distributed.LocalCluster`` of
worker processes with one thread each and stops it on the way out, also on Ctrl-C.

:func:`run_tasks` submits every task under its own key (a task that Dask reschedules after
its worker died is still one task with one result), hands each result to a callback as it
arrives, and records a task that raised as failed without stopping the others.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from spraybench.models.exceptions import InputError

#: How long stopping a local cluster may take before its workers are killed [s].
CLOSE_TIMEOUT_S = 5.0


def default_workers() -> int:
    """One worker per core."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else (os.cpu_count() or 1))


def _inside_worker() -> bool:
    try:
        from distributed import get_worker

        get_worker()
    except (ImportError, ValueError):
        return False
    return True


@dataclass
class Connection:
    """A client and what it runs on.

    Attributes:
        client: the ``distributed.Client``.
        workers: the number of workers.
        started: whether we started the cluster (and stop it at the end).
    """

    client: Any
    workers: int
    started: bool


@contextmanager
def cluster(scheduler: str | None = None, workers: int | None = None,
            **options: Any) -> Iterator[Connection]:
    """Connect to a cluster for the duration of the block (see the module docstring).

    Args:
        scheduler: a scheduler address (``tcp://host:8786``), or ``None``.
        workers: worker processes of a local cluster (default: one per core).
        **options: more options of a local cluster (``memory_limit=0``: no limit).

    Raises:
        InputError: the scheduler cannot be reached, or has no worker.
    """
    from distributed import Client, LocalCluster, worker_client

    if scheduler is None and _inside_worker():
        with worker_client() as client:
            yield Connection(client, len(client.scheduler_info()["workers"]), False)
        return
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise InputError(f"--scheduler {scheduler}", f"cannot connect: {e}; start one "
                             "with 'dask scheduler' and 'dask worker ADDRESS'") from e
        try:
            n = len(client.scheduler_info()["workers"])
            if n == 0:
                client.wait_for_workers(1, timeout=30)
                n = len(client.scheduler_info()["workers"])
            yield Connection(client, n, False)
        finally:
            client.close()
        return
    n = workers or default_workers()
    # ":0": the scheduler's HTTP server on a free port (8787 may be taken by another cluster,
    # which Dask warns about); None does not turn it off
    local = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                         dashboard_address=":0", silence_logs=logging.ERROR, **options)
    client = Client(local)
    try:
        client.run(_preload)
        yield Connection(client, n, True)
    finally:
        _close(client, local)


def _preload() -> None:
    """Import the simulator on a new worker (part of the cluster's start, not of a task)."""
    import spraybench.studies.sweep.tasks  # noqa: F401


def _close(client: Any, local: Any) -> None:
    """Stop a local cluster within a few seconds (an interrupt must not wait for tasks).

    A close that times out (a busy machine, a worker being restarted) ends the worker
    processes directly: stopping never fails the sweep whose results are stored.
    """
    try:
        client.close(timeout=2)
    except (TimeoutError, OSError):
        pass
    try:
        local.close(timeout=CLOSE_TIMEOUT_S)
    except (TimeoutError, OSError, RuntimeError):
        for nanny in list(getattr(local, "workers", {}).values()):
            proc = getattr(getattr(nanny, "process", None), "process", None)
            pid = getattr(proc, "pid", None)
            if pid:
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)


def run_tasks(conn: Connection, func: Callable[[Any], Any], tasks: Sequence[Any],
              keys: Sequence[str], on_result: Callable[[int, Any], None],
              on_error: Callable[[int, BaseException], None], *, retries: int = 1) -> None:
    """Evaluate ``func(task)`` for every task on the cluster.

    Args:
        conn: the connection.
        func: a module-level function (it is pickled to the workers).
        tasks: the tasks.
        keys: a unique Dask key per task (a hash of its inputs).
        on_result: called with (index, result) as each task finishes, in finishing order.
        on_error: called with (index, exception) for a task that raised (after
            ``retries`` more attempts); if it raises, the other tasks are cancelled.
        retries: attempts after a task raised (a killed worker's tasks are rescheduled
            anyway).
    """
    from distributed import as_completed

    client = conn.client
    index = {}
    futures = []
    for i, (task, key) in enumerate(zip(tasks, keys, strict=True)):
        fut = client.submit(func, task, key=key, retries=retries)
        index[fut.key] = i
        futures.append(fut)
    try:
        for fut in as_completed(futures):
            i = index[fut.key]
            if fut.status == "finished":
                on_result(i, fut.result())
            else:
                on_error(i, fut.exception())
            fut.release()
    except BaseException:
        client.cancel(futures, force=True)
        raise
