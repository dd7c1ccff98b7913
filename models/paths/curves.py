"""Painting paths: space curves with their moving trihedral, and polylines (seed 5.2, 7.2–7.4).

A **space curve** is any regular parametric curve ``r(u)`` given as a CasADi ``SX`` expression
in one symbol ``u`` (5.1–5.2). CasADi's algorithmic differentiation gives every derivative, so
nothing below is differentiated by hand:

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

A **paint path** (:class:`PaintPath`) adds the hand frame ``[t b n]`` of the gun: ``t`` the stroke
tangent, ``n`` the gun axis pointing at the surface, ``b = n × t`` (right-handed). The nozzle
sits ``standoff`` before the surface point along ``n``, the wrist point (frame-6 origin)
``standoff + tool length`` before it. Two kinds:

- :class:`CurvePath`: a :class:`SpaceCurve` with a hand-frame rule — :class:`FrenetHand`
  (``t = T``, ``n = ±N``: the helix uses ``n = −N``, outward, the parabola ``n = +N``) or
  :class:`FixedHand` (a constant frame, the seed's line at α = 40°);
- :class:`PolylinePath`: piecewise-linear rasters (the plate), with the tool frame held
  constant as the seed does for the plate (7.30–7.32), or following the segments.

Both evaluate vectorised ``frame(s)`` for arc lengths ``s ∈ [0, length]`` and give a CasADi
``Function`` of the curve parameter (:meth:`PaintPath.casadi_frame`) for OCPs that move a
progress variable along the path.

The seed's three curves, with the seed's coefficients, are :func:`seed_line`,
:func:`seed_helix` and :func:`seed_parabola`.

Arc lengths (closed forms, checked by the tests):

- helix ``eᵘ(cos u, sin u, 0.577)``, ``u ∈ [π/12, π/4]`` (7.4): ``ds/du = √(2 + 0.577²) eᵘ``
  (7.8), so ``L = √2.332929 (e^{π/4} − e^{π/12}) = 1.36551 m``. The seed prints 1.363 m
  (7.18): it writes ``√2.33`` for ``√(2 + 0.577²) = √2.332929`` (−0.06 %) and the limits 15°
  and 45° as 0.262 and 0.785 rad: ``√2.33 (e^0.785 − e^0.262) = 1.3629``;
- parabola ``(u, 2(u − 0.7)² + 1, 0.5)``, ``u ∈ [0.1, 1.3]`` (7.20): with ``w = 4(u − 0.7)``,
  ``L = [w√(1 + w²) + asinh w]/8`` from −2.4 to 2.4 ``= 1.96236 m`` (the seed states none);
- line P1 (1, 1.54, 0) → P2 (0.1, 2.2, 0.56) (7.1): ``L = |P2 − P1| = 1.24868 m``, direction
  cosines (−0.72076, 0.52855, 0.44847); (7.2) should read ``z = 0.44847 s`` (erratum 2).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.exceptions import InputError
from spraybench.models.validate import unit_vector

#: Panels of the composite Gauss–Legendre arc-length rule (the error estimate uses half).
GL_PANELS = 64
#: Gauss–Legendre nodes per panel.
GL_ORDER = 8
#: Newton iterations of ``u(s)`` before giving up, and the convergence threshold [m].
NEWTON_MAX_ITER = 30
NEWTON_TOL_M = 1e-14
#: Curvature below which a curve counts as straight and N, B, torsion are undefined [1/m].
STRAIGHT_KAPPA = 1e-12
#: Tolerance of "unit" and "orthogonal" for user-given frames (absolute, dimensionless).
FRAME_TOL = 1e-9


# ----------------------------------------------------------------------------- helpers

def _as_batch(x: np.ndarray | float) -> np.ndarray:
    """A 1-D float array from a scalar or an array."""
    return np.atleast_1d(np.asarray(x, dtype=float)).ravel()


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.cross(a, b)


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


class PathFrame(NamedTuple):
    """Surface points and tool frames along a paint path, each (N, 3) in the base frame.

    Attributes:
        p: surface point [m].
        t: stroke tangent, the hand frame's x axis.
        n: gun axis, pointing at the surface (the hand frame's z axis).
    """

    p: np.ndarray
    t: np.ndarray
    n: np.ndarray


class CasadiPathFrame(NamedTuple):
    """A paint path as a CasADi function of its curve parameter, for OCPs.

    Attributes:
        function: ``u -> (p, t, n, ds_du)``: surface point (3,) [m], stroke tangent (3,),
            gun axis (3,) pointing at the surface, and ``ds/du`` [m per unit of u].
        u_min: parameter at arc length 0.
        u_max: parameter at the end of the path.
    """

    function: ca.Function
    u_min: float
    u_max: float


class PathKinematics(NamedTuple):
    """What a joint trajectory along a path needs at a batch of arc lengths (arrays (N, 3)).

    Derivatives are with respect to arc length ``s``; at a constant speed ``S`` multiply first
    derivatives by ``S`` and second derivatives by ``S²`` to get time derivatives.

    Attributes:
        s: arc length [m], (N,).
        u: curve parameter, (N,).
        p: surface point [m].
        t: stroke tangent (hand x axis).
        b: hand y axis ``n × t``.
        n: gun axis (hand z axis), pointing at the surface.
        tangent: unit path tangent ``dp/ds`` (equals ``t`` unless the frame is held fixed).
        kappa: curvature [1/m], (N,).
        torsion: torsion [1/m], (N,) (NaN where ``κ = 0``).
        wrist: wrist point ``p − lever·n`` [m].
        wrist_s: ``d wrist/ds`` [-].
        wrist_ss: ``d² wrist/ds²`` [1/m].
        omega_s: angular velocity of the hand frame per unit arc length [rad/m]:
            ``dR/ds = [ω_s]× R``, ``ω_s = ½ (t × t' + b × b' + n × n')``.
        omega_ss: ``d ω_s/ds`` [rad/m²].
    """

    s: np.ndarray
    u: np.ndarray
    p: np.ndarray
    t: np.ndarray
    b: np.ndarray
    n: np.ndarray
    tangent: np.ndarray
    kappa: np.ndarray
    torsion: np.ndarray
    wrist: np.ndarray
    wrist_s: np.ndarray
    wrist_ss: np.ndarray
    omega_s: np.ndarray
    omega_ss: np.ndarray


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
            InputError: an ``s`` outside ``[0, length]`` (beyond 1e-9 m of round-off).
        """
        ss = _as_batch(s)
        if ss.size and (ss.min() < -1e-9 or ss.max() > self.length + 1e-9):
            raise InputError(f"curve {self.name!r}",
                             f"arc length must lie in [0, {self.length:.6f}] m, got "
                             f"[{ss.min():.6g}, {ss.max():.6g}]")
        ss = np.clip(ss, 0.0, self.length)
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
        if worst > 1e-9:  # pragma: no cover - a regular curve converges in a few steps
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


# ----------------------------------------------------------------------------- paint paths

class PaintPath(ABC):
    """A path for the gun: surface points with a tool frame, parametrised by arc length.

    Attributes:
        name: identifier (a scenario name such as ``"helix"``).
    """

    name: str

    @property
    @abstractmethod
    def length(self) -> float:
        """Arc length of the path [m]."""

    @property
    @abstractmethod
    def smooth(self) -> bool:
        """True if the path is C2 with a C2 frame (a constant-speed trajectory exists)."""

    @abstractmethod
    def u_of_s(self, s: np.ndarray | float) -> np.ndarray:
        """Curve parameter at arc lengths ``s`` [m], (N,)."""

    @abstractmethod
    def s_of_u(self, u: np.ndarray | float) -> np.ndarray:
        """Arc lengths [m] at curve parameters ``u``, (N,)."""

    @abstractmethod
    def frame_at_u(self, u: np.ndarray | float) -> PathFrame:
        """Surface points and tool frames at curve parameters ``u``."""

    @abstractmethod
    def casadi_frame(self) -> CasadiPathFrame:
        """The path as a CasADi ``Function`` of its parameter ``u -> (p, t, n, ds_du)``."""

    def frame(self, s: np.ndarray | float) -> PathFrame:
        """Surface points ``p`` [m], stroke tangents ``t`` and gun axes ``n``, each (N, 3).

        Args:
            s: arc lengths in ``[0, length]`` [m].
        """
        return self.frame_at_u(self.u_of_s(s))

    def check_arc_length(self, s: np.ndarray | float) -> np.ndarray:
        """``s`` as a 1-D array, or :class:`InputError` if outside ``[0, length]``."""
        ss = _as_batch(s)
        if ss.size and (ss.min() < -1e-9 or ss.max() > self.length + 1e-9):
            raise InputError(f"path {self.name!r}",
                             f"arc length must lie in [0, {self.length:.6f}] m, got "
                             f"[{ss.min():.6g}, {ss.max():.6g}]")
        return np.clip(ss, 0.0, self.length)


class CurvePath(PaintPath):
    """A space curve with a hand-frame rule: a smooth paint path.

    Args:
        curve: the space curve.
        hand: the hand-frame rule.
        name: identifier (default: the curve's name).
    """

    def __init__(self, curve: SpaceCurve, hand: HandFrameRule, name: str | None = None
                 ) -> None:
        self.curve = curve
        self.hand = hand
        self.name = curve.name if name is None else name
        u = curve.u
        t, n = hand.build(curve)
        p = curve.r
        speed = ca.norm_2(curve.r_u)
        self._frame_fn = ca.Function(f"paint_frame_{_safe(self.name)}", [u],
                                     [p, t, n, speed], ["u"], ["p", "t", "n", "ds_du"])
        self._frame = BatchEvaluator(self._frame_fn)
        lever = ca.SX.sym("lever")

        def d_ds(f: ca.SX) -> ca.SX:
            return ca.jacobian(f, u) / speed

        b = ca.cross(n, t)
        tangent = curve.r_u / speed
        omega = 0.5 * (ca.cross(t, d_ds(t)) + ca.cross(b, d_ds(b)) + ca.cross(n, d_ds(n)))
        wrist = p - lever * n
        wrist_s = d_ds(wrist)
        cr = ca.cross(curve.r_u, curve.r_uu)
        ncr = ca.norm_2(cr)
        kappa = ncr / speed ** 3
        torsion = ca.dot(cr, curve.r_uuu) / ncr ** 2
        self._kin = BatchEvaluator(ca.Function(
            f"path_kinematics_{_safe(self.name)}", [u, lever],
            [p, t, b, n, tangent, kappa, torsion, wrist, wrist_s, d_ds(wrist_s), omega,
             d_ds(omega)],
            ["u", "lever"],
            ["p", "t", "b", "n", "tangent", "kappa", "torsion", "wrist", "wrist_s",
             "wrist_ss", "omega_s", "omega_ss"]))

    @property
    def length(self) -> float:
        """Arc length [m] (composite Gauss–Legendre, :attr:`SpaceCurve.length_error`)."""
        return self.curve.length

    @property
    def smooth(self) -> bool:
        """Always true for a curve path."""
        return True

    def u_of_s(self, s: np.ndarray | float) -> np.ndarray:
        """Newton inverse of the arc length (:meth:`SpaceCurve.u_of_s`)."""
        return self.curve.u_of_s(self.check_arc_length(s))

    def s_of_u(self, u: np.ndarray | float) -> np.ndarray:
        """Arc length by quadrature (:meth:`SpaceCurve.s_of_u`)."""
        return self.curve.s_of_u(u)

    def frame_at_u(self, u: np.ndarray | float) -> PathFrame:
        """Surface points and tool frames at parameters ``u``."""
        p, t, n, _ = self._frame(_as_batch(u)[:, None])
        return PathFrame(p, t, n)

    def casadi_frame(self) -> CasadiPathFrame:
        """``u -> (p, t, n, ds_du)`` with the curve's parameter range."""
        return CasadiPathFrame(self._frame_fn, self.curve.u_min, self.curve.u_max)

    def kinematics(self, s: np.ndarray | float, lever: float) -> PathKinematics:
        """Frames, wrist points and their arc-length derivatives (by CasADi AD).

        Args:
            s: arc lengths [m].
            lever: distance from the surface point back to the wrist point along ``n``,
                ``standoff + tool length`` [m].
        """
        ss = self.check_arc_length(s)
        u = self.curve.u_of_s(ss)
        out = self._kin(u[:, None], np.array([float(lever)]))
        p, t, b, n, tangent, kappa, torsion, wrist, wrist_s, wrist_ss, om, om_s = out
        return PathKinematics(ss, u, p, t, b, n, tangent, kappa[:, 0], torsion[:, 0], wrist,
                              wrist_s, wrist_ss, om, om_s)

    def __repr__(self) -> str:
        return f"CurvePath({self.name!r}, {self.hand.describe()}, length {self.length:.6f} m)"


class PolylinePath(PaintPath):
    """A piecewise-linear paint path (rasters), parametrised by arc length (``u = s``).

    Args:
        name: identifier.
        vertices: (M, 3) corner points on the surface [m], M >= 2, no two consecutive equal.
        normal: constant gun axis (3,), unit, pointing at the surface.
        tangent: constant stroke tangent (3,), unit, orthogonal to ``normal`` (the seed holds
            the plate's frame constant, 7.30–7.32); ``None``: each segment's direction,
            projected orthogonal to ``normal`` (then every segment must be orthogonal to it).

    Raises:
        InputError: fewer than two vertices, a zero-length segment, or a bad frame.
    """

    def __init__(self, name: str, vertices: np.ndarray, normal: Sequence[float],
                 tangent: Sequence[float] | None = None) -> None:
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 2 or not np.all(np.isfinite(v)):
            raise InputError(f"polyline {name!r}", "vertices must be (M, 3) finite, M >= 2")
        seg = np.diff(v, axis=0)
        lengths = np.linalg.norm(seg, axis=1)
        if lengths.min() <= 1e-12:
            k = int(np.argmin(lengths))
            raise InputError(f"polyline {name!r}", f"vertices {k} and {k + 1} coincide")
        self.name = name
        self.vertices = v
        self.normal = unit_vector(normal, f"polyline {name!r} normal", FRAME_TOL)
        dirs = seg / lengths[:, None]
        if tangent is None:
            off = np.abs(dirs @ self.normal)
            if off.max() > FRAME_TOL:
                raise InputError(f"polyline {name!r}",
                                 f"segment {int(np.argmax(off))} is not orthogonal to the gun "
                                 "axis; give a constant tangent instead")
            self.tangent: np.ndarray | None = None
        else:
            t = unit_vector(tangent, f"polyline {name!r} tangent", FRAME_TOL)
            if abs(float(t @ self.normal)) > FRAME_TOL:
                raise InputError(f"polyline {name!r}", "tangent must be orthogonal to normal")
            self.tangent = t
        self._dirs = dirs
        self._knots_s = np.concatenate([[0.0], np.cumsum(lengths)])

    @property
    def length(self) -> float:
        """Total length of the segments [m]."""
        return float(self._knots_s[-1])

    @property
    def smooth(self) -> bool:
        """False: the corners make the velocity of a constant-speed traversal jump."""
        return False

    @property
    def vertex_arc_lengths(self) -> np.ndarray:
        """Arc length of each vertex [m], (M,)."""
        return self._knots_s.copy()

    def u_of_s(self, s: np.ndarray | float) -> np.ndarray:
        """The identity: a polyline is parametrised by arc length."""
        return self.check_arc_length(s)

    def s_of_u(self, u: np.ndarray | float) -> np.ndarray:
        """The identity (clipped to ``[0, length]``)."""
        return np.clip(_as_batch(u), 0.0, self.length)

    def _segment(self, s: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self._knots_s, s, side="right") - 1, 0,
                       len(self.vertices) - 2)

    def frame_at_u(self, u: np.ndarray | float) -> PathFrame:
        """Points by linear interpolation; ``t`` held or the segment's direction."""
        s = self.check_arc_length(u)
        p = np.stack([np.interp(s, self._knots_s, self.vertices[:, k]) for k in range(3)],
                     axis=1)
        n = np.broadcast_to(self.normal, p.shape).copy()
        if self.tangent is not None:
            t = np.broadcast_to(self.tangent, p.shape).copy()
        else:
            t = self._dirs[self._segment(s)]
        return PathFrame(p, t, n)

    def direction(self, s: np.ndarray | float) -> np.ndarray:
        """Unit direction of travel (the segment's) at arc lengths ``s``, (N, 3)."""
        return self._dirs[self._segment(self.check_arc_length(s))]

    def casadi_frame(self) -> CasadiPathFrame:
        """``u -> (p, t, n, ds_du)`` with ``u = s``: ``pw_lin`` points, ``ds/du = 1``.

        The function is continuous in ``p`` but not differentiable at the vertices.
        """
        u = ca.SX.sym("u")
        grid = ca.DM(self._knots_s)
        p = ca.vertcat(*[ca.pw_lin(u, grid, ca.DM(self.vertices[:, k])) for k in range(3)])
        if self.tangent is not None:
            t = ca.SX(ca.DM(self.tangent))
        else:
            inner = ca.DM(self._knots_s[1:-1]) if len(self._knots_s) > 2 else ca.DM.zeros(0, 1)
            t = ca.vertcat(*[ca.pw_const(u, inner, ca.DM(self._dirs[:, k])) for k in range(3)])
        n = ca.SX(ca.DM(self.normal))
        fn = ca.Function(f"paint_frame_{_safe(self.name)}", [u], [p, t, n, ca.SX(1.0)],
                         ["u"], ["p", "t", "n", "ds_du"])
        return CasadiPathFrame(fn, 0.0, self.length)

    def __repr__(self) -> str:
        return (f"PolylinePath({self.name!r}, {len(self.vertices)} vertices, "
                f"length {self.length:.6f} m)")


# ----------------------------------------------------------------------------- seed curves

#: Spatial line of (7.1): start and end points [m].
SEED_LINE_P1 = (1.0, 1.54, 0.0)
SEED_LINE_P2 = (0.1, 2.2, 0.56)
#: Inclination of the line's constant hand frame [deg] (7.1).
SEED_LINE_ALPHA_DEG = 40.0
#: Conic helix (7.4): height coefficient (the seed's 0.577 for a 60° cone) and range [rad].
SEED_HELIX_HEIGHT = 0.577
SEED_HELIX_RANGE = (math.radians(15.0), math.radians(45.0))
#: Spatial parabola (7.20): ``(u, a(u − c)² + k, z)`` and its range [m].
SEED_PARABOLA = {"a": 2.0, "c": 0.7, "k": 1.0, "z": 0.5}
SEED_PARABOLA_RANGE = (0.1, 1.3)
#: Gun tilt about the tangent of the ``parabola`` scenario [deg]: clears the wrist singularity
#: of the seed's horizontal gun axis (|sin q5| >= sin 20° = 0.342 along the path).
PARABOLA_TILT_DEG = 20.0


def line_hand(alpha_deg: float = SEED_LINE_ALPHA_DEG) -> FixedHand:
    """The line's constant hand frame for inclination α (7.1).

    ``t = (−1, 0, 0)``, ``b = (0, cos α, sin α)``, ``n = (0, sin α, −cos α)``; for α = 40° these
    are the seed's columns (0, .76604, .64279) and (0, .64279, −.76604).
    """
    a = math.radians(alpha_deg)
    return FixedHand((-1.0, 0.0, 0.0), (0.0, math.sin(a), -math.cos(a)))


def seed_line() -> CurvePath:
    """The spatial line P1 → P2 with the constant hand frame at α = 40° (7.1–7.2, erratum 2).

    ``r(u) = P1 + u (P2 − P1)``, ``u ∈ [0, 1]``; length 1.24868 m.
    """
    u = ca.SX.sym("u")
    p1, p2 = ca.DM(SEED_LINE_P1), ca.DM(SEED_LINE_P2)
    return CurvePath(SpaceCurve("line", u, p1 + u * (p2 - p1), (0.0, 1.0)), line_hand())


def seed_helix() -> CurvePath:
    """The conic helix ``eᵘ(cos u, sin u, 0.577)``, ``u ∈ [15°, 45°]``, gun along ``−N`` (7.4–7.16).

    The robot stands on the helix's axis, so the gun points outward (7.15). Length 1.36551 m.
    """
    u = ca.SX.sym("u")
    r = ca.exp(u) * ca.vertcat(ca.cos(u), ca.sin(u), SEED_HELIX_HEIGHT)
    return CurvePath(SpaceCurve("helix", u, r, SEED_HELIX_RANGE), FrenetHand(-1.0))


def seed_parabola(tilt_deg: float = 0.0) -> CurvePath:
    """The spatial parabola ``(u, 2(u − 0.7)² + 1, 0.5)``, ``u ∈ [0.1, 1.3]``, gun along ``+N``.

    (7.20–7.28); the robot is outside the curve so the hand normal is the principal normal.
    Length 1.96236 m.

    With the seed's rule (``tilt_deg = 0``) the gun axis is horizontal, and near
    ``s = 1.194 m`` (``u = 0.895``) it is perpendicular to the arm's vertical plane, i.e. along
    joint 2's axis: ``sin q5 = 0`` on every IK branch of the seed's wrist. The scenario
    ``parabola`` therefore turns the gun by :data:`PARABOLA_TILT_DEG` about the tangent (see
    :mod:`models.paths.scenarios`).

    Args:
        tilt_deg: rotation of the gun axis about the tangent [deg] (:class:`FrenetHand`).
    """
    u = ca.SX.sym("u")
    c = SEED_PARABOLA
    r = ca.vertcat(u, c["a"] * (u - c["c"]) ** 2 + c["k"], c["z"])
    return CurvePath(SpaceCurve("parabola", u, r, SEED_PARABOLA_RANGE),
                     FrenetHand(1.0, math.radians(tilt_deg)))


__all__ = [
    "CasadiPathFrame",
    "CurvePath",
    "FixedHand",
    "FrenetFrame",
    "FrenetHand",
    "HandFrameRule",
    "PaintPath",
    "PathFrame",
    "PathKinematics",
    "PolylinePath",
    "SpaceCurve",
    "line_hand",
    "seed_helix",
    "seed_line",
    "seed_parabola",
]
