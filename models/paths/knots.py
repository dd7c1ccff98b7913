"""Teach-in knots: points with a tool frame, their CSV files and time scaling (seed 5.3–5.4).

A **knot** is a surface point ``p`` [m] in the base frame with the tool frame at that point:
the stroke tangent ``t`` and the gun axis ``n`` (pointing at the surface), unit and
orthogonal, ``b = n × t``.

**Knot CSV.** The header is exactly ``x,y,z,tx,ty,tz,nx,ny,nz``; then one knot per row, metres,
base frame. Blank lines are skipped. The file is UTF-8 with or without a byte-order mark (a
spreadsheet's "CSV UTF-8"), LF or CRLF line ends. A bad file raises :class:`InputError` with
one line naming the file, the row (data rows count from 1; the line number is given too) and
the reason:

- wrong header (its characters outside printable ASCII are shown as escapes, so a stray
  zero-width space or look-alike letter is visible), wrong column count, a value that is not
  a finite number;
- ``t`` or ``n`` not unit: ``||t| − 1| >`` :data:`UNIT_TOL` (1e-3, so the seed's three-digit
  values such as (0, 0.866, −0.5) are accepted);
- ``t`` and ``n`` not orthogonal: ``|t·n| >`` :data:`ORTHO_TOL` (1e-3);
- two consecutive identical knots: chord below :data:`MIN_CHORD_M` (1 µm);
- fewer than two knots.

Accepted frames are made exactly orthonormal (``n ← n/|n|``, then ``t`` Gram–Schmidt against
``n``), a change below the tolerances. Reachability needs a robot and is checked by
:func:`models.paths.teach.knot_joint_angles` (it names the row and the distance in mm).

**Time scaling.** The chord-length parameter (5.11–5.13) is ``u_1 = 0``,
``u_i = u_{i−1} + |P_i − P_{i−1}|``; the knot times (5.15) are ``t_i = T u_i / u_n`` with the
task time ``T`` given, or ``T = d/S`` (5.16) for a given speed ``S``, where ``d = u_n`` is the
total chord length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import atomic_write_text, decode_text, visible

#: The byte-order mark, ignored at the start of a file.
BOM = "\ufeff"
#: The exact header of a knot file.
KNOT_HEADER: tuple[str, ...] = ("x", "y", "z", "tx", "ty", "tz", "nx", "ny", "nz")
#: Largest accepted ``||v| − 1|`` of the tangent and the gun axis.
UNIT_TOL = 1e-3
#: Largest accepted ``|t·n|``.
ORTHO_TOL = 1e-3
#: Smallest accepted distance between consecutive knots [m].
MIN_CHORD_M = 1e-6
#: Significant digits of the values written by :func:`knots_csv_text`.
CSV_DIGITS = 12
#: Values below this magnitude are written as 0 (round-off of exact zeros).
CSV_ZERO = 1e-14


def orthonormalise(t: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact orthonormal frames: ``n`` normalised, ``t`` Gram–Schmidt against it; (N, 3) each."""
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    t = t - np.sum(t * n, axis=1, keepdims=True) * n
    t = t / np.linalg.norm(t, axis=1, keepdims=True)
    return t, n


