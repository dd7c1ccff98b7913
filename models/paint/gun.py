"""The spray gun: a point source whose flux follows a beta (or double-beta) pattern.

The seed never measures paint; this module supplies the flux half of the deposition model
(:mod:`models.paint.deposition` does the surface and time integration).

Pattern on the reference plane
------------------------------
The gun is characterised on its *reference plane*: the plane perpendicular to the gun axis
``a`` at the nominal standoff ``h`` in front of the nozzle. A cone of half-angle ``θ`` cuts it
in a disc of radius ``R = h·tan θ``. The film growth rate on that plane is the beta
distribution ::

    q_ref(r) = q0 · (1 − r²/R²)^(β−1)      for r < R, zero outside,

with ``β = 1`` a uniform disc, ``β = 1.5`` a hemispherical-looking pattern whose moving-gun
cross profile is a parabola, and large ``β`` a peaked, nearly Gaussian pattern. The rate is a
*volume* of dry film per unit area and time [m³/(m²·s) = m/s], so integrating it over time
gives a thickness in metres. ``q0`` follows from the emitted flow rate ``Q`` [m³/s of solids]:
``∫ q_ref dA = Q`` gives ``q0 = Q·β/(π R²)``.

The optional *elliptical double-beta* pattern (Balkan & Arikan's form) has semi-axes
``R1 = h·tan θ1`` along the pattern axis ``e1`` (supplied per pose, ⊥ ``a``) and
``R2 = h·tan θ2`` along ``e2 = a × e1``::

    q_ref(x, y) = q0 · (1 − x²/R1²)^(β1−1) · (1 − y²/(R2²·(1 − x²/R1²)))^(β2−1)

inside the ellipse. With ``R1 = R2`` and ``β1 = β2`` it is exactly the circular pattern.
Its integral is ``q0·R1·R2·B(½, β1+½)·B(½, β2)`` (``B`` the Euler beta function), which
reduces to ``q0·π R²/β`` in the circular case.

From the reference plane to any surface point (conservation per solid angle)
-----------------------------------------------------------------------------
Paint leaves the nozzle ``p`` along straight rays and nothing is lost in flight, so the
volume emitted per unit time into a solid angle ``dΩ`` around a ray direction is a property
of the gun alone, ``Φ(u)·dΩ``. Consider the ray at angle ``α`` from the axis.

1. It meets the reference plane at distance ``l_ref = h / cos α`` (not ``h``), at radius
   ``r = h·tan α``. A plane element ``dA_ref`` there is seen under the solid angle
   ``dΩ = dA_ref·cos α / l_ref² = dA_ref·cos³α / h²`` (the plane's normal is the axis, at
   angle ``α`` to the ray). Hence ``Φ = q_ref·dA_ref/dΩ = q_ref(h tan α)·h²/cos³α``.
2. A surface element ``dS`` at distance ``l`` along the same ray, whose normal makes the
   incidence angle ``γ`` with the reversed ray, subtends ``dΩ = dS·cos γ / l²``. The same
   paint per solid angle lands on it: ``q = Φ·dΩ/dS``.

Together::

    q(x) = q_ref(h·tan α) · (h/l)² · cos γ / cos³α
         = q_ref(h·tan α) · (l_ref/l)² · cos γ / cos α.

The second form is the textbook ``(h/l)²·cos γ/cos α`` correction *with h measured along the
ray* (``l_ref``). Writing it with the perpendicular standoff ``h`` instead drops two powers
of ``cos α`` and creates paint; the mass-balance tests (``∫ q dS = Q`` over a plane, tilted
gun included) catch exactly that. On the reference plane itself ``l = l_ref`` and
``γ = α``, so ``q = q_ref``, as it must.

In vectors, with ``u = x − p`` (not normalised) and the outward surface normal ``n``
(pointing towards the gun): ``cos α = u·a/|u|``, ``cos γ = −u·n/|u|`` and the pattern
coordinates are ``s1 = (u·e1)/((u·a)·tan θ1)``, ``s2 = (u·e2)/((u·a)·tan θ2)``. Then ::

    q(x) = Q / (tan θ1·tan θ2·N_β) · f(s1, s2) · (−u·n) / (u·a)³,

where ``f`` is the unit-peak pattern shape and ``N_β = B(½, β1+½)·B(½, β2)``. No square
root is needed, and the nominal standoff cancels: the film depends on the pose only through
the geometry of the rays. Changing the standoff changes ``l``; tilting the gun changes
``α``, ``γ`` and ``l`` together.

Assumptions (documented limits of the model): a point source and straight rays (no air-flow
deflection, no bounce-back, no electrostatic wrap), every ray that meets the surface sticks
(transfer efficiency is therefore a geometric *capture* proxy), no self-occlusion (fine for
plates and gently curved panels; a deep concave part would need ray casting), and a pattern
that scales conically with distance.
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
    g *= gun.flow_rate / (t1 * t2 * gun.shape_integral)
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
