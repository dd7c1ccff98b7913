"""The film on a mesh: the plate again, a cylinder's closed form, a step's shadow, the PLY file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy import special

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import coat_plate
from spraybench.models.paint.deposition import bounding_cone, film_thickness
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.mesh_film import (
    FilmOptions,
    film_on_mesh,
    ray_engine,
    write_thickness_ply,
)
from spraybench.models.paint.raster import ideal_raster
from spraybench.models.parts.mesh import part_from_mesh, plate_part
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.parts.shapes import curved_panel, step_panel
from spraybench.models.paths.surface_raster import raster_on_mesh

#: The issue's requirement: the plate as a mesh reproduces the plate's mean and CV to 1 %.
PLATE_REL = 0.01


def test_plate_as_a_mesh_reproduces_coat_plate() -> None:
    """Same gun, same motion: the seed's 3-pass raster at 50 % overlap, through the mesh path
    (raster_on_mesh on the plate's mesh, film_on_mesh with occlusion) against coat_plate."""
    gun = SprayGun()
    plate = RectangularPlate(size_u=0.50, size_v=0.30, resolution=0.005, margin=0.10,
                             edge_band=0.05)
    ref = coat_plate(ideal_raster(plate, gun), plate, gun).metrics.as_dict()
    part = plate_part(plate)
    raster = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], overlap=0.5,
                            pattern_width_m=gun.width, margin_m=gun.radius,
                            standoff_m=gun.standoff)
    film = film_on_mesh(part, gun, GunHistory(*raster.gun_poses(0.5)))
    got = film.metrics()
    for key in ("thickness_mean_um", "thickness_cv", "overspray_fraction"):
        assert got[key] == pytest.approx(ref[key], rel=PLATE_REL), key
    assert got["coverage"] == 1.0
    assert got["transfer_efficiency"] == pytest.approx(1.0 - got["overspray_fraction"])


def _straight_pass_film(gun: SprayGun, speed: float, nozzle_xz: np.ndarray, axis_xz: np.ndarray,
                        rho: float, phi: np.ndarray) -> np.ndarray:
    """Closed-form film of an infinite straight pass along y on the cylinder (x, z) = ρ(sin φ,
    cos φ − 1) of a circular beta gun, the axis ⊥ y (docs/mesh-parts.md, "A cylinder")."""
    t = math.tan(gun.half_angle)
    beta = gun.beta
    dx = rho * np.sin(phi) - nozzle_xz[0]
    dz = rho * np.cos(phi) - rho - nozzle_xz[1]
    A = axis_xz[0] * dx + axis_xz[1] * dz  # depth along the gun axis
    B = -(dx * np.sin(phi) + dz * np.cos(phi))  # −u·n
    c2 = (A * t) ** 2 - (dx * dx + dz * dz - A * A)
    ok = (A > 0) & (B > 0) & (c2 > 0)
    A, B, c2 = np.where(ok, A, 1.0), np.where(ok, B, 0.0), np.where(ok, c2, 0.0)
    scale = gun.flow_rate * special.beta(0.5, beta) / (t * t * gun.shape_integral * speed)
    return np.where(ok, scale * B / A**3 * c2 ** (beta - 0.5) / (A * t) ** (2 * beta - 2), 0.0)


def test_cylinder_section_against_its_closed_form() -> None:
    """Passes along the axis of a cylinder section, gun on the normal at constant standoff:
    every pass is a straight line, so the film is a sum of closed-form pass profiles."""
    gun, speed, rho, margin = SprayGun(), 0.5, 0.5, 0.3
    part = part_from_mesh(curved_panel(rho, 90.0, 0.6, 90, 60), paint="all")
    raster = raster_on_mesh(part, direction=[0.0, 1.0, 0.0], spacing_m=0.15, margin_m=margin,
                            standoff_m=gun.standoff)
    film = film_on_mesh(part, gun, GunHistory(*raster.gun_poses(speed)))
    c = np.asarray(part.mesh.triangles_center)
    phi = np.arctan2(c[:, 0], c[:, 2] + rho)
    exact = np.zeros(len(c))
    for p in raster.passes:
        noz, ax = raster.nozzles[p.start:p.stop], raster.axes[p.start:p.stop]
        assert np.ptp(noz[:, [0, 2]], axis=0).max() < 1e-9  # a straight pass along y
        exact += _straight_pass_film(gun, speed, noz[0, [0, 2]], ax[0, [0, 2]], rho, phi)
    err = np.abs(film.face_thickness - exact).max() / exact.max()
    # the face centroids lie up to 2/3 of a 1° cell's sagitta (13 µm) inside the cylinder and
    # the time integral has the R/100 step error (2e-4 of the peak, models.paint.deposition)
    assert err < 2e-3
    assert film.metrics()["coverage"] == 1.0


