"""Where the emitted paint goes: quadratures over the gun's rays and exact ray fractions.

A ray is labelled by its normalised reference-plane coordinates ``(s1, s2)`` (direction
``∝ a + tan θ1·s1·e1 + tan θ2·s2·e2``) and carries the paint of its neighbourhood of the
double-beta density (:mod:`models.paint.gun`, ``docs/spray-gun.md``).
:func:`pattern_quadrature` gives rays with weights; :func:`pattern_fraction` integrates the
density exactly over the rays that satisfy linear constraints (the rays that land on a plate).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun


def pattern_quadrature(gun: SprayGun, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A quadrature over the emitted flux: tangent-plane directions and weights.

    A ray through the reference-plane point ``(s1·R1, s2·R2)`` carries the paint of its
    neighbourhood. Writing ``s2 = v·√(1 − s1²)`` separates the double-beta integral into
    Gauss–Gegenbauer in ``s1`` (weight ``(1 − s1²)^(β1−½)``) times Gauss–Jacobi in ``v``
    (weight ``(1 − v²)^(β2−1)``), exact for polynomials and convergent for the indicator
    functions used to ask where paint lands.

    Args:
        gun: the gun.
        n: nodes per dimension (n² rays), >= 1.

    Returns:
        ``(tan1, tan2, w)``: ray slopes ``tan θ1·s1`` and ``tan θ2·s2`` of every ray in the
        gun frame (direction ∝ a + tan1·e1 + tan2·e2), and weights summing to 1 (the
        fraction of the flow rate each ray carries).
    """
    if n < 1:
        raise InputError("pattern quadrature", f"needs n >= 1 nodes, got {n}")
    x1, w1 = special.roots_jacobi(n, gun.beta - 0.5, gun.beta - 0.5)
    x2, w2 = special.roots_jacobi(n, gun.beta2 - 1.0, gun.beta2 - 1.0)
    s1 = np.repeat(x1, n)
    s2 = np.repeat(np.sqrt(1.0 - x1 * x1), n) * np.tile(x2, n)
    w = np.repeat(w1, n) * np.tile(w2, n)
    w = w / w.sum()
    return math.tan(gun.half_angle) * s1, math.tan(gun.half_angle2) * s2, w


#: Equal φ pieces the outer integral of :func:`pattern_fraction` starts from.
FIXED_PIECES = 4


def _breakpoints(c: np.ndarray) -> np.ndarray:
    """Breakpoints (M, B) in s1 where the half-plane integrand may lose smoothness.

    They are the polygon vertices inside the unit disc and the crossings of each line with
    the unit circle; NaN marks "none".
    """
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    J = c.shape[1]
    pts = []
    with np.errstate(divide="ignore", invalid="ignore"):
        # Vertices inside the disc: pairwise line intersections (Cramer's rule).
        for i in range(J):
            for j in range(i + 1, J):
                den = c1[:, i] * c2[:, j] - c2[:, i] * c1[:, j]
                s1 = (c2[:, i] * c0[:, j] - c0[:, i] * c2[:, j]) / den
                s2 = (c0[:, i] * c1[:, j] - c1[:, i] * c0[:, j]) / den
                pts.append(np.where((den != 0.0) & (s1 * s1 + s2 * s2 < 1.0), s1, np.nan))
        # Crossings of each line with the unit circle (a double root for lines s1 = const).
        qa = c1 * c1 + c2 * c2
        disc = c2 * c2 * (qa - c0 * c0)
        root = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        for sign in (-1.0, 1.0):
            pts.extend(np.where(qa > 0.0, (-c0 * c1 + sign * root) / qa, np.nan).T)
    out = np.stack(pts, axis=1)
    return np.where(np.abs(out) < 1.0, out, np.nan)


