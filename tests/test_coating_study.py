"""Coating studies: the study-level claims they rest on.

Every study's files, figures and determinism are checked for the whole quick report in
``tests/test_report.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.overlap import optimal_overlap
from spraybench.models.parts.plate import RectangularPlate
from spraybench.studies.coating.overlap import cv_from_2d, optimum_from_2d, overlap_summary
from spraybench.studies.coating.sensitivity import coating_sensitivity, slice_transfer

TOL = {
    "opt_2d": 0.01,  # 2-D optimum (parabola through 3 CVs 0.05 apart) vs the closed form
    "cv_2d": 2e-4,  # CV of the 2-D integral vs the closed form on the same cells, 8 mm/3 mm
    "speed": 1e-9,
}


def test_the_2d_integral_reproduces_the_closed_form_cv() -> None:
    opt = optimal_overlap(1.5)
    cv2d, cv_cells = cv_from_2d(1.5, opt.overlap, 0.008, max_step=0.003)
    assert abs(cv2d - cv_cells) < TOL["cv_2d"]


def test_the_2d_optimum_is_stable_under_grid_refinement() -> None:
    """The overlap optimum found from the 2-D integral alone, on two grids."""
    scan = np.array([0.25, 0.30, 0.35])
    exact = optimal_overlap(1.5).overlap
    coarse, _ = optimum_from_2d(1.5, scan, 0.008, max_step=0.003)
    fine, _ = optimum_from_2d(1.5, scan, 0.004, max_step=0.0015)
    assert abs(coarse - exact) < TOL["opt_2d"]
    assert abs(fine - exact) < TOL["opt_2d"]
    assert abs(fine - coarse) < TOL["opt_2d"]


def test_overlap_summary_has_the_cli_keys() -> None:
    s = overlap_summary(2.0)
    assert 0.05 <= s["optimal_overlap"] <= 0.5
    assert s["cv_at_optimum"] <= s["cv_at_50pct"]
    assert len(s["cv_curve"]) > 5


def test_sensitivity_speed_offset_scales_the_mean() -> None:
    plate = RectangularPlate(resolution=0.02)
    nominal = coating_sensitivity(plate=plate).metrics
    fast = coating_sensitivity(speed_error=0.25, plate=plate).metrics
    assert fast.part.mean * 1.25 == pytest.approx(nominal.part.mean, rel=TOL["speed"])
    assert fast.part.cv == pytest.approx(nominal.part.cv, rel=TOL["speed"])
    closer = coating_sensitivity(-0.02, plate=plate).metrics
    assert closer.part.cv != pytest.approx(nominal.part.cv, rel=1e-3)


def test_sensitivity_rejects_an_unknown_mode() -> None:
    with pytest.raises(InputError, match="coating sensitivity mode"):
        coating_sensitivity(mode="sine")


def test_pattern_filter_is_normalised_and_decays() -> None:
    assert slice_transfer(1.5, 0.0) == 1.0
    assert slice_transfer(1.5, 1e-4) == pytest.approx(1.0, abs=1e-8)
    assert abs(slice_transfer(1.5, 20.0)) < 0.05
