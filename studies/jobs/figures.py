"""The figures of a job a user opens: thickness maps, the 3-D scene, the painting animation.

- ``thickness_<stage>.png``: the part coloured by the film of each motion (per face, projected
  along its mean normal; :func:`studies.coating.mesh_plots.plot_mesh_thickness_map`), labelled
  colour bar in µm.
- ``scene.png``: robot (its links at the start, middle and end of the primary motion), the
  part, the planned path (passes solid, turnarounds dashed) and the executed spray spot, on
  equal axis scales.
- ``painting.gif``: the robot painting, the part's film growing frame by frame
  (:data:`GIF_FRAMES` frames; the seed plate's film on a coarse grid of
  :data:`GIF_RESOLUTION_M`; matplotlib's PillowWriter).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.mesh_film import MeshFilm
from spraybench.models.parts.mesh import MeshPart
from spraybench.models.robot.model import Robot
from spraybench.studies.coating.mesh_plots import plot_mesh_thickness_map
from spraybench.studies.coating.plots import pyplot
from spraybench.studies.io import save_figure
from spraybench.studies.jobs.coat import coat_motion
from spraybench.studies.jobs.geometry import JobPath
from spraybench.studies.jobs.spec import MOTION_STAGES, Job
from spraybench.studies.jobs.stages import StageMotion

#: Frames, film grid [m] and frame rate [1/s] of the animation.
GIF_FRAMES = 16
GIF_RESOLUTION_M = 0.02
GIF_FPS = 6


def equal_axes(ax: Any, points: np.ndarray) -> None:
    """Equal scales on a 3-D axes: one cube around ``points`` (N, 3) [m]."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    c, r = 0.5 * (lo + hi), 0.5 * float((hi - lo).max()) * 1.05
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def _draw_part(ax: Any, part: MeshPart, film: np.ndarray | None = None,
               vmax: float = 1.0) -> None:
    """The part's faces on a 3-D axes: grey, or coloured by a face film [m]."""
    from matplotlib import cm
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tri = np.asarray(part.mesh.vertices)[np.asarray(part.mesh.faces)]
    if film is None:
        colours: Any = "0.8"
    else:
        colours = cm.viridis(np.clip(film / max(vmax, 1e-12), 0.0, 1.0))
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolor="none",
                                         alpha=0.9 if film is not None else 0.5))


def _spots(robot: Robot, q: np.ndarray, standoff: float) -> np.ndarray:
    fr = robot.fk_nozzle(q)
    return fr[:, :3, 3] + standoff * fr[:, :3, 2]


def scene_figure(path: Path, robot: Robot, part: MeshPart, jp: JobPath,
                 sm: StageMotion, standoff: float) -> Path:
    """Save the 3-D view of robot, part, planned path and executed spray spot."""
    plt = pyplot()
    fig = plt.figure(figsize=(7.0, 6.0))
    ax = fig.add_subplot(projection="3d")
    _draw_part(ax, part)
    pts = [np.asarray(part.mesh.vertices)]
    for i in range(-1, jp.n_passes):
        seg = np.where(jp.pass_index == i, 1.0, np.nan)[:, None] * jp.points
        ax.plot(*seg.T, color="tab:blue" if i >= 0 else "0.5", ls="-" if i >= 0 else "--",
                lw=1.0)
    ax.scatter(*jp.knots.points.T, s=4, color="tab:blue", label="knots")
    step = max(1, sm.motion.t.size // 2000)
    spots = _spots(robot, sm.motion.q[::step], standoff)
    ax.plot(*spots.T, color="tab:red", lw=0.8, label=f"spray spot ({sm.stage})")
    for k in (0, sm.motion.t.size // 2, sm.motion.t.size - 1):
        o = robot.origins(sm.motion.q[k])
        ax.plot(*o, color="k", lw=2.0, marker="o", ms=3)
        pts.append(o.T)
    pts += [spots, jp.knots.points]
    equal_axes(ax, np.vstack(pts))
    ax.set_title(f"robot, part and path ({sm.stage}); equal axis scales", fontsize=9)
    ax.legend(loc="upper left", fontsize=7)
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def animation_gif(path: Path, robot: Robot, part: MeshPart, gun: SprayGun,
                  sm: StageMotion, frames: int = GIF_FRAMES,
                  coarse_part: MeshPart | None = None) -> Path:
    """Save ``painting.gif``: the robot painting with the film growing.

    ``coarse_part`` (default the part) is the mesh the film is computed on, once per frame.
    """
    from matplotlib.animation import PillowWriter

    coarse = part if coarse_part is None else coarse_part
    times = np.linspace(sm.motion.t[0], sm.motion.t[-1], frames)
    films = []
    for tk in times:
        upto = replace(sm, gun_on=sm.gun_on & (sm.motion.t <= tk))
        films.append(coat_motion(robot, coarse, gun, upto, occlusion=False).face_thickness
                     if upto.gun_on.sum() >= 2 else np.zeros(len(coarse.mesh.faces)))
    vmax = float(max(f.max() for f in films))
    spots = _spots(robot, sm.motion.q[::max(1, sm.motion.t.size // 1000)], gun.standoff)
    plt = pyplot()
    fig = plt.figure(figsize=(5.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    bounds = np.vstack([np.asarray(part.mesh.vertices), spots,
                        robot.origins(sm.motion.q[0]).T])
    writer = PillowWriter(fps=GIF_FPS)
    tmp = path.with_name(path.name + ".part.gif")
    with writer.saving(fig, str(tmp), dpi=70):
        for tk, film in zip(times, films, strict=True):
            ax.cla()
            _draw_part(ax, coarse, film, vmax)
            k = int(np.searchsorted(sm.motion.t, tk).clip(0, sm.motion.t.size - 1))
            ax.plot(*robot.origins(sm.motion.q[k]), color="k", lw=2.0, marker="o", ms=3)
            equal_axes(ax, bounds)
            ax.set_title(f"{sm.stage}: t = {tk - sm.motion.t[0]:.2f} s, film up to "
                         f"{film.max() * 1e6:.0f} µm", fontsize=8)
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(path)
    return path


def job_figures(out: Path, job: Job, robot: Robot, part: MeshPart, jp: JobPath,
                motions: dict[str, StageMotion], films: dict[str, MeshFilm],
                gun: SprayGun, *, figures: bool = True, animation: bool = False,
                coarse_part: MeshPart | None = None) -> list[str]:
    """Write the job's figures into ``out``; returns their file names."""
    files = []
    shown = [s for s in MOTION_STAGES if s in motions and (s in job.stages.run or s == "teach")]
    main = motions[[s for s in MOTION_STAGES if s in job.stages.run and s in motions]
                   [-1] if any(s in job.stages.run for s in MOTION_STAGES) else "teach"]
    if figures:
        vmax = max((float(f.face_thickness.max()) * 1e6 for f in films.values()), default=None)
        for stage, film in films.items():
            plot_mesh_thickness_map(part, film, out / f"thickness_{stage}.png", vmax_um=vmax,
                                    title=f"{job.name}: film of the {stage} motion")
            files.append(f"thickness_{stage}.png")
        scene_figure(out / "scene.png", robot, part, jp, main, gun.standoff)
        files.append("scene.png")
    if animation and shown:
        animation_gif(out / "painting.gif", robot, part, gun, main, coarse_part=coarse_part)
        files.append("painting.gif")
    return files


__all__ = ["GIF_FRAMES", "animation_gif", "equal_axes", "job_figures", "scene_figure"]
