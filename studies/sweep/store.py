"""The per-task result store of a sweep: one Parquet file per finished task.

``DIR/tasks/<key>.parquet`` holds the rows of the task whose inputs hash to ``key``
(:func:`studies.sweep.tasks.task_key`). A file is written to a temporary name and renamed
(:func:`models.fileio.atomic_write_bytes`), so it is either absent or complete: an interrupt,
a crash or a killed worker never leaves half a task, and a task stored twice (computed again
after its worker died) replaces itself with the same rows.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from spraybench.models.fileio import atomic_write_bytes


def table_bytes(table: pa.Table) -> bytes:
    """A table as the bytes of a Parquet file."""
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return bytes(sink.getvalue().to_pybytes())


def rows_table(rows: list[dict[str, Any]]) -> pa.Table:
    """Rows (dicts) as a table; columns in order of first appearance."""
    columns: dict[str, None] = {}
    for r in rows:
        columns.update(dict.fromkeys(r))
    return pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows])


class ResultStore:
    """The finished tasks of a sweep folder.

    Args:
        folder: the sweep's output folder (the files go under ``folder/tasks``).
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder) / "tasks"

    def path(self, key: str) -> Path:
        """The file of task ``key``."""
        return self.folder / f"{key}.parquet"

    def has(self, key: str) -> bool:
        """Whether task ``key`` is stored."""
        return self.path(key).is_file()

    def write(self, key: str, rows: list[dict[str, Any]]) -> Path:
        """Store a finished task's rows (atomically)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        return atomic_write_bytes(self.path(key), table_bytes(rows_table(rows)))

    def read(self, key: str) -> pa.Table:
        """The stored rows of task ``key``."""
        return pq.read_table(self.path(key))
