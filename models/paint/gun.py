"""The spray gun: a point source whose flux follows a beta (or double-beta) pattern.

The seed never measures paint; this module and :mod:`models.paint.rate` and
:mod:`models.paint.rays` supply the flux half of the deposition model
(:mod:`models.paint.deposition` does the surface and time integration).

On its *reference plane* (perpendicular to the gun axis at the nominal standoff ``h``) the film
grows at ``q_ref(r) = q0·(1 − r²/R²)^(β−1)`` [m/s] inside the pattern radius ``R = h·tan θ``
(an elliptical double-beta pattern has two semi-axes and two exponents), with
``q0 = Q·β/(π R²)`` for the emitted solids flow ``Q`` [m³/s]. Conservation of paint per solid
angle carries it to any surface point (:func:`models.paint.rate.rate_matrix`). The derivation
and the model's assumptions (a point source, straight rays, every ray sticks, no
self-occlusion) are in ``docs/spray-gun.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

from spraybench.models.exceptions import InputError
from spraybench.models.validate import cone_half_angle, positive

#: Default cone half-angle: the seed's 30 cm spray width at the robot file's 0.20 m standoff.
SEED_HALF_ANGLE = math.atan2(0.15, 0.20)
#: How to fix a half-angle out of range.
HALF_ANGLE_HINT = "typical air guns have 15°–45° (the seed's 30 cm width at 0.2 m is 36.9°)"


@dataclass(frozen=True)
class SprayGun:
    """Configuration of the spray gun's flux model (immutable, validated on construction).

    Attributes:
        beta: exponent β of the pattern along the pattern axis [-], > 0; ``1`` is a uniform
            disc and ``1.5`` gives a parabolic moving-gun cross profile.
        half_angle: cone half-angle θ along the pattern axis [rad], in (0, π/2).
        standoff: nominal nozzle-to-surface distance h [m], > 0; the pattern radius is
            ``R = h·tan θ``. It sets the reference plane only: the film depends on the actual
            pose geometry.
        flow_rate: emitted paint volume flow of *solids* (dry film volume) Q [m³/s], > 0.
        beta_minor: exponent across the pattern axis for an elliptical double-beta pattern
            [-], or ``None`` for the circular pattern (then ``beta``).
        half_angle_minor: half-angle across the pattern axis [rad], ``<= half_angle``, or
            ``None`` for the circular pattern (then ``half_angle``).

    Raises:
        InputError: a value is out of range (one line naming the field and a typical value).
    """

    beta: float = 1.5
    half_angle: float = SEED_HALF_ANGLE
    standoff: float = 0.20
    flow_rate: float = 2.0e-6
    beta_minor: float | None = None
    half_angle_minor: float | None = None

    def __post_init__(self) -> None:
        positive(self.beta, "spray gun beta",
                 hint="β = 1 is a uniform disc, 1.5 a parabolic cross profile")
        cone_half_angle(self.half_angle, "spray gun half_angle", hint=HALF_ANGLE_HINT)
        positive(self.standoff, "spray gun standoff", hint="air guns work at 0.15–0.30 m")
        positive(self.flow_rate, "spray gun flow_rate",
                 hint="give the solids volume flow in m^3/s, e.g. 2e-6")
        if self.beta_minor is not None:
            positive(self.beta_minor, "spray gun beta_minor",
                     hint="or leave it None for a circular pattern")
        if self.half_angle_minor is not None:
            cone_half_angle(self.half_angle_minor, "spray gun half_angle_minor",
                            hint=HALF_ANGLE_HINT)
            if self.half_angle_minor > self.half_angle:
                raise InputError(
                    "spray gun half_angle_minor",
                    f"{math.degrees(self.half_angle_minor):.6g}° exceeds half_angle "
                    f"{math.degrees(self.half_angle):.6g}°; swap them and turn the pattern "
                    "axis by 90°",
                )

    # ------------------------------------------------------------------ derived numbers
    @property
    def beta2(self) -> float:
        """Exponent across the pattern axis [-] (equals ``beta`` for a circular pattern)."""
        return self.beta if self.beta_minor is None else self.beta_minor

    @property
    def half_angle2(self) -> float:
        """Half-angle across the pattern axis [rad] (``half_angle`` if circular)."""
        return self.half_angle if self.half_angle_minor is None else self.half_angle_minor

    @property
    def is_elliptical(self) -> bool:
        """Whether the pattern differs along and across its axis (then the roll matters)."""
        return self.beta2 != self.beta or self.half_angle2 != self.half_angle

    @property
    def radius(self) -> float:
        """Pattern radius R along the pattern axis at the nominal standoff [m]."""
        return self.standoff * math.tan(self.half_angle)

    @property
    def radius2(self) -> float:
        """Pattern radius across the pattern axis at the nominal standoff [m]."""
        return self.standoff * math.tan(self.half_angle2)

    @property
    def width(self) -> float:
        """Pattern width W = 2R along the pattern axis [m] (the overlap reference)."""
        return 2.0 * self.radius

    @property
    def max_half_angle(self) -> float:
        """Largest angle between the axis and a ray that carries paint [rad]."""
        return max(self.half_angle, self.half_angle2)

    @property
    def shape_integral(self) -> float:
        """``N_β = B(½, β1+½)·B(½, β2)``: the unit-peak pattern's integral over the unit ellipse."""
        return float(special.beta(0.5, self.beta + 0.5) * special.beta(0.5, self.beta2))

    @property
    def rate_scale(self) -> float:
        """``Q/(tan θ1·tan θ2·N_β)`` [m³/s]: the factor of the rate at surface points.

        The one statement of the factor of :func:`models.paint.rate.rate_matrix` and of the
        smooth rate of :mod:`models.paint.smooth`.
        """
        return self.flow_rate / (math.tan(self.half_angle) * math.tan(self.half_angle2)
                                 * self.shape_integral)

    @property
    def peak_rate(self) -> float:
        """Film growth rate at the pattern centre on the reference plane, q0 [m/s]."""
        return self.flow_rate / (self.radius * self.radius2 * self.shape_integral)


