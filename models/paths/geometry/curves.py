"""Space curves and their moving trihedral, and the rules of the hand frame (seed 5.1–5.10).

A **space curve** (:class:`SpaceCurve`) is any regular parametric curve ``r(u)`` given as a
CasADi ``SX`` expression in one symbol ``u`` (5.1–5.2). CasADi's algorithmic differentiation
gives every derivative, so nothing below is differentiated by hand:

- unit tangent ``T = r'/|r'|`` (5.6), binormal ``B = r' × r''/|r' × r''|``, principal normal
  ``N = B × T`` (5.7), curvature ``κ = |r' × r''|/|r'|³`` and torsion
  ``τ = (r' × r'')·r'''/|r' × r''|²`` — the Frenet–Serret apparatus (5.8–5.10);
- the arc length ``s(u) = ∫ |r'(v)| dv`` (7.17) by composite Gauss–Legendre quadrature:
  :data:`GL_PANELS` equal panels in ``u`` with :data:`GL_ORDER` nodes each. The error estimate
  is the difference from the same rule on half as many panels; for the seed's curves it is below
  1e-15 m (the rule is exact for polynomials of degree 15 on each panel);
- the inverse map ``u(s)`` for a constant nozzle speed ``S`` with ``s = S·t`` (5.14), by Newton's
  method on ``s(u) − s = 0`` (derivative ``|r'(u)|``), vectorised over all samples, started from
  linear interpolation in the table of panel ends. It converges quadratically, to 1e-14 m.

A **hand-frame rule** (:class:`HandFrameRule`) says how the gun's frame ``[t b n]`` follows a
curve: :class:`FrenetHand` (``t = T``, ``n = ±N``, optionally turned about ``T``) or
:class:`FixedHand` (a constant frame). A curve with a rule is a paint path
(:class:`models.paths.geometry.paint_path.CurvePath`); the seed's three curves are in
:mod:`models.paths.geometry.seed_curves`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.exceptions import InputError
from spraybench.models.tolerances import (
    ARC_LENGTH_INVERSION_TOL_M,
    ARC_LENGTH_SLACK_M,
    FRAME_TOL,
    STRAIGHT_KAPPA,
)
from spraybench.models.validate import unit_vector

#: Panels of the composite Gauss–Legendre arc-length rule (the error estimate uses half).
GL_PANELS = 64
#: Gauss–Legendre nodes per panel.
GL_ORDER = 8
#: Newton iterations of ``u(s)`` before giving up, and the convergence threshold [m].
NEWTON_MAX_ITER = 30
NEWTON_TOL_M = 1e-14


# ----------------------------------------------------------------------------- helpers

def _as_batch(x: np.ndarray | float) -> np.ndarray:
    """A 1-D float array from a scalar or an array."""
    return np.atleast_1d(np.asarray(x, dtype=float)).ravel()


def arc_lengths(s: np.ndarray | float, length: float, where: str) -> np.ndarray:
    """Arc lengths ``s`` as a 1-D array clipped to ``[0, length]`` [m].

    Raises:
        InputError: an ``s`` outside ``[0, length]`` by more than
            :data:`models.tolerances.ARC_LENGTH_SLACK_M` (round-off is clipped).
    """
    ss = _as_batch(s)
    if ss.size and (ss.min() < -ARC_LENGTH_SLACK_M or ss.max() > length + ARC_LENGTH_SLACK_M):
        raise InputError(where, f"arc length must lie in [0, {length:.6f}] m, got "
                                f"[{ss.min():.6g}, {ss.max():.6g}]")
    return np.clip(ss, 0.0, length)


class FrenetFrame(NamedTuple):
    """The moving trihedral of a curve at a batch of parameters, all arrays (N, 3) or (N,).

    Attributes:
        r: curve point [m].
        T: unit tangent (5.6).
        N: principal normal (5.7); NaN where ``κ = 0`` (a straight piece).
        B: binormal ``T × N``; NaN where ``κ = 0``.
        kappa: curvature [1/m] (5.7).
        torsion: torsion [1/m] (5.9–5.10); NaN where ``κ = 0``.
        speed: ``ds/du = |r'(u)|`` [m per unit of u].
    """

    r: np.ndarray
    T: np.ndarray
    N: np.ndarray
    B: np.ndarray
    kappa: np.ndarray
    torsion: np.ndarray
    speed: np.ndarray



# ----------------------------------------------------------------------------- space curve

class SpaceCurve:
    """A regular parametric space curve ``r(u)``, ``u ∈ [u_min, u_max]`` (5.1–5.10).

    Args:
        name: identifier.
        u: the CasADi ``SX`` symbol of the parameter (scalar).
        r: the curve, a (3, 1) ``SX`` expression in ``u`` [m].
        u_range: ``(u_min, u_max)``, ``u_min < u_max``.

    Raises:
        InputError: ``r`` is not a 3-vector of ``u`` alone, the range is empty, or the curve is
            not regular (``|r'| = 0``) at a quadrature node or panel end (the check is on that
            grid of 64·9 + 1 points, not everywhere).
    """

    def __init__(self, name: str, u: ca.SX, r: ca.SX, u_range: tuple[float, float]) -> None:
        if not (isinstance(u, ca.SX) and u.is_symbolic() and u.numel() == 1):
            raise InputError(f"curve {name!r}", "u must be one scalar CasADi SX symbol")
        r = ca.SX(r)
        if r.shape != (3, 1):
            raise InputError(f"curve {name!r}", f"r(u) must be a (3, 1) expression, got {r.shape}")
        free = [str(v) for v in ca.symvar(r) if not ca.is_equal(v, u)]
        if free:
            raise InputError(f"curve {name!r}", f"r(u) has free symbols besides u: {free}")
        u0, u1 = float(u_range[0]), float(u_range[1])
        if not (math.isfinite(u0) and math.isfinite(u1) and u0 < u1):
            raise InputError(f"curve {name!r}", f"u range must satisfy u_min < u_max, got "
                                                f"{u_range}")
        self.name = name
        self.u = u
        self.r = r
        self.u_min, self.u_max = u0, u1
        self.r_u = ca.jacobian(r, u)
        self.r_uu = ca.jacobian(self.r_u, u)
        self.r_uuu = ca.jacobian(self.r_uu, u)
        speed = ca.norm_2(self.r_u)
        cr = ca.cross(self.r_u, self.r_uu)
        ncr = ca.norm_2(cr)
        T = self.r_u / speed
        B = cr / ncr
        N = ca.cross(B, T)
        kappa = ncr / speed ** 3
        torsion = ca.dot(cr, self.r_uuu) / ncr ** 2
        self._frenet = BatchEvaluator(ca.Function(
            f"frenet_{_safe(name)}", [u], [r, T, N, B, kappa, torsion, speed],
            ["u"], ["r", "T", "N", "B", "kappa", "torsion", "speed"]))
        self._speed = BatchEvaluator(ca.Function(f"speed_{_safe(name)}", [u], [speed]))
        # composite Gauss–Legendre table on the fine grid
        self._edges = np.linspace(u0, u1, GL_PANELS + 1)
        xi, wi = np.polynomial.legendre.leggauss(GL_ORDER)
        self._xi, self._wi = xi, wi
        edge_speed = self.speed(self._edges)
        if not np.all(np.isfinite(edge_speed)) or edge_speed.min() <= 0.0:
            raise InputError(f"curve {name!r}",
                             "r'(u) vanishes or is not finite on the range: the curve must be "
                             "regular; reparametrise it or shorten the range")
        fine = self._panel_integrals(self._edges)
        coarse = self._panel_integrals(np.linspace(u0, u1, GL_PANELS // 2 + 1))
        self._cum = np.concatenate([[0.0], np.cumsum(fine)])
        self.length = float(self._cum[-1])
        #: estimated quadrature error of :attr:`length` [m] (fine − coarse rule)
        self.length_error = float(abs(self.length - coarse.sum()))

    # ---------------------------------------------------------------- evaluation
    def speed(self, u: np.ndarray | float) -> np.ndarray:
        """``ds/du = |r'(u)|`` (7.7) at a batch of parameters, (N,)."""
        uu = _as_batch(u)
        return self._speed(uu[:, None])[0][:, 0]

    def position(self, u: np.ndarray | float) -> np.ndarray:
        """Curve points ``r(u)`` [m], (N, 3)."""
        return self.frenet(u).r

    def frenet(self, u: np.ndarray | float) -> FrenetFrame:
        """The moving trihedral, curvature and torsion at a batch of parameters (5.6–5.10)."""
        uu = _as_batch(u)
        r, T, N, B, kappa, torsion, speed = self._frenet(uu[:, None])
        kap, tor = kappa[:, 0], torsion[:, 0].copy()
        straight = ~(kap > STRAIGHT_KAPPA)
        N[straight], B[straight], tor[straight] = np.nan, np.nan, np.nan
        return FrenetFrame(r, T, N, B, kap, tor, speed[:, 0])

    # ---------------------------------------------------------------- arc length
    def _panel_integrals(self, edges: np.ndarray) -> np.ndarray:
        a, b = edges[:-1, None], edges[1:, None]
        x = 0.5 * (b - a) * self._xi[None, :] + 0.5 * (a + b)
        sp = self.speed(x.ravel()).reshape(x.shape)
        if not np.all(np.isfinite(sp)) or sp.min() <= 0.0:
            raise InputError(f"curve {self.name!r}",
                             "r'(u) vanishes or is not finite on the range: the curve must be "
                             "regular; reparametrise it or shorten the range")
        return (0.5 * (b - a)[:, 0]) * (sp @ self._wi)

    def s_of_u(self, u: np.ndarray | float) -> np.ndarray:
        """Arc length from ``u_min`` to ``u`` [m] (7.17), vectorised, (N,).

        ``u`` is clipped to the curve's range.
        """
        uu = np.clip(_as_batch(u), self.u_min, self.u_max)
        k = np.clip(np.searchsorted(self._edges, uu, side="right") - 1, 0, GL_PANELS - 1)
        a = self._edges[k]
        half = 0.5 * (uu - a)
        x = half[:, None] * (self._xi[None, :] + 1.0) + a[:, None]
        sp = self.speed(x.ravel()).reshape(x.shape)
        return self._cum[k] + half * (sp @ self._wi)

    def u_of_s(self, s: np.ndarray | float) -> np.ndarray:
        """Parameter at arc length ``s`` [m] by vectorised Newton iteration, (N,).

        Newton on ``s(u) − s = 0`` with ``ds/du = |r'(u)|``, started by linear interpolation in
        the table of panel ends, stopped at ``|s(u) − s| <=`` :data:`NEWTON_TOL_M` for all.

        Raises:
            InputError: an ``s`` outside ``[0, length]`` (beyond
                :data:`models.tolerances.ARC_LENGTH_SLACK_M` of round-off).
        """
        ss = arc_lengths(s, self.length, f"curve {self.name!r}")
        u = np.interp(ss, self._cum, self._edges)
        for _ in range(NEWTON_MAX_ITER):
            f = self.s_of_u(u) - ss
            if np.all(np.abs(f) <= NEWTON_TOL_M):
                return u
            u_new = np.clip(u - f / self.speed(u), self.u_min, self.u_max)
            if np.all(u_new == u):  # converged to the last bit
                return u
            u = u_new
        worst = float(np.abs(self.s_of_u(u) - ss).max())
        # not covered: a regular curve converges in a few steps
        if worst > ARC_LENGTH_INVERSION_TOL_M:  # pragma: no cover
            raise InputError(f"curve {self.name!r}", f"arc-length inversion did not converge "
                                                     f"(residual {worst:.3g} m); check that "
                                                     "the curve is regular")
        return u

    def __repr__(self) -> str:
        return (f"SpaceCurve({self.name!r}, u in [{self.u_min:g}, {self.u_max:g}], "
                f"length {self.length:.6f} m)")


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name)



