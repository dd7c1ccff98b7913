"""Validators of input values: one implementation of each check, with one-line errors.

Every check raises :class:`models.exceptions.InputError` naming ``where`` (a field, an option
or a file and row: the caller's words) and saying what was wrong and how to fix it. Library
messages never name CLI flags: the CLI maps a field to its option.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.tolerances import UNIT_VECTOR_TOL


def positive(value: object, where: str, *, unit: str = "", allow_zero: bool = False,
             hint: str = "") -> float:
    """A finite number > 0 (or >= 0 with ``allow_zero``), returned as a float.

    Args:
        value: the value to check (a bool is not a number here).
        where: what is checked, for the message.
        unit: the unit shown in the message, e.g. ``"m"``.
        allow_zero: accept 0.
        hint: how to fix it, appended to the message.

    Returns:
        ``float(value)``.

    Raises:
        InputError: not a number, not finite, or out of range.
    """
    bound = ">= 0" if allow_zero else "> 0"
    tail = f"; {hint}" if hint else ""
    shown_unit = f" [{unit}]" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(where, f"must be a finite number {bound}{shown_unit}, got {value!r}{tail}")
    v = float(value)
    if not math.isfinite(v) or (v < 0.0 if allow_zero else v <= 0.0):
        raise InputError(where, f"must be a finite number {bound}{shown_unit}, got {value!r}{tail}")
    return v


def unit_vector(v: Sequence[float] | np.ndarray, where: str,
                tol: float = UNIT_VECTOR_TOL) -> np.ndarray:
    """Three finite numbers of norm 1 within ``tol``, returned as a float array.

    Raises:
        InputError: wrong shape, non-finite, or not of unit norm.
    """
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(where, f"must be 3 finite numbers, got {v!r}")
    nrm = float(np.linalg.norm(a))
    if abs(nrm - 1.0) > tol:
        raise InputError(where, f"must be a unit vector (|v| = {nrm:.9g}); normalise it")
    return a