@dataclass(frozen=True)
class KnotSet:
    """Taught knots: surface points with their tool frames.

    Attributes:
        name: identifier (a scenario name or the file stem).
        points: surface points (N, 3) [m], base frame.
        tangents: stroke tangents (N, 3), unit.
        normals: gun axes (N, 3), unit, orthogonal to the tangents, pointing at the surface.
        source: where the knots came from (a file path, or a description).
        lines: the file line of each knot (for messages), or empty.
    """

    name: str
    points: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    source: str = ""
    lines: tuple[int, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        shape = np.shape(self.points)
        if len(shape) != 2 or shape[1] != 3 or shape[0] < 2:
            raise InputError(self.label(), f"needs at least 2 knots as (N, 3) arrays, got "
                                           f"points of shape {shape}")
        for arr, what in ((self.tangents, "tangents"), (self.normals, "normals")):
            if np.shape(arr) != shape:
                raise InputError(self.label(), f"{what} must have shape {shape}")
        pts = np.asarray(self.points, dtype=float)
        t = np.asarray(self.tangents, dtype=float)
        n = np.asarray(self.normals, dtype=float)
        for k in range(shape[0]):
            _check_frame(self.where(k), pts[k], t[k], n[k])
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if chords.min() < MIN_CHORD_M:
            k = int(np.argmin(chords)) + 1
            raise InputError(self.where(k), f"repeats the previous knot (chord {chords[k - 1]:.3g}"
                                            f" m < {MIN_CHORD_M:g} m); remove one of the two")
        t, n = orthonormalise(t, n)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "tangents", t)
        object.__setattr__(self, "normals", n)

    def __len__(self) -> int:
        return int(self.points.shape[0])

    def label(self) -> str:
        """The source for messages (the file, else the name)."""
        return self.source or self.name

    def where(self, k: int) -> str:
        """Location of knot ``k`` (0-based) for messages: ``"FILE: row 3 (line 4)"``."""
        if self.lines:
            return f"{self.label()}: row {k + 1} (line {self.lines[k]})"
        return f"{self.label()}: knot {k + 1}"

    @property
    def binormals(self) -> np.ndarray:
        """``b = n × t``, (N, 3)."""
        return np.cross(self.normals, self.tangents)

    def chord_parameter(self) -> np.ndarray:
        """The chord-length parameter ``u_i`` [m] (5.11–5.13), (N,)."""
        return chord_parameter(self.points)


def _check_frame(where: str, p: np.ndarray, t: np.ndarray, n: np.ndarray) -> None:
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(t)) and np.all(np.isfinite(n))):
        raise InputError(where, "values must be finite numbers")
    for vec, cols in ((t, "tx,ty,tz"), (n, "nx,ny,nz")):
        nrm = float(np.linalg.norm(vec))
        if abs(nrm - 1.0) > UNIT_TOL:
            raise InputError(where, f"({cols}) is not a unit vector: its length is {nrm:.6g} "
                                    f"(tolerance {UNIT_TOL:g}); normalise it")
    dot = float(t @ n)
    if abs(dot) > ORTHO_TOL:
        raise InputError(where, f"tangent (tx,ty,tz) and gun axis (nx,ny,nz) are not "
                                f"orthogonal: t·n = {dot:.6g} (tolerance {ORTHO_TOL:g})")


