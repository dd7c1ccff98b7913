"""Painting motions measured with the robot's own functions: path, speed and gun-axis errors.

Whatever produced a joint motion — the painting OCP (reconstructed between its nodes), the
IK/teach-in reference, or the computed-torque closed loop — it is judged here the same way,
from q(t) and q̇(t) alone, with :meth:`models.robot.model.Robot.fk_nozzle` and
:meth:`models.robot.model.Robot.jacobian_nozzle`:

- the spray spot is nozzle + standoff·z_nozzle; its **path error** is its distance to the path
  (the closest point of the painting segment, found by projection from the planned arc length),
  so it measures leaving the path, not running early or late;
- the **speed error** is |v_spot|/S − 1, with v_spot = v_nozzle + ω × (standoff·z_nozzle) from
  the nozzle Jacobian (J q̇, no finite differences);
- the **orientation error** is the angle between z_nozzle and the path's gun axis at that closest
  point (the roll about the gun axis is not an error: the spray cone is axisymmetric).

Errors are taken over the painting windows only (the ramp-up and the plate's turnarounds are
gun-off motion). :func:`reconstruct_paint` rebuilds an OCP solution exactly between the nodes:
with a first-order hold of the jerk the joint motion is a cubic in time on every interval.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.robot.model import Robot
from spraybench.models.robot.spot import spot_kinematics
from spraybench.models.tolerances import COUNT_SLACK, TIME_ROUNDOFF_S
from spraybench.models.trajectory import HoldsMotion, JointMotion
from spraybench.ocp.nlp.layout import JERK_STATE

#: Sample interval of dense motions [s] (the coating's gun-pose history step).
DENSE_DT_S = 0.001
#: Projection iterations onto a curve (each multiplies the distance error by ~κ·d).
PROJECTION_ITERATIONS = 4
#: Gauss–Legendre points per panel, and the longest panel [s], of the energy quadrature.
GAUSS_POINTS = 3
MAX_PANEL_S = 0.005


@dataclass(frozen=True)
class PaintWindow:
    """A stretch of a motion that paints: time [t0, t1] covers arc length [s0, s1] linearly.

    Attributes:
        t0: start time [s].
        t1: end time [s].
        s0: arc length at t0 [m].
        s1: arc length at t1 [m].
    """

    t0: float
    t1: float
    s0: float
    s1: float

    def planned_s(self, t: np.ndarray) -> np.ndarray:
        """The arc length planned at times ``t`` (linear in time) [m]."""
        f = (np.asarray(t, dtype=float) - self.t0) / (self.t1 - self.t0)
        return self.s0 + np.clip(f, 0.0, 1.0) * (self.s1 - self.s0)


@dataclass(frozen=True)
class DenseMotion(HoldsMotion):
    """A joint motion on a dense grid (τ from the robot's RNEA) and its painting windows.

    ``name``, ``t``, ``q``, ``qd``, ``qdd`` and ``tau`` are the motion's.

    Attributes:
        motion: the joint motion (times increasing, with ``tau``).
        windows: the painting windows.
    """

    motion: JointMotion = field(repr=False)
    windows: tuple[PaintWindow, ...]

    def painting(self) -> np.ndarray:
        """Boolean mask (M,) of the samples inside a painting window."""
        mask = np.zeros(self.t.size, dtype=bool)
        for w in self.windows:
            mask |= (self.t >= w.t0 - TIME_ROUNDOFF_S) & (self.t <= w.t1 + TIME_ROUNDOFF_S)
        return mask

    def peak_torque(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Max |τ_i| per joint over the samples (or a mask of them) (6,) [N m]."""
        return self.motion.peak_torque(mask)


def travel_frame(path: PaintPath, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Surface points, unit directions of travel and gun axes at arc lengths ``s``, (n, 3)."""
    fr = path.frame(s)
    if isinstance(path, CurvePath):
        T = path.curve.frenet(path.u_of_s(s)).T
    elif isinstance(path, PolylinePath):
        T = path.direction(s)
    else:  # pragma: no cover - only the two kinds exist
        raise TypeError(f"unsupported path {path!r}")
    return fr.p, T, fr.n


def project(path: PaintPath, points: np.ndarray, s_guess: np.ndarray, s_lo: np.ndarray,
            s_hi: np.ndarray) -> np.ndarray:
    """Arc lengths of the closest path points to ``points``, started at ``s_guess``.

    Gauss–Newton steps s ← s + (x − p(s))·T(s) within [s_lo, s_hi] (one step is exact on a
    straight segment).
    """
    s = np.clip(np.asarray(s_guess, dtype=float), s_lo, s_hi)
    for _ in range(PROJECTION_ITERATIONS):
        p, T, _ = travel_frame(path, s)
        s = np.clip(s + np.einsum("mi,mi->m", points - p, T), s_lo, s_hi)
        if isinstance(path, PolylinePath) and path.straight_passes:
            break
    return s


def path_measures(robot: Robot, path: PaintPath, speed: float, motion: DenseMotion
                  ) -> dict[str, float]:
    """Path, speed and gun-axis errors of a motion over its painting windows (FK only).

    Returns:
        ``max_path_error_m``, ``rms_path_error_m``, ``speed_error_rel`` (max |v|/S − 1),
        ``speed_error_rms_rel``, ``max_orientation_error_deg`` and ``painting_samples``.
    """
    mask = motion.painting()
    t, q, qd = motion.t[mask], motion.q[mask], motion.qd[mask]
    spot, v, R = spot_kinematics(robot, q, qd, robot.params.tool.standoff, origin="nozzle")
    z = R[:, :, 2]
    s_guess = np.empty(t.size)
    lo = np.empty(t.size)
    hi = np.empty(t.size)
    for w in motion.windows:
        inside = (t >= w.t0 - TIME_ROUNDOFF_S) & (t <= w.t1 + TIME_ROUNDOFF_S)
        s_guess[inside] = w.planned_s(t[inside])
        lo[inside], hi[inside] = min(w.s0, w.s1), max(w.s0, w.s1)
    s = project(path, spot, s_guess, lo, hi)
    p, _, n = travel_frame(path, s)
    dist = np.linalg.norm(spot - p, axis=1)
    speed_rel = np.linalg.norm(v, axis=1) / speed - 1.0
    angle = np.degrees(np.arccos(np.clip(np.einsum("mi,mi->m", z, n), -1.0, 1.0)))
    return {"max_path_error_m": float(dist.max()),
            "rms_path_error_m": float(np.sqrt(np.mean(dist ** 2))),
            "speed_error_rel": float(np.abs(speed_rel).max()),
            "speed_error_rms_rel": float(np.sqrt(np.mean(speed_rel ** 2))),
            "max_orientation_error_deg": float(angle.max()),
            "painting_samples": float(t.size)}


def cubic_motion(t_nodes: np.ndarray, x: np.ndarray, w: np.ndarray, t: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ of a first-order-hold jerk motion at times ``t`` (exact between the nodes).

    Args:
        t_nodes: physical node times (N + 1,) [s].
        x: node states (N + 1, ≥ 18), columns q, q̇, q̈.
        w: jerks (N, 6) [rad/s³].
        t: evaluation times [s] within [t_0, t_N].
    """
    N = w.shape[0]
    k = np.clip(np.searchsorted(t_nodes, t, side="right") - 1, 0, N - 1)
    s = (t - t_nodes[k])[:, None]
    L = JERK_STATE
    q0, v0, a0, j = x[k, L["q"]], x[k, L["qd"]], x[k, L["qdd"]], w[k]
    q = q0 + v0 * s + a0 * s ** 2 / 2 + j * s ** 3 / 6
    qd = v0 + a0 * s + j * s ** 2 / 2
    qdd = a0 + j * s
    return q, qd, qdd


def gauss_panels(t_nodes: np.ndarray, points: int = GAUSS_POINTS,
                 max_panel: float = MAX_PANEL_S) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre times and weights on every interval of ``t_nodes``."""
    xi, wi = np.polynomial.legendre.leggauss(points)
    ts, ws = [], []
    for a, b in itertools.pairwise(t_nodes):
        m = max(1, int(np.ceil((b - a) / max_panel - COUNT_SLACK)))
        edges = np.linspace(a, b, m + 1)
        half = 0.5 * np.diff(edges)[:, None]
        mid = 0.5 * (edges[:-1] + edges[1:])[:, None]
        ts.append((mid + half * xi[None, :]).ravel())
        ws.append((half * wi[None, :]).ravel())
    return np.concatenate(ts), np.concatenate(ws)


def energies(robot: Robot, t: np.ndarray, weights: np.ndarray, q: np.ndarray, qd: np.ndarray,
             qdd: np.ndarray, f_tool: np.ndarray) -> dict[str, float]:
    """∫τᵀτ dt [N²m²s], ∫q̈ᵀq̈ dt [rad²/s³] and the positive mechanical work [J] by quadrature."""
    tau = robot.rnea(q, qd, qdd, f_tool)
    power = tau * qd
    return {"effort_N2m2s": float(weights @ np.sum(tau ** 2, axis=1)),
            "qdd_effort": float(weights @ np.sum(qdd ** 2, axis=1)),
            "energy_J": float(weights @ np.sum(np.maximum(power, 0.0), axis=1)),
            "net_work_J": float(weights @ np.sum(power, axis=1))}


__all__ = ["DENSE_DT_S", "DenseMotion", "PaintWindow", "cubic_motion", "energies",
           "gauss_panels", "path_measures", "project", "travel_frame"]
