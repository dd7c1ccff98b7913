"""The law study: tests of studies/control/law.py (quick mode)."""

from __future__ import annotations

import math
import re

import pytest

from tests.tolerances import REL_ROUNDOFF


@pytest.fixture(scope="module")
def two_runs(quick_report):
    """The study's result from the session's quick report (determinism and quick-invariance
    are checked for the whole report in tests/test_report.py)."""
    out, by_name = quick_report
    return (out, by_name["law"]), None


def test_study_tables_figures_and_key_numbers(two_runs):
    (a, res), _ = two_runs
    assert [t.name for t in res.tables] == ["convergence", "gains", "discretisation", "tuning",
                                            "lqr_comparison"]
    for fig in res.figures:
        path = a / "figures" / fig.file
        assert path.is_file() and path.stat().st_size > 1000
    k = res.key_numbers
    assert k["zeta"] == pytest.approx(2 / math.sqrt(6), rel=1e-12)
    assert k["h_over_T_stability_limit"] == pytest.approx(0.5, abs=1e-9)
    assert k["h_over_T_stability_limit_analytic"] == pytest.approx(0.5, abs=1e-12)
    assert 1 / 3 < k["h_over_T_well_damped_max"] < 0.5
    assert 0.9 < k["observed_order"] < 1.1
    assert k["u0_error_N_max"] > 0.0
    assert k["sensitivity_peak"] == pytest.approx(1.0, abs=1e-12)
    assert all(isinstance(v, float) for v in k.values())
    md = (a / "law.md").read_text()
    assert "0.82" in md and "0.8164965809" in md
    # the residuals of the symbolic checks are reported as decade bounds at round-off level
    # (read the whole exponent: "< 1e-1" would also match "< 1e-14")
    m = re.search(r"reproduces \(kp, kd\) to a relative (0|< 1e(-?\d+)) ", md)
    assert m is not None, "the LQR residual sentence is missing from law.md"
    assert m.group(1) == "0" or 10.0 ** int(m.group(2)) <= REL_ROUNDOFF, m.group(0)


