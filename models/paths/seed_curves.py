"""The seed's three curves with the seed's coefficients: line, conic helix, parabola (7.1–7.29).

:func:`seed_line`, :func:`seed_helix` and :func:`seed_parabola` are
:class:`models.paths.paint_path.CurvePath` objects. Arc lengths (closed forms, checked by the
tests):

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

import casadi as ca

from spraybench.models.paths.curves import FixedHand, FrenetHand, SpaceCurve
from spraybench.models.paths.paint_path import CurvePath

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
    "PARABOLA_TILT_DEG",
    "SEED_HELIX_HEIGHT",
    "SEED_HELIX_RANGE",
    "SEED_LINE_ALPHA_DEG",
    "SEED_LINE_P1",
    "SEED_LINE_P2",
    "SEED_PARABOLA",
    "SEED_PARABOLA_RANGE",
    "line_hand",
    "seed_helix",
    "seed_line",
    "seed_parabola",
]
