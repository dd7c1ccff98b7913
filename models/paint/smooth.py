"""The smooth deposition rate: the gun of :mod:`models.paint.gun` with a soft cone edge.

The rate of :func:`models.paint.rate.rate_matrix` for a circular pattern is ::

    q(x) = K · (1 − ρ²)_+^(β−1) · (−u·n) / (u·a)³,      K = Q/(tan²θ·N_β)

(:attr:`models.paint.gun.SprayGun.rate_scale`), with ``u = x − p`` from the nozzle to the
point and ``ρ² = (|u|² − (u·a)²)/((u·a)·tan θ)²`` the squared distance from the axis in cone
radii. Its cone edge ``(·)_+^(β−1)`` has an infinite slope at ρ = 1 for β < 2 (the seed's
β = 1.5 is a square root), so a gradient-based optimiser that moves the gun sees a kink at the
footprint's rim. The smooth rate replaces the edge by a softplus of width ``ε`` (in units of
ρ²)::

    (1 − ρ²)_+  →  ε·log(1 + exp((1 − ρ²)/ε)),

evaluated through its logarithm (a stable softplus) so that nothing overflows or divides by
zero far inside or outside the cone (:func:`soft_log_base`). As ε → 0 it is the exact rate;
the error is confined to a band of width ~ε around the rim (tests: the exact limit and
the convergence).
The same formula runs on NumPy arrays and on CasADi expressions (:class:`Ops`): one source for
the coat-optimal OCP's film (:mod:`ocp.coat`) and its numerical checks. The assumptions are
the exact rate's (``docs/spray-gun.md``); the smooth rate also assumes the point faces the
gun (``−u·n > 0``), which holds for every gun pose within the standoff and gun-axis bands of
:mod:`ocp.coat` over the parts painted there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.surface import SurfaceSamples

#: Default width ε of the soft cone edge, in units of ρ² [-].
DEFAULT_SOFTNESS = 0.02
#: Below this value of (1 − ρ²)/ε the log-softplus is continued linearly [-] (its slope is
#: 1 − O(e^z) there): exp of a large negative number never reaches the logarithm.
LOG_SOFTPLUS_FLOOR = -30.0


@dataclass(frozen=True)
class Ops:
    """The elementary functions of one backend (NumPy arrays or CasADi expressions)."""

    exp: Any
    log: Any
    log1p: Any
    fmax: Any
    fabs: Any


NUMPY = Ops(exp=np.exp, log=np.log, log1p=np.log1p, fmax=np.maximum, fabs=np.abs)
CASADI = Ops(exp=ca.exp, log=ca.log, log1p=ca.log1p, fmax=ca.fmax, fabs=ca.fabs)


def soft_log_base(base: Any, softness: float, ops: Ops) -> Any:
    """``log(ε·log(1 + exp(b/ε)))``: the logarithm of the softened pattern base ``b = 1 − ρ²``.

    Args:
        base: ``1 − ρ²`` [-] (array or expression).
        softness: ε > 0 [-].
        ops: the backend.

    Returns:
        The logarithm (same shape), continued linearly below :data:`LOG_SOFTPLUS_FLOOR`.
    """
    z = base / softness
    zc = ops.fmax(z, LOG_SOFTPLUS_FLOOR)
    softplus = ops.fmax(zc, 0.0) + ops.log1p(ops.exp(-ops.fabs(zc)))  # log(1 + e^z), stable
    return math.log(softness) + ops.log(softplus) + (z - zc)


def smooth_rate(gun: SprayGun, points: np.ndarray, normals: np.ndarray, nozzle: Any, axis: Any,
                *, softness: float = DEFAULT_SOFTNESS, ops: Ops = NUMPY) -> Any:
    """Film growth rate at surface points for one gun pose, with a soft cone edge [m/s].

    Args:
        gun: the gun (circular pattern).
        points: surface points (N, 3) [m].
        normals: unit outward normals (N, 3), towards the gun.
        nozzle: nozzle position (3,) [m] (NumPy array, or CasADi 3×1 expression).
        axis: unit gun axis (3,), pointing at the surface (same kind as ``nozzle``).
        softness: width ε of the soft edge [-], > 0.
        ops: :data:`NUMPY` or :data:`CASADI` (then the result is an N×1 expression).

    Returns:
        Rates (N,) [m/s] (or an N×1 CasADi expression).

    Raises:
        InputError: an elliptical gun or a non-positive softness.
    """
    _check(gun, softness)
    X = np.asarray(points, dtype=float)
    Nrm = np.asarray(normals, dtype=float)
    origin = X.mean(axis=0)  # a local origin, as in rate_matrix (no cancellation)
    X = X - origin
    if ops is CASADI:
        Xd, Nd = ca.DM(X), ca.DM(Nrm)
        p = nozzle - ca.DM(origin)
        ua = ca.mtimes(Xd, axis) - ca.dot(p, axis)
        dist2 = ca.DM(np.einsum("ij,ij->i", X, X)) - 2.0 * ca.mtimes(Xd, p) + ca.dot(p, p)
        un = ca.mtimes(Nd, p) - ca.DM(np.einsum("ij,ij->i", X, Nrm))
    else:
        p = np.asarray(nozzle, dtype=float) - origin
        a = np.asarray(axis, dtype=float)
        ua = X @ a - p @ a
        dist2 = np.einsum("ij,ij->i", X, X) - 2.0 * (X @ p) + p @ p
        un = Nrm @ p - np.einsum("ij,ij->i", X, Nrm)
    return _rate(gun, ua, dist2, un, softness, ops)


def smooth_rate_point(gun: SprayGun, point: Any, normal: Any, nozzle: Any, axis: Any, *,
                      softness: float = DEFAULT_SOFTNESS) -> ca.SX:
    """The smooth rate at one surface point, all four vectors CasADi 3×1 expressions [m/s].

    The point is an input here (not a constant), so that one small function, mapped over
    the points and the gun poses, serves every part and compiles to a short loop.

    Args:
        gun: the gun (circular pattern).
        point: surface point [m].
        normal: unit outward normal.
        nozzle: nozzle position [m].
        axis: unit gun axis, pointing at the surface.
        softness: width ε of the soft edge [-].
    """
    _check(gun, softness)
    u = point - nozzle
    ua = ca.dot(u, axis)
    return _rate(gun, ua, ca.dot(u, u), -ca.dot(u, normal), softness, CASADI)


def _check(gun: SprayGun, softness: float) -> None:
    if gun.is_elliptical:
        raise InputError("smooth deposition rate", "needs a circular pattern (beta_minor and "
                         "half_angle_minor None)")
    if not (math.isfinite(softness) and softness > 0.0):
        raise InputError("smooth deposition rate softness", f"must be > 0, got {softness!r}")


def _rate(gun: SprayGun, ua: Any, dist2: Any, un: Any, softness: float, ops: Ops) -> Any:
    """``K·exp((β − 1)·log softplus_ε(1 − ρ²))·(−u·n)/(u·a)³`` from u·a, |u|² and −u·n."""
    t = math.tan(gun.half_angle)
    rho2 = (dist2 - ua * ua) / (ua * ua * (t * t))
    shape = ops.exp((gun.beta - 1.0) * soft_log_base(1.0 - rho2, softness, ops))
    return gun.rate_scale * shape * un / (ua * ua * ua)


def smooth_film(history: GunHistory, surface: SurfaceSamples, gun: SprayGun, *,
                softness: float = DEFAULT_SOFTNESS) -> np.ndarray:
    """Film thickness of a history with the smooth rate (trapezoid rule in time) [m].

    The NumPy twin of the coat-optimal OCP's film: the same rate, the history's own samples
    (no resampling), for checks and for the OCP's value at its start.

    Args:
        history: gun poses (the trigger weights the samples).
        surface: the sampled surface.
        gun: the gun (circular).
        softness: width ε of the soft edge [-].

    Returns:
        Thickness (N,) [m].
    """
    w = history.time_weights()
    film = np.zeros(surface.n_samples)
    for k in np.flatnonzero(w > 0.0):
        film += w[k] * smooth_rate(gun, surface.points, surface.normals,
                                   history.nozzle_positions[k], history.axes[k],
                                   softness=softness)
    return film


__all__ = ["CASADI", "DEFAULT_SOFTNESS", "NUMPY", "Ops", "smooth_film", "smooth_rate",
           "smooth_rate_point", "soft_log_base"]
