"""Raster histories: pass layout, trigger, arcing geometry and execution errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec, ideal_raster, pass_spacing, raster_history
from spraybench.models.parts.plate import RectangularPlate

TOL = {"exact": 1e-12, "time": 1e-6}


@pytest.fixture
def seed_plate() -> RectangularPlate:
    return RectangularPlate(resolution=0.01)


def test_seed_raster_puts_the_outer_passes_on_the_plate_edges(seed_plate: RectangularPlate
                                                               ) -> None:
    gun = SprayGun()
    h = ideal_raster(seed_plate, gun)
    on = h.flow_fraction() > 0
    v = np.unique(np.round(h.nozzle_positions[on, 1], 12))
    np.testing.assert_allclose(v, [0.0, 0.15, 0.30], atol=TOL["exact"])
    assert pass_spacing(gun, RasterSpec()) == pytest.approx(0.15, rel=TOL["exact"])
    # Perpendicular gun at the standoff while spraying.
    np.testing.assert_allclose(h.nozzle_positions[on, 2], gun.standoff, atol=TOL["exact"])
    np.testing.assert_allclose(h.axes[on], np.tile([0, 0, -1.0], (on.sum(), 1)),
                               atol=TOL["exact"])
    # Three passes of (0.5 + 2R) m at 0.5 m/s, nothing sprayed in between.
    assert h.spray_time() == pytest.approx(3 * (0.5 + 2 * gun.radius) / 0.5, rel=TOL["time"])


def test_serpentine_alternates_the_pass_direction(seed_plate: RectangularPlate) -> None:
    h = ideal_raster(seed_plate, SprayGun())
    on = h.flow_fraction() > 0
    dx = np.diff(h.nozzle_positions[:, 0])
    v = h.nozzle_positions[:-1, 1]
    both_on = on[:-1] & on[1:] & (np.diff(h.times) > 0)
    assert np.all(dx[both_on & (np.abs(v - 0.15) < 1e-9)] < 0)
    assert np.all(dx[both_on & (np.abs(v) < 1e-9)] > 0)


def test_arcing_pass_keeps_length_and_speed_and_reaches_its_angle(
        seed_plate: RectangularPlate) -> None:
    gun = SprayGun()
    arc = math.radians(45.0)
    spec = RasterSpec(n_passes=1, run_out=0.0, arc_angle=arc, step=0.001)
    h = raster_history(seed_plate, gun, spec)
    p = h.nozzle_positions
    path = np.linalg.norm(np.diff(p, axis=0), axis=1).sum()
    assert path == pytest.approx(0.5, rel=1e-5)  # the chord sum of a fine arc
    assert h.spray_time() == pytest.approx(0.5 / 0.5, rel=TOL["time"])
    tilt = np.degrees(np.arccos(-h.axes[:, 2]))
    assert tilt[0] == pytest.approx(45.0, abs=1e-9) and tilt[-1] == pytest.approx(45.0, abs=1e-9)
    mid = int(np.argmin(np.abs(p[:, 0] - 0.25)))
    assert p[mid, 2] == pytest.approx(gun.standoff, abs=1e-6)  # standoff only at the centre
    assert p[0, 2] > gun.standoff + 0.05
    # the axis points outwards at the ends (paint thrown past the plate ends)
    assert h.axes[0, 0] < 0 < h.axes[-1, 0]


def test_speed_and_standoff_errors_are_applied(seed_plate: RectangularPlate) -> None:
    gun = SprayGun()
    base = raster_history(seed_plate, gun, RasterSpec(n_passes=1))
    slow = raster_history(seed_plate, gun, RasterSpec(n_passes=1, speed_offset=-0.2))
    assert slow.spray_time() == pytest.approx(base.spray_time() / 0.8, rel=TOL["time"])
    ripple = raster_history(seed_plate, gun, RasterSpec(n_passes=1, standoff_ripple=0.01,
                                                        ripple_wavelength=0.1, step=0.0005))
    z = ripple.nozzle_positions[:, 2]
    assert z.max() == pytest.approx(gun.standoff + 0.01, abs=1e-5)
    assert z.min() == pytest.approx(gun.standoff - 0.01, abs=1e-5)
    wobble = raster_history(seed_plate, gun, RasterSpec(n_passes=1, speed_ripple=0.2,
                                                        step=0.0005))
    s = wobble.nozzle_positions[:, 0]
    v = np.diff(s) / np.diff(wobble.times)
    assert v.max() == pytest.approx(0.5 * 1.2, rel=1e-3)
    assert v.min() == pytest.approx(0.5 * 0.8, rel=1e-3)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"n_passes": 0}, "n_passes: must be an integer >= 1"),
    ({"overlap": 1.0}, r"overlap: must lie in \[0, 1\)"),
    ({"speed": 0.0}, "speed: must be a finite number > 0"),
    ({"standoff": -0.1}, "standoff: must be a finite number > 0"),
    ({"arc_angle": math.pi / 2}, "arc_angle"),
    ({"speed_offset": -1.0}, "speed_offset: must be > −1"),
    ({"speed_ripple": 1.0}, "speed_ripple"),
    ({"standoff_ripple": -0.01}, "standoff_ripple: must be >= 0"),
    ({"run_out": float("inf")}, "run_out"),
])
def test_bad_raster_specs_are_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        RasterSpec(**kwargs)


def test_impossible_executions_are_rejected(seed_plate: RectangularPlate) -> None:
    gun = SprayGun()
    with pytest.raises(InputError, match="touch the plate"):
        raster_history(seed_plate, gun, RasterSpec(standoff_offset=-0.25))
    with pytest.raises(InputError, match="leaves no pass"):
        raster_history(seed_plate, gun, RasterSpec(run_out=-0.3))
