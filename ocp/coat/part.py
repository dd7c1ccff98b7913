"""The parts of the coat-optimal OCP: one interface over the plate and the cylinder panel.

A part is painted by passes along its ``u`` coordinate stacked along ``v`` (the plate's
edges, the cylinder's axis and arc length). :class:`CoatPart` gives the OCP what it needs of
either: part coordinates ``(u, v, h)`` and the outward normal as CasADi expressions, world
points of part coordinates, the film samples, the ordinary coat path
(:func:`models.paint.coating.coat_plate` / :func:`~models.paint.coating.coat_surface`), and
constant-speed raster gun histories with arbitrary pass positions (:func:`raster`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import CoatingResult, coat_plate, coat_surface
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory, concatenate
from spraybench.models.parts.cylinder import CylinderPanel, seed_cylinder
from spraybench.models.parts.plate import RectangularPlate, seed_plate
from spraybench.models.parts.surface import SurfaceSamples, parametric_surface
from spraybench.models.tolerances import MIN_TRANSIT_S

#: The parts ``coat optimize`` knows by name.
PARTS: tuple[str, ...] = ("plate", "cylinder")


@dataclass(frozen=True)
class CoatPart:
    """A plate or a cylinder panel, seen through part coordinates.

    Attributes:
        shape: the part (in the robot's base frame).
    """

    shape: RectangularPlate | CylinderPanel

    @property
    def name(self) -> str:
        """The part's name."""
        return self.shape.name

    @property
    def size(self) -> tuple[float, float]:
        """``(size_u, size_v)`` [m]."""
        return (self.shape.size_u, self.shape.size_v)

    def local_expr(self, p: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """``(u, v, h, n)`` of a point (3×1): part coordinates [m] and outward normal."""
        s = self.shape
        if isinstance(s, CylinderPanel):
            return s.local_expr(p)
        d = p - ca.DM(np.asarray(s.origin, float))
        n = ca.DM(s.normal)
        return ca.dot(d, ca.DM(s.u_axis)), ca.dot(d, ca.DM(s.v_axis)), ca.dot(d, n), n

    def point(self, u: np.ndarray, v: np.ndarray, h: np.ndarray | float = 0.0) -> np.ndarray:
        """World points (…, 3) of part coordinates [m]."""
        s = self.shape
        if isinstance(s, CylinderPanel):
            return s.point(u, v, h)
        return np.asarray(s.point(u, v) + np.asarray(h, float)[..., None] * s.normal)

    def normal(self, v: np.ndarray) -> np.ndarray:
        """Outward normals (…, 3) along the passes at ``v`` (constant along ``u``)."""
        s = self.shape
        if isinstance(s, CylinderPanel):
            return s.outward_normal(v)
        return np.broadcast_to(s.normal, (*np.shape(v), 3)).copy()

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """``(u, v, h)`` of points (N, 3)."""
        return self.shape.to_local(points)

    def samples(self, resolution: float, *, margin: float | None = None) -> SurfaceSamples:
        """The part's samples at ``resolution`` [m] (``margin`` default the part's)."""
        changes: dict[str, float] = {"resolution": resolution}
        if margin is not None:
            changes["margin"] = margin
        return replace(self.shape, **changes).samples()  # type: ignore[arg-type]

    def film_samples(self, n_u: int, n_v: int) -> SurfaceSamples:
        """Midpoint samples of the part alone on an ``n_u × n_v`` grid (no margin)."""
        s = self.shape
        flip = isinstance(s, CylinderPanel)
        return parametric_surface(lambda u, v: self.point(u, v), (0.0, s.size_u),
                                  (0.0, s.size_v), n_u, n_v, flip_normals=flip)

    def coat(self, history: GunHistory, gun: SprayGun, resolution: float, *,
             max_step: float | None = None) -> CoatingResult:
        """The ordinary coat path of a gun history at ``resolution`` [m].

        ``max_step`` is the footprint motion per time sample [m] (default
        :func:`models.paint.deposition.default_max_step`).
        """
        s = replace(self.shape, resolution=resolution)
        if isinstance(s, RectangularPlate):
            return coat_plate(history, s, gun, max_step=max_step)
        return coat_surface(history, s.samples(), gun, max_step=max_step)


def coat_part(name: str) -> CoatPart:
    """A part by name (:data:`PARTS`): the seed's plate or the cylinder panel.

    Raises:
        InputError: an unknown name.
    """
    if name == "plate":
        return CoatPart(seed_plate())
    if name == "cylinder":
        return CoatPart(seed_cylinder())
    raise InputError("coat optimize scenario", f"unknown part {name!r}; use one of "
                     f"{', '.join(PARTS)} or a job file")


def pass_history(part: CoatPart, v: float, u0: float, u1: float, speeds: np.ndarray,
                 standoff: float, t0: float, step: float) -> GunHistory:
    """One straight pass from ``u0`` to ``u1`` at ``v``, its speed piecewise linear in ``u``.

    Args:
        part: the part.
        v: the pass's ``v`` [m].
        u0: start of the pass [m].
        u1: end of the pass [m].
        speeds: nozzle speeds at equally spaced knots from ``u0`` to ``u1`` (K >= 1) [m/s].
        standoff: nozzle height above the surface [m].
        t0: start time [s].
        step: sample spacing along the pass [m].

    Returns:
        The pass's history, trigger on.
    """
    length = abs(u1 - u0)
    n = max(2, math.ceil(length / step) + 1)
    f = np.linspace(0.0, 1.0, n)
    sp = np.asarray(speeds, float)
    speed = np.interp(f, np.linspace(0.0, 1.0, sp.size), sp) if sp.size > 1 else np.full(n, sp[0])
    if np.any(speed <= 0.0):
        raise InputError("pass speeds", "must be > 0 [m/s]")
    inv = 1.0 / speed
    t = t0 + np.concatenate(([0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(f) * length)))
    u = u0 + f * (u1 - u0)
    vv = np.full(n, v)
    pos = part.point(u, vv, standoff)
    axes = -part.normal(vv)
    return GunHistory(times=t, nozzle_positions=pos, axes=axes)


def off_move(prev: GunHistory, nozzle: np.ndarray, axis: np.ndarray, t0: float, dt: float
             ) -> GunHistory:
    """A straight move with the gun off from the end of ``prev`` to a pose, from ``t0`` [s].

    Args:
        prev: the history the move starts from (its last pose).
        nozzle: the nozzle position the move ends at [m].
        axis: the gun axis it ends with.
        t0: start time [s].
        dt: duration [s].
    """
    return GunHistory(times=np.array([t0, t0 + dt]),
                      nozzle_positions=np.stack([prev.nozzle_positions[-1], nozzle]),
                      axes=np.stack([prev.axes[-1], axis]), trigger=np.zeros(2))


def raster(part: CoatPart, centres: np.ndarray, speeds: np.ndarray, run_out: np.ndarray,
           standoff: float, step: float = 0.005) -> GunHistory:
    """A serpentine raster: pass k at ``v = centres[k]``, trigger off on the straight moves.

    Args:
        part: the part.
        centres: the passes' ``v`` (n,) [m].
        speeds: per pass the knot speeds (n, K) [m/s] (K = 1: constant speed).
        run_out: per pass the travel beyond each end (n, 2) [m]: before ``u = 0`` and after
            ``u = size_u`` (a negative value stops short of the edge).
        standoff: nozzle height above the surface [m].
        step: sample spacing [m].

    Returns:
        The history (the first pass runs along +u).
    """
    size_u = part.size[0]
    pieces: list[GunHistory] = []
    t = 0.0
    for k, v in enumerate(np.asarray(centres, float)):
        a, b = -run_out[k][0], size_u + run_out[k][1]
        u0, u1 = (a, b) if k % 2 == 0 else (b, a)
        piece = pass_history(part, float(v), u0, u1, np.atleast_1d(speeds[k]), standoff, t, step)
        if pieces:
            prev = pieces[-1]
            p0, p1 = prev.nozzle_positions[-1], piece.nozzle_positions[0]
            dt = max(float(np.linalg.norm(p1 - p0)) / float(np.min(speeds[k])), MIN_TRANSIT_S)
            pieces.append(off_move(prev, p1, piece.axes[0], t, dt))
            piece = GunHistory(times=piece.times + dt, nozzle_positions=piece.nozzle_positions,
                               axes=piece.axes)
        pieces.append(piece)
        t = float(pieces[-1].times[-1])
    return concatenate(pieces)


__all__ = ["PARTS", "CoatPart", "coat_part", "off_move", "pass_history", "raster"]
