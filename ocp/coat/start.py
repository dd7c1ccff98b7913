"""The start of the coat-optimal OCP: the best constant-speed raster, and the robot along it.

:func:`raster_cv` coats a part with a centred constant-speed raster of ``n`` passes a spacing
``d`` apart (run-out R beyond the ends) by the ordinary coat path and returns the film's CV over
the part; :func:`best_raster` minimises it over ``n`` and ``d`` (a scan, then a bounded scalar
refinement per ``n``). The speed does not change a constant-speed raster's CV (the film scales
as 1/S), so it stays the scenario's. :func:`robot_start` turns a raster plan into a joint
motion by the robot's closed-form IK, node by node of the OCP's phases: the warm start.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy import optimize
from scipy.interpolate import CubicSpline

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import coat_surface
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.coat.part import CoatPart, raster
from spraybench.ocp.coat.problem import PAINT, RAMP, TURN, CoatPhase, interval_lengths
from spraybench.ocp.paint.guess import quintic

#: The scenario's gun speed [m/s] (the seed's 0.5 m/s).
START_SPEED = 0.5
#: Ramp-up and turnaround durations of the start [s].
RAMP_S = 0.6
TURN_S = 0.6
#: Footprint motion per time sample of the raster search, in pattern radii [-] (the CV of the
#: search's rasters changes by < 1e-4 against the default R/100).
SEARCH_STEP_R = 0.02
#: IK sample step along a pass for the start's splines [s].
IK_STEP_S = 0.01


@dataclass(frozen=True)
class RasterPlan:
    """A centred constant-speed raster.

    Attributes:
        n_passes: number of passes.
        spacing: pass spacing d [m].
        speed: nozzle speed [m/s].
        run_out: travel beyond each end [m].
        standoff: nozzle height above the surface [m].
        cv: the film's CV over the part by the ordinary coat path (at the search's grid) [-].
    """

    n_passes: int
    spacing: float
    speed: float
    run_out: float
    standoff: float
    cv: float = float("nan")

    def centres(self, part: CoatPart) -> np.ndarray:
        """The passes' ``v`` [m], centred on the part."""
        k = np.arange(self.n_passes) - (self.n_passes - 1) / 2.0
        return part.size[1] / 2.0 + k * self.spacing

    def overlap(self, gun: SprayGun) -> float:
        """Overlap on the pattern width W [-] (``1 − d/W``)."""
        return 1.0 - self.spacing / gun.width

    def history(self, part: CoatPart) -> GunHistory:
        """The raster's gun history."""
        n = self.n_passes
        return raster(part, self.centres(part), np.full((n, 1), self.speed),
                      np.full((n, 2), self.run_out), self.standoff)


def raster_cv(part: CoatPart, gun: SprayGun, plan: RasterPlan, resolution: float, *,
              max_step: float | None = None) -> float:
    """CV of a raster's film over the part by the ordinary coat path (part samples only) [-]."""
    surface = part.samples(resolution, margin=0.0)
    res = coat_surface(plan.history(part), surface, gun, max_step=max_step)
    return float(res.metrics.part.cv)


def best_raster(part: CoatPart, gun: SprayGun, *, passes: tuple[int, ...] = (3, 4, 5),
                overlaps: tuple[float, float] = (0.0, 0.8), resolution: float = 0.01,
                scan: int = 9, speed: float = START_SPEED) -> RasterPlan:
    """The centred constant-speed raster with the smallest film CV over the part.

    The spacing is capped so that the outer passes' centre lines lie within R/2 of the part's
    edges (:func:`max_spacing`): a raster does not spray mostly beside the part.

    Args:
        part: the part.
        gun: the gun.
        passes: numbers of passes tried.
        overlaps: the overlap range scanned (fractions of W), cut by the cap.
        resolution: grid of the ordinary coat path [m].
        scan: scan points per number of passes before the refinement.
        speed: the constant speed [m/s].
    """
    best: RasterPlan | None = None
    for n in passes:
        def cv(o: float, n: int = n) -> float:
            plan = RasterPlan(n, (1.0 - o) * gun.width, speed, gun.radius, gun.standoff)
            return raster_cv(part, gun, plan, resolution, max_step=gun.radius * SEARCH_STEP_R)
        lo_o = max(overlaps[0], 1.0 - max_spacing(part, gun, n) / gun.width)
        grid = np.linspace(lo_o, overlaps[1], scan)
        vals = [cv(float(o)) for o in grid]
        i = int(np.argmin(vals))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, scan - 1)]
        r = optimize.minimize_scalar(cv, bounds=(lo, hi), method="bounded",
                                     options={"xatol": 1e-3})
        o, c = (float(r.x), float(r.fun)) if r.fun < vals[i] else (float(grid[i]), vals[i])
        if best is None or c < best.cv:
            best = RasterPlan(n, (1.0 - o) * gun.width, speed, gun.radius, gun.standoff, c)
    assert best is not None
    return best


