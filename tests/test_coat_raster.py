"""Rasters of the coat-optimal OCP's parts and the kinematic speed optimum (ocp/coat)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from spraybench.models.paint.coating import coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import ideal_raster
from spraybench.models.parts.plate import RectangularPlate
from spraybench.ocp.coat.kinematic import optimise_speeds, profile_history
from spraybench.ocp.coat.part import coat_part
from spraybench.ocp.coat.start import RasterPlan

GUN = SprayGun()


def test_part_raster_is_the_ideal_raster_on_the_plate() -> None:
    """The parts' raster at the seed's 50 % rule lays the film of models.paint.raster."""
    part = coat_part("plate")
    plate = part.shape
    plan = RasterPlan(3, 0.5 * GUN.width, 0.5, GUN.radius, GUN.standoff)
    ours = part.coat(plan.history(part), GUN, 0.01)
    assert isinstance(plate, RectangularPlate)
    theirs = coat_plate(ideal_raster(plate, GUN), replace(plate, resolution=0.01), GUN)
    np.testing.assert_allclose(ours.thickness, theirs.thickness, rtol=0,
                               atol=2e-3 * theirs.thickness.max())


def test_kinematic_optimum_is_linear_least_squares_and_beats_constant_speed() -> None:
    part = coat_part("plate")
    plan = RasterPlan(4, 0.1, 0.5, GUN.radius, GUN.standoff)
    film = part.film_samples(12, 10)
    const = part.coat(plan.history(part), GUN, 0.01)
    target = const.metrics.part.mean
    prof = optimise_speeds(part, GUN, plan, film, target, knots=5)
    # the model's prediction against the ordinary coat path of the profile's history
    ordinary = part.coat(profile_history(part, prof), GUN, 0.01)
    assert ordinary.metrics.part.cv < const.metrics.part.cv
    assert abs(ordinary.metrics.part.mean / target - 1.0) < 0.02
    assert np.all(prof.speeds(np.linspace(0, 1, 11)) <= 1.5 + 1e-9)
    assert np.all(prof.speeds(np.linspace(0, 1, 11)) >= 0.1 - 1e-9)
