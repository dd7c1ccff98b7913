"""Figures of the paths study: joint plots, the paths with their hand frames, teach-in errors.

Joint displacements and velocities in the manner of seed Figs 7.6–7.9 and 7.16–7.21, a 3-D
view of every path with its hand frames, and the teach-in error on the helix per scheme.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.paths.geometry.seed_curves import PARABOLA_TILT_DEG
from spraybench.models.paths.scenarios import SCENARIO_SPEED, teach_plate
from spraybench.models.paths.teach import TaughtTrajectory, TeachInfo, teach_info
from spraybench.models.paths.trajectory_info import PathInfo, trajectory_info
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import Figure
from spraybench.studies.io import save_figure


def _joint_figure(traj: SampledTrajectory, title: str, path: Path, dpi: int,
                  overlay: SampledTrajectory | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    panels = [(traj.q, (0, 1, 2), "first three joints [rad]"),
              (traj.q, (3, 4, 5), "wrist joints [rad]"),
              (traj.qd, (0, 1, 2), "first three joint velocities [rad/s]"),
              (traj.qd, (3, 4, 5), "wrist joint velocities [rad/s]")]
    ref = None
    if overlay is not None:
        tt = traj.t / traj.duration * overlay.duration
        ref = overlay.sample(tt)
    for ax, (data, joints, label) in zip(axes.ravel(), panels, strict=True):
        for j in joints:
            (line,) = ax.plot(traj.t, data[:, j], label=f"joint {j + 1}")
            if ref is not None:
                rdata = ref[0] if data is traj.q else ref[1]
                ax.plot(traj.t, rdata[:, j], "--", color=line.get_color(), linewidth=0.8)
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    if isinstance(traj.meta, TeachInfo):
        for ax in axes.ravel():
            ax.vlines(traj.meta.knot_times_s, 0, 1, transform=ax.get_xaxis_transform(),
                      colors="0.8", linewidth=0.5, zorder=0)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


def _frames_figure(robot: Robot, trajs: dict[str, SampledTrajectory], path: Path, dpi: int
                   ) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(trajs)
    fig = plt.figure(figsize=(11, 9))
    for k, name in enumerate(names):
        tr = trajs[name]
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        m = trajectory_info(tr)
        p = m.points
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "k-", linewidth=1.2, label="spray spot")
        ax.plot(*m.wrist_points.T if isinstance(m, PathInfo) else
                (p - 0.3 * m.normals).T, color="0.6", linewidth=0.8, label="wrist point")
        idx = np.linspace(0, len(p) - 1, 9).round().astype(int)
        for vec, col, lab in ((m.tangents, "tab:red", "t"), (m.binormals, "tab:green", "b"),
                              (m.normals, "tab:blue", "n")):
            ax.quiver(p[idx, 0], p[idx, 1], p[idx, 2], vec[idx, 0], vec[idx, 1], vec[idx, 2],
                      length=0.12, color=col, linewidth=0.8, label=lab)
        arm = robot.origins(tr.q[0])
        ax.plot(arm[0], arm[1], arm[2], "o-", color="tab:orange", markersize=3,
                linewidth=1.5, label="arm at t = 0")
        if name == "teach-plate":
            c = teach_plate().corners()
            c = np.vstack([c, c[:1]])
            ax.plot(c[:, 0], c[:, 1], c[:, 2], color="tab:purple", linewidth=1.0, label="plate")
            kp = teach_info(tr).knots.points
            ax.scatter(kp[:, 0], kp[:, 1], kp[:, 2], s=6, color="tab:purple")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_box_aspect((1, 1, 1))
        lo = np.minimum(p.min(axis=0), arm.min(axis=1))
        hi = np.maximum(p.max(axis=0), arm.max(axis=1))
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() + 0.05
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        if k == 0:
            ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


def _error_figure(robot: Robot, taught: TaughtTrajectory, reference: SampledTrajectory,
                  schemes: dict[str, Any], path: Path, dpi: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tau = np.linspace(0.0, 1.0, 1201)
    qr = reference.sample(tau * reference.duration)[0]
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, interp in schemes.items():
        e = np.abs(interp(tau * taught.duration) - qr).max(axis=1)
        ax.semilogy(tau * taught.duration, np.maximum(e, 1e-12), label=label)
    ax.vlines(taught.knot_times, 0, 1, transform=ax.get_xaxis_transform(), colors="0.8",
              linewidth=0.5, zorder=0)
    ax.set_xlabel("time [s] (knots: grey lines)")
    ax.set_ylabel("max joint error [rad]")
    ax.set_title("teach-helix against the analytic IK trajectory (equal normalised time)",
                 fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


def _captions() -> dict[str, str]:
    """The captions of the joint figures, by scenario."""
    return {
        "helix": f"Conic helix at {SCENARIO_SPEED:g} m/s: joint displacements and velocities "
                 "(seed Figs 7.6–7.9)",
        "line": "Spatial line: joint displacements and velocities (seed Figs 7.24–7.25 show "
                "parts of these)",
        "parabola": f"Spatial parabola, gun turned {PARABOLA_TILT_DEG:g}° about the tangent: "
                    "joint displacements and velocities (seed Fig. 7.26 shows parts of these)",
        "teach-helix": "Teach-in on the conic helix, overlapped cubics (solid) against the "
                       "analytic IK trajectory (dashed); grey lines are knot times (seed "
                       "Figs 7.16–7.19)",
        "teach-plate": "Teach-in on the inclined plate: joint displacements and velocities; "
                       "grey lines are knot times (seed Figs 7.20–7.21)",
    }


def paths_figures(robot: Robot, trajs: dict[str, SampledTrajectory], taught: TaughtTrajectory,
                  reference: SampledTrajectory, schemes: dict[str, Any], fig_dir: Path,
                  dpi: int) -> list[Figure]:
    """Write the study's figures into ``fig_dir``.

    Args:
        robot: the robot.
        trajs: the scenarios' reference trajectories, by name.
        taught: the teach-in on the helix.
        reference: the analytic IK trajectory along the helix.
        schemes: the interpolants compared on the helix, by label.
        fig_dir: the figure directory.
        dpi: resolution [dots per inch].

    Returns:
        The figures, in report order.
    """
    figures: list[Figure] = []
    plate_knots = len(teach_info(trajs["teach-plate"]).teach.knots)
    captions = _captions()
    for name, tr in trajs.items():
        file = f"paths_joints_{name.replace('-', '_')}.png"
        title = f"{name}: joint displacements and velocities"
        if name == "teach-helix":
            title += " (dashed: analytic IK along the helix)"
        _joint_figure(tr, title, fig_dir / file, dpi,
                      overlay=reference if name == "teach-helix" else None)
        figures.append(Figure(file, captions[name]))
    _frames_figure(robot, {k: trajs[k] for k in ("line", "helix", "parabola", "teach-plate")},
                   fig_dir / "paths_frames_3d.png", dpi)
    figures.append(Figure("paths_frames_3d.png", "The paths with hand frames t (red), b (green), "
                                                 "n (blue, the gun axis), the wrist-point path "
                                                 "and the arm at t = 0; the plate with its "
                                                 f"{plate_knots} knots"))
    _error_figure(robot, taught, reference, schemes, fig_dir / "paths_teach_helix_error.png",
                  dpi)
    figures.append(Figure("paths_teach_helix_error.png",
                          "Teach-in on the helix: largest joint error against the analytic "
                          "trajectory, per scheme"))
    return figures


__all__ = ["paths_figures"]
