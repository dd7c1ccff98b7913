"""Free-form parts from triangle meshes (STL, OBJ, PLY), placed in the robot's base frame.

A :class:`MeshPart` is a :class:`trimesh.Trimesh` in the robot **base frame, in metres**, with
its placement ``part_to_base`` (4×4) and the *area to paint* as a face mask. The mesh file is
read by trimesh (no hand-written mesh I/O); its coordinates are scaled by the stated units
(``"m"`` or ``"mm"``, never guessed) and then placed by :func:`placement`: position [m] of the
part frame's origin in the base frame and ``rpy_deg`` = roll, pitch, yaw about the *fixed*
x, y, z axes (``R = Rz(yaw)·Ry(pitch)·Rx(roll)``).

**The area to paint** (``paint``, :func:`paint_mask`):

* ``"robot"`` (default): the faces that look at the robot, i.e. whose unit normal ``n`` makes
  an angle of at most ``max_angle_deg`` with the horizontal direction from the face centroid
  to the base z axis (a part standing in front of the robot is painted from the robot's side);
* ``"all"``: every face (an open panel whose normals already face the gun side);
* a 3-vector in the part frame: the faces whose normal is within ``max_angle_deg`` of it.

Normals are the faces' outward normals from the winding (counter-clockwise seen from the
painted side); the deposition paints a face only from the side its normal points to.

Checks (one-line :class:`models.exceptions.InputError`): a missing or unreadable file, a file
without triangles, units other than m and mm, an inconsistent winding (normals would flip
from face to face), an edge shared by more than two faces (non-manifold: the smoothed normals
and the slices are undefined there), and an empty area to paint. Degenerate (zero-area) faces
are dropped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from spraybench.models.exceptions import InputError
from spraybench.models.frozen import freeze
from spraybench.models.parts.plate import RectangularPlate, seed_plate
from spraybench.models.tolerances import MESH_DEGENERATE_AREA_REL
from spraybench.models.validate import plausible_magnitude

#: Metres per unit of the mesh file.
UNITS: dict[str, float] = {"m": 1.0, "mm": 1e-3}
#: File suffixes trimesh reads here.
MESH_SUFFIXES = (".stl", ".obj", ".ply")
#: Default largest angle between a painted face's normal and the paint side [deg].
PAINT_MAX_ANGLE_DEG = 85.0
#: A placed part farther than this from the base is probably in millimetres [m].
PLAUSIBLE_REACH_M = 20.0

PaintSide = str | Sequence[float]


@dataclass(frozen=True, eq=False)
class MeshPart:
    """A triangle-mesh part in the robot base frame (metres), with the area to paint.

    Attributes:
        mesh: the mesh in the base frame [m]; treat it as read-only (it is shared).
        part_to_base: homogeneous placement of the part frame in the base frame (4, 4).
        paint_mask: faces to paint (F,) bool (the rule is in the module docstring).
        name: identifier (default: the file stem).
        source: where the mesh came from (a file or a description).

    Raises:
        InputError: no triangles, a mask of the wrong length, or an empty area to paint.
    """

    mesh: trimesh.Trimesh
    part_to_base: np.ndarray
    paint_mask: np.ndarray
    name: str = "part"
    source: str = ""

    def __post_init__(self) -> None:
        where = self.source or self.name
        if len(self.mesh.faces) == 0:
            raise InputError(where, "the mesh has no triangles")
        mask = np.array(self.paint_mask, dtype=bool)
        if mask.shape != (len(self.mesh.faces),):
            raise InputError(where, f"paint mask has shape {mask.shape}, the mesh has "
                                    f"{len(self.mesh.faces)} faces")
        if not mask.any():
            raise InputError(where, "no face is in the area to paint; check the placement "
                                    "(the painted side must face the robot) or use paint='all'")
        T = np.array(self.part_to_base, dtype=float)
        if T.shape != (4, 4):
            raise InputError(where, f"part_to_base must be 4x4, got {T.shape}")
        freeze(self, part_to_base=T, paint_mask=mask)

    @property
    def n_faces(self) -> int:
        """Number of triangles F."""
        return len(self.mesh.faces)

    @property
    def face_areas(self) -> np.ndarray:
        """Area of every face (F,) [m²]."""
        return np.asarray(self.mesh.area_faces)

    @property
    def paint_area(self) -> float:
        """Area to paint [m²]."""
        return float(self.face_areas[self.paint_mask].sum())

    @property
    def face_normals(self) -> np.ndarray:
        """Unit face normals (F, 3), base frame."""
        return np.asarray(self.mesh.face_normals)

    @property
    def vertex_normals(self) -> np.ndarray:
        """Smoothed (area-weighted) unit vertex normals (V, 3), base frame."""
        return np.asarray(self.mesh.vertex_normals)

    def to_base(self, vectors: np.ndarray) -> np.ndarray:
        """Directions (…, 3) from the part frame to the base frame (rotation only)."""
        return np.asarray(vectors, float) @ self.part_to_base[:3, :3].T

    def painted(self) -> MeshPart:
        """The same part cut down to its area to paint (a new mesh of the masked faces)."""
        sub = self.mesh.submesh([np.flatnonzero(self.paint_mask)], append=True)
        if not isinstance(sub, trimesh.Trimesh):  # pragma: no cover - append=True gives one
            raise InputError(self.source or self.name, "cannot cut out the area to paint")
        return MeshPart(sub, self.part_to_base, np.ones(len(sub.faces), bool), self.name,
                        self.source)


def placement(position: Sequence[float], rpy_deg: Sequence[float]) -> np.ndarray:
    """Part-to-base transform (4, 4) from a position [m] and roll, pitch, yaw about fixed axes.

    Args:
        position: part frame origin in the base frame (3,) [m].
        rpy_deg: roll, pitch, yaw [deg] about the fixed x, y, z axes.

    Returns:
        ``[[Rz(yaw)·Ry(pitch)·Rx(roll), position], [0, 0, 0, 1]]``.
    """
    p = np.asarray(position, dtype=float)
    r = np.asarray(rpy_deg, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError("part position", f"must be 3 finite numbers [m], got {position!r}")
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise InputError("part rpy_deg", f"must be 3 finite angles [deg], got {rpy_deg!r}")
    roll, pitch, yaw = np.radians(r)
    T = trimesh.transformations.euler_matrix(roll, pitch, yaw, "sxyz")
    T[:3, 3] = p
    return np.asarray(T)


def paint_mask(mesh: trimesh.Trimesh, part_to_base: np.ndarray, paint: PaintSide = "robot",
               max_angle_deg: float = PAINT_MAX_ANGLE_DEG) -> np.ndarray:
    """The faces of a placed mesh to paint (F,) bool, by the rule of the module docstring.

    Args:
        mesh: the mesh in the base frame [m].
        part_to_base: its placement (4, 4) (turns a part-frame paint side into the base frame).
        paint: ``"robot"``, ``"all"`` or a direction (3,) in the part frame.
        max_angle_deg: largest angle between a painted face's normal and the side [deg].

    Returns:
        The mask.
    """
    n = np.asarray(mesh.face_normals)
    if isinstance(paint, str):
        if paint == "all":
            return np.ones(len(n), bool)
        if paint != "robot":
            raise InputError("part paint", f"must be 'robot', 'all' or a direction [x, y, z] "
                                           f"in the part frame, got {paint!r}")
        c = np.asarray(mesh.triangles_center)
        side = np.column_stack([-c[:, 0], -c[:, 1], np.zeros(len(c))])
        norm = np.linalg.norm(side, axis=1)
        side = side / np.where(norm > 0.0, norm, 1.0)[:, None]
    else:
        d = np.asarray(paint, dtype=float)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or not np.linalg.norm(d) > 0.0:
            raise InputError("part paint", f"a paint direction must be 3 finite numbers, not "
                                           f"all zero, got {paint!r}")
        side = np.broadcast_to(np.asarray(part_to_base)[:3, :3] @ (d / np.linalg.norm(d)),
                               n.shape)
    if not (math.isfinite(max_angle_deg) and 0.0 < max_angle_deg <= 180.0):
        raise InputError("part max_angle_deg", f"must lie in (0, 180], got {max_angle_deg!r}")
    return np.asarray(np.einsum("ij,ij->i", n, side) >= math.cos(math.radians(max_angle_deg)))


def _check_topology(mesh: trimesh.Trimesh, where: str) -> None:
    edges = np.sort(np.asarray(mesh.edges), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if len(counts) and counts.max() > 2:
        raise InputError(where, f"non-manifold: an edge is shared by {int(counts.max())} faces; "
                                "repair the mesh (e.g. MeshLab: Repair non Manifold Edges)")
    if not mesh.is_winding_consistent:
        raise InputError(where, "inconsistent winding: neighbouring faces' normals point to "
                                "opposite sides; re-export with consistent normals (or "
                                "trimesh.repair.fix_winding)")


def part_from_mesh(mesh: trimesh.Trimesh, *, units: str = "m",
                   position: Sequence[float] = (0.0, 0.0, 0.0),
                   rpy_deg: Sequence[float] = (0.0, 0.0, 0.0), name: str = "part",
                   paint: PaintSide = "robot", max_angle_deg: float = PAINT_MAX_ANGLE_DEG,
                   source: str = "") -> MeshPart:
    """Place an in-memory mesh (part frame, in ``units``) as a part in the base frame.

    Args:
        mesh: the mesh in its own frame (not modified; a copy is placed).
        units: ``"m"`` or ``"mm"``, the units of the mesh's coordinates.
        position: part frame origin in the base frame (3,) [m].
        rpy_deg: roll, pitch, yaw about the fixed base axes [deg].
        name: identifier.
        paint: the area-to-paint rule (module docstring).
        max_angle_deg: its largest normal angle [deg].
        source: where the mesh came from, for messages.

    Returns:
        The part.

    Raises:
        InputError: bad units, no triangles, bad topology or an empty area to paint.
    """
    where = source or name
    if units not in UNITS:
        raise InputError(f"{where}: units", f"must be 'm' or 'mm' (the units of the mesh "
                                            f"file, never guessed), got {units!r}")
    T = placement(position, rpy_deg)
    m = mesh.copy()
    if len(m.faces) == 0:
        raise InputError(where, "the mesh has no triangles")
    m.apply_scale(UNITS[units])
    area = np.asarray(m.area_faces)
    keep = area > MESH_DEGENERATE_AREA_REL * max(float(area.max()), 0.0)
    if not keep.all():
        m.update_faces(keep)
        m.remove_unreferenced_vertices()
    if len(m.faces) == 0:
        raise InputError(where, "every triangle of the mesh is degenerate (zero area)")
    _check_topology(m, where)
    m.apply_transform(T)
    plausible_magnitude(float(np.abs(m.bounds).max()), f"{where}: placed mesh extent",
                        bound=PLAUSIBLE_REACH_M, unit="m", mistake="millimetres given as metres",
                        factor=1000.0, small_unit="mm", stacklevel=2)
    return MeshPart(m, T, paint_mask(m, T, paint, max_angle_deg), name, source or name)


def load_part(path: str | Path, units: str, position: Sequence[float],
              rpy_deg: Sequence[float], name: str | None = None, *,
              paint: PaintSide = "robot",
              max_angle_deg: float = PAINT_MAX_ANGLE_DEG) -> MeshPart:
    """Read a mesh file (STL, OBJ or PLY) and place it in the robot base frame.

    Args:
        path: the mesh file.
        units: ``"m"`` or ``"mm"``: the units of the file's coordinates (stated, never guessed).
        position: part frame origin in the base frame (3,) [m].
        rpy_deg: roll, pitch, yaw about the fixed base x, y, z axes [deg].
        name: identifier (default: the file stem).
        paint: the area-to-paint rule (module docstring).
        max_angle_deg: its largest normal angle [deg].

    Returns:
        The part.

    Raises:
        InputError: one line naming the file and the reason (missing, unreadable, not a
            triangle mesh, bad units, bad topology, nothing to paint).
    """
    p = Path(path)
    where = str(p)
    if units not in UNITS:
        raise InputError(f"{where}: units", f"must be 'm' or 'mm' (the units of the mesh "
                                            f"file, never guessed), got {units!r}")
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise InputError(where, f"unknown mesh format {p.suffix!r}; give an STL, OBJ or PLY "
                                "file")
    if not p.is_file():
        raise InputError(where, "mesh file not found")
    try:
        loaded = trimesh.load(p, force="mesh", process=True)
    except Exception as e:  # trimesh raises many types for a corrupt file
        raise InputError(where, f"cannot read the mesh: {e}") from e
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(where, "the file holds no triangles")
    return part_from_mesh(loaded, units=units, position=position, rpy_deg=rpy_deg,
                          name=p.stem if name is None else name, paint=paint,
                          max_angle_deg=max_angle_deg, source=where)


def grid_mesh(n_u: int, n_v: int, size_u: float, size_v: float) -> trimesh.Trimesh:
    """A flat ``size_u × size_v`` rectangle in the x–y plane, normal +z, two triangles a cell.

    Args:
        n_u: cells along x.
        n_v: cells along y.
        size_u: length along x [m].
        size_v: length along y [m].

    Returns:
        The mesh, corner at the origin.
    """
    x = np.linspace(0.0, size_u, n_u + 1)
    y = np.linspace(0.0, size_v, n_v + 1)
    X, Y = np.meshgrid(x, y)
    vertices = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i, j = np.meshgrid(np.arange(n_u), np.arange(n_v))
    a = (j * (n_u + 1) + i).ravel()
    b, c, d = a + 1, a + n_u + 2, a + n_u + 1
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return trimesh.Trimesh(vertices, faces, process=False)


def plate_part(plate: RectangularPlate | None = None) -> MeshPart:
    """A rectangular plate as a mesh part: its part rectangle on its cell grid, all faces painted.

    The plate's frame (``origin``, ``edge_u``, ``edge_v``, ``normal``) is the part frame; the
    mesh is in the plate's own frame (the base frame for :func:`models.parts.plate.seed_plate`).

    Args:
        plate: the plate (its ``resolution`` sets the grid); default the seed's plate in the
            base frame (:func:`models.parts.plate.seed_plate`).

    Returns:
        The part; its normals are the plate's ``normal``.
    """
    plate = seed_plate() if plate is None else plate
    nu, nv = plate.cells
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = plate.u_axis, plate.v_axis, plate.normal
    T[:3, 3] = np.asarray(plate.origin, float)
    m = grid_mesh(nu, nv, plate.size_u, plate.size_v)
    m.apply_transform(T)
    return MeshPart(m, T, np.ones(len(m.faces), bool), plate.name, f"plate {plate.name}")


__all__ = [
    "MESH_SUFFIXES",
    "UNITS",
    "MeshPart",
    "grid_mesh",
    "load_part",
    "paint_mask",
    "part_from_mesh",
    "placement",
    "plate_part",
]
