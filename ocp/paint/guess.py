"""The warm start of a painting OCP from its scenario's reference.

The warm start is the scenario's own reference (IK of the curve at constant speed, or the
overlapped-cubic teach-in), each phase mapped onto the reference's time window, preceded on
the ramp-up by a quintic from rest onto its start state (:func:`reference_guess`); without a
ramp-up on a smooth path, the clamped cubic spline of the reference is a feasible point
(:func:`clamped_spline_guess`).
"""

from __future__ import annotations

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.teach import TeachInfo
from spraybench.models.trajectory import SampledTrajectory
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.layout import JERK_STATE as J
from spraybench.ocp.nlp.problem import N_JOINTS
from spraybench.ocp.paint.evaluate import PaintWindow
from spraybench.ocp.paint.model import QDD, U
from spraybench.ocp.paint.phases import phase_starts
from spraybench.ocp.paint.problem import PaintProblem


def reference_windows(path: PaintPath, reference: SampledTrajectory, speed: float
                      ) -> tuple[PaintWindow, ...]:
    """Where the reference paints: its time windows of the painting segments.

    A smooth path's IK reference covers s = S·t; a teach-in covers the whole path in its
    duration; on a raster each pass runs between the times of the teach-in knots at its
    vertices.
    """
    if isinstance(path, CurvePath):
        return (PaintWindow(0.0, reference.duration, 0.0, path.length),)
    assert isinstance(path, PolylinePath)
    meta = reference.meta
    sv = path.vertex_arc_lengths
    if isinstance(meta, TeachInfo):
        pts = np.asarray(meta.knots.points)
        times = np.asarray(meta.knot_times_s)
        tv = np.array([times[int(np.argmin(np.linalg.norm(pts - v, axis=1)))]
                       for v in path.vertices])
    else:
        tv = sv / speed
    return tuple(PaintWindow(float(tv[k]), float(tv[k + 1]), float(sv[k]), float(sv[k + 1]))
                 for k in range(0, len(sv) - 1, 2))


def _phase_reference_windows(problem: PaintProblem, windows: tuple[PaintWindow, ...]
                             ) -> list[tuple[float, float]]:
    """The reference's time window of every phase (a point at its start for the ramp-up)."""
    out: list[tuple[float, float]] = []
    k = 0
    for p in problem.phases:
        if p.kind == "paint":
            out.append((windows[k].t0, windows[k].t1))
            k += 1
        elif p.kind == "turn":
            out.append((windows[k - 1].t1, windows[k].t0))
        else:
            out.append((windows[0].t0, windows[0].t0))
    return out


def quintic(x0: np.ndarray, v0: np.ndarray, a0: np.ndarray, x1: np.ndarray, v1: np.ndarray,
             a1: np.ndarray, T: float, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per-joint quintic from (x0, v0, a0) at 0 to (x1, v1, a1) at T, with two derivatives."""
    A = np.array([[T ** 3, T ** 4, T ** 5], [3 * T ** 2, 4 * T ** 3, 5 * T ** 4],
                  [6 * T, 12 * T ** 2, 20 * T ** 3]])
    rhs = np.vstack([x1 - x0 - v0 * T - a0 * T ** 2 / 2, v1 - v0 - a0 * T, a1 - a0])
    c3, c4, c5 = np.linalg.solve(A, rhs)
    s = t[:, None]
    q = x0 + v0 * s + a0 * s ** 2 / 2 + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5
    qd = v0 + a0 * s + 3 * c3 * s ** 2 + 4 * c4 * s ** 3 + 5 * c5 * s ** 4
    qdd = a0 + 6 * c3 * s + 12 * c4 * s ** 2 + 20 * c5 * s ** 3
    return q, qd, qdd


def reference_guess(problem: PaintProblem, reference: SampledTrajectory,
                    windows: tuple[PaintWindow, ...], name: str = "reference") -> Guess:
    """The warm start from the reference: each phase mapped onto the reference's window.

    Painting phases and turnarounds take the reference's motion over the same stretch (time
    scaled if the durations differ); the ramp-up is a quintic from the initial state onto the
    reference's start state. The jerk is the difference quotient of q̈ over each interval.
    """
    phases = problem.phases
    starts = phase_starts(phases)
    durations = problem.durations()
    N = problem.intervals
    x = np.zeros((N + 1, problem.nx))
    ref_w = _phase_reference_windows(problem, windows)
    for i, p in enumerate(phases):
        a, b = int(starts[i]), int(starts[i + 1])
        tl = np.linspace(0.0, durations[i], p.intervals + 1)
        if p.kind == "ramp":
            qr, qdr, qddr = reference.sample(np.array([ref_w[i][0]]))
            q0 = problem.initial.q
            z = np.zeros(N_JOINTS)
            q, qd, qdd = quintic(q0, problem.initial.qd, z, qr[0], qdr[0], qddr[0],
                                  durations[i], tl)
            u = np.full(tl.size, p.u_start)
        else:
            t0, t1 = ref_w[i]
            f = (t1 - t0) / durations[i]
            q, qd, qdd = reference.sample(t0 + f * tl)
            qd, qdd = qd * f, qdd * f * f
            frac = tl / durations[i]
            if p.painting:
                u = problem.path.u_of_s(p.s_start + frac * p.length_m)
            else:
                u = p.u_start + frac * (p.u_end - p.u_start)
        x[a:b + 1, J["q"]], x[a:b + 1, J["qd"]], x[a:b + 1, J["qdd"]] = q, qd, qdd
        x[a:b + 1, U] = u
    if problem.free:
        x[:, U + 1:] = durations[list(problem.free)]
    if not phases[0].kind == "ramp":
        x[0, J["q"]], x[0, J["qd"]] = problem.initial.q, problem.initial.qd
    h = problem.interval_lengths()
    w = np.diff(x[:, QDD:QDD + 6], axis=0) / h[:, None]
    return Guess(name, x, w)


def clamped_spline_guess(problem: PaintProblem, reference: SampledTrajectory,
                         windows: tuple[PaintWindow, ...]) -> Guess:
    """The reference as an exactly representable point of an on-path OCP (no ramp-up).

    On each phase, the C2 cubic spline through the reference's node positions, clamped to the
    reference's rates at both ends: a first-order-hold jerk motion that is on the path at
    every node, at speed at the segment ends, and off it by O(h⁴) between the nodes. For a
    smooth path (one painting phase) it is a feasible point of the NLP.
    """
    from scipy.interpolate import CubicSpline

    base = reference_guess(problem, reference, windows, name="reference spline")
    if problem.phases[0].kind == "ramp" or len(problem.phases) != 1:
        raise InputError("clamped_spline_guess", "needs a single painting phase without "
                         "ramp-up (from_rest=False on a smooth path)")
    t = np.concatenate([[0.0], np.cumsum(problem.interval_lengths())])
    x = base.x.copy()
    _qr, qdr, _ = reference.sample(np.array([windows[0].t0, windows[0].t1]))
    x[0, J["q"]], x[0, J["qd"]] = problem.initial.q, problem.initial.qd
    cs = CubicSpline(t, x[:, J["q"]], axis=0, bc_type=((1, x[0, J["qd"]]), (1, qdr[1])))
    x[:, J["qd"]] = cs(t, 1)
    x[:, J["qdd"]] = cs(t, 2)
    h = np.diff(t)
    w = np.diff(x[:, J["qdd"]], axis=0) / h[:, None]
    return Guess("reference spline", x, w)


__all__ = [
    "clamped_spline_guess", "quintic", "reference_guess", "reference_windows"]