def pattern_fraction(gun: SprayGun, constraints: np.ndarray, *, nodes: int = 24
                     ) -> np.ndarray:
    """Fraction of the emitted paint whose rays satisfy linear constraints.

    Rays are labelled by their normalised reference-plane coordinates ``(s1, s2)``
    (direction ∝ ``a + tan θ1·s1·e1 + tan θ2·s2·e2``). A straight line on any plane maps to
    a straight line in ``(s1, s2)`` under the central projection from the nozzle, so "the ray
    lands inside a convex polygon of a plane" is an intersection of half-planes
    ``c0 + c1·s1 + c2·s2 >= 0``. With ``s2 = v·√(1 − s1²)`` the inner integral over ``v`` of
    the double-beta density is the regularised incomplete beta function, exactly. The outer
    integral, over ``s1 = sin φ`` with weight ``cos^(2β1) φ``, is split at every polygon
    vertex and every crossing of a constraint line with the unit circle, where the integrand
    loses smoothness; each piece is mapped by the sine transformation
    ``ψ(t) = t − sin(2πt)/(2π)`` (flattening the power-law behaviour at its ends) before
    Gauss–Legendre. Poses whose constraint lines all miss the unit disc are decided at the
    pattern centre.

    Args:
        gun: the gun.
        constraints: half-plane coefficients (M, J, 3) ``[c0, c1, c2]`` for M poses.
        nodes: Gauss–Legendre nodes per smooth piece.

    Returns:
        Fractions (M,) in [0, 1].
    """
    c = np.asarray(constraints, dtype=float)
    if c.ndim != 3 or c.shape[2] != 3:
        raise InputError("pattern fraction", f"constraints must be (M, J, 3), got {c.shape}")
    # A line that misses the open unit disc keeps all of it (drop the line) or none of it
    # (the fraction is 0); poses left without a cutting line are then decided at once.
    cuts = c[:, :, 0] ** 2 < c[:, :, 1] ** 2 + c[:, :, 2] ** 2
    empty = np.any(~cuts & (c[:, :, 0] < 0.0), axis=1)
    out = np.where(empty, 0.0, 1.0)
    todo = ~empty & cuts.any(axis=1)
    if not todo.any():
        return out
    c = np.where(cuts[:, :, None], c, np.array([1.0, 0.0, 0.0]))[todo]
    brk = _breakpoints(c)
    count = np.isfinite(brk).sum(axis=1)
    frac = np.empty(len(c))
    for n_brk in np.unique(count):  # group poses by their number of pieces
        sel = count == n_brk
        frac[sel] = _fraction_pieces(gun, c[sel], brk[sel], int(n_brk), nodes)
    out[todo] = frac
    return out


def _symmetric_beta_cdf(b: float, v: np.ndarray) -> np.ndarray:
    """CDF on [−1, 1] of the density ∝ (1 − v²)^(b−1), closed forms for common b."""
    v = np.clip(v, -1.0, 1.0)
    if b == 1.0:
        return np.asarray(0.5 * (v + 1.0))
    if b == 1.5:
        return np.asarray(0.5 + (v * np.sqrt(1.0 - v * v) + np.arcsin(v)) / np.pi)
    if b == 2.0:
        return np.asarray(0.5 + 0.25 * v * (3.0 - v * v))
    if b == 3.0:
        v2 = v * v
        return np.asarray(0.5 + (15.0 / 16.0) * v * (1.0 - v2 * (2.0 / 3.0 - v2 / 5.0)))
    return np.asarray(special.betainc(b, b, 0.5 * (v + 1.0)))


def _fraction_pieces(gun: SprayGun, c: np.ndarray, brk: np.ndarray, n_brk: int,
                     nodes: int) -> np.ndarray:
    """The outer quadrature of :func:`pattern_fraction` for poses with ``n_brk`` breakpoints."""
    m_poses = c.shape[0]
    # Fixed extra breakpoints keep every piece shorter than π/FIXED_PIECES in φ.
    fixed = np.sin(np.linspace(-np.pi / 2, np.pi / 2, FIXED_PIECES + 1)[1:-1])
    inner_brk = np.sort(np.where(np.isfinite(brk), brk, -1.0), axis=1)[:, brk.shape[1] - n_brk:]
    edges = np.sort(np.concatenate([np.full((m_poses, 1), -1.0), inner_brk,
                                    np.broadcast_to(fixed, (m_poses, len(fixed))),
                                    np.full((m_poses, 1), 1.0)], axis=1), axis=1)
    phi = np.arcsin(edges)
    xg, wg = np.polynomial.legendre.leggauss(nodes)
    tg = 0.5 * (xg + 1.0)
    # Sine transformation of each piece: it flattens the (distance)^β2 behaviour of the
    # inner integral where a line enters the disc, so Gauss–Legendre converges fast.
    psi = tg - np.sin(2.0 * np.pi * tg) / (2.0 * np.pi)
    dpsi = 0.5 * wg * (1.0 - np.cos(2.0 * np.pi * tg))
    a, b = phi[:, :-1, None], phi[:, 1:, None]  # (M, P, 1) pieces
    ph = a + (b - a) * psi  # (M, P, n)
    w = (b - a) * dpsi * np.cos(ph) ** (2.0 * gun.beta)
    s1 = np.sin(ph).reshape(m_poses, 1, -1)
    r = np.cos(ph).reshape(m_poses, 1, -1)
    k = c[:, :, None, 0] + c[:, :, None, 1] * s1  # (M, J, P·n)
    m = c[:, :, None, 2] * r
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -k / m
    lo = np.where(m > 0.0, bound, -np.inf)
    hi = np.where(m < 0.0, bound, np.inf)
    never = (m == 0.0) & (k < 0.0)
    lo = np.where(never, np.inf, lo).max(axis=1)
    hi = hi.min(axis=1)
    b2 = gun.beta2
    inner = np.where(hi > lo, _symmetric_beta_cdf(b2, hi) - _symmetric_beta_cdf(b2, lo), 0.0)
    total = float(special.beta(0.5, gun.beta + 0.5))
    return np.asarray(np.einsum("mk,mk->m", inner, w.reshape(m_poses, -1)) / total)


__all__ = ["FIXED_PIECES", "pattern_fraction", "pattern_quadrature"]