# ----------------------------------------------------------------------------- hand frames

class HandFrameRule(ABC):
    """How the hand frame ``[t b n]`` follows a curve."""

    @abstractmethod
    def build(self, curve: SpaceCurve) -> tuple[ca.SX, ca.SX]:
        """``(t(u), n(u))`` as (3, 1) ``SX`` expressions in ``curve.u``."""

    @abstractmethod
    def describe(self) -> str:
        """A one-line description for reports."""


@dataclass(frozen=True)
class FrenetHand(HandFrameRule):
    """The hand follows the moving trihedral: ``t = T``, ``n = ±N`` (turned about T), ``b = n × t``.

    With ``n0 = normal_sign · N`` the gun axis is ``n = cos β n0 + sin β (T × n0)``: ``n0``
    rotated right-handedly about the tangent by the tilt ``β``. Untilted, ``n = −N`` (the
    helix, 7.15) gives ``b = B`` and ``n = +N`` (the parabola) gives ``b = −B``. In every case the
    hand frame is the Frenet frame turned by a constant rotation about ``T``, so its angular
    velocity is the Darboux vector ``S(τ T + κ B)``.

    Attributes:
        normal_sign: +1 (gun along the principal normal) or -1 (opposite to it).
        tilt: rotation of the gun axis about the tangent ``β`` [rad] (0: the seed's rule).
    """

    normal_sign: float = 1.0
    tilt: float = 0.0

    def __post_init__(self) -> None:
        if self.normal_sign not in (1.0, -1.0):
            raise InputError("FrenetHand.normal_sign", f"must be +1 or -1, got "
                                                       f"{self.normal_sign}")
        if not math.isfinite(self.tilt) or abs(self.tilt) >= 0.5 * math.pi:
            raise InputError("FrenetHand.tilt", f"must be finite with |tilt| < 90 deg, got "
                                                f"{self.tilt!r} rad")

    def build(self, curve: SpaceCurve) -> tuple[ca.SX, ca.SX]:
        """``t = T``, ``n = cos β (±N) + sin β T × (±N)`` from the curve's derivatives."""
        speed = ca.norm_2(curve.r_u)
        T = curve.r_u / speed
        cr = ca.cross(curve.r_u, curve.r_uu)
        n0 = self.normal_sign * ca.cross(cr / ca.norm_2(cr), T)
        if self.tilt == 0.0:
            return T, n0
        return T, math.cos(self.tilt) * n0 + math.sin(self.tilt) * ca.cross(T, n0)

    def describe(self) -> str:
        """E.g. ``t = T, n = -N (Frenet)``."""
        text = f"t = T, n = {'+' if self.normal_sign > 0 else '-'}N (Frenet)"
        if self.tilt:
            text += f" turned {math.degrees(self.tilt):g} deg about T"
        return text


