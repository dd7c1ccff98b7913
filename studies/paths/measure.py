"""Measuring a joint trajectory against its path: spot kinematics, distances, deviations.

The spray spot by FK (:func:`models.robot.spot.spot_kinematics`), the angle between hand
rotations, the distance to a dense polyline, and from them the deviation of a taught trajectory
from the analytic one (:func:`teach_deviation`) and from the plate's raster
(:func:`plate_statistics`). Round-off residuals enter the key numbers as decade bounds
(:func:`studies.io.decade_bound`).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.path_trajectory import time_grid
from spraybench.models.paths.teach import TaughtTrajectory
from spraybench.models.paths.trajectory_info import path_info
from spraybench.models.robot.model import Robot
from spraybench.models.robot.spot import spot_kinematics
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.io import decade_bound  # re-exported (moved to studies.io)

#: Samples of normalised time at which taught and analytic trajectories are compared.
COMPARE_SAMPLES = 4001
#: Samples of the dense curve used for the nearest-point distance.
CURVE_SAMPLES = 20001
#: Distances from the raster corners beyond which the plate's statistics are also given [m].
CORNER_ZONES_M = (0.0, 0.05, 0.10)


# ----------------------------------------------------------------------------- geometry

def rotation_angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Angle of ``Raᵀ Rb`` per sample [deg] (robust near 0: from the skew part)."""
    Rr = np.einsum("nji,njk->nik", Ra, Rb)
    skew = np.stack([Rr[:, 2, 1] - Rr[:, 1, 2], Rr[:, 0, 2] - Rr[:, 2, 0],
                     Rr[:, 1, 0] - Rr[:, 0, 1]], axis=1)
    c = 0.5 * (np.trace(Rr, axis1=1, axis2=2) - 1.0)
    return np.degrees(np.arctan2(0.5 * np.linalg.norm(skew, axis=1), c))


