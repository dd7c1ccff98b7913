"""Interpolation of knot values in time: overlapped cubics (seed 5.17–5.18) and a C2 cubic spline.

Both interpolate values ``y_j`` (one column per joint) at increasing times ``t_j`` and evaluate
the function with its first three time derivatives, vectorised.

**Overlapped cubics** (:class:`OverlappedCubics`). The seed fits one cubic ``C_k`` to each four
consecutive knots ``k … k+3`` (5.17–5.18) and shifts by one knot, but does not say how
successive cubics are joined; chaining them is only C0 (erratum 8). The rule used here:

1. ``C_k`` is the cubic through knots ``k, k+1, k+2, k+3``, ``k = 0 … n−4`` (the same cubic as
   (5.18), computed in the scaled variable ``x = (t − t_k)/(t_{k+3} − t_k)`` so that the 4 × 4
   Vandermonde system stays well conditioned).
2. Each knot ``j`` owns the **knot cubic** ``K_j = ½ (C_{j−2} + C_{j−1})`` with the indices
   clipped to ``[0, n−4]`` (duplicates counted once). The two cubics overlap in three knots,
   as the seed intends for C2, and both pass through ``j−1, j, j+1``; so ``K_j`` does too, and
   it is symmetric about knot ``j``.
3. On the knot interval ``[t_j, t_{j+1}]`` with ``σ = (t − t_j)/(t_{j+1} − t_j)``::

       q(t) = (1 − w(σ)) K_j(t) + w(σ) K_{j+1}(t),   w(σ) = 10σ³ − 15σ⁴ + 6σ⁵

   (erratum 8). ``w`` has ``w(0) = 0``, ``w(1) = 1`` and vanishing first and second
   derivatives at both ends, so at ``t_j`` the function equals ``K_j`` with its first two
   derivatives from either side: the result is **C2**, and it passes through every knot. In
   exact arithmetic the jumps at the junctions are zero; in floating point they are round-off
   (``w(1) = 1``, ``w'(1) = w''(1) = 0`` exactly). It is even **C3**: ``K_j`` and ``K_{j+1}``
   both pass through knots ``j`` and ``j+1``, so ``D = K_{j+1} − K_j`` vanishes at both ends
   of the interval and the ``w''' D`` term of the third derivative drops out there.

   Interior intervals thus blend all three cubics that cover them,
   ``q = ½(1 − w) C_{j−2} + ½ C_{j−1} + ½ w C_j``: the cubic for which the interval is the
   middle one always has weight ½. The scheme is local (knot ``i`` enters ``C_{i−3} … C_i``,
   hence ``K_{i−2} … K_{i+2}``, hence only the three intervals on either side of it) and
   symmetric under time reversal.
4. **Ends.** Only ``C_0`` covers the first interval and only ``C_{n−4}`` the last: there
   ``K_0 = K_1 = C_0`` and ``K_{n−2} = K_{n−1} = C_{n−4}``, so the first and last intervals are
   exactly those cubics. The velocity at the ends is the cubic's, not zero: the seed's robot
   likewise starts moving at speed (ch. 8). With 2 or 3 knots the result is the line or the
   parabola through them.

The alternative **forward** variant (``K_j = C_{j−1}``, i.e. blending the cubic for which the
interval is the middle one with the next cubic, for which it is the first) is kept for the
comparison in the paths study.

**C2 cubic spline** (:class:`CubicSplineC2`): the interpolating cubic spline with continuous
second derivatives, by the moment equations (a dense linear solve), with not-a-knot ends (the
third derivative is continuous at the second and the second-to-last knot) or natural ends
(zero second derivative). It is global: moving one knot changes every interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from spraybench.models.exceptions import InputError

Variant = Literal["symmetric", "forward"]


def _check_knots(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if t.ndim != 1 or t.size < 2 or y.shape[0] != t.size:
        raise InputError("interpolation knots", f"need at least 2 times and matching values, "
                                                f"got t {t.shape} and y {y.shape}")
    if not np.all(np.diff(t) > 0):
        raise InputError("interpolation knots", "knot times must be strictly increasing")
    return t, y


def blend_weight(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``w(σ) = 10σ³ − 15σ⁴ + 6σ⁵`` and its first three derivatives in σ (erratum 8)."""
    s2 = s * s
    return (s2 * s * (10.0 - 15.0 * s + 6.0 * s2), 30.0 * s2 * (1.0 - s) ** 2,
            60.0 * s * (1.0 - 3.0 * s + 2.0 * s2), 60.0 - 360.0 * s + 360.0 * s2)


