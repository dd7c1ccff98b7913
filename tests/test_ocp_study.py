"""The OCP study (studies/ocp/transfer.py), quick mode."""

from __future__ import annotations

import pytest

from spraybench.studies.ocp.transfer_tables import TAU_AGREE_PCT


@pytest.fixture(scope="module")
def quick_run(quick_report):
    """The study's result from the session's quick report (tests/conftest.py)."""
    out, by_name = quick_report
    return out, by_name["ocp"]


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
    # the starts, recomputed from the table's objectives: every start reaches the same optimum
    # (within the solver's tolerance), and the key number counts them
    tab = {t.name: t for t in res.tables}["tau_multistart"]
    objectives = [row[2] for row in tab.rows if row[1] == "success"]
    spread = 100 * (max(objectives) - min(objectives)) / min(objectives)
    best = min(objectives)
    agree = sum(100 * (o - best) / best <= TAU_AGREE_PCT for o in objectives)
    assert k["transfer_tau_starts_agree"] == agree
    assert k["transfer_tau_starts_agree"] == k["transfer_tau_starts_converged"] == len(tab.rows)
    assert f"spread of their optima (max − min)/min = {spread:.3g} %" in tab.note or spread < 1e-9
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