def nearest_on_polyline(points: np.ndarray, vertices: np.ndarray, s_vertices: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Distance of points to a dense polyline and the arc length of the nearest point.

    A k-d tree finds the nearest vertex; the point is projected on the two segments at it.

    Returns:
        ``(distance, s)``, each (N,) [m].
    """
    tree = cKDTree(vertices)
    _, idx = tree.query(points)
    best_d = np.full(len(points), np.inf)
    best_s = np.zeros(len(points))
    for off in (-1, 0):
        i0 = np.clip(idx + off, 0, len(vertices) - 2)
        a, b = vertices[i0], vertices[i0 + 1]
        ab = b - a
        f = np.clip(np.sum((points - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        d = np.linalg.norm(points - (a + f[:, None] * ab), axis=1)
        better = d < best_d
        best_d[better] = d[better]
        best_s[better] = (s_vertices[i0] + f * (s_vertices[i0 + 1] - s_vertices[i0]))[better]
    return best_d, best_s


# ----------------------------------------------------------------------------- teach-in checks

def teach_deviation(robot: Robot, taught: TaughtTrajectory, reference: SampledTrajectory,
                    interpolant: Any = None) -> dict[str, float]:
    """Deviation of a taught trajectory from the analytic one along the same curve.

    Two comparisons: at **equal normalised time** ``τ = t/T`` (both run from the first to the
    last knot; this includes the timing difference of chord-length against arc-length
    parametrisation), and at the **same path point** (the analytic configuration at the curve
    point nearest to the taught spot: the interpolation error alone).

    Args:
        robot: the robot.
        taught: the teach-in trajectory.
        reference: the analytic trajectory along the curve (its ``meta`` a ``PathInfo``).
        interpolant: evaluate this instead of ``taught.interpolant`` (same knots and times).

    Returns:
        ``joint_rad``, ``joint_same_point_rad``, ``position_mm``, ``path_deviation_mm``,
        ``speed_pct`` (of the spot speed against the reference speed ``S``),
        ``orientation_deg``, ``orientation_same_point_deg``, ``gun_axis_same_point_deg``.
    """
    interp = taught.interpolant if interpolant is None else interpolant
    tau = np.linspace(0.0, 1.0, COMPARE_SAMPLES)
    d = interp.derivatives(tau * taught.duration)
    q, qd = d[0], d[1]
    qr, qdr, _ = reference.sample(tau * reference.duration)
    lever = taught.lever
    p, v, R = spot_kinematics(robot, q, qd, lever)
    pr, _, Rr = spot_kinematics(robot, qr, qdr, lever)
    ref = path_info(reference)
    path = ref.path
    s_dense = np.linspace(0.0, path.length, CURVE_SAMPLES)
    dist, s_near = nearest_on_polyline(p, path.frame(s_dense).p, s_dense)
    S = ref.speed_m_s
    q_near = reference.sample(s_near / S)[0]
    _, _, R_near = spot_kinematics(robot, q_near, np.zeros_like(q_near), lever)
    gun = np.degrees(np.arccos(np.clip(np.sum(R[:, :, 2] * R_near[:, :, 2], axis=1), -1, 1)))
    return {
        "joint_rad": float(np.abs(q - qr).max()),
        "joint_same_point_rad": float(np.abs(q - q_near).max()),
        "position_mm": float(1000 * np.linalg.norm(p - pr, axis=1).max()),
        "path_deviation_mm": float(1000 * dist.max()),
        "speed_pct": float(100 * np.abs(np.linalg.norm(v, axis=1) / S - 1.0).max()),
        "orientation_deg": float(rotation_angle_deg(Rr, R).max()),
        "orientation_same_point_deg": float(rotation_angle_deg(R_near, R).max()),
        "gun_axis_same_point_deg": float(gun.max()),
    }


def step_changes(interp: Any, duration: float, dt: float) -> tuple[float, float]:
    """Largest per-sample change of velocity and of acceleration on a grid of step ``dt``."""
    d = interp.derivatives(time_grid(duration, dt))
    return (float(np.abs(np.diff(d[1], axis=0)).max()),
            float(np.abs(np.diff(d[2], axis=0)).max()))


def plate_statistics(robot: Robot, taught: TaughtTrajectory, path: PolylinePath,
                     interpolant: Any = None) -> dict[str, Any]:
    """Deviation of a taught plate trajectory from the raster, speed and frame errors.

    Args:
        robot: the robot.
        taught: the teach-in trajectory on the raster's knots.
        path: the raster.
        interpolant: evaluate this instead of ``taught.interpolant``.

    Returns:
        ``zones``: for each distance from the nearest raster corner in :data:`CORNER_ZONES_M`,
        ``(max distance from the raster [mm], max spot speed error [%])`` over the samples
        farther than that from every corner; and ``min_speed_m_s``, ``orientation_error_deg``
        (from the constant tool frame), ``max_abs_qd_rad_s``, ``max_abs_qdd_rad_s2``.
    """
    interp = taught.interpolant if interpolant is None else interpolant
    t = np.linspace(0.0, taught.duration, COMPARE_SAMPLES)
    d = interp.derivatives(t)
    p, v, R = spot_kinematics(robot, d[0], d[1], taught.lever)
    sv = path.vertex_arc_lengths
    s_dense = np.concatenate([np.linspace(a, b, 200, endpoint=False)
                              for a, b in itertools.pairwise(sv)] + [sv[-1:]])
    dist, s_near = nearest_on_polyline(p, path.frame(s_dense).p, s_dense)
    corner = np.min(np.abs(s_near[:, None] - sv[None, :]), axis=1)
    speed = np.linalg.norm(v, axis=1)
    S = taught.path_length / taught.duration
    err = np.abs(speed / S - 1.0)
    zones = {}
    for z in CORNER_ZONES_M:
        m = corner >= z
        zones[z] = (float(1000 * dist[m].max()), float(100 * err[m].max()))
    fixed = path.frame(np.array([0.0]))
    R0 = np.stack([fixed.t[0], np.cross(fixed.n[0], fixed.t[0]), fixed.n[0]], axis=1)
    ang = rotation_angle_deg(np.broadcast_to(R0, R.shape).copy(), R)
    return {
        "zones": zones,
        "min_speed_m_s": float(speed.min()),
        "orientation_error_deg": float(ang.max()),
        "max_abs_qd_rad_s": float(np.abs(d[1]).max()),
        "max_abs_qdd_rad_s2": float(np.abs(d[2]).max()),
    }


__all__ = ["COMPARE_SAMPLES", "CORNER_ZONES_M", "CURVE_SAMPLES", "decade_bound",
           "nearest_on_polyline", "plate_statistics", "rotation_angle_deg", "step_changes",
           "teach_deviation"]
