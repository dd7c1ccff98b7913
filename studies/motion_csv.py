"""``trajectory.csv``: the one file format of a joint motion that other tools replay.

Every command that makes a motion (``teach``, ``path``, ``simulate``, ``ocp paint``, ``coat
optimize``, the stages of ``run``) writes it with :func:`write_motion_csv`, and every command
that takes a motion file reads it with :func:`read_motion_csv`. The columns are ``t`` [s],
``q1..q6`` [rad], ``qd1..qd6`` [rad/s], ``qdd1..qdd6`` [rad/s²] (:data:`MOTION_COLUMNS`, what
``teach`` writes), then, where the motion has them, ``tau1..tau6`` [N m] and ``gun_on`` (1 while
the gun sprays, else 0) (:data:`REPLAY_COLUMNS`).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import decode_text
from spraybench.models.trajectory import JointMotion
from spraybench.studies.io import write_csv

#: Columns of a kinematic motion (``teach`` and ``path`` write these).
MOTION_COLUMNS: tuple[str, ...] = ("t", *(f"{s}{i}" for s in ("q", "qd", "qdd")
                                          for i in range(1, 7)))
#: Columns of a motion with its torques and the gun state, for replay elsewhere.
REPLAY_COLUMNS: tuple[str, ...] = (*MOTION_COLUMNS, *(f"tau{i}" for i in range(1, 7)),
                                   "gun_on")
#: Significant digits of ``trajectory.csv``.
CSV_DIGITS = 12


def write_motion_csv(path: str | Path, motion: JointMotion,
                     gun_on: np.ndarray | None = None) -> Path:
    """Write a motion as CSV, atomically.

    Args:
        path: the file to write (usually ``DIR/trajectory.csv``).
        motion: the samples; with ``tau`` (or ``gun_on``) the file has :data:`REPLAY_COLUMNS`
            (torques of a motion without them are written as empty cells), else
            :data:`MOTION_COLUMNS`.
        gun_on: per sample, true while the gun sprays (n,), or ``None`` (written as 0 when the
            file has the replay columns).

    Returns:
        The path written.

    Raises:
        InputError: ``gun_on`` is not one value per sample.
    """
    n = motion.t.size
    cols = [motion.t[:, None], motion.q, motion.qd, motion.qdd]
    header: tuple[str, ...] = MOTION_COLUMNS
    if motion.tau is not None or gun_on is not None:
        header = REPLAY_COLUMNS
        tau = motion.tau if motion.tau is not None else np.full((n, 6), np.nan)
        on = np.zeros(n) if gun_on is None else np.asarray(gun_on, dtype=float).ravel()
        if on.size != n:
            raise InputError("gun_on", f"needs one value per sample ({n}), got {on.size}")
        cols += [tau, (on > 0.5).astype(float)[:, None]]
    rows = np.concatenate(cols, axis=1).tolist()
    rows = [["" if isinstance(c, float) and c != c else c for c in r] for r in rows]
    return write_csv(path, header, rows, digits=CSV_DIGITS)


def read_motion_csv(path: str | Path, name: str | None = None
                    ) -> tuple[JointMotion, np.ndarray | None]:
    """Read a motion written by :func:`write_motion_csv` (or by another tool, same columns).

    Args:
        path: the CSV file; its header must start with :data:`MOTION_COLUMNS`; ``tau1..tau6``
            and ``gun_on`` are read where present.
        name: the motion's name (default: the file's stem).

    Returns:
        ``(motion, gun_on)``: the motion (with ``tau`` if every torque cell is filled) and
        the gun state per sample as booleans, or ``None`` without a ``gun_on`` column.

    Raises:
        InputError: the file is missing, a column is missing, a cell is not a number (naming
            its row and column), or the times are not strictly increasing.
    """
    p = Path(path)
    try:
        text = decode_text(p.read_bytes())
    except OSError as e:
        raise InputError(str(p), f"cannot read the motion file ({e.strerror}); give a "
                         "trajectory.csv written by teach, simulate or ocp paint") from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise InputError(str(p), "the motion file is empty")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in MOTION_COLUMNS if c not in header]
    if missing:
        raise InputError(f"{p}: header", f"missing columns {', '.join(missing)}; the columns "
                         f"are {','.join(MOTION_COLUMNS)} [, tau1..tau6, gun_on]")
    wanted = [c for c in REPLAY_COLUMNS if c in header]
    data = np.full((len(rows) - 1, len(wanted)), np.nan)
    for r, row in enumerate(rows[1:], start=2):
        for k, c in enumerate(wanted):
            cell = row[header.index(c)].strip() if header.index(c) < len(row) else ""
            if cell == "" and c.startswith("tau"):
                continue
            try:
                data[r - 2, k] = float(cell)
            except ValueError:
                raise InputError(f"{p}: row {r}, column {c}",
                                 f"not a number: {cell!r}") from None
    col = {c: data[:, k] for k, c in enumerate(wanted)}

    def block(prefix: str) -> np.ndarray:
        return np.stack([col[f"{prefix}{i}"] for i in range(1, 7)], axis=1)

    tau = block("tau") if all(f"tau{i}" in col for i in range(1, 7)) else None
    if tau is not None and not np.all(np.isfinite(tau)):
        tau = None
    motion = JointMotion(name or p.stem, col["t"], block("q"), block("qd"), block("qdd"),
                         tau=tau)
    gun_on = col["gun_on"] > 0.5 if "gun_on" in col else None
    return motion, gun_on