def pattern_shape(gun: SprayGun, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """Unit-peak pattern shape f(s1, s2) in normalised reference-plane coordinates.

    Args:
        gun: the gun.
        s1: coordinate along the pattern axis divided by R1 [-].
        s2: coordinate across the pattern axis divided by R2 [-].

    Returns:
        ``f`` in [0, ∞) (bounded by 1 for β ≥ 1), zero outside the unit ellipse.
    """
    s1 = np.asarray(s1, dtype=float)
    s2 = np.asarray(s2, dtype=float)
    a = 1.0 - s1 * s1
    inside = (s1 * s1 + s2 * s2) < 1.0
    out = np.zeros(np.broadcast(s1, s2).shape)
    if not gun.is_elliptical:
        rim = np.where(inside, a - s2 * s2, 1.0)
        out = np.where(inside, _power(rim, gun.beta - 1.0), 0.0)
        return out
    a_safe = np.where(inside, a, 1.0)
    b = np.where(inside, 1.0 - s2 * s2 / a_safe, 1.0)
    val = _power(a_safe, gun.beta - 1.0) * _power(b, gun.beta2 - 1.0)
    return np.where(inside, val, 0.0)


def _power(x: np.ndarray, e: float) -> np.ndarray:
    """``x**e`` with the cheap special cases of the common exponents."""
    if e == 0.0:
        return np.ones_like(x)
    if e == 1.0:
        return x
    if e == 0.5:
        return np.sqrt(x)
    if e == 2.0:
        return x * x
    return np.power(x, e)


def reference_plane_rate(gun: SprayGun, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Film growth rate on the reference plane at the nominal standoff [m/s].

    Args:
        gun: the gun.
        x: coordinate along the pattern axis, from the axis [m].
        y: coordinate across the pattern axis [m].

    Returns:
        ``q_ref(x, y)`` [m/s].
    """
    return gun.peak_rate * pattern_shape(gun, np.asarray(x) / gun.radius,
                                         np.asarray(y) / gun.radius2)


def pass_profile(gun: SprayGun, x: np.ndarray, speed: float) -> np.ndarray:
    """Closed-form film thickness across one straight pass of a perpendicular gun [m].

    The gun moves at constant ``speed`` at the nominal standoff, perpendicular to a plane,
    with its pattern axis across the motion (the usual fan orientation). Integrating the
    reference-plane rate along the motion gives ::

        T(x) = q0·R2·B(½, β2)/v · (1 − x²/R1²)^(β1−½),

    so the cross profile of a beta pattern is again a beta-type curve with exponent β − ½.
    This is the reference the 2-D integration is tested against; the overlap study sums it.

    Args:
        gun: the gun.
        x: distance across the pass from its centre line [m].
        speed: gun speed [m/s], > 0.

    Returns:
        Thickness [m], zero for ``|x| >= R1``.
    """
    positive(speed, "spray gun pass speed", hint="give the gun speed in m/s")
    z = np.asarray(x, dtype=float) / gun.radius
    inside = np.abs(z) < 1.0
    core = np.where(inside, 1.0 - z * z, 1.0)
    scale = gun.peak_rate * gun.radius2 * float(special.beta(0.5, gun.beta2)) / speed
    return np.where(inside, scale * _power(core, gun.beta - 0.5), 0.0)


__all__ = [
    "SEED_HALF_ANGLE",
    "SprayGun",
    "pass_profile",
    "pattern_shape",
    "reference_plane_rate",
]
