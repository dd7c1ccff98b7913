"""The OCP study (studies/ocp_study.py), quick mode."""

from __future__ import annotations

import pytest

from studies.base import write_study
from studies.ocp_study import run


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ocp_study")
    res = run(out, quick=True)
    write_study(res, out)
    return out, res


def test_tables_figures_and_key_numbers(quick_run):
    out, res = quick_run
    assert [t.name for t in res.tables] == ["transfer", "coincidence", "torque_limited",
                                            "tau_multistart", "solvers", "mpc"]
    for fig in res.figures:
        path = out / "figures" / fig.file
        assert path.is_file() and path.stat().st_size > 1000
    k = res.key_numbers
    assert k["transfer_u_energy_ratio_ocp_over_law"] == pytest.approx(1.0, abs=1e-9)
    assert k["transfer_u_limited_energy_ratio_ocp_over_law"] > 1.0
    assert k["transfer_u_limited_binding_joints"] >= 1
    assert k["transfer_tau_energy_ratio_ocp_over_law"] < 1.0
    assert k["transfer_tau_spread_pct"] >= 0.0
    assert 1.9 < k["coincidence_zoh_energy_order_20_40"] < 2.1
    assert k["fatrop_structure_detected"] == 1.0
    assert k["ipopt_fatrop_objectives_agree"] == 1.0
    assert all(isinstance(v, float) for v in k.values())


def test_no_timings_in_the_tables(quick_run):
    """Timings are machine-dependent: they belong to the benchmark, never to the report."""
    out, res = quick_run
    for table in res.tables:
        for col in table.columns:
            assert "wall" not in col.lower() and "time" not in col.lower(), col
    md = (out / "ocp.md").read_text()
    assert "wall_s" not in md and "build" not in md.lower()


def test_quick_is_deterministic(quick_run, tmp_path):
    """A second quick run writes byte-identical tables and Markdown."""
    out, _ = quick_run
    again = run(tmp_path, quick=True)
    write_study(again, tmp_path)
    names = sorted(p.name for p in out.iterdir() if p.suffix in (".csv", ".md"))
    assert names == sorted(p.name for p in tmp_path.iterdir() if p.suffix in (".csv", ".md"))
    for name in names:
        assert (out / name).read_bytes() == (tmp_path / name).read_bytes(), name