def max_spacing(part: CoatPart, gun: SprayGun, n_passes: int) -> float:
    """Largest spacing with the outer centre lines within R/2 of the edges [m]."""
    return (part.size[1] + gun.radius) / max(n_passes - 1, 1)


def _ik_path(robot: Robot, part: CoatPart, u: np.ndarray, v: np.ndarray,
             branch: int | None) -> tuple[np.ndarray, int]:
    """Joint angles (M, 6) with the spot at ``(u, v)`` and the gun along −normal."""
    pts = part.point(u, v)
    axis = -part.normal(v)
    tangent = np.broadcast_to(_stroke(part), pts.shape)
    sols = robot.ik_paint(pts, tangent, axis)
    if branch is None:
        ok = [b for b in range(sols.shape[1]) if np.all(np.isfinite(sols[:, b]))]
        if not ok:
            raise InputError(f"coat optimize part '{part.name}'",
                             "out of the robot's reach: no IK branch reaches every point of "
                             "the start raster; move the part closer or make it smaller")
        branch = ok[0]
    q = sols[:, branch]
    if not np.all(np.isfinite(q)):
        raise InputError(f"coat optimize part '{part.name}'", "out of the robot's reach on the "
                         "start raster's IK branch; move the part or reduce the run-out")
    return np.unwrap(q, axis=0), branch


def _stroke(part: CoatPart) -> np.ndarray:
    """The hand's x axis while painting: against the part's ``u`` (the seed's T = −î)."""
    p = part.point(np.array([0.0, 1.0]), np.array([part.size[1] / 2] * 2))
    d = p[1] - p[0]
    return np.asarray(-d / np.linalg.norm(d))