def _stationary(nozzle: list[float], axis: list[float]) -> GunHistory:
    return GunHistory(times=[0.0, 1.0], nozzle_positions=[nozzle, nozzle], axes=[axis, axis])


def test_step_shadows_the_region_behind_it() -> None:
    """A gun 5 cm before a 8 cm step down, 16 cm above the upper part: rays to the lower part
    just behind the step pass below its edge for 0 < x < x_s, with
    x_s = (H/h)(−x_n)/(1 − H/h) = 2.5 cm (H = 8 cm the edge's height, h = 24 cm the nozzle's
    above the lower part). The shadow is that strip inside the pattern's disc of radius
    R = h·tan θ on the lower part."""
    gun = SprayGun()
    cell, H, x_n, z_n = 0.0025, 0.08, -0.05, 0.16
    part = part_from_mesh(step_panel(0.4, 0.5, H, cell), paint="all")
    h = z_n + H
    x_s = (H / h) * (-x_n) / (1.0 - H / h)
    hist = _stationary([x_n, 0.0, z_n], [0.0, 0.0, -1.0])
    lit = film_on_mesh(part, gun, hist, FilmOptions(occlusion=False)).face_thickness
    film = film_on_mesh(part, gun, hist)
    c = np.asarray(part.mesh.triangles_center)
    R = h * math.tan(gun.half_angle)
    lower = np.isclose(c[:, 2], -H) & (np.hypot(c[:, 0] - x_n, c[:, 1]) < R)
    assert np.all(lit[lower] > 0.0)
    shadow = lower & (film.face_thickness == 0.0)
    strip = (c[:, 0] > 0.0) & (c[:, 0] < x_s)
    assert np.array_equal(shadow, lower & strip)  # the shadow is exactly the strip

    def segment(a: float) -> float:  # area of the disc beyond the line x − x_n = a
        return R * R * math.acos(a / R) - a * math.sqrt(R * R - a * a)

    expected = segment(-x_n) - segment(x_s - x_n)
    area = float(part.face_areas[shadow].sum())
    rim = 2.0 * R * (math.acos(-x_n / R) - math.acos((x_s - x_n) / R))  # disc rim in the strip
    assert abs(area - expected) <= rim * cell * math.sqrt(2.0)
    assert abs(area - expected) / expected < 0.02
    unshadowed = ~(lower & strip)
    assert np.array_equal(film.face_thickness[unshadowed], lit[unshadowed])


@pytest.mark.skipif(not trimesh.ray.has_embree, reason="embreex is not installed")
def test_embree_and_rtree_engines_agree() -> None:
    gun = SprayGun()
    part = part_from_mesh(step_panel(0.3, 0.2, 0.05, 0.01), paint="all")
    hist = _stationary([-0.03, 0.0, 0.15], [0.0, 0.0, -1.0])
    a = film_on_mesh(part, gun, hist, FilmOptions(engine="embree"))
    b = film_on_mesh(part, gun, hist, FilmOptions(engine="rtree"))
    assert (a.engine, b.engine) == ("embree", "rtree")
    assert np.array_equal(a.face_thickness > 0, b.face_thickness > 0)
    assert np.allclose(a.face_thickness, b.face_thickness, rtol=1e-12, atol=0.0)


