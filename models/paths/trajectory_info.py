"""What a reference trajectory along a path knows besides ``q(t)``: margins and FK samples.

A :class:`models.trajectory.SampledTrajectory` made here carries one of these in its ``meta``
field: :class:`PathInfo` for the IK trajectory along a smooth curve
(:func:`models.paths.path_trajectory.path_trajectory`), :class:`models.paths.teach.TeachInfo`
for a teach-in. Both share :class:`TrajectoryInfo`; read them with :func:`trajectory_info`,
:func:`path_info` and :func:`models.paths.teach.teach_info`, which check the kind.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.paint_path import PaintPath


@dataclass(frozen=True, kw_only=True, eq=False)
class TrajectoryInfo:
    """Summary and per-sample FK data of a reference trajectory along a path.

    Attributes:
        duration_s: duration [s].
        speed_m_s: spot speed [m/s] (a teach-in's average over the chords).
        branch: label of the IK branch, e.g. ``"front/elbow-/wrist+"``.
        standoff_m: nozzle-to-surface distance [m].
        min_abs_sin_q5: smallest ``|sin q5|`` (wrist singularity margin) [-].
        min_abs_sin_q3: smallest ``|sin q3|`` (elbow boundary margin) [-].
        max_cond_jacobian: largest condition number of the Jacobian [-].
        points: spray spot (surface point) per sample (N, 3) [m].
        tangents: stroke tangent ``t`` per sample (N, 3).
        binormals: ``b = n × t`` per sample (N, 3).
        normals: gun axis ``n`` per sample (N, 3), pointing at the surface.
        sin_q5: ``sin q5`` per sample (N,).
        cond_jacobian: Jacobian condition number per sample (N,).
        path: the paint path the trajectory follows (a teach-in: the path its knots came
            from), or ``None`` if unknown.
    """

    duration_s: float
    speed_m_s: float
    branch: str
    standoff_m: float
    min_abs_sin_q5: float
    min_abs_sin_q3: float
    max_cond_jacobian: float
    points: np.ndarray
    tangents: np.ndarray
    binormals: np.ndarray
    normals: np.ndarray
    sin_q5: np.ndarray
    cond_jacobian: np.ndarray
    path: PaintPath | None = None

    @property
    def length_m(self) -> float:
        """Length of the path [m]: the arc length, or a teach-in's chord length."""
        raise NotImplementedError  # pragma: no cover - every kind overrides it


@dataclass(frozen=True, kw_only=True, eq=False)
class PathInfo(TrajectoryInfo):
    """A trajectory at constant spot speed along a smooth curve (IK at every sample).

    Attributes:
        arc_length_m: arc length of the path [m].
        dt_s: sample interval [s].
        tool_length_m: frame-6 origin to nozzle distance [m].
        s_at_min_abs_sin_q5_m: arc length of the smallest ``|sin q5|`` [m].
        s_at_max_cond_m: arc length of the largest condition number [m].
        s: arc length per sample (N,) [m].
        u: curve parameter per sample (N,).
        wrist_points: wrist point (frame-6 origin) per sample (N, 3) [m].
        path: the curve the trajectory follows.
    """

    arc_length_m: float
    dt_s: float
    tool_length_m: float
    s_at_min_abs_sin_q5_m: float
    s_at_max_cond_m: float
    s: np.ndarray
    u: np.ndarray
    wrist_points: np.ndarray
    path: PaintPath

    @property
    def length_m(self) -> float:
        """The arc length [m]."""
        return self.arc_length_m


Info = TypeVar("Info", bound=TrajectoryInfo)


def info_of(traj: Any, kind: type[Info], missing: str) -> Info:
    """The ``meta`` of a trajectory if it is a ``kind``.

    Args:
        traj: a trajectory (any object with ``name`` and ``meta``).
        kind: the info class expected.
        missing: what the message says when it is not, e.g. "was not planned by teach-in".

    Raises:
        InputError: the trajectory carries no info of that kind.
    """
    info = getattr(traj, "meta", None)
    if not isinstance(info, kind):
        raise InputError(f"trajectory {getattr(traj, 'name', '')!r}", missing)
    return info


def trajectory_info(traj: Any) -> TrajectoryInfo:
    """The info of a trajectory along a path (its ``meta``).

    Raises:
        InputError: the trajectory carries none (it was not planned along a path).
    """
    return info_of(traj, TrajectoryInfo,
                   "has no path information: plan it along a path or by teach-in")


def path_info(traj: Any) -> PathInfo:
    """The info of a trajectory along a smooth curve.

    Raises:
        InputError: the trajectory was not planned along a curve.
    """
    return info_of(traj, PathInfo, "was not planned along a smooth curve")


__all__ = ["PathInfo", "TrajectoryInfo", "info_of", "path_info", "trajectory_info"]