def _quintic(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...], T: float,
             t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-joint quintic from (q, q̇, q̈) ``a`` at 0 to ``b`` at T (paint.guess.quintic)."""
    q, qd, qdd = quintic(a[0], a[1], a[2], b[0], b[1], b[2], T, t)
    return q, qd, qdd


State = tuple[np.ndarray, np.ndarray, np.ndarray]
Piece = tuple[str, float, Callable[[np.ndarray], State]]
#: A pass's timing: node times (from 0) [s] and the nozzle's ``u`` there [m].
Timing = tuple[np.ndarray, np.ndarray]


def constant_timings(part: CoatPart, plan: RasterPlan) -> list[Timing]:
    """The passes' timings at the plan's constant speed (serpentine, first along +u)."""
    size_u = part.size[0]
    out = []
    for k in range(plan.n_passes):
        a, b = -plan.run_out, size_u + plan.run_out
        u0, u1 = (a, b) if k % 2 == 0 else (b, a)
        T = abs(u1 - u0) / plan.speed
        t = np.linspace(0.0, T, max(8, math.ceil(T / IK_STEP_S) + 1))
        out.append((t, u0 + (u1 - u0) * t / T))
    return out


def joint_pieces(robot: Robot, part: CoatPart, centres: np.ndarray, timings: list[Timing],
                 ramp_s: float = RAMP_S, turn_s: float = TURN_S) -> list[Piece]:
    """The robot's motion along a raster, piece by piece: ramp-up, passes and turnarounds.

    Each pass is the IK of its stroke at its timing, splined in time; the ramp-up (from rest
    where a constant acceleration along the first pass's line would start) and each
    turnaround are joint quintics between the neighbouring states.

    Returns:
        ``(kind, duration, state(t))`` per piece, ``state`` giving (q, q̇, q̈) at local times.
    """
    branch: int | None = None
    passes: list[CubicSpline] = []
    for (t, u), v in zip(timings, centres, strict=True):
        q, branch = _ik_path(robot, part, u, np.full(t.size, v), branch)
        passes.append(CubicSpline(t, q, axis=0))

    def ends(cs: CubicSpline, t: float | np.ndarray) -> State:
        return cs(t), cs(t, 1), cs(t, 2)

    t0, u0 = timings[0]
    speed0 = abs(u0[1] - u0[0]) / (t0[1] - t0[0])
    back = u0[0] - np.sign(u0[1] - u0[0]) * 0.5 * speed0 * ramp_s
    q_rest, _ = _ik_path(robot, part, np.array([back]), centres[:1], branch)
    first = ends(passes[0], 0.0)
    q_rest = q_rest[0] + 2 * np.pi * np.round((first[0] - q_rest[0]) / (2 * np.pi))
    rest = (q_rest, np.zeros(6), np.zeros(6))
    pieces: list[Piece] = [(RAMP, ramp_s, partial(_quintic, rest, first, ramp_s))]
    for k, cs in enumerate(passes):
        if k:
            a, b = ends(passes[k - 1], passes[k - 1].x[-1]), ends(cs, 0.0)
            pieces.append((TURN, turn_s, partial(_quintic, a, b, turn_s)))
        pieces.append((PAINT, float(cs.x[-1]), partial(ends, cs)))
    return pieces


def robot_start(robot: Robot, part: CoatPart, plan: RasterPlan,
                phases: tuple[CoatPhase, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The start's node states, jerks and phase durations for the robot along a raster.

    The pieces of :func:`joint_pieces` at the plan's constant speed, their positions at the
    phases' nodes (the phases' durations must be the pieces'), joined by the C2 cubic spline
    through them from rest.

    Returns:
        ``(x, w, D)``: states (N + 1, 18) [rad, rad/s, rad/s²], jerks (N, 6) [rad/s³] (the
        spline's third derivative on each interval) and the durations (len(phases),) [s].
    """
    pieces = joint_pieces(robot, part, plan.centres(part), constant_timings(part, plan),
                          phases[0].guess_s, phases[2].guess_s if len(phases) > 2 else TURN_S)
    D = np.array([p.guess_s for p in phases])
    xs: list[np.ndarray] = []
    for (_, dur, state), ph in zip(pieces, phases, strict=True):
        seg = np.hstack(state(np.linspace(0.0, dur, ph.intervals + 1)))
        xs.append(seg if not xs else seg[1:])
    q = np.vstack(xs)[:, 0:6]
    tn = np.concatenate([[0.0], np.cumsum(interval_lengths(phases, D))])
    # the C2 cubic spline through the nodes' IK positions, from rest: a jerk-hold motion, so
    # the start satisfies the NLP's dynamics rows exactly (and is a feasible fallback)
    cs = CubicSpline(tn, q, axis=0, bc_type=((1, np.zeros(6)), "natural"))
    x = np.hstack([cs(tn), cs(tn, 1), cs(tn, 2)])
    return x, 6.0 * cs.c[0], D


def pieces_motion(robot: Robot, pieces: list[Piece], dt: float = 0.001
                  ) -> tuple[JointMotion, np.ndarray]:
    """The pieces sampled every ``dt`` [s] with RNEA torques, and the gun state (on on passes)."""
    ts: list[np.ndarray] = []
    qs: list[np.ndarray] = []
    on: list[np.ndarray] = []
    t0 = 0.0
    for kind, dur, state in pieces:
        n = max(2, math.ceil(dur / dt) + 1)
        tl = np.linspace(0.0, dur, n)
        if ts:
            tl = tl[1:]
        ts.append(t0 + tl)
        qs.append(np.hstack(state(tl)))
        on.append(np.full(tl.size, kind == PAINT))
        t0 += dur
    t, x = np.concatenate(ts), np.vstack(qs)
    tau = robot.rnea(x[:, 0:6], x[:, 6:12], x[:, 12:18])
    return JointMotion("raster", t, x[:, 0:6], x[:, 6:12], x[:, 12:18], tau=tau), \
        np.concatenate(on)


__all__ = ["START_SPEED", "RasterPlan", "best_raster", "constant_timings",
           "joint_pieces", "max_spacing", "pieces_motion", "raster_cv", "robot_start"]
