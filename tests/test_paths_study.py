"""The paths study (quick mode): determinism, tables, figures and key numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.studies.paths.study import decade_bound, nearest_on_polyline, rotation_angle_deg


@pytest.fixture(scope="module")
def two_runs(quick_report):
    """The study's result from the session's quick report (determinism and quick-invariance
    are checked for the whole report in tests/test_report.py)."""
    out, by_name = quick_report
    return (out, by_name["paths"]), None


def test_tables_figures_and_key_numbers(two_runs) -> None:
    (a, res), _ = two_runs
    assert [t.name for t in res.tables] == ["arc_lengths", "scenarios", "teach_helix",
                                            "junctions", "plate_placement", "plate_teach",
                                            "plate_deviation"]
    for fig in res.figures:
        f = a / "figures" / fig.file
        assert f.is_file() and f.stat().st_size > 5000
    k = res.key_numbers
    assert all(isinstance(v, float) for v in k.values())
    a_ = 0.577
    assert k["helix_arc_length_m"] == pytest.approx(
        math.sqrt(2 + a_ * a_) * (math.exp(math.pi / 4) - math.exp(math.pi / 12)), abs=1e-12)
    assert round(k["helix_arc_length_seed_rounding_m"], 3) == 1.363
    assert round(k["parabola_arc_length_m"], 5) == 1.96236
    assert round(k["line_arc_length_m"], 5) == 1.24868
    assert k["teach_plate_knots"] == 44
    assert k["teach_plate_overlap_pct"] == pytest.approx(50.0)
    for what in ("position", "velocity", "acceleration"):
        assert k[f"max_junction_jump_{what}_bound"] <= 1e-12
    assert k["unjoined_cubics_max_junction_jump_velocity"] > 1e-3
    assert 0 < k["teach_helix_max_path_deviation_mm"] < k["teach_helix_max_position_error_mm"]
    md = (a / "paths.md").read_text()
    assert "1.363" in md and "erratum 8" in md


def test_helpers() -> None:
    assert decade_bound(3e-15) == 1e-14
    assert decade_bound(1e-14) == 1e-14
    assert decade_bound(0.0) == 1e-16
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.0]])
    d, s = nearest_on_polyline(np.array([[0.5, 0.2, 0], [1.3, 0.5, 0]]), v, np.array([0, 1, 2.0]))
    np.testing.assert_allclose(d, [0.2, 0.3])
    np.testing.assert_allclose(s, [0.5, 1.5])
    c, sn = math.cos(0.3), math.sin(0.3)
    R = np.array([[[c, -sn, 0], [sn, c, 0], [0, 0, 1]]])
    np.testing.assert_allclose(rotation_angle_deg(np.eye(3)[None], R), [math.degrees(0.3)])
