"""Example part meshes built from extruded profiles, and the script that writes the shipped files.

Every shape is a sheet: a profile ``(x(k), z(k))`` in the x–z plane, traversed along +x and
extruded along y over ``[−width/2, width/2]``, two triangles a cell, normals on the +z side
of the profile (so a flat profile faces +z). The part frame is the shapes' frame: place a
shape in front of the robot with its +z towards the robot (e.g. ``rpy_deg = [90, 0, 0]``
turns +z into −y, towards a robot at the origin when the part stands at +y).

* :func:`curved_panel`: a cylinder section (radius ``radius``, arc ``arc_deg``, axis along y),
  its apex at the origin, convex towards +z: the shipped ``curved-panel.stl``.
* :func:`step_panel`: a flat panel that steps down by ``step_m`` at ``x = 0`` (upper part
  for x < 0), the vertical wall facing +x: the shipped ``step-panel.ply``. A gun above the
  upper part sees over the step's edge and leaves the lower part just behind it in shadow.

``python -m spraybench.models.parts.shapes DIR`` writes both files into ``DIR`` (the package's
``models/data`` when no directory is given).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import trimesh

from spraybench.models.exceptions import InputError
from spraybench.models.fileio import atomic_write_bytes

#: The shipped files (in models/data) and the sizes they are made with.
CURVED_PANEL_FILE = "curved-panel.stl"
STEP_PANEL_FILE = "step-panel.ply"


def extruded_profile(x: np.ndarray, z: np.ndarray, width: float, n_y: int) -> trimesh.Trimesh:
    """A sheet: the profile ``(x, z)`` extruded along y, normals on the profile's +z side.

    Args:
        x: profile abscissae (K,) [m], K >= 2 (may repeat for a vertical wall).
        z: profile heights (K,) [m].
        width: extrusion length along y [m], centred on y = 0.
        n_y: cells along y, >= 1.

    Returns:
        The mesh (K·(n_y+1) vertices, 2·(K−1)·n_y faces).
    """
    x = np.asarray(x, float)
    z = np.asarray(z, float)
    if x.shape != z.shape or x.ndim != 1 or len(x) < 2 or n_y < 1 or not width > 0.0:
        raise InputError("extruded profile", "needs x, z of equal length >= 2, n_y >= 1 and "
                                             "width > 0")
    k = len(x)
    y = np.linspace(-0.5 * width, 0.5 * width, n_y + 1)
    vertices = np.column_stack([np.tile(x, n_y + 1), np.repeat(y, k), np.tile(z, n_y + 1)])
    i, j = np.meshgrid(np.arange(k - 1), np.arange(n_y))
    a = (j * k + i).ravel()
    b, c, d = a + 1, a + k + 1, a + k
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return trimesh.Trimesh(vertices, faces, process=False)


def curved_panel(radius: float = 0.6, arc_deg: float = 80.0, width: float = 0.5,
                 n_arc: int = 40, n_y: int = 25) -> trimesh.Trimesh:
    """A cylinder section, axis along y, apex at the origin, convex towards +z.

    Args:
        radius: cylinder radius ρ [m].
        arc_deg: the section's angle [deg] (the arc length is ρ·arc).
        width: length along the axis [m].
        n_arc: cells along the arc.
        n_y: cells along the axis.

    Returns:
        The mesh; the point at angle θ from the apex is ``(ρ sin θ, y, ρ cos θ − ρ)``.
    """
    half = math.radians(arc_deg) / 2.0
    th = np.linspace(-half, half, n_arc + 1)
    return extruded_profile(radius * np.sin(th), radius * np.cos(th) - radius, width, n_y)


def step_panel(length: float = 0.6, width: float = 0.4, step_m: float = 0.08,
               cell: float = 0.01) -> trimesh.Trimesh:
    """A flat panel stepping down by ``step_m`` at x = 0 (upper part x ∈ [−length/2, 0]).

    Args:
        length: extent along x [m], the step in the middle.
        width: extent along y [m].
        step_m: height of the step [m].
        cell: cell size [m].

    Returns:
        The mesh: the upper part at z = 0, the wall at x = 0 facing +x, the lower part at
        z = −step_m.
    """
    n = max(1, math.ceil(0.5 * length / cell))
    upper = np.linspace(-0.5 * length, 0.0, n + 1)
    lower = np.linspace(0.0, 0.5 * length, n + 1)
    m = max(1, math.ceil(step_m / cell))
    wall = np.linspace(0.0, -step_m, m + 1)[1:-1]
    x = np.concatenate([upper, np.zeros(len(wall)), lower])
    z = np.concatenate([np.zeros(n + 1), wall, np.full(n + 1, -step_m)])
    return extruded_profile(x, z, width, max(1, math.ceil(width / cell)))


def write_examples(directory: str | Path) -> list[Path]:
    """Write the shipped example meshes into ``directory`` (atomically); returns the paths."""
    out = Path(directory)
    files = [(CURVED_PANEL_FILE, trimesh.exchange.stl.export_stl(curved_panel())),
             (STEP_PANEL_FILE, trimesh.exchange.ply.export_ply(step_panel(), encoding="binary"))]
    return [atomic_write_bytes(out / name, data) for name, data in files]


def data_dir() -> Path:
    """The package's data directory (``models/data``)."""
    return Path(__file__).resolve().parent.parent / "data"


if __name__ == "__main__":  # pragma: no cover - the generator script
    for p in write_examples(sys.argv[1] if len(sys.argv) > 1 else data_dir()):
        print(p)


__all__ = [
    "CURVED_PANEL_FILE",
    "STEP_PANEL_FILE",
    "curved_panel",
    "data_dir",
    "extruded_profile",
    "step_panel",
    "write_examples",
]
