"""Rasters on a mesh: the plate's raster again, standoff and gun axis on a curved part, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.mesh import part_from_mesh, plate_part
from spraybench.models.parts.plate import RectangularPlate, seed_plate
from spraybench.models.parts.shapes import curved_panel
from spraybench.models.paths.surface_raster import raster_on_mesh, spacing_for_overlap

EXACT = 1e-9
#: The curved test part: radius, arc, cells (1° per cell), standoff.
RHO, ARC_DEG, N_ARC, H = 0.5, 90.0, 90, 0.2
#: A facet lies inside the cylinder by at most the sagitta of one cell.
SAG = RHO * (1.0 - math.cos(math.radians(ARC_DEG / N_ARC) / 2.0))


def _curved():
    return part_from_mesh(curved_panel(RHO, ARC_DEG, 0.6, N_ARC, 30), paint="all")


def test_plate_raster_is_the_seed_raster() -> None:
    gun = SprayGun()
    plate = RectangularPlate(size_u=0.5, size_v=0.3, resolution=0.01)
    part = plate_part(plate)
    r = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], overlap=0.5, pattern_width_m=gun.width,
                       margin_m=gun.radius, standoff_m=gun.standoff)
    assert [p.forward for p in r.passes] == [True, False, True]
    local = plate.to_local(r.points)
    for k, p in enumerate(r.passes):
        seg = local[p.start:p.stop]
        assert np.allclose(seg[:, 1], 0.15 * k, atol=EXACT)  # on the edges and the centre
        ends = seg[[0, -1], 0]
        want = [-gun.radius, 0.5 + gun.radius]
        assert np.allclose(ends, want if p.forward else want[::-1], atol=EXACT)
        assert r.gun_on[p.start:p.stop].all()
    assert not r.gun_on[r.pass_index < 0].any()
    assert np.allclose(plate.to_local(r.nozzles)[:, 2], gun.standoff, atol=EXACT)
    assert np.allclose(r.axes, -plate.normal, atol=EXACT)
    assert np.allclose(r.tangents, plate.u_axis, atol=EXACT)
    poly = r.to_polyline()
    assert len(poly.vertices) == 6 and poly.length == pytest.approx(3 * 0.8 + 2 * 0.15)
    knots = r.to_knots()
    assert np.allclose(knots.normals, -plate.normal, atol=EXACT)
    on = r.knot_gun_on()
    assert on.sum() == len(knots) - 3  # off on the two turnarounds and after the last knot


def test_pass_times_and_the_trigger_switch_at_the_pass_ends() -> None:
    r = raster_on_mesh(plate_part(seed_plate()), direction=[1.0, 0.0, 0.0], spacing_m=0.15,
                       margin_m=0.05, standoff_m=0.2)
    h = GunHistory(*r.gun_poses(0.5))
    assert h.duration == pytest.approx((3 * 0.6 + 2 * 0.15) / 0.5, rel=1e-12)
    assert h.spray_time() == pytest.approx(3 * 0.6 / 0.5, rel=1e-12)


@pytest.mark.parametrize("direction", [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
def test_curved_raster_keeps_standoff_and_gun_axis(direction: list[float]) -> None:
    """Along the cylinder's axis and around it: the nozzle stays ρ + h from the cylinder axis
    and the gun axis points at it (Phong normals of a cylinder are radial)."""
    part = _curved()
    r = raster_on_mesh(part, direction=direction, spacing_m=0.1, margin_m=0.05, standoff_m=H)
    edge = math.radians(ARC_DEG / 2.0) - 1.5 * math.radians(ARC_DEG / N_ARC)
    theta = np.arctan2(r.points[:, 0], r.points[:, 2] + RHO)
    inside = (r.pass_index >= 0) & (np.abs(theta) < edge) & (np.abs(r.points[:, 1]) < 0.3)
    for p in r.passes:  # the run-outs are off the part
        inside[p.start:p.start + 10] = inside[p.stop - 10:p.stop] = False
    assert inside.sum() > 100
    rel = r.nozzles[inside] - [0.0, 0.0, -RHO]
    radial = np.linalg.norm(rel[:, [0, 2]], axis=1)
    assert np.all(np.abs(radial - (RHO + H)) <= SAG + EXACT)
    unit = -rel[:, [0, 2]] / radial[:, None]
    assert np.allclose(r.axes[inside][:, [0, 2]], unit, atol=1e-9)
    assert np.allclose(r.axes[inside][:, 1], 0.0, atol=1e-9)
    assert np.allclose(np.einsum("ij,ij->i", r.tangents, r.axes), 0.0, atol=EXACT)
    knots = r.to_knots(0.05)
    assert len(knots) > 2 * len(r.passes)
    with pytest.raises(InputError, match="curved part"):
        r.to_polyline()


def test_spacing_rules() -> None:
    assert spacing_for_overlap(0.3, 0.3) == pytest.approx(0.21, rel=1e-12)
    part = plate_part(RectangularPlate(size_u=0.5, size_v=0.3, resolution=0.05))
    r = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], spacing_m=0.2, margin_m=0.0,
                       standoff_m=0.2)
    assert len(r.passes) == 3  # ceil(0.3/0.2) + 1: the outer passes reach past the edges
    assert [p.offset_m for p in r.passes] == pytest.approx([-0.05, 0.15, 0.35])


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"spacing_m": 0.1, "overlap": 0.5}, "exactly one of"),
    ({"overlap": 0.5}, "pattern width"),
    ({"overlap": 1.0, "pattern_width_m": 0.3}, r"\[0, 1\)"),
    ({"spacing_m": 0.0}, "spacing_m"),
    ({"spacing_m": 0.1, "direction": [0.0, 0.0, 1.0]}, "mean normal"),
    ({"spacing_m": 0.1, "direction": [0.0, 0.0, 0.0]}, "not all zero"),
])
def test_raster_errors(kwargs: dict, match: str) -> None:
    part = plate_part(RectangularPlate(size_u=0.5, size_v=0.3, resolution=0.05))
    args = {"direction": [1.0, 0.0, 0.0], "margin_m": 0.05, "standoff_m": 0.2} | kwargs
    with pytest.raises(InputError, match=match):
        raster_on_mesh(part, **args)


def test_shipped_panel_raster_is_taught_by_the_seed_robot(seed_robot) -> None:
    """The documented placement of the shipped curved panel: its raster's knots are reachable
    on one IK branch, and the taught motion keeps the knots' gun axes."""
    from spraybench.models.parts.mesh import load_part
    from spraybench.models.parts.shapes import CURVED_PANEL_FILE
    from spraybench.models.paths.teach import TeachOptions, teach_trajectory
    from spraybench.models.robot.robot_file import data_file

    gun = SprayGun()
    part = load_part(data_file(CURVED_PANEL_FILE), "m", [0.0, 1.5, 0.6], [90.0, 0.0, 0.0])
    r = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], overlap=0.5, pattern_width_m=gun.width,
                       margin_m=gun.radius, standoff_m=gun.standoff)
    knots = r.to_knots()
    taught = teach_trajectory(seed_robot, knots, TeachOptions(speed=0.5))
    T = seed_robot.fk_nozzle(taught.knot_q)
    assert np.allclose(T[:, :3, 2], knots.normals, atol=1e-9)
    assert np.allclose(T[:, :3, 3], knots.points - gun.standoff * knots.normals, atol=1e-9)


