"""Coating studies: quick runs, determinism, and the study-level claims they rest on."""

from __future__ import annotations

import importlib
import math
from pathlib import Path

import numpy as np
import pytest

from models.exceptions import InputError
from models.overlap import optimal_overlap
from models.surface import RectangularPlate
from studies.base import StudyResult, write_study
from studies.coating import STUDY_MODULES
from studies.coating.overlap import cv_from_2d, optimum_from_2d, overlap_summary
from studies.coating.sensitivity import coating_sensitivity, slice_transfer

TOL = {
    "opt_2d": 0.01,  # 2-D optimum (parabola through 3 CVs 0.05 apart) vs the closed form
    "cv_2d": 2e-4,  # CV of the 2-D integral vs the closed form on the same cells, 8 mm/3 mm
    "speed": 1e-9,
}


def _run_twice(module: str, root: Path) -> tuple[StudyResult, Path, Path]:
    mod = importlib.import_module(module)
    outs = []
    result = None
    for k in range(2):
        out = root / f"run{k}"
        result = mod.run(out, quick=True)
        write_study(result, out)
        outs.append(out)
    assert result is not None
    return result, outs[0], outs[1]


@pytest.fixture(scope="module", params=STUDY_MODULES)
def study_runs(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
               ) -> tuple[StudyResult, Path, Path]:
    root = tmp_path_factory.mktemp(request.param.rsplit(".", 1)[-1])
    return _run_twice(request.param, root)


def test_study_writes_markdown_csv_and_figures(study_runs: tuple[StudyResult, Path, Path]
                                               ) -> None:
    result, out, _ = study_runs
    assert (out / f"{result.name}.md").is_file()
    for tab in result.tables:
        assert (out / f"{result.name}__{tab.name}.csv").is_file()
    for fig in result.figures:
        assert (out / "figures" / fig.file).stat().st_size > 1000
    assert result.key_numbers
    assert all(math.isfinite(v) for v in result.key_numbers.values())


def test_study_output_is_deterministic(study_runs: tuple[StudyResult, Path, Path]) -> None:
    _, a, b = study_runs
    files = sorted(p.name for p in a.iterdir() if p.suffix in (".md", ".csv"))
    assert files
    for name in files:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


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
