"""Film growth rate at surface points for gun poses [m/s] (conservation per solid angle).

With ``u = x − p`` from the nozzle ``p`` to a surface point ``x`` (outward normal ``n``, towards
the gun), the gun axis ``a`` and the pattern axes ``e1``, ``e2 = a × e1``::

    q(x) = Q / (tan θ1·tan θ2·N_β) · f(s1, s2) · (−u·n) / (u·a)³,

``s1 = (u·e1)/((u·a)·tan θ1)``, ``s2 = (u·e2)/((u·a)·tan θ2)``, ``f`` the unit-peak pattern shape
(:func:`models.paint.gun.pattern_shape`) and ``N_β = B(½, β1+½)·B(½, β2)``. The derivation is in
``docs/spray-gun.md``.
"""

from __future__ import annotations

import math

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun, _power, pattern_shape


def _dot_rows(M: np.ndarray, V: np.ndarray) -> np.ndarray:
    """``M @ V.T`` for 3-vectors without BLAS (faster for an inner dimension of 3)."""
    out: np.ndarray = M[:, 0:1] * V[:, 0]
    out += M[:, 1:2] * V[:, 1]
    out += M[:, 2:3] * V[:, 2]
    return out


def rate_matrix(gun: SprayGun, points: np.ndarray, normals: np.ndarray, nozzles: np.ndarray,
                axes: np.ndarray, pattern_axes: np.ndarray | None = None) -> np.ndarray:
    """Film growth rate at many surface points for many gun poses [m/s].

    Implements ``q = Q/(tan θ1 tan θ2 N_β) · f(s1, s2) · (−u·n)/(u·a)³`` (module docstring)
    with (points × poses) arrays only: no (points × poses × 3) temporary is formed. A point
    receives paint only if it lies inside the cone (``u·a > 0``, ``f > 0``) and faces the gun
    (``u·n < 0``).

    Args:
        gun: the gun.
        points: surface points (N, 3) [m].
        normals: unit outward normals (N, 3), pointing towards the painted side.
        nozzles: nozzle positions (K, 3) [m].
        axes: unit gun axes (K, 3), pointing from the nozzle towards the surface.
        pattern_axes: unit pattern axes e1 (K, 3), ⊥ the axes; needed only when the pattern
            is elliptical.

    Returns:
        Rates (N, K) [m/s].

    Raises:
        InputError: an elliptical pattern without pattern axes.
    """
    X = np.asarray(points, dtype=float)
    Nrm = np.asarray(normals, dtype=float)
    P = np.atleast_2d(np.asarray(nozzles, dtype=float))
    A = np.atleast_2d(np.asarray(axes, dtype=float))
    if gun.is_elliptical and pattern_axes is None:
        raise InputError("deposition", "the gun's pattern is elliptical: pass pattern axes "
                         "(the major-axis direction of every pose)")
    # Shift to a local origin so |x|² − 2x·p + |p|² does not cancel catastrophically.
    origin = X.mean(axis=0) if len(X) else np.zeros(3)
    X = X - origin
    P = P - origin
    t1 = math.tan(gun.half_angle)
    t2 = math.tan(gun.half_angle2)
    ua = _dot_rows(X, A)
    ua -= np.einsum("ij,ij->i", P, A)
    # ``g`` becomes the pattern's base (1 − ρ²) in the circular case, f in general.
    if gun.is_elliptical:
        E1 = np.atleast_2d(np.asarray(pattern_axes, dtype=float))
        E2 = np.cross(A, E1)
        lit = ua > 0.0
        ua_safe = np.where(lit, ua, 1.0)
        s1 = _dot_rows(X, E1)
        s1 -= np.einsum("ij,ij->i", P, E1)
        s1 /= ua_safe * t1
        s2 = _dot_rows(X, E2)
        s2 -= np.einsum("ij,ij->i", P, E2)
        s2 /= ua_safe * t2
        g = pattern_shape(gun, s1, s2)
        mask = lit & (g > 0.0)
    else:
        g = np.einsum("ij,ij->i", X, X)[:, None] + np.einsum("ij,ij->i", P, P)
        g -= 2.0 * _dot_rows(X, P)
        ua2 = ua * ua
        g -= ua2  # squared distance from the axis
        ua2 *= t1 * t1  # squared cone radius at that depth
        np.divide(g, ua2, out=g, where=ua2 > 0.0)  # ρ²
        mask = (ua > 0.0) & (g < 1.0)
        np.subtract(1.0, g, out=g)
        np.maximum(g, 0.0, out=g)
        g = _power(g, gun.beta - 1.0)
    un = _dot_rows(Nrm, P)
    un -= np.einsum("ij,ij->i", X, Nrm)[:, None]  # −u·n = n·p − n·x
    mask &= un > 0.0
    g = g * un
    cube = ua * ua
    cube *= ua
    np.divide(g, cube, out=g, where=mask)
    g[~mask] = 0.0
    g *= gun.rate_scale
    return g


def deposition_rate(gun: SprayGun, points: np.ndarray, normals: np.ndarray,
                    nozzle: np.ndarray, axis: np.ndarray,
                    pattern_axis: np.ndarray | None = None) -> np.ndarray:
    """Film growth rate at surface points for one gun pose [m/s].

    Args:
        gun: the gun.
        points: surface points (N, 3) [m].
        normals: unit outward normals (N, 3), pointing towards the gun's side.
        nozzle: nozzle position (3,) [m].
        axis: unit gun axis (3,), pointing at the surface.
        pattern_axis: unit pattern axis (3,) ⊥ ``axis``; needed for an elliptical pattern.

    Returns:
        Rates (N,) [m/s].
    """
    e1 = None if pattern_axis is None else np.asarray(pattern_axis, float)[None, :]
    return rate_matrix(gun, points, normals, np.asarray(nozzle, float)[None, :],
                       np.asarray(axis, float)[None, :], e1)[:, 0]


__all__ = ["deposition_rate", "rate_matrix"]
