"""A gun-pose history: what the deposition model needs from a trajectory.

Any source of motion (the ideal raster of :mod:`models.paint.raster`, the reference path, a
closed-loop simulation or an OCP solution) is reduced to samples of

* ``times`` (M,) [s], non-decreasing;
* ``nozzle_positions`` (M, 3) [m], in one fixed frame (the surface's frame);
* ``axes`` (M, 3), unit gun axes pointing from the nozzle towards the surface
  (the robot's hand normal ``n`` = z6 column of the nozzle frame);
* optionally ``pattern_axes`` (M, 3), unit vectors ⊥ the axes along the pattern's major
  axis (needed only for an elliptical pattern; for the seed's hand frame ``[t b n P]``
  this is usually ``b``, across the stroke);
* optionally ``trigger`` (M,) in [0, 1], the fraction of the nominal flow (1 = spraying).

Time integration is the trapezoid rule of ``trigger(t)·rate(t)`` with both linearly
interpolated between samples. A repeated time stamp is a zero-length interval: use it to
switch the trigger exactly at an instant (as :func:`models.paint.raster.raster_history` does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.frozen import freeze
from spraybench.models.tolerances import SAMPLED_UNIT_TOL, SLERP_SMALL_ANGLE_RAD


def _as_array(name: str, value: np.ndarray, shape_tail: tuple[int, ...]) -> np.ndarray:
    arr = np.array(value, dtype=float, copy=True)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(M" + "".join(f", {s}" for s in shape_tail) + ")"
        raise InputError(f"gun history {name}", f"must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr.reshape(len(arr), -1)).any(axis=1))[0, 0])
        raise InputError(f"gun history {name}", f"sample {bad} is not finite; drop or repair it")
    return arr


@dataclass(frozen=True, eq=False)
class GunHistory:
    """Sampled gun poses over time (validated and frozen; arrays are read-only copies).

    Attributes:
        times: sample times (M,) [s], non-decreasing, M >= 2.
        nozzle_positions: nozzle positions (M, 3) [m].
        axes: unit gun axes (M, 3), pointing at the surface.
        pattern_axes: unit pattern major axes (M, 3) ⊥ ``axes``, or ``None``.
        trigger: flow fraction (M,) in [0, 1], or ``None`` for always on.

    Raises:
        InputError: wrong shapes, non-finite values, times going back, non-unit axes, or
            pattern axes not perpendicular to the gun axes.
    """

    times: np.ndarray
    nozzle_positions: np.ndarray
    axes: np.ndarray
    pattern_axes: np.ndarray | None = None
    trigger: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = _as_array("times", self.times, ())
        if len(t) < 2:
            raise InputError("gun history times", f"needs at least 2 samples, got {len(t)}")
        dt = np.diff(t)
        if np.any(dt < 0.0):
            k = int(np.argmax(dt < 0.0)) + 1
            raise InputError("gun history times",
                             f"go back by {-dt[k - 1]:.3g} s at sample {k}; sort them by time")
        m = len(t)
        p = _as_array("nozzle_positions", self.nozzle_positions, (3,))
        a = _as_array("axes", self.axes, (3,))
        for name, arr in (("nozzle_positions", p), ("axes", a)):
            if len(arr) != m:
                raise InputError(f"gun history {name}", f"has {len(arr)} samples, times has {m}")
        norm = np.linalg.norm(a, axis=1)
        if np.any(np.abs(norm - 1.0) > SAMPLED_UNIT_TOL):
            k = int(np.argmax(np.abs(norm - 1.0)))
            raise InputError("gun history axes",
                             f"sample {k} has length {norm[k]:.9g}, not 1; normalise the axes")
        a /= norm[:, None]
        e1: np.ndarray | None = None
        if self.pattern_axes is not None:
            e1 = _as_array("pattern_axes", self.pattern_axes, (3,))
            if len(e1) != m:
                raise InputError("gun history pattern_axes",
                                 f"has {len(e1)} samples, times has {m}")
            dots = np.einsum("ij,ij->i", e1, a)
            n1 = np.linalg.norm(e1, axis=1)
            bad = (np.abs(n1 - 1.0) > SAMPLED_UNIT_TOL) | (np.abs(dots) > SAMPLED_UNIT_TOL)
            if np.any(bad):
                k = int(np.argmax(bad))
                raise InputError("gun history pattern_axes",
                                 f"sample {k} is not a unit vector ⊥ the gun axis "
                                 f"(|e1| = {n1[k]:.6g}, e1·a = {dots[k]:.3g})")
            e1 = e1 - dots[:, None] * a
            e1 /= np.linalg.norm(e1, axis=1)[:, None]
        trig = None
        if self.trigger is not None:
            trig = _as_array("trigger", self.trigger, ())
            if len(trig) != m:
                raise InputError("gun history trigger", f"has {len(trig)} samples, times has {m}")
            if np.any((trig < 0.0) | (trig > 1.0)):
                raise InputError("gun history trigger", "must lie in [0, 1] (fraction of the "
                                 "nominal flow)")
        freeze(self, times=t, nozzle_positions=p, axes=a, pattern_axes=e1, trigger=trig)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_nozzle_frames(cls, times: np.ndarray, frames: np.ndarray, *,
                           pattern_column: int | None = 1,
                           trigger: np.ndarray | None = None) -> GunHistory:
        """Build a history from nozzle frames, e.g. ``Robot.fk_nozzle(q)`` of a joint history.

        Args:
            times: sample times (M,) [s].
            frames: homogeneous nozzle frames (M, 4, 4) in the surface's frame; column 2
                (z, the hand normal n) is the gun axis and column 3 the nozzle position.
            pattern_column: which rotation column is the pattern's major axis (0 = t, the
                stroke tangent; 1 = b, across the stroke), or ``None`` for no pattern axes.
            trigger: optional flow fraction (M,) in [0, 1].

        Returns:
            The history.
        """
        T = np.asarray(frames, dtype=float)
        if T.ndim != 3 or T.shape[1:] != (4, 4):
            raise InputError("gun history frames", f"must have shape (M, 4, 4), got {T.shape}")
        e1 = None if pattern_column is None else T[:, :3, pattern_column]
        return cls(times=times, nozzle_positions=T[:, :3, 3], axes=T[:, :3, 2],
                   pattern_axes=e1, trigger=trigger)

    # ------------------------------------------------------------------ queries
    @property
    def n_samples(self) -> int:
        """Number of samples M."""
        return len(self.times)

    @property
    def duration(self) -> float:
        """Time span of the history [s]."""
        return float(self.times[-1] - self.times[0])

    def flow_fraction(self) -> np.ndarray:
        """Trigger per sample (M,), ones when the history has no trigger."""
        return np.ones(self.n_samples) if self.trigger is None else np.asarray(self.trigger)

    def time_weights(self) -> np.ndarray:
        """Trapezoid weights times the trigger (M,) [s]: ``∫ g dt ≈ Σ w_i g_i``."""
        dt = np.diff(self.times)
        w = np.zeros(self.n_samples)
        w[:-1] += 0.5 * dt
        w[1:] += 0.5 * dt
        return w * self.flow_fraction()

    def spray_time(self) -> float:
        """Time integral of the trigger [s]: emitted volume = flow rate × this."""
        return float(self.time_weights().sum())

    def max_step(self, reach: float) -> float:
        """Largest per-interval motion of the spray footprint [m].

        Args:
            reach: lever arm converting axis rotation into footprint motion [m] (the
                standoff).

        Returns:
            ``max_i |Δp_i| + reach·∠(a_i, a_i+1)`` over intervals of non-zero length.
        """
        return float(self._steps(reach).max(initial=0.0))

    def _steps(self, reach: float) -> np.ndarray:
        dp = np.linalg.norm(np.diff(self.nozzle_positions, axis=0), axis=1)
        cosang = np.clip(np.einsum("ij,ij->i", self.axes[:-1], self.axes[1:]), -1.0, 1.0)
        step = dp + reach * np.arccos(cosang)
        if self.pattern_axes is not None:
            c = np.clip(np.einsum("ij,ij->i", self.pattern_axes[:-1], self.pattern_axes[1:]),
                        -1.0, 1.0)
            step = np.maximum(step, reach * np.arccos(c))
        return np.where(np.diff(self.times) > 0.0, step, 0.0)

    # ------------------------------------------------------------------ resampling
    def resampled(self, max_step: float, *, reach: float) -> GunHistory:
        """Subdivide intervals so the footprint moves at most ``max_step`` per interval.

        Positions and the trigger are interpolated linearly, axes by spherical linear
        interpolation (constant angular rate), pattern axes likewise and then
        re-orthogonalised. Zero-length intervals (trigger switches) are kept as they are.

        Args:
            max_step: largest allowed footprint motion per interval [m], > 0.
            reach: lever arm of the axis rotation [m] (the standoff).

        Returns:
            A new history (``self`` if no interval needs splitting).
        """
        if not (math.isfinite(max_step) and max_step > 0.0):
            raise InputError("gun history resampling", f"max_step must be > 0, got {max_step}")
        n_sub = np.maximum(1, np.ceil(self._steps(reach) / max_step).astype(int))
        if np.all(n_sub == 1):
            return self
        idx = np.repeat(np.arange(len(n_sub)), n_sub)
        start = np.concatenate(([0], np.cumsum(n_sub)[:-1]))
        frac = (np.arange(len(idx)) - np.repeat(start, n_sub)) / np.repeat(n_sub, n_sub)
        idx = np.append(idx, len(n_sub) - 1)
        frac = np.append(frac, 1.0)

        def lerp(x: np.ndarray) -> np.ndarray:
            f = frac.reshape((-1,) + (1,) * (x.ndim - 1))
            return (1.0 - f) * x[idx] + f * x[idx + 1]

        def slerp(x: np.ndarray) -> np.ndarray:
            x0, x1 = x[idx], x[idx + 1]
            ang = np.arccos(np.clip(np.einsum("ij,ij->i", x0, x1), -1.0, 1.0))
            small = ang < SLERP_SMALL_ANGLE_RAD
            s = np.where(small, 1.0, np.sin(ang))
            c0 = np.where(small, 1.0 - frac, np.sin((1.0 - frac) * ang) / s)
            c1 = np.where(small, frac, np.sin(frac * ang) / s)
            y = c0[:, None] * x0 + c1[:, None] * x1
            return np.asarray(y / np.linalg.norm(y, axis=1)[:, None])

        axes = slerp(self.axes)
        e1 = None
        if self.pattern_axes is not None:
            e1 = slerp(self.pattern_axes)
            e1 = e1 - np.einsum("ij,ij->i", e1, axes)[:, None] * axes
            e1 /= np.linalg.norm(e1, axis=1)[:, None]
        trig = None if self.trigger is None else lerp(self.trigger)
        return GunHistory(times=lerp(self.times), nozzle_positions=lerp(self.nozzle_positions),
                          axes=axes, pattern_axes=e1, trigger=trig)


def concatenate(histories: list[GunHistory]) -> GunHistory:
    """Join histories end to end (each must start at or after the previous one's end).

    Args:
        histories: the pieces, in time order; all with or all without pattern axes.

    Returns:
        One history; missing triggers count as always on.
    """
    if not histories:
        raise InputError("gun history concatenate", "needs at least one history")
    with_e1 = {h.pattern_axes is not None for h in histories}
    if len(with_e1) != 1:
        raise InputError("gun history concatenate",
                         "give pattern axes for all pieces or for none")
    e1 = (np.concatenate([np.asarray(h.pattern_axes) for h in histories])
          if with_e1.pop() else None)
    return GunHistory(
        times=np.concatenate([h.times for h in histories]),
        nozzle_positions=np.concatenate([h.nozzle_positions for h in histories]),
        axes=np.concatenate([h.axes for h in histories]),
        pattern_axes=e1,
        trigger=np.concatenate([h.flow_fraction() for h in histories]),
    )
