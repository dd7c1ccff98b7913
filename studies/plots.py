"""Figures shared by the CLI and the studies (matplotlib, Agg, deterministic PNG output).

The joint time-series figures follow the seed's Figs 7.6–7.27: one panel for the first three
joints (the arm) and one for the wrist joints, against time.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from spraybench.ocp.control.simulate import SimResult
from spraybench.studies.io import save_figure

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def label_axes(ax: Any, *, xlabel: str = "", ylabel: str = "", title: str = "",
               title_size: float | None = None, legend_size: float | None = None,
               ncol: int = 1, which: str = "major") -> None:
    """The house finish of a plot: axis labels, a title, a light grid and the legend."""
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, **({} if title_size is None else {"fontsize": title_size}))
    ax.grid(True, which=which, alpha=0.3)
    ax.legend(**({} if legend_size is None else {"fontsize": legend_size}),
              **({} if ncol == 1 else {"ncol": ncol}))


def joint_series_figure(t: np.ndarray, y: np.ndarray, *, title: str, ylabel: str,
                        ref: np.ndarray | None = None, path: str | Path) -> Path:
    """Two panels (joints 1–3, joints 4–6) of a (N, 6) series against time; saved as PNG.

    Args:
        t: times [s] (N,).
        y: values (N, 6).
        title: figure title (say which seed figure it reproduces).
        ylabel: y-axis label with unit.
        ref: optional reference (N, 6), drawn dashed.
        path: output PNG.
    """
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for ax, joints, label in ((axes[0], range(3), "first three joints"),
                              (axes[1], range(3, 6), "wrist joints")):
        for j in joints:
            ax.plot(t, y[:, j], color=COLORS[j], lw=1.4, label=f"joint {j + 1}")
            if ref is not None:
                ax.plot(t, ref[:, j], color=COLORS[j], lw=0.9, ls="--")
        ax.set_ylabel(ylabel)
        ax.set_title(label, fontsize=9, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=3, loc="best")
    axes[1].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def simulation_figures(res: SimResult, out_dir: str | Path, prefix: str,
                       seed_figs: dict[str, str] | None = None) -> list[tuple[str, str]]:
    """The five standard figures of a closed-loop run.

    Displacements, velocities, torques, position errors and speed errors. Returns (file name,
    caption) pairs.

    Args:
        res: an :class:`ocp.control.simulate.SimResult`.
        out_dir: directory for the PNGs.
        prefix: file-name prefix, e.g. ``"helix"``.
        seed_figs: optional seed figure numbers per quantity, for the captions.
    """
    seed_figs = seed_figs or {}
    t = res.t
    t_tau = t[:-1]
    items = [
        ("q", "joint displacements", "angle [rad]", res.q, res.q_ref, t),
        ("qd", "joint velocities", "rate [rad/s]", res.qd, res.qd_ref, t),
        ("tau", "joint torques", "torque [N m]", res.tau, None, t_tau),
        ("e", "position errors q_d − q", "error [rad]", res.position_error, None, t),
        ("edot", "speed errors q̇_d − q̇", "error [rad/s]", res.speed_error, None, t),
    ]
    out = []
    for key, what, ylabel, y, ref, tt in items:
        fig_no = seed_figs.get(key)
        title = f"{prefix}: {what}" + (f" (seed Fig. {fig_no})" if fig_no else "")
        name = f"{prefix}_{key}.png"
        joint_series_figure(tt, y, title=title, ylabel=ylabel, ref=ref,
                            path=Path(out_dir) / name)
        out.append((name, title + ("; dashed: reference" if ref is not None else "")))
    return out


def robot_path_3d_figure(origins: Sequence[np.ndarray], path_points: np.ndarray, *,
                         frames: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                         plate_corners: np.ndarray | None = None, title: str,
                         path: str | Path, frame_len: float = 0.08) -> Path:
    """3-D view: the painted path, hand frames, the robot drawn at a few instants, a plate.

    Args:
        origins: robot skeletons, each (3, k) (frame origins and nozzle, as from
            ``robot.origins(q)``).
        path_points: (N, 3) surface points of the path [m].
        frames: optional (points (M,3), tangents (M,3), gun axes (M,3)) to draw as arrows.
        plate_corners: optional (4, 3) corners of a plate.
        title: figure title.
        path: output PNG.
        frame_len: arrow length [m].
    """
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(*path_points.T, color="k", lw=1.6, label="path")
    if frames is not None:
        p, tvec, nvec = frames
        ax.quiver(*p.T, *(frame_len * tvec).T, color="tab:red", lw=0.8, label="t")
        ax.quiver(*p.T, *(frame_len * nvec).T, color="tab:blue", lw=0.8, label="n (gun axis)")
    for k, o in enumerate(origins):
        o = np.asarray(o)
        ax.plot(*o, color="tab:gray", lw=2.5, marker="o", ms=3, alpha=0.4 + 0.6 * k /
                max(1, len(origins) - 1))
    if plate_corners is not None:
        c = np.vstack([plate_corners, plate_corners[:1]])
        ax.plot(*c.T, color="tab:green", lw=1.2, label="plate")
    pts = np.vstack([path_points] + [np.asarray(o).T for o in origins])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, span = 0.5 * (lo + hi), 0.55 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(max(0.0, mid[2] - span), mid[2] + span)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