@dataclass(frozen=True)
class FixedHand(HandFrameRule):
    """A constant hand frame (the seed's line, 7.1: ``t = −î``, ``n = (0, sin α, −cos α)``).

    Attributes:
        tangent: constant ``t``, unit.
        normal: constant gun axis ``n``, unit, orthogonal to ``t``.
    """

    tangent: tuple[float, float, float]
    normal: tuple[float, float, float]

    def __post_init__(self) -> None:
        t = unit_vector(self.tangent, "FixedHand.tangent", FRAME_TOL)
        n = unit_vector(self.normal, "FixedHand.normal", FRAME_TOL)
        if abs(float(t @ n)) > FRAME_TOL:
            raise InputError("FixedHand", f"tangent and normal must be orthogonal "
                                          f"(t·n = {float(t @ n):.3g})")

    def build(self, curve: SpaceCurve) -> tuple[ca.SX, ca.SX]:
        """Constant expressions."""
        return ca.SX(ca.DM(self.tangent)), ca.SX(ca.DM(self.normal))

    def describe(self) -> str:
        """E.g. ``fixed t = (-1, 0, 0), n = (...)``."""
        return (f"fixed t = ({', '.join(f'{x:.5g}' for x in self.tangent)}), "
                f"n = ({', '.join(f'{x:.5g}' for x in self.normal)})")


__all__ = [
    "FixedHand",
    "FrenetFrame",
    "FrenetHand",
    "HandFrameRule",
    "SpaceCurve",
]
