"""Validators of input values: one implementation of each check, with one-line errors.

Every check raises :class:`models.exceptions.InputError` naming ``where`` (a field, an option
or a file and row: the caller's words) and saying what was wrong and how to fix it. Library
messages never name CLI flags: the CLI maps a field to its option.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Sequence

import numpy as np

from spraybench.models.exceptions import InputError, LimitWarning, UnitWarning
from spraybench.models.tolerances import (
    JOINT_LIMIT_TOL,
    POSE_ROTATION_TOL,
    RADIANS_AS_DEGREES_TOL,
    UNIT_VECTOR_TOL,
)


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


# ---- joint vectors, open intervals and cone half-angles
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


# ---- arrays given to the Robot API, and likely unit mistakes (issue 12, items 8 and 11) ----
# Errors name the argument, the expected shape and what was given; warnings are one line of
# the family :class:`models.exceptions.SprayBenchWarning`, attributed to the caller.


def real_array(value: object, where: str) -> np.ndarray:
    """``value`` as a float array (no copy if it is one), or one line saying why not.

    Raises:
        InputError: complex numbers, or values that are not numbers.
    """
    if np.iscomplexobj(value):  # type: ignore[arg-type]
        raise InputError(where, "must be real numbers, got complex values")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise InputError(where, f"must be numbers, got {shown}") from None


def all_finite(a: np.ndarray, where: str) -> None:
    """Raise naming the first NaN or inf of ``a`` and its index.

    Raises:
        InputError: ``a`` has a value that is not finite.
    """
    if not np.isfinite(a).all():
        idx = np.argwhere(~np.isfinite(a))[0]
        raise InputError(where, f"must be finite, got {a[tuple(idx)]} at "
                                f"[{', '.join(str(int(i)) for i in idx)}]")


def vector_batch(value: object, where: str, size: int) -> np.ndarray:
    """One vector of ``size`` finite numbers, shape (size,), or a batch (N, size), N >= 1.

    Args:
        value: an array or a nested sequence.
        where: the method and argument, e.g. ``"Robot.fk: q"``.
        size: the vector length (6 for a joint state, 3 for a force).

    Returns:
        The values as a float array (the input itself if it was one).

    Raises:
        InputError: wrong shape, an empty batch, or a value that is not a finite number.
    """
    a = real_array(value, where)
    if a.ndim not in (1, 2) or a.shape[-1] != size:
        raise InputError(where, f"must have shape ({size},) or (N, {size}), got shape {a.shape}")
    if a.ndim == 2 and a.shape[0] == 0:
        raise InputError(where, f"must have shape ({size},) or (N, {size}) with N >= 1, "
                                f"got shape {a.shape}")
    all_finite(a, where)
    return a


def batch_size(arrays: dict[str, np.ndarray], where: str, *, ndim: int = 2) -> int | None:
    """The common batch size N of the arrays that are batches (``ndim`` dimensions).

    Arrays with fewer dimensions are single items, broadcast to the batch.

    Returns:
        N, or ``None`` when no array is a batch.

    Raises:
        InputError: two batches differ in size.
    """
    sizes = {k: a.shape[0] for k, a in arrays.items() if a.ndim == ndim}
    if len(set(sizes.values())) > 1:
        raise InputError(where, "batch sizes differ: " + ", ".join(
            f"{k} has {n} states" for k, n in sizes.items()) + "; give equal batches, or one "
            "item to use for every state")
    return next(iter(sizes.values()), None)


_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def pose_matrix(value: object, where: str, tol: float = POSE_ROTATION_TOL) -> np.ndarray:
    """A rigid transform (4, 4), or a batch (N, 4, 4), N >= 1, of them.

    Each pose must be finite, have the bottom row ``[0 0 0 1]`` and a proper rotation part
    (``|RᵀR − I| <= tol`` entrywise and ``det R > 0``).

    Returns:
        The poses as a float array (the input itself if it was one).

    Raises:
        InputError: wrong shape, a value that is not finite, or a pose that is not a rigid
            transform (a batch names the first bad pose, ``where[k]``).
    """
    a = real_array(value, where)
    if a.ndim not in (2, 3) or a.shape[-2:] != (4, 4):
        raise InputError(where, f"must have shape (4, 4) or (N, 4, 4), got shape {a.shape}")
    if a.size == 0:
        raise InputError(where, f"must have shape (4, 4) or (N, 4, 4) with N >= 1, "
                                f"got shape {a.shape}")
    all_finite(a, where)
    T = a.reshape(-1, 4, 4)
    bottom = np.abs(T[:, 3, :] - _BOTTOM_ROW).max(axis=1)
    t, b, n = np.ascontiguousarray(T[:, :3, :3].transpose(2, 1, 0))  # columns, each (3, N)
    ortho = np.maximum.reduce([np.abs(np.einsum("in,in->n", u, v) - (1.0 if u is v else 0.0))
                               for u, v in ((t, t), (b, b), (n, n), (t, b), (t, n), (b, n))])
    det = (n[0] * (t[1] * b[2] - t[2] * b[1]) + n[1] * (t[2] * b[0] - t[0] * b[2])
           + n[2] * (t[0] * b[1] - t[1] * b[0]))  # t x b . n
    bad = (bottom > tol) | (ortho > tol) | (det <= 0.0)
    if not bad.any():
        return a
    k = int(np.argmax(bad))
    at = f"{where}[{k}]" if a.ndim == 3 else where
    if bottom[k] > tol:
        row = " ".join(f"{x:g}" for x in T[k, 3])
        raise InputError(at, f"the bottom row must be [0 0 0 1], got [{row}]")
    if ortho[k] > tol:
        raise InputError(at, f"the rotation part must be orthonormal (|R^T R - I| = "
                             f"{ortho[k]:.2g} > {tol:g}); give its columns t, b, n as unit "
                             "vectors at right angles")
    raise InputError(at, f"the rotation part must be a proper rotation (det R = {det[k]:.3g}); "
                         "it is a reflection: make the frame right-handed, b = n x t")


def _warn(category: type[Warning], text: str, stacklevel: int) -> None:
    warnings.warn(category(text), stacklevel=stacklevel + 2)


def _radian_match(value: float, radian_range: tuple[float, float] | None) -> float | None:
    """The angle in degrees that ``value`` is when read as radians, if it looks like one."""
    for deg in (45.0, 90.0, 135.0, 180.0, -45.0, -90.0, -135.0, -180.0):
        if abs(value - math.radians(deg)) <= RADIANS_AS_DEGREES_TOL:
            return deg
    if radian_range is not None and radian_range[0] < value < radian_range[1]:
        return math.degrees(value)
    return None


def degrees_not_radians(value: float | Sequence[float], where: str, *,
                        radian_range: tuple[float, float] | None = None,
                        stacklevel: int = 1) -> None:
    """Warn when an angle (or angles) given in degrees is plausible only in radians.

    The rule: a value within :data:`models.tolerances.RADIANS_AS_DEGREES_TOL` of the radian
    value of ±45°, ±90°, ±135° or ±180° (e.g. ``1.5708``), or one strictly inside
    ``radian_range``, the values valid only as radians (a cone half-angle below π/2 "deg").
    A sequence warns once, if any value matches.

    Args:
        value: the angle(s) as given [deg].
        where: the field or option, e.g. ``"my.toml: link[1].alpha_deg"``.
        radian_range: open interval of values that are plausible only as radians.
        stacklevel: as for :func:`warnings.warn`, counted from the caller.
    """
    values = [float(v) for v in (value if isinstance(value, Sequence) else [value])]
    matches = [_radian_match(v, radian_range) for v in values]
    if all(m is None for m in matches):
        return
    if isinstance(value, Sequence):
        given = "[" + ", ".join(f"{v:g}" for v in values) + "]"
        meant = "[" + ", ".join(f"{math.degrees(v):.4g}" for v in values) + "]"
    else:
        given, meant = f"{values[0]:g}", f"{math.degrees(values[0]):.4g}"
    _warn(UnitWarning, f"{where} = {given} deg looks like radians ({given} rad = {meant} deg); "
                       "the value is read in degrees", stacklevel)


def plausible_magnitude(value: float, where: str, *, bound: float, unit: str, mistake: str,
                        factor: float, small_unit: str, stacklevel: int = 1) -> None:
    """Warn when ``|value| > bound``: a value plausible only in a unit ``factor`` times smaller.

    Args:
        value: the value as given [``unit``].
        where: the field, e.g. ``"my.toml: link[2].a"``.
        bound: the largest plausible magnitude [``unit``].
        unit: the unit of the field, e.g. ``"m"``.
        mistake: the likely mistake, e.g. ``"millimetres given as metres"``.
        factor: how many ``small_unit`` make one ``unit`` (1000 for mm in m).
        small_unit: the unit likely given, e.g. ``"mm"``.
        stacklevel: as for :func:`warnings.warn`, counted from the caller.
    """
    if abs(value) > bound:
        _warn(UnitWarning, f"{where} = {value:g} {unit} is over {bound:g} {unit}: {mistake}? "
                           f"({value:g} {small_unit} = {value / factor:g} {unit})", stacklevel)


def within_joint_limits(q: np.ndarray, limits: np.ndarray, where: str, *,
                        stacklevel: int = 1) -> None:
    """Warn once when a joint value of ``q`` (one state or a batch) is outside ``limits``.

    A value beyond 2π in magnitude is read as degrees given as radians
    (:class:`models.exceptions.UnitWarning`); any other value outside its limits by more
    than :data:`models.tolerances.JOINT_LIMIT_TOL` is a
    :class:`models.exceptions.LimitWarning`. The message names the first offending joint and,
    for a batch, how many states are outside.

    Args:
        q: joint values (6,) or (N, 6) [rad], already checked finite.
        limits: (6, 2) lower and upper limits [rad].
        where: the method and argument, e.g. ``"Robot.fk: q"``.
        stacklevel: as for :func:`warnings.warn`, counted from the caller.
    """
    qb = np.atleast_2d(q)
    out = (qb < limits[:, 0] - JOINT_LIMIT_TOL) | (qb > limits[:, 1] + JOINT_LIMIT_TOL)
    if not out.any():
        return
    huge = np.abs(qb) > 2.0 * math.pi
    row, j = (int(i) for i in np.argwhere(huge if huge.any() else out)[0])
    x = float(qb[row, j])
    at = f" (state {row})" if np.ndim(q) == 2 else ""
    count = (f"; {int(out.any(axis=1).sum())} of {qb.shape[0]} states are outside"
             if np.ndim(q) == 2 else "")
    if huge.any():
        _warn(UnitWarning, f"{where}: joint {j + 1} = {x:g} rad{at} is beyond 2π: degrees "
                           f"given as radians? the angles are read in radians ({x:g} deg = "
                           f"{math.radians(x):.4g} rad){count}", stacklevel)
        return
    lo, hi = np.degrees(limits[j])
    _warn(LimitWarning, f"{where}: joint {j + 1} = {math.degrees(x):.4g} deg{at} is outside its "
                        f"limits [{lo:g}, {hi:g}] deg{count}", stacklevel)


# ---- sizes of sampled and batched requests (issue 12, item 1) ----
# A request's size is checked before anything is allocated: count × bytes per sample against
# one memory budget, SPRAYBENCH_MAX_SAMPLES simulator steps (the user can raise or lower it).

#: The environment variable holding the cap, in simulator steps.
MAX_SAMPLES_ENV = "SPRAYBENCH_MAX_SAMPLES"
#: The default cap: 300000 simulator steps, about 0.92 GB (5 minutes at 1 kHz).
DEFAULT_MAX_SAMPLES = 300_000
#: Peak memory of one closed-loop step of :meth:`ocp.control.simulate.Simulator.run` and
#: its metrics [bytes], the unit of the budget: an upper bound of the tracemalloc peak per
#: step measured on the helix with 1e4 and 1e5 steps (2.2 kB per step for the every-step
#: policy, 2.9 kB for period and strata, the fixed part included).
SIM_STEP_BYTES = 3072


def sample_budget(count: float, where: str, *, per_sample_bytes: float = SIM_STEP_BYTES,
                  what: str = "samples", hint: str = "") -> int:
    """Refuse a request of ``count`` samples whose arrays would exceed the memory budget.

    The budget is ``SPRAYBENCH_MAX_SAMPLES`` (default :data:`DEFAULT_MAX_SAMPLES`) times
    :data:`SIM_STEP_BYTES` bytes, about 0.92 GB by default; a kind of sample ``per_sample_bytes``
    large may have ``budget / per_sample_bytes`` of them. Call it where the count is known
    and nothing is allocated yet.

    Args:
        count: the number of samples the request needs (a float: it may be huge or inf).
        where: the field that sets the count, e.g. ``"rate_hz"``.
        per_sample_bytes: an upper bound of the peak memory per sample [bytes].
        what: what is counted, e.g. ``"controller steps"``.
        hint: how to shrink the request, e.g. ``"lower the rate or shorten the run"``.

    Returns:
        ``count`` rounded up to an integer.

    Raises:
        InputError: the request is over the budget (names ``where``, the estimate and the
            cap), or ``SPRAYBENCH_MAX_SAMPLES`` is not an integer >= 1.
    """
    text = os.environ.get(MAX_SAMPLES_ENV, "").strip()
    try:
        cap_steps = int(float(text)) if text else DEFAULT_MAX_SAMPLES
    except ValueError:
        cap_steps = 0
    if cap_steps < 1:
        raise InputError(MAX_SAMPLES_ENV, f"must be an integer >= 1, got {text!r}")
    budget = cap_steps * SIM_STEP_BYTES
    cap = max(1, int(budget // per_sample_bytes))
    c = float(count)
    if math.isfinite(c) and c <= cap:
        return max(0, math.ceil(c))
    need = f"about {c * per_sample_bytes / 1e9:.3g} GB" if math.isfinite(c) else "unbounded memory"
    tail = f"; {hint}" if hint else ""
    raise InputError(where, f"{c:.3g} {what} would need {need}; the cap is {cap} {what} "
                            f"(about {cap * per_sample_bytes / 1e9:.2g} GB, set by "
                            f"{MAX_SAMPLES_ENV}={cap_steps}){tail}")


#: Peak memory per sample of :func:`models.paths.path_trajectory.path_trajectory` with its
#: info and of a teach-in's samples [bytes] (a teach-in adds 16 B per knot): an upper bound
#: of the tracemalloc peak measured with 1e4 and 1e5 samples (1.2 kB path, 1.1 kB teach-in).
PATH_SAMPLE_BYTES = 1536
#: Memory per cell of a plate's samples and of the film on it [bytes], an upper bound of the
#: measured peak of :meth:`models.parts.plate.RectangularPlate.samples` (166 B per cell).
PLATE_CELL_BYTES = 512
#: Memory per gun-history sample of the deposition (film and ray budget) [bytes], an upper
#: bound of the measured growth of the peak with the samples (about 600 B per sample).
GUN_SAMPLE_BYTES = 1024
#: Peak memory per interval of a robot OCP (the transfer, the painting OCP): NLP, derivatives
#: and the solver's factorisation [bytes]; an estimate (not measured): about 900 intervals.
OCP_INTERVAL_BYTES = 1_000_000
#: Peak memory per interval of the minimum-energy law's numeric OCP (two states) [bytes].
LAW_INTERVAL_BYTES = 16384
#: Memory per RK4 sub-step unrolled in the simulator's step function [bytes]: the symbolic
#: graph grows by 0.5 MB per sub-step (measured RSS, 1 to 32 sub-steps); the rest is an
#: allowance for generating and compiling its C code (about 110 sub-steps by default).
SUBSTEP_BYTES = 8_000_000
#: Peak memory per node of the infinite raster's period quadrature [bytes]
#: (:func:`models.paint.overlap.raster_cv`; 57 B measured with 1e5 and 1e6 nodes).
QUADRATURE_NODE_BYTES = 64
