"""Mesh parts: reading STL/OBJ/PLY, units, placement, the area to paint and the input errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from spraybench.models.exceptions import InputError
from spraybench.models.parts.mesh import (
    grid_mesh,
    load_part,
    paint_mask,
    part_from_mesh,
    placement,
    plate_part,
)
from spraybench.models.parts.plate import seed_plate
from spraybench.models.parts.shapes import (
    CURVED_PANEL_FILE,
    STEP_PANEL_FILE,
    curved_panel,
    step_panel,
    write_examples,
)
from spraybench.models.robot.robot_file import data_file

EXACT = 1e-12


def _write(tmp_path: Path, mesh: trimesh.Trimesh, name: str) -> Path:
    path = tmp_path / name
    data = mesh.export(file_type=path.suffix[1:])
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_formats_units_and_placement(tmp_path: Path, suffix: str) -> None:
    mm = grid_mesh(4, 2, 400.0, 200.0)  # a 0.4 x 0.2 m panel written in millimetres
    path = _write(tmp_path, mm, "panel" + suffix)
    part = load_part(path, "mm", [0.0, 1.5, 0.6], [90.0, 0.0, 0.0], paint="all")
    assert part.name == "panel"
    assert part.n_faces == 16
    assert part.paint_area == pytest.approx(0.08, rel=1e-6)
    # roll 90° about x: part x stays x, part y goes to base z, part z (the normal) to −y
    T = part.part_to_base
    assert np.allclose(T[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=EXACT)
    lo, hi = part.mesh.bounds
    assert np.allclose(lo, [0.0, 1.5, 0.6], atol=1e-6)
    assert np.allclose(hi, [0.4, 1.5, 0.8], atol=1e-6)
    assert np.allclose(part.face_normals, [0.0, -1.0, 0.0], atol=1e-6)


def test_rpy_is_fixed_axes_roll_then_pitch_then_yaw() -> None:
    r, p, y = 20.0, -35.0, 110.0
    T = placement([1.0, 2.0, 3.0], [r, p, y])

    def rot(axis: int, deg: float) -> np.ndarray:
        c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(3)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R

    assert np.allclose(T[:3, :3], rot(2, y) @ rot(1, p) @ rot(0, r), atol=EXACT)
    assert np.allclose(T[:3, 3], [1.0, 2.0, 3.0], atol=EXACT)


def test_paint_rules() -> None:
    mesh = step_panel()  # upper and lower parts face +z, the wall faces +x
    T = placement([0.0, 1.3, 0.6], [90.0, 0.0, 0.0])  # +z of the part towards the robot (−y)
    placed = mesh.copy()
    placed.apply_transform(T)
    n = np.asarray(placed.face_normals)
    robot = paint_mask(placed, T, "robot")
    assert np.array_equal(robot, n[:, 1] < -0.5)
    assert paint_mask(placed, T, "all").all()
    wall = paint_mask(placed, T, [1.0, 0.0, 0.0], max_angle_deg=10.0)
    assert np.array_equal(wall, n[:, 0] > 0.5) and wall.sum() > 0
    with pytest.raises(InputError, match="'robot', 'all' or a direction"):
        paint_mask(placed, T, "front")


def test_plate_part_is_the_plate() -> None:
    plate = seed_plate()
    part = plate_part()  # the seed's plate by default
    nu, nv = plate.cells
    assert part.n_faces == 2 * nu * nv
    assert part.paint_area == pytest.approx(plate.size_u * plate.size_v, rel=1e-12)
    assert np.allclose(part.face_normals, plate.normal, atol=EXACT)
    assert np.allclose(np.sort(part.mesh.bounds.ravel()),
                       np.sort(np.array([plate.corners().min(0), plate.corners().max(0)]).ravel()),
                       atol=EXACT)


def test_shipped_examples_read() -> None:
    panel = load_part(data_file(CURVED_PANEL_FILE), "m", [0.0, 1.5, 0.6], [90.0, 0.0, 0.0])
    assert panel.n_faces == len(curved_panel().faces)
    assert panel.paint_mask.all()
    step = load_part(data_file(STEP_PANEL_FILE), "m", [0.0, 1.3, 0.6], [90.0, 0.0, 0.0])
    assert 0 < step.paint_mask.sum() < step.n_faces  # the wall is not painted


def _nonmanifold() -> trimesh.Trimesh:
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    return trimesh.Trimesh(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]], process=False)


def _flipped() -> trimesh.Trimesh:
    m = grid_mesh(2, 1, 1.0, 1.0)
    f = np.asarray(m.faces).copy()
    f[0] = f[0][::-1]
    return trimesh.Trimesh(m.vertices, f, process=False)


@pytest.mark.parametrize(("case", "match"), [
    ("missing", "mesh file not found"),
    ("garbage", "cannot read the mesh|holds no triangles"),
    ("suffix", "unknown mesh format"),
    ("units", "must be 'm' or 'mm'"),
    ("nonmanifold", "non-manifold"),
    ("winding", "inconsistent winding"),
    ("backwards", "no face is in the area to paint"),
])
def test_input_errors_are_one_line(tmp_path: Path, case: str, match: str) -> None:
    good = _write(tmp_path, grid_mesh(2, 2, 1.0, 1.0), "good.stl")
    units = "m"
    rpy = [90.0, 0.0, 0.0]
    if case == "missing":
        path = tmp_path / "nothere.stl"
    elif case == "garbage":
        path = tmp_path / "bad.ply"
        path.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    elif case == "suffix":
        path = tmp_path / "part.step"
        path.write_text("ISO-10303-21;")
    elif case == "units":
        path, units = good, "inch"
    elif case == "nonmanifold":
        path = _write(tmp_path, _nonmanifold(), "nm.ply")
    elif case == "winding":
        path = _write(tmp_path, _flipped(), "flip.ply")
    else:
        path, rpy = good, [-90.0, 0.0, 0.0]  # the normal now faces away from the robot
    with pytest.raises(InputError, match=match) as err:
        load_part(path, units, [0.0, 1.5, 0.6], rpy)
    assert "\n" not in str(err.value)
    assert str(path) in str(err.value)


def test_in_memory_parts_are_copies() -> None:
    mesh = curved_panel(n_arc=4, n_y=2)
    before = np.asarray(mesh.vertices).copy()
    part_from_mesh(mesh, position=[0.0, 1.0, 0.0], rpy_deg=[90.0, 0.0, 0.0])
    assert np.array_equal(mesh.vertices, before)


def test_shipped_examples_are_the_generator_output(tmp_path: Path) -> None:
    for path in write_examples(tmp_path):
        assert path.read_bytes() == data_file(path.name).read_bytes(), path.name


def test_millimetres_given_as_metres_warn(tmp_path: Path) -> None:
    from spraybench.models.exceptions import UnitWarning

    path = _write(tmp_path, grid_mesh(2, 2, 400.0, 200.0), "mm.stl")
    with pytest.warns(UnitWarning, match="millimetres given as metres"):
        load_part(path, "m", [0.0, 1.5, 0.6], [90.0, 0.0, 0.0], paint="all")