def test_normal_smoothing_along_the_passes() -> None:
    """On a plate the smoothed normals are the plate's; around a cylinder the Gaussian average
    of radial normals stays radial in direction up to the ends' one-sided windows."""
    part = plate_part(RectangularPlate(size_u=0.5, size_v=0.3, resolution=0.05))
    r = raster_on_mesh(part, direction=[1.0, 0.0, 0.0], spacing_m=0.15, margin_m=0.05,
                       standoff_m=0.2, smoothing_m=0.02)
    assert np.allclose(r.normals, [0.0, 0.0, 1.0], atol=EXACT)
    curved = _curved()
    plain = raster_on_mesh(curved, direction=[1.0, 0.0, 0.0], spacing_m=0.2, margin_m=0.0,
                           standoff_m=H)
    smooth = raster_on_mesh(curved, direction=[1.0, 0.0, 0.0], spacing_m=0.2, margin_m=0.0,
                            standoff_m=H, smoothing_m=0.02)
    p = smooth.passes[1]
    mid = slice(p.start + 20, p.stop - 20)  # 10 cm from the ends: 5 smoothing widths
    cos = np.einsum("ij,ij->i", smooth.normals[mid], plain.normals[mid])
    # averaging unit normals that turn at 1/ρ over a width σ shortens them by σ²/(2ρ²) but
    # keeps their direction where the window is symmetric
    assert np.all(cos > 1.0 - 1e-6)
    ends = np.einsum("ij,ij->i", smooth.normals[[p.start]], plain.normals[[p.start]])
    assert ends[0] < 1.0 - 1e-6  # the one-sided window at the end tilts the normal
