"""The ``spraybench law`` and ``tune`` subcommands: tests of studies/cli/motion/law_cmd.py."""

from __future__ import annotations

import json
import math

import pytest

from spraybench.studies.cli import build_parser, main

REL = 1e-12  # JSON values computed from the symbolic law


def run_json(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr().out
    assert rc == 0
    return json.loads(out)


def test_commands_are_registered():
    sub = build_parser()._subparsers
    assert sub is not None
    choices = dict(sub._group_actions[0].choices or {})  # type: ignore[call-overload]
    assert "law" in choices and "tune" in choices


@pytest.mark.parametrize("T", [0.5, 2.0])
def test_law_json(capsys, T):
    rep = run_json(capsys, ["law", "--horizon", str(T), "--json", "--N-list", "40", "5", "10"])
    for key in ("kp", "kd", "zeta", "omega_n", "analytic_u0", "numeric"):
        assert key in rep
    assert rep["kp"] == pytest.approx(6 / T**2, rel=REL)
    assert rep["kd"] == pytest.approx(4 / T, rel=REL)
    assert rep["zeta"] == pytest.approx(2 / math.sqrt(6), rel=REL)
    assert rep["omega_n"] == pytest.approx(math.sqrt(6) / T, rel=REL)
    assert rep["analytic_u0"] == pytest.approx(6 / T**2 * 1.0 + 4 / T * 0.5, rel=REL)
    assert [r["N"] for r in rep["numeric"]] == [5, 10, 40]
    for r in rep["numeric"]:
        assert set(r) >= {"N", "u0", "abs_error"}
        assert r["abs_error"] == pytest.approx(abs(r["u0"] - rep["analytic_u0"]), rel=1e-9)
    errs = [r["abs_error"] for r in rep["numeric"]]
    assert errs == sorted(errs, reverse=True)
    assert rep["closed_loop_polynomial_in_T"] == "s^2 + (4/T) s + 6/T^2"


def test_law_default_grid_and_initial_state(capsys):
    rep = run_json(capsys, ["law", "--horizon", "1", "--json"])
    assert [r["N"] for r in rep["numeric"]] == [5, 10, 20, 40, 80, 160, 320]
    assert (rep["e0_rad"], rep["edot0_rad_s"]) == (1.0, 0.5)
    assert 0.9 < rep["observed_order"] < 1.1
    quick = run_json(capsys, ["law", "--horizon", "1", "--json", "--quick"])
    assert [r["N"] for r in quick["numeric"]] == [5, 10, 20, 40, 80]


def test_law_human_output(capsys):
    assert main(["law", "--horizon", "0.5", "--quick"]) == 0
    out = capsys.readouterr().out
    assert "kp = 6/T^2 = 24 1/s^2" in out
    assert "observed order" in out
    assert "0.816497" in out


def test_tune_json(capsys):
    rep = run_json(capsys, ["tune", "--json", "--horizons", "0.1", "1", "--bandwidth", "20",
                            "--error-budget", "0.001", "--disturbance", "0.5",
                            "--compare", "1"])
    assert [r["horizon_s"] for r in rep["tuning"]] == [0.1, 1.0]
    for r in rep["tuning"]:
        assert r["zeta"] == pytest.approx(2 / math.sqrt(6), rel=REL)
        assert r["Ms"] == pytest.approx(1.0, abs=1e-12)
        assert r["bandwidth_rad_s"] * r["horizon_s"] == pytest.approx(
            rep["tuning"][0]["bandwidth_rad_s"] * 0.1, rel=1e-9)
    b = rep["horizon_for_bandwidth"]
    assert b["achieved_bandwidth_rad_s"] == pytest.approx(20.0, rel=1e-9)
    e = rep["horizon_for_error_budget"]
    assert e["horizon_s"] == pytest.approx(math.sqrt(6 * 0.001 / 0.5), rel=1e-12)
    assert e["steady_error_rad"] == pytest.approx(0.001, rel=1e-9)
    assert rep["comparison"][0]["family"] == "min-energy"


def test_tune_human_output(capsys):
    assert main(["tune", "--horizons", "1", "--compare", "1"]) == 0
    out = capsys.readouterr().out
    assert "bw [rad/s]" in out and "pole placement" in out


@pytest.mark.parametrize("argv,match", [
    (["law", "--horizon", "0"], "--horizon must be a finite number > 0"),
    (["law", "--horizon", "-1"], "--horizon must be a finite number > 0"),
    (["law", "--horizon", "nan"], "--horizon must be a finite number > 0"),
    (["law", "--horizon", "inf"], "--horizon must be a finite number > 0"),
    (["law", "--horizon", "abc"], "--horizon must be a number"),
    (["law"], "required"),
    (["law", "--horizon", "1", "--N-list", "0"], "--N-list must be >= 1"),
    (["law", "--horizon", "1", "--e0", "nan"], "--e0 must be a finite number"),
    (["tune", "--horizons", "0"], "--horizons must be a finite number > 0"),
    (["tune", "--bandwidth", "-3"], "--bandwidth must be a finite number > 0"),
    (["tune", "--bound", "mean"], "invalid choice"),
])
def test_bad_options_exit_2_with_one_line(capsys, argv, match):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert match in err


def test_budget_without_disturbance_is_one_line(capsys):
    assert main(["tune", "--error-budget", "0.01"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "give both" in err