def _read_ply(path: Path) -> tuple[list[str], np.ndarray]:
    """The vertex records of a binary little-endian PLY (header parsed here, no library)."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[1] == "format binary_little_endian 1.0"
    names, types, n = [], [], 0
    kinds = {"float": "<f4", "double": "<f8", "int": "<i4", "uchar": "u1"}
    in_vertex = False
    for line in header:
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            n, in_vertex = int(words[2]), True
        elif words[0] == "element":
            in_vertex = False
        elif words[0] == "property" and in_vertex:
            types.append(kinds[words[1]])
            names.append(words[2])
    dtype = np.dtype(list(zip(names, types, strict=True)))
    return header, np.frombuffer(data[end:end + n * dtype.itemsize], dtype=dtype)


def test_thickness_ply_round_trip(tmp_path: Path) -> None:
    gun = SprayGun()
    part = part_from_mesh(curved_panel(0.5, 60.0, 0.3, 12, 6), paint="all")
    film = film_on_mesh(part, gun, _stationary([0.0, 0.0, 0.2], [0.0, 0.0, -1.0]))
    path = write_thickness_ply(tmp_path / "thickness.ply", part, film)
    header, v = _read_ply(path)
    assert "property double thickness_um" in header
    assert np.allclose(v["thickness_um"], film.vertex_thickness * 1e6, rtol=0, atol=0)
    assert np.allclose(np.column_stack([v["x"], v["y"], v["z"]]), part.mesh.vertices,
                       atol=1e-6)
    back = trimesh.load(path, process=False)
    assert len(back.faces) == part.n_faces
    assert list(tmp_path.iterdir()) == [path]  # no temporary left behind
    with pytest.raises(InputError, match="another mesh"):
        write_thickness_ply(tmp_path / "x.ply", plate_part(RectangularPlate(resolution=0.1)),
                            film)


def test_vertex_thickness_is_the_area_weighted_face_mean() -> None:
    part = part_from_mesh(curved_panel(0.5, 60.0, 0.3, 12, 6), paint="all")
    film = film_on_mesh(part, SprayGun(), _stationary([0.0, 0.0, 0.2], [0.0, 0.0, -1.0]),
                        FilmOptions(occlusion=False))
    k = 20
    faces = np.flatnonzero((np.asarray(part.mesh.faces) == k).any(axis=1))
    w = part.face_areas[faces]
    assert film.vertex_thickness[k] == pytest.approx(
        float(w @ film.face_thickness[faces] / w.sum()), rel=1e-12)


def test_coverage_counts_the_area_to_paint_only_and_progress_is_reported() -> None:
    gun = SprayGun()
    part = part_from_mesh(step_panel(0.4, 0.3, 0.05, 0.01), position=[0.0, 0.0, 0.0],
                          paint=[0.0, 0.0, 1.0], max_angle_deg=10.0)
    calls: list[tuple[int, int]] = []
    film = film_on_mesh(part, gun, _stationary([-0.1, 0.0, 0.2], [0.0, 0.0, -1.0]),
                        progress=lambda done, total: calls.append((done, total)))
    painted = part.paint_mask
    w = part.face_areas
    want = float(w[painted & (film.face_thickness > 0)].sum() / w[painted].sum())
    m = film.metrics()
    assert m["coverage"] == pytest.approx(want, rel=1e-12)
    assert 0.0 < m["coverage"] < 1.0
    assert calls and calls[-1][0] == calls[-1][1]
    assert m["rays"] > 0 and film.engine in ("embree", "rtree")


def test_engine_option_is_checked() -> None:
    with pytest.raises(InputError, match="film engine"):
        FilmOptions(engine="optix")
    assert ray_engine(trimesh.creation.box(), "rtree")[1] == "rtree"


def test_bounding_cone_holds_every_pose_cone() -> None:
    rng = np.random.default_rng(3)
    theta = math.radians(37.0)
    for _ in range(20):
        axes = np.array([0.0, 0.0, -1.0]) + 0.15 * rng.normal(size=(8, 3))
        axes /= np.linalg.norm(axes, axis=1)[:, None]
        nozzles = rng.normal(size=(8, 3)) * 0.05
        cone = bounding_cone(nozzles, axes, theta)
        assert cone is not None
        apex, axis, wide = cone
        for p, a in zip(nozzles, axes, strict=True):  # rays on each cone's rim
            e1 = np.cross(a, [1.0, 0.0, 0.0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(a, e1)
            phi = rng.uniform(0.0, 2.0 * np.pi, 50)
            d = math.cos(theta) * a + math.sin(theta) * (np.outer(np.cos(phi), e1)
                                                        + np.outer(np.sin(phi), e2))
            pts = p + d * rng.uniform(0.0, 2.0, (50, 1))
            v = pts - apex
            ang = np.arccos(np.clip(v @ axis / np.linalg.norm(v, axis=1), -1.0, 1.0))
            assert np.all(ang <= wide + 1e-12)
    assert bounding_cone(np.zeros((2, 3)), np.array([[1.0, 0, 0], [-1.0, 0, 0]]), theta) is None


def test_chunk_cone_culling_gives_the_per_pose_film() -> None:
    gun = SprayGun()
    plate = RectangularPlate(size_u=0.3, size_v=0.2, resolution=0.01, margin=0.05,
                             edge_band=0.02)
    hist = ideal_raster(plate, gun, n_passes=2).resampled(0.0015, reach=gun.standoff)
    surf = plate.samples()
    a = film_thickness(hist, surf, gun)
    b = film_thickness(hist, surf, gun, chunk_cone=True)
    assert np.allclose(a, b, rtol=1e-12, atol=0.0)
    assert a.max() > 0.0
