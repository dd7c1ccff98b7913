"""Deterministic, atomic file output for studies and the CLI.

Nothing is ever half-written: every file goes to a temporary name in the same directory and
is renamed into place. Numbers are formatted with fixed significant digits so that two runs
write byte-identical files.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.fileio import atomic_write_bytes, atomic_write_text

__all__ = ["atomic_write_bytes", "atomic_write_text", "csv_text", "format_number",
           "save_figure", "write_csv"]


def format_number(value: Any, digits: int = 6) -> str:
    """Format a number with ``digits`` significant digits, stably across runs."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if v != v:
            return "nan"
        if v == 0.0:
            return "0"
        return f"{v:.{digits}g}"
    return str(value)


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]], digits: int = 10) -> str:
    """Render a CSV table with stable number formatting."""
    lines = [",".join(header)]
    for row in rows:
        cells = []
        for cell in row:
            text = format_number(cell, digits)
            if "," in text or '"' in text:
                text = '"' + text.replace('"', '""') + '"'
            cells.append(text)
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence[Any]],
              digits: int = 10) -> Path:
    """Write a CSV table atomically."""
    return atomic_write_text(path, csv_text(header, rows, digits))


def save_figure(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Save a matplotlib figure atomically as PNG, without timestamps in its metadata."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return atomic_write_bytes(path, buf.getvalue())
