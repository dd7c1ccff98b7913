"""Kinematic gun-speed optimisation without the robot, in the style of Chen & Xi (2006).

The CAD-guided planners fix the passes and optimise the gun's speed along them for a uniform
film, ignoring the robot. Here: the passes of a raster (their ``v`` fixed), the gun
perpendicular at the standoff, and along each pass the *time per metre* ``c(u) = 1/speed``
piecewise linear between ``knots`` equally spaced knots. The film is then linear in the knot
values, ``T = G c`` with ``G`` from the exact rate (:func:`models.paint.rate.rate_matrix`)
integrated along each pass, so the best profile is a bounded linear least-squares problem
(``min Σ_p A_p (T_p − H)²`` with ``1/v_max ≤ c ≤ 1/v_min``, :func:`scipy.optimize.lsq_linear`):
its optimum is global. The robot then has to execute the result
(:func:`ocp.coat.start.joint_pieces` with :func:`timings`), which is where the comparison
with the coat-optimal OCP lies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory, concatenate
from spraybench.models.paint.rate import rate_matrix
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.ocp.coat.part import CoatPart, off_move
from spraybench.ocp.coat.start import RasterPlan, Timing

#: Knots of the inverse-speed profile per pass.
KNOTS = 9
#: Sample step along a pass for the film's matrix [m].
STEP_M = 0.004


@dataclass(frozen=True)
class SpeedProfile:
    """Per-pass inverse-speed knots along a raster's passes.

    Attributes:
        plan: the raster (its passes, run-out and standoff; its speed is the start).
        c: time per metre at the knots (n_passes, K) [s/m], from each pass's start.
        cost: the least-squares residual ``Σ A (T − H)²/(A H²)`` at the optimum [-].
    """

    plan: RasterPlan
    c: np.ndarray
    cost: float

    def speeds(self, f: np.ndarray) -> np.ndarray:
        """Speeds (n_passes, len(f)) at fractions ``f`` of each pass [m/s]."""
        k = np.linspace(0.0, 1.0, self.c.shape[1])
        return np.stack([1.0 / np.interp(f, k, ck) for ck in self.c])


def _pass_samples(part: CoatPart, plan: RasterPlan, k: int, v: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(f, u, nozzles, axes)`` along pass k (fractions from its start, serpentine)."""
    size_u = part.size[0]
    a, b = -plan.run_out, size_u + plan.run_out
    u0, u1 = (a, b) if k % 2 == 0 else (b, a)
    n = int(np.ceil(abs(u1 - u0) / STEP_M)) + 1
    f = np.linspace(0.0, 1.0, n)
    u = u0 + f * (u1 - u0)
    vv = np.full(n, v)
    return f, u, part.point(u, vv, plan.standoff), -part.normal(vv)


def optimise_speeds(part: CoatPart, gun: SprayGun, plan: RasterPlan, film: SurfaceSamples,
                    target: float, *, knots: int = KNOTS, speed_min: float = 0.1,
                    speed_max: float = 1.5) -> SpeedProfile:
    """The inverse-speed knots minimising the film's squared deviation from ``target``.

    Args:
        part: the part.
        gun: the gun.
        plan: the raster (its passes stay where they are).
        film: the film's sample points (part only).
        target: target thickness H [m].
        knots: knots per pass.
        speed_min: least speed [m/s].
        speed_max: largest speed [m/s].
    """
    cols = []
    kn = np.linspace(0.0, 1.0, knots)
    length = part.size[0] + 2 * plan.run_out
    for k, v in enumerate(plan.centres(part)):
        f, _, noz, ax = _pass_samples(part, plan, k, float(v))
        R = rate_matrix(gun, film.points, film.normals, noz, ax)  # (P, M) [m/s]
        wu = np.full(f.size, length / (f.size - 1))
        wu[[0, -1]] *= 0.5  # trapezoid in u: dt = c(u) du
        hat = np.clip(1.0 - np.abs(f[:, None] - kn[None, :]) * (knots - 1), 0.0, None)
        cols.append(R @ (wu[:, None] * hat))
    G = np.hstack(cols)
    sw = np.sqrt(film.weights / film.weights.sum())[:, None] / target
    res = lsq_linear(sw * G, sw[:, 0] * target, bounds=(1.0 / speed_max, 1.0 / speed_min))
    return SpeedProfile(plan=plan, c=res.x.reshape(plan.n_passes, knots),
                        cost=float(np.sum((sw[:, 0] * (G @ res.x - target)) ** 2)))


def timings(part: CoatPart, profile: SpeedProfile) -> list[Timing]:
    """The passes' timings ``(t, u)`` of a speed profile (t = ∫ c du, trapezoid)."""
    out = []
    length = part.size[0] + 2 * profile.plan.run_out
    for k, v in enumerate(profile.plan.centres(part)):
        f, u, _, _ = _pass_samples(part, profile.plan, k, float(v))
        c = np.interp(f, np.linspace(0.0, 1.0, profile.c.shape[1]), profile.c[k])
        t = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * np.diff(f) * length)])
        out.append((t, u))
    return out


def profile_history(part: CoatPart, profile: SpeedProfile) -> GunHistory:
    """The kinematic gun history of a speed profile (trigger off on the moves between passes)."""
    pieces: list[GunHistory] = []
    t0 = 0.0
    for k, ((t, _), v) in enumerate(zip(timings(part, profile), profile.plan.centres(part),
                                        strict=True)):
        _, _, noz, ax = _pass_samples(part, profile.plan, k, float(v))
        if pieces:
            pieces.append(off_move(pieces[-1], noz[0], ax[0], t0, 1.0))
            t0 += 1.0
        pieces.append(GunHistory(times=t0 + t, nozzle_positions=noz, axes=ax))
        t0 += float(t[-1])
    return concatenate(pieces)


__all__ = ["KNOTS", "SpeedProfile", "optimise_speeds", "profile_history", "timings"]