def chord_parameter(points: np.ndarray) -> np.ndarray:
    """Chord-length parameter (5.11–5.13): ``u_1 = 0``, ``u_i = u_{i−1} + |P_i − P_{i−1}|`` [m].

    Args:
        points: knot positions (N, 3) [m].
    """
    pts = np.asarray(points, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def knot_times(u: np.ndarray, *, total_time: float | None = None, speed: float | None = None
               ) -> np.ndarray:
    """Time normalisation of the knots (5.15–5.16).

    Args:
        u: chord-length parameter (N,) [m], increasing from 0.
        total_time: task time ``T`` [s]; ``t_i = T u_i / u_n`` (5.15).
        speed: average speed ``S`` [m/s]; ``T = u_n / S`` (5.16), then (5.15).

    Returns:
        Knot times (N,) [s].

    Raises:
        InputError: not exactly one of ``total_time`` and ``speed``, or a non-positive value.
    """
    if (total_time is None) == (speed is None):
        raise InputError("teach-in timing", "give exactly one of the total time and the speed")
    value = total_time if total_time is not None else speed
    name = "total time" if total_time is not None else "speed"
    if value is None or not math.isfinite(value) or value <= 0:
        raise InputError(f"teach-in {name}", f"must be a finite number > 0, got {value!r}")
    u = np.asarray(u, dtype=float)
    T = float(total_time) if total_time is not None else float(u[-1]) / float(value)
    return T * u / u[-1]


# ----------------------------------------------------------------------------- CSV

def _header_reason(line: str) -> str:
    """Why a header line is wrong, its characters outside printable ASCII shown as escapes."""
    shown = visible(line)
    hint = " (characters outside printable ASCII shown as escapes)" if shown != line else ""
    return f"the header must be exactly '{','.join(KNOT_HEADER)}', got '{shown}'{hint}"


def parse_knots(text: str, source: str = "<knots>", name: str | None = None) -> KnotSet:
    """Parse knot CSV text.

    Args:
        text: the file contents (a leading byte-order mark is ignored; any line ends).
        source: the file name, for messages.
        name: the knot set's name (default: the file stem).

    Raises:
        InputError: one line naming the file, the row and the reason.
    """
    rows: list[list[float]] = []
    lines: list[int] = []
    header_seen = False
    for lineno, raw in enumerate(text.removeprefix(BOM).splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        if not header_seen:
            if tuple(cells) != KNOT_HEADER:
                raise InputError(f"{source}: line {lineno}", _header_reason(line))
            header_seen = True
            continue
        where = f"{source}: row {len(rows) + 1} (line {lineno})"
        if len(cells) != len(KNOT_HEADER):
            raise InputError(where, f"has {len(cells)} values, expected {len(KNOT_HEADER)} "
                                    f"({','.join(KNOT_HEADER)})")
        values = []
        for col, cell in zip(KNOT_HEADER, cells, strict=True):
            try:
                v = float(cell)
            except ValueError:
                raise InputError(where, f"column {col} is not a number: {cell!r}") from None
            if not math.isfinite(v):
                raise InputError(where, f"column {col} is not a finite number: {cell!r}")
            values.append(v)
        rows.append(values)
        lines.append(lineno)
    if not header_seen:
        raise InputError(source, f"is empty; expected the header '{','.join(KNOT_HEADER)}' "
                                 "and one knot per row")
    if len(rows) < 2:
        raise InputError(source, f"needs at least 2 knots, got {len(rows)}")
    a = np.array(rows)
    stem = Path(source).stem if name is None else name
    return KnotSet(stem, a[:, :3], a[:, 3:6], a[:, 6:9], source, tuple(lines))


def read_knots(path: str | Path) -> KnotSet:
    """Read a knot CSV file (see the module docstring for the format and the checks).

    The file is UTF-8, with or without a byte-order mark, with LF or CRLF line ends (what a
    spreadsheet's "CSV UTF-8" writes).

    Raises:
        InputError: the file is missing, unreadable or invalid (names the file and the row).
    """
    p = Path(path)
    try:
        text = decode_text(p.read_bytes())
    except FileNotFoundError:
        raise InputError(str(p), "knot file not found") from None
    except UnicodeDecodeError as e:
        raise InputError(str(p), f"cannot read the knot file: {e.reason}") from e
    except OSError as e:
        raise InputError(str(p), f"cannot read the knot file: {e}") from e
    return parse_knots(text, str(p))


def _cell(x: float) -> str:
    return "0" if abs(x) < CSV_ZERO else format(x, f".{CSV_DIGITS}g")


def knots_csv_text(knots: KnotSet) -> str:
    """The CSV text of a knot set.

    Values have :data:`CSV_DIGITS` significant digits (1e-12 m; the text then does not depend
    on the last bits of the platform's libm), and magnitudes below :data:`CSV_ZERO` are written
    as 0.
    """
    out = [",".join(KNOT_HEADER)]
    data = np.concatenate([knots.points, knots.tangents, knots.normals], axis=1)
    for row in data:
        out.append(",".join(_cell(float(x)) for x in row))
    return "\n".join(out) + "\n"


def write_knots(path: str | Path, knots: KnotSet) -> Path:
    """Write a knot CSV file atomically (temporary file, then rename)."""
    return atomic_write_text(path, knots_csv_text(knots))


__all__ = [
    "KNOT_HEADER",
    "MIN_CHORD_M",
    "ORTHO_TOL",
    "UNIT_TOL",
    "KnotSet",
    "chord_parameter",
    "knot_times",
    "knots_csv_text",
    "orthonormalise",
    "parse_knots",
    "read_knots",
    "write_knots",
]
