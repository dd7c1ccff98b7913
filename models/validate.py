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


# ---------------------------------------------------------------- added by the limits change
def joint_vector(value: object, where: str, n: int = 6, *, positive: bool = False
                 ) -> np.ndarray:
    """``n`` numbers, one per joint, returned as a float array (a scalar is broadcast).

    Args:
        value: the numbers (a sequence, an array or one number for all joints).
        where: what is checked, for the message.
        n: the number of entries.
        positive: every entry > 0, ``inf`` allowed (a limit: ``inf`` for "no limit");
            otherwise every entry finite.

    Returns:
        The (n,) float array.

    Raises:
        InputError: not numbers, the wrong count, or out of range.
    """
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as e:
        raise InputError(where, f"must be {n} numbers, got {value!r}") from e
    if arr.size == 1 and n > 1:
        arr = np.full(n, float(arr[0]))
    if arr.size != n:
        raise InputError(where, f"must have {n} entries (one per joint), got {arr.size}")
    if positive:
        if np.any(np.isnan(arr)) or np.any(arr <= 0.0):
            raise InputError(where, f"every entry must be > 0 (inf for 'no limit'), got "
                             f"{np.round(arr, 6).tolist()}")
    elif not np.all(np.isfinite(arr)):
        raise InputError(where, f"every entry must be finite, got {arr.tolist()}")
    return arr


def open_interval(value: object, where: str, lower: float, upper: float, *,
                  unit: str = "") -> float:
    """A number strictly between ``lower`` and ``upper``, returned as a float.

    Args:
        value: the value to check (a bool is not a number here).
        where: what is checked, for the message.
        lower: the excluded lower end.
        upper: the excluded upper end.
        unit: the unit shown after the interval, e.g. ``"deg"``.

    Raises:
        InputError: not a number or outside the open interval.
    """
    shown_unit = f" {unit}" if unit else ""
    ok = (not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
          and lower < float(value) < upper)
    if not ok:
        raise InputError(where, f"must be in ({lower:g}, {upper:g}){shown_unit}, got {value!r}")
    return float(value)  # type: ignore[arg-type]


def cone_half_angle(value: object, where: str, *, hint: str = "") -> float:
    """A cone half-angle strictly between 0 and π/2 [rad], shown in degrees in the message.

    Args:
        value: the angle [rad].
        where: what is checked, for the message.
        hint: how to fix it, appended to the message.

    Raises:
        InputError: not a finite number in (0, π/2).
    """
    number = not isinstance(value, bool) and isinstance(value, (int, float, np.integer,
                                                                np.floating))
    if not (number and math.isfinite(float(value)) and 0.0 < float(value) < math.pi / 2):  # type: ignore[arg-type]
        shown = f"{math.degrees(value):.6g}°" if number else repr(value)  # type: ignore[arg-type]
        tail = f"; {hint}" if hint else ""
        raise InputError(where, f"must lie strictly between 0° and 90°, got {shown}{tail}")
    return float(value)  # type: ignore[arg-type]
