"""Paint paths: surface points with the gun's hand frame, parametrised by arc length (seed 5.2).

A **paint path** (:class:`PaintPath`) adds the hand frame ``[t b n]`` of the gun to a path:
``t`` the stroke tangent, ``n`` the gun axis pointing at the surface, ``b = n × t``
(right-handed). The nozzle sits ``standoff`` before the surface point along ``n``, the wrist
point (frame-6 origin) ``standoff + tool length`` before it. Two kinds:

- :class:`CurvePath`: a :class:`models.paths.geometry.curves.SpaceCurve` with a hand-frame rule —
  :class:`models.paths.geometry.curves.FrenetHand` (``t = T``, ``n = ±N``: the helix uses ``n =
  −N``, outward, the parabola ``n = +N``) or :class:`models.paths.geometry.curves.FixedHand` (a
  constant frame, the seed's line at α = 40°);
- :class:`models.paths.geometry.polyline.PolylinePath`: piecewise-linear rasters (the plate),
  with the tool frame held constant as the seed does for the plate (7.30–7.32), or following the
  segments.

Both evaluate vectorised ``frame(s)`` for arc lengths ``s ∈ [0, length]`` and give a CasADi
``Function`` of the curve parameter (:meth:`PaintPath.casadi_frame`) for OCPs that move a
progress variable along the path.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import casadi as ca
import numpy as np

from spraybench.models.evaluation.batch import BatchEvaluator
from spraybench.models.paths.geometry.curves import (
    HandFrameRule,
    SpaceCurve,
    _as_batch,
    _safe,
    arc_lengths,
)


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
        return arc_lengths(s, self.length, f"path {self.name!r}")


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


__all__ = [
    "CasadiPathFrame",
    "CurvePath",
    "PaintPath",
    "PathFrame",
    "PathKinematics",
]
