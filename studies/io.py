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


# ------------------------------------------------------------------ round-off residuals

#: Below this magnitude a residual or difference is round-off: its digits depend on the
#: machine (BLAS, compiler, CPU), so reports print it as a decade bound (:func:`roundoff`).
ROUNDOFF_LEVEL = 1e-9
#: The smallest decade bound printed or keyed: about the unit round-off of a double.
DECADE_FLOOR = 1e-16


def _decade(x: float, floor: float, strict: bool) -> int:
    """The exponent of the smallest power of ten ≥ |x| (> |x| if ``strict``), ≥ ``floor``."""
    x, low = abs(float(x)), round(float(np.log10(floor)))
    if x < floor or (x == floor and not strict):
        return low
    return max(low, int(np.ceil(np.log10(x) + (1e-12 if strict else -1e-12))))


def decade_bound(x: float, floor: float = DECADE_FLOOR) -> float:
    """The smallest power of ten ≥ ``x`` (and ≥ ``floor``): a platform-stable bound."""
    if not x > floor:
        return floor
    return float(10.0 ** _decade(x, floor, strict=False))


def roundoff_bound(x: float, floor: float = DECADE_FLOOR) -> str:
    """A round-off-level value as a decade bound, ``"< 1e-14"``: stable across machines.

    The rule: the smallest power of ten strictly above |x|, but at least ``floor``; an exact
    0 stays ``"0"``.
    """
    if x == 0.0:
        return "0"
    return f"< 1e{_decade(x, floor, strict=True)}"


def roundoff(x: float, threshold: float = ROUNDOFF_LEVEL) -> float | str:
    """A table cell of a residual or difference: |x| < ``threshold`` as its decade bound.

    Values at or above the threshold stay numbers (:func:`roundoff_bound` for the rule).
    """
    return roundoff_bound(x) if abs(x) < threshold else x


def roundoff_text(x: float, spec: str = "g", threshold: float = ROUNDOFF_LEVEL) -> str:
    """A residual in running text: its decade bound below ``threshold``, else ``x:{spec}``."""
    return roundoff_bound(x) if abs(x) < threshold else format(x, spec)


__all__ += ["DECADE_FLOOR", "ROUNDOFF_LEVEL", "decade_bound", "roundoff", "roundoff_bound",
            "roundoff_text"]