@dataclass(frozen=True)
class _Cubics:
    """Cubics in scaled variables: ``p(t) = Σ c_i x^i``, ``x = (t − origin)/scale``."""

    coef: np.ndarray  # (K, 4, m)
    origin: np.ndarray  # (K,)
    scale: np.ndarray  # (K,)

    def derivatives(self, k: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Values and 3 time derivatives of cubic ``k[i]`` at ``t[i]``: (4, N, m)."""
        h = self.scale[k][:, None]
        x = (t - self.origin[k])[:, None] / h
        c = self.coef[k]
        c0, c1, c2, c3 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        p = c0 + x * (c1 + x * (c2 + x * c3))
        d1 = (c1 + x * (2.0 * c2 + 3.0 * x * c3)) / h
        d2 = (2.0 * c2 + 6.0 * x * c3) / (h * h)
        d3 = 6.0 * c3 / (h * h * h)
        return np.stack([p, d1, d2, np.broadcast_to(d3, p.shape)])


def _fit_cubics(t: np.ndarray, y: np.ndarray) -> _Cubics:
    """``C_k`` through knots ``k … k+deg`` (deg = min(3, n − 1)) — (5.18) in scaled variables."""
    n = t.size
    deg = min(3, n - 1)
    K = n - deg
    idx = np.arange(K)[:, None] + np.arange(deg + 1)[None, :]
    origin = t[idx[:, 0]]
    scale = t[idx[:, -1]] - origin
    x = (t[idx] - origin[:, None]) / scale[:, None]  # (K, deg+1) in [0, 1]
    V = x[:, :, None] ** np.arange(deg + 1)[None, None, :]
    c = np.linalg.solve(V, y[idx])  # (K, deg+1, m)
    coef = np.zeros((K, 4, y.shape[1]))
    coef[:, : deg + 1] = c
    return _Cubics(coef, origin, scale)


class PiecewiseInterpolant:
    """Common evaluation API of the two schemes.

    Attributes:
        t: knot times (n,) [s].
        y: knot values (n, m).
    """

    t: np.ndarray
    y: np.ndarray

    def _interval(self, tt: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.t.size - 2)

    def _on_interval(self, tt: np.ndarray, j: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def derivatives(self, t: np.ndarray) -> np.ndarray:
        """Value and first three time derivatives at times ``t`` (clipped to the knot range).

        Returns:
            (4, N, m): position, velocity, acceleration, jerk.
        """
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        return self._on_interval(tt, self._interval(tt))

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Values at times ``t``, (N, m)."""
        return self.derivatives(t)[0]

    def junction_jumps(self) -> np.ndarray:
        """Largest jump over the interior knots and all columns, per derivative order 0…3.

        Each interior knot is evaluated from the interval on its left (at its right end) and
        from the interval on its right (at its left end).

        Returns:
            (4,): max |left − right| of position, velocity, acceleration and jerk (zeros for
            fewer than three knots).
        """
        if self.t.size < 3:
            return np.zeros(4)
        inner = np.arange(1, self.t.size - 1)
        tk = self.t[inner]
        left = self._on_interval(tk, inner - 1)
        right = self._on_interval(tk, inner)
        return np.abs(left - right).max(axis=(1, 2))


class OverlappedCubics(PiecewiseInterpolant):
    """Overlapped cubics joined by the quintic blend (see the module docstring).

    Args:
        t: knot times (n,) [s], strictly increasing, n >= 2.
        y: values (n,) or (n, m).
        variant: ``"symmetric"`` (default, ``K_j = ½(C_{j−2} + C_{j−1})``) or ``"forward"``
            (``K_j = C_{j−1}``).
    """

    def __init__(self, t: np.ndarray, y: np.ndarray, variant: Variant = "symmetric") -> None:
        self.t, self.y = _check_knots(t, y)
        if variant not in ("symmetric", "forward"):
            raise InputError("overlapped cubics", f"variant must be 'symmetric' or 'forward', "
                                                  f"got {variant!r}")
        self.variant = variant
        self.cubics = _fit_cubics(self.t, self.y)
        n, K = self.t.size, self.cubics.origin.size
        j = np.arange(n)
        if variant == "symmetric":
            self.owner_a = np.clip(j - 2, 0, K - 1)
            self.owner_b = np.clip(j - 1, 0, K - 1)
        else:
            self.owner_a = np.clip(j - 1, 0, K - 1)
            self.owner_b = self.owner_a

    def _knot_cubic(self, j: np.ndarray, tt: np.ndarray) -> np.ndarray:
        a = self.cubics.derivatives(self.owner_a[j], tt)
        b = self.cubics.derivatives(self.owner_b[j], tt)
        return 0.5 * (a + b)

    def _on_interval(self, tt: np.ndarray, j: np.ndarray) -> np.ndarray:
        h = (self.t[j + 1] - self.t[j])[:, None]
        s = (tt - self.t[j])[:, None] / h
        w0, w1, w2, w3 = blend_weight(s)
        w = [w0, w1 / h, w2 / (h * h), w3 / (h * h * h)]
        A = self._knot_cubic(j, tt)
        D = self._knot_cubic(j + 1, tt) - A
        out = A.copy()
        binom = ((1,), (1, 1), (1, 2, 1), (1, 3, 3, 1))
        for m in range(4):
            for i in range(m + 1):
                out[m] = out[m] + binom[m][i] * w[i] * D[m - i]
        return out


class SwitchedCubics(OverlappedCubics):
    """The seed's overlapping cubics **without** a joining rule, for comparison (only C0).

    On the interval ``[t_j, t_{j+1}]`` the cubic ``C_{j−1}`` (clipped), for which the interval
    is the middle one, is used alone; at each knot the function switches to the next cubic.
    Both pass through the knot, so the result is continuous, but its slope and curvature jump
    (erratum 8).
    """

    def __init__(self, t: np.ndarray, y: np.ndarray) -> None:
        super().__init__(t, y, "forward")

    def _on_interval(self, tt: np.ndarray, j: np.ndarray) -> np.ndarray:
        return self.cubics.derivatives(self.owner_a[j], tt)


class CubicSplineC2(PiecewiseInterpolant):
    """Interpolating C2 cubic spline, own implementation (moment equations).

    Args:
        t: knot times (n,) [s], strictly increasing, n >= 2.
        y: values (n,) or (n, m).
        bc: ``"not-a-knot"`` (default) or ``"natural"``. With fewer than 4 knots the
            not-a-knot spline is the interpolating polynomial (as in SciPy).
    """

    def __init__(self, t: np.ndarray, y: np.ndarray,
                 bc: Literal["not-a-knot", "natural"] = "not-a-knot") -> None:
        self.t, self.y = _check_knots(t, y)
        if bc not in ("not-a-knot", "natural"):
            raise InputError("cubic spline", f"bc must be 'not-a-knot' or 'natural', got {bc!r}")
        self.bc = bc
        n = self.t.size
        h = np.diff(self.t)
        A = np.zeros((n, n))
        rhs = np.zeros((n, self.y.shape[1]))
        if n == 2 or (n == 3 and bc == "not-a-knot"):
            # the interpolating polynomial: moments from the divided differences
            if n == 2:
                self.M = np.zeros_like(self.y)
                return
            dd = ((self.y[2] - self.y[1]) / h[1] - (self.y[1] - self.y[0]) / h[0]) / (h[0] + h[1])
            self.M = np.tile(2.0 * dd, (3, 1))
            return
        for i in range(1, n - 1):
            A[i, i - 1], A[i, i], A[i, i + 1] = h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]
            rhs[i] = 6.0 * ((self.y[i + 1] - self.y[i]) / h[i]
                            - (self.y[i] - self.y[i - 1]) / h[i - 1])
        if bc == "natural":
            A[0, 0] = A[-1, -1] = 1.0
        else:  # third derivative continuous at knots 1 and n-2
            A[0, 0], A[0, 1], A[0, 2] = h[1], -(h[0] + h[1]), h[0]
            A[-1, -3], A[-1, -2], A[-1, -1] = h[-1], -(h[-2] + h[-1]), h[-2]
        self.M = np.linalg.solve(A, rhs)

    def _on_interval(self, tt: np.ndarray, j: np.ndarray) -> np.ndarray:
        h = (self.t[j + 1] - self.t[j])[:, None]
        a = (self.t[j + 1] - tt)[:, None]
        b = (tt - self.t[j])[:, None]
        M0, M1 = self.M[j], self.M[j + 1]
        c0 = self.y[j] / h - M0 * h / 6.0
        c1 = self.y[j + 1] / h - M1 * h / 6.0
        p = (M0 * a ** 3 + M1 * b ** 3) / (6.0 * h) + c0 * a + c1 * b
        d1 = (-M0 * a * a + M1 * b * b) / (2.0 * h) - c0 + c1
        d2 = (M0 * a + M1 * b) / h
        d3 = np.broadcast_to((M1 - M0) / h, p.shape)
        return np.stack([p, d1, d2, d3])


__all__ = ["CubicSplineC2", "OverlappedCubics", "PiecewiseInterpolant", "SwitchedCubics",
           "blend_weight"]
