"""The scenario registry, the shipped knot files and the plate."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import PLATE_GUN_AXIS, RectangularPlate, seed_plate
from spraybench.models.paths.knots import read_knots
from spraybench.models.paths.paint_path import CurvePath
from spraybench.models.paths.plate_raster import pass_spacing, pattern_overlap, raster_vertices
from spraybench.models.paths.polyline import PolylinePath
from spraybench.models.paths.scenarios import (
    HELIX_KNOT_MIN_GAP_M,
    builtin_knot_csv,
    generate_knots,
    get_scenario,
    paint_path,
    reference_trajectory,
    scenario_knots,
    scenario_names,
    teach_plate,
)
from spraybench.models.paths.teach import TaughtTrajectory, teach_info
from spraybench.models.paths.trajectory_info import path_info
from spraybench.models.robot.robot_file import data_file
from spraybench.models.trajectory import SampledTrajectory


def test_names() -> None:
    assert scenario_names() == ("line", "helix", "parabola", "teach-helix", "teach-plate")
    with pytest.raises(InputError, match="unknown scenario 'spiral'; valid names: line, helix, "
                                         "parabola, teach-helix, teach-plate"):
        get_scenario("spiral")
    with pytest.raises(InputError, match="valid names"):
        paint_path("spiral")
    with pytest.raises(InputError, match="has no knots"):
        generate_knots("helix")


def test_paint_paths() -> None:
    for name in scenario_names():
        p = paint_path(name)
        assert p.name == name
    assert isinstance(paint_path("teach-helix"), CurvePath)
    assert paint_path("teach-helix").length == paint_path("helix").length
    raster = paint_path("teach-plate")
    assert isinstance(raster, PolylinePath) and raster.length == pytest.approx(1.8)


@pytest.mark.parametrize("name", ["teach-helix", "teach-plate"])
def test_shipped_knot_files_equal_the_generator(name) -> None:
    f = data_file(f"{name}.csv")
    assert f.read_text() == builtin_knot_csv(name)
    shipped, gen = read_knots(f), generate_knots(name)
    for a, b in ((shipped.points, gen.points), (shipped.tangents, gen.tangents),
                 (shipped.normals, gen.normals)):
        np.testing.assert_allclose(a, b, atol=1e-11)
    assert scenario_knots(name).name == name


def test_teach_helix_knots() -> None:
    k = scenario_knots("teach-helix")
    helix = paint_path("helix")
    assert len(k) == 16
    ends = helix.frame(np.array([0.0, helix.length]))
    np.testing.assert_allclose(k.points[[0, -1]], ends.p, atol=1e-11)
    assert np.diff(k.chord_parameter()).min() >= HELIX_KNOT_MIN_GAP_M * (1 - 1e-6)
    # on the helix, with its hand frame
    s = helix.s_of_u(np.arctan2(k.points[:, 1], k.points[:, 0]))
    fr = helix.frame(s)
    np.testing.assert_allclose(k.points, fr.p, atol=1e-11)
    np.testing.assert_allclose(k.normals, fr.n, atol=1e-11)
    gaps = np.diff(s)
    assert gaps.max() / gaps.min() > 3  # unevenly spaced


def test_teach_plate_knots_and_plate() -> None:
    plate = teach_plate()
    k = scenario_knots("teach-plate")
    assert len(k) == 44
    # every raster vertex is a knot
    for v in raster_vertices(plate):
        assert np.linalg.norm(k.points - v, axis=1).min() < 1e-11
    # on the plate, constant frame T = −î, N_H = (0, 0.866, −0.5) (erratum 3)
    np.testing.assert_allclose(plate.to_local(k.points)[:, 2], 0.0, atol=1e-11)
    np.testing.assert_allclose(k.tangents, np.tile([-1.0, 0, 0], (44, 1)), atol=1e-12)
    np.testing.assert_allclose(k.normals, np.tile(PLATE_GUN_AXIS, (44, 1)), atol=1e-11)
    np.testing.assert_allclose(k.normals[0], [0, 0.866, -0.5], atol=3e-5)
    # denser near the corners: the spacing next to a vertex is below the median spacing
    gaps = np.diff(k.chord_parameter())
    path = paint_path("teach-plate")
    assert isinstance(path, PolylinePath)
    sv = path.vertex_arc_lengths
    at = np.isin(np.round(k.chord_parameter(), 9), np.round(sv, 9))
    assert at.sum() == 6
    near = np.concatenate([gaps[at[:-1]], gaps[at[1:]]])
    assert near.max() < np.median(gaps)


def test_plate_geometry() -> None:
    p = seed_plate()
    assert p.size == pytest.approx((0.5, 0.3))
    np.testing.assert_allclose(p.u_axis, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(p.v_axis, [0, 0.5, math.sqrt(3) / 2], atol=1e-15)
    np.testing.assert_allclose(p.normal, [0, -math.sqrt(3) / 2, 0.5], atol=1e-15)
    np.testing.assert_allclose(p.gun_axis, PLATE_GUN_AXIS, atol=1e-15)
    np.testing.assert_allclose(p.center, [0, 1.3, 0.8], atol=1e-15)
    c = p.corners()
    np.testing.assert_allclose(np.linalg.norm(c[1] - c[0]), 0.5)
    np.testing.assert_allclose(p.to_local(c)[:, :2], [[0, 0], [0.5, 0], [0.5, 0.3], [0, 0.3]],
                               atol=1e-15)
    np.testing.assert_allclose(p.point(0.25, 0.15), p.center, atol=1e-15)
    assert pass_spacing(p, 3) == pytest.approx(0.15)
    assert pattern_overlap(p, 3, 0.30) == pytest.approx(0.5)
    with pytest.raises(InputError, match="⊥ edge_u"):
        RectangularPlate((0, 0, 0), (1, 0, 0), (0.6, 0.8, 0))
    with pytest.raises(InputError, match="at least 2 passes"):
        pass_spacing(p, 1)


@pytest.mark.parametrize("name", ["line", "helix", "parabola", "teach-helix", "teach-plate"])
def test_reference_trajectories(seed_robot, name) -> None:
    tr = reference_trajectory(name, seed_robot)
    assert isinstance(tr, SampledTrajectory) and tr.name == name
    assert tr.t[0] == 0.0 and tr.duration > 1.0
    assert tr.meta.path.name == name
    assert tr.meta.min_abs_sin_q5 > 0.3
    assert tr.meta.branch == get_scenario(name).branch.label
    assert tr.meta.points.shape == (tr.t.size, 3)
    if get_scenario(name).kind == "teach":
        info = teach_info(tr)
        assert isinstance(info.teach, TaughtTrajectory) and info.teach.name == name
        np.testing.assert_array_equal(info.knot_times_s, info.teach.knot_times)
        assert info.length_m == info.path_length_m == info.teach.path_length
        with pytest.raises(InputError, match="smooth curve"):
            path_info(tr)
    else:
        info_p = path_info(tr)
        assert info_p.length_m == info_p.arc_length_m == paint_path(name).length
        with pytest.raises(InputError, match="teach-in"):
            teach_info(tr)


def test_reference_trajectory_options(seed_robot) -> None:
    a = reference_trajectory("helix", seed_robot)
    b = reference_trajectory("helix", seed_robot, speed=1.0, branch="front/elbow+/wrist+")
    assert b.duration == pytest.approx(a.duration / 2)
    assert b.meta.branch == "front/elbow+/wrist+"
    c = reference_trajectory("teach-plate", seed_robot, total_time=7.2)
    assert c.duration == pytest.approx(7.2)
    with pytest.raises(InputError, match="unknown option\\(s\\) sped"):
        reference_trajectory("helix", seed_robot, sped=1.0)
    with pytest.raises(InputError, match="branch: must look like"):
        reference_trajectory("helix", seed_robot, branch="upside-down")
