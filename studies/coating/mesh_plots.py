"""Figures of the film on a mesh part: the part coloured by thickness, with a colour bar in µm.

Two views, both with equal axis scales and a labelled colour bar:

* :func:`plot_mesh_thickness`: the part in 3-D, seen from the painted side (along its mean
  normal), faces coloured by their thickness;
* :func:`plot_mesh_thickness_map`: the part projected on the plane ⊥ its mean normal (a flat
  map that shows every face, also on a large mesh), faces coloured by their thickness, the
  area to paint outlined by its faces' colours only (faces outside it are grey).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from spraybench.models.paint.mesh_film import MeshFilm, metrics_text
from spraybench.models.parts.mesh import MeshPart
from spraybench.studies.coating.plots import pyplot
from spraybench.studies.io import save_figure

#: Faces drawn in 3-D at most (matplotlib's 3-D polygons are slow); larger meshes are drawn
#: as the flat map instead.
MAX_3D_FACES = 60_000
#: Colour bar label.
THICKNESS_LABEL = "dry film thickness [µm]"


def _mean_normal(part: MeshPart) -> np.ndarray:
    m = part.paint_mask
    n = (part.face_normals[m] * part.face_areas[m][:, None]).sum(axis=0)
    return np.asarray(n / np.linalg.norm(n))


def _stats(film: MeshFilm) -> str:
    return metrics_text(film.metrics(), um_digits=1, cv_digits=3)


def plot_mesh_thickness(part: MeshPart, film: MeshFilm, path: str | Path, *, title: str = "",
                        vmax_um: float | None = None) -> Path:
    """Save a 3-D view of the part coloured by film thickness [µm] (equal axis scales).

    Args:
        part: the painted part.
        film: its film.
        path: PNG file to write.
        title: figure title (the metrics are appended).
        vmax_um: upper end of the colour scale [µm] (default: the largest thickness).

    Returns:
        The path written (the flat map when the mesh has more than :data:`MAX_3D_FACES`).
    """
    if part.n_faces > MAX_3D_FACES:
        return plot_mesh_thickness_map(part, film, path, title=title, vmax_um=vmax_um)
    import matplotlib
    from matplotlib import cm, colors
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = pyplot()
    t_um = np.asarray(film.face_thickness) * 1e6
    top = float(t_um.max()) if vmax_um is None else vmax_um
    norm = colors.Normalize(vmin=0.0, vmax=max(top, 1e-12))
    cmap = matplotlib.colormaps["viridis"]
    rgba = cmap(norm(t_um))
    rgba[~part.paint_mask] = (0.7, 0.7, 0.7, 1.0)
    fig = plt.figure(figsize=(7.4, 5.6))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(np.asarray(part.mesh.triangles), facecolors=rgba,
                                         linewidths=0.0))
    lo, hi = part.mesh.bounds
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    n = _mean_normal(part)
    ax.view_init(elev=math.degrees(math.asin(float(np.clip(n[2], -1.0, 1.0)))),
                 azim=math.degrees(math.atan2(float(n[1]), float(n[0]))))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.7,
                 label=THICKNESS_LABEL)
    ax.set_title(f"{title}\n{_stats(film)}" if title else _stats(film), fontsize=9)
    out = save_figure(fig, path)
    plt.close(fig)
    return out


def plot_mesh_thickness_map(part: MeshPart, film: MeshFilm, path: str | Path, *,
                            title: str = "", vmax_um: float | None = None) -> Path:
    """Save the part projected on the plane ⊥ its mean normal, coloured by thickness [µm].

    The arguments are those of :func:`plot_mesh_thickness`; returns the path written.
    """
    plt = pyplot()
    n = _mean_normal(part)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    v = np.asarray(part.mesh.vertices)
    x, y = v @ e1, v @ e2
    t_um = np.asarray(film.face_thickness) * 1e6
    top = float(t_um.max()) if vmax_um is None else vmax_um
    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    faces = np.asarray(part.mesh.faces)
    mask = part.paint_mask
    if (~mask).any():
        ax.tripcolor(x, y, faces[~mask], facecolors=np.zeros(int((~mask).sum())),
                     cmap="Greys", vmin=-1.0, vmax=1.0)
    order = np.argsort(np.asarray(part.mesh.triangles_center)[mask] @ n)  # nearer on top
    im = ax.tripcolor(x, y, faces[mask][order], facecolors=t_um[mask][order], cmap="viridis",
                      vmin=0.0, vmax=max(top, 1e-12))
    ax.set_aspect("equal")
    fig.colorbar(im, ax=ax, label=THICKNESS_LABEL)
    ax.set_xlabel("across the mean normal, first axis [m]")
    ax.set_ylabel("second axis [m]")
    ax.set_title(f"{title}\n{_stats(film)}" if title else _stats(film), fontsize=9)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out


__all__ = ["MAX_3D_FACES", "plot_mesh_thickness", "plot_mesh_thickness_map"]
