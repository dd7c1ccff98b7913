"""Coating metrics: weighted statistics, regions, paint budget and the along-u profile."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import PaintBudget, coat_plate, coating_metrics, film_stats
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import ideal_raster
from spraybench.models.parts.plate import RectangularPlate

TOL = {"exact": 1e-12}


def test_film_stats_are_area_weighted() -> None:
    t = np.array([1.0, 3.0, 5.0])
    w = np.array([1.0, 1.0, 2.0])
    s = film_stats(t, w, np.ones(3, bool))
    assert s.mean == pytest.approx(3.5, abs=TOL["exact"])
    assert s.std == pytest.approx(np.sqrt((2.5**2 + 0.5**2 + 2 * 1.5**2) / 4), abs=TOL["exact"])
    assert s.cv == pytest.approx(s.std / s.mean, abs=TOL["exact"])
    assert (s.min, s.max, s.area) == (1.0, 5.0, 4.0)
    with pytest.raises(InputError, match="no samples"):
        film_stats(t, w, np.zeros(3, bool))


def test_budget_splits_part_margin_and_beyond() -> None:
    plate = RectangularPlate(size_u=0.1, size_v=0.1, resolution=0.05, margin=0.05,
                             edge_band=0.0)
    surf = plate.samples()
    thick = np.where(surf.on_part, 2.0, 1.0)
    area = 0.05 * 0.05
    emitted = 10.0
    m = coating_metrics(thick, surf, emitted, beyond=3.0)
    assert m.budget.on_part == pytest.approx(4 * 2.0 * area, abs=TOL["exact"])
    assert m.budget.on_margin == pytest.approx(12 * 1.0 * area, abs=TOL["exact"])
    assert m.transfer_efficiency == pytest.approx(m.budget.on_part / emitted, abs=TOL["exact"])
    assert m.budget.mass_balance_residual == pytest.approx(
        (m.budget.on_part + m.budget.on_margin + 3.0 - emitted) / emitted, abs=TOL["exact"])
    assert PaintBudget(emitted=1.0, on_part=0.5, on_margin=0.2).mass_balance_residual is None


def test_interior_excludes_the_thin_stroke_ends() -> None:
    gun = SprayGun()
    plate = RectangularPlate(resolution=0.01)
    # Strokes that stop at the plate ends (no run-out) half-coat the end columns.
    res = coat_plate(ideal_raster(plate, gun, run_out=0.0), plate, gun)
    m = res.metrics
    assert m.part.min < m.interior.min
    assert m.part.cv > m.interior.cv
    assert m.interior.area < m.part.area
    d = m.as_dict()
    for key in ("thickness_mean_um", "thickness_cv", "overspray_fraction",
                "interior_thickness_cv", "transfer_efficiency", "mass_balance_residual"):
        assert key in d
    assert d["thickness_mean_um"] == pytest.approx(m.part.mean * 1e6, rel=TOL["exact"])


def test_profile_along_u_averages_across_the_passes() -> None:
    gun = SprayGun()
    plate = RectangularPlate(resolution=0.01)
    res = coat_plate(ideal_raster(plate, gun), plate, gun)
    u, prof = res.profile_along_u()
    assert len(u) == plate.cells[0]
    # Run-out R: every column sees complete passes, so the profile is flat.
    assert prof.std() / prof.mean() < 1e-9
    assert prof.mean() == pytest.approx(res.metrics.part.mean, rel=1e-9)
