"""Messages and report cells: the iteration-limit advice, one statement of the painting
objective, round-off residuals as machine-independent decade bounds."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from spraybench.models.exceptions import EXIT_SOLVE
from spraybench.ocp.nlp.solvers import SolverOptions, failure_advice
from spraybench.ocp.paint.problem import describe_objective
from spraybench.ocp.paint.scenario import PaintConfig
from spraybench.studies.cli import main
from spraybench.studies.io import decade_bound, roundoff, roundoff_bound, roundoff_text

OTHER = "relax the limits"


@pytest.mark.parametrize(("solver", "status", "iterations"), [
    ("ipopt", "Maximum_Iterations_Exceeded", 7),
    ("fatrop", "fatrop flag 1 (SOLVER_RET_UNKNOWN)", 8),  # fatrop's flag does not say it
])
def test_a_solve_stopped_by_the_iteration_limit_says_raise_it(solver, status, iterations) -> None:
    sol = SimpleNamespace(solver=solver, status=status, iterations=iterations)
    advice = failure_advice(sol, SolverOptions(max_iter=7), OTHER)  # type: ignore[arg-type]
    assert advice == "raise max_iter (now 7)"  # the field, not a CLI flag


def test_other_failures_keep_the_problem_advice() -> None:
    sol = SimpleNamespace(solver="ipopt", status="Infeasible_Problem_Detected", iterations=12)
    assert failure_advice(sol, SolverOptions(max_iter=500), OTHER) == OTHER  # type: ignore[arg-type]


def test_the_cli_says_raise_max_iter(capsys) -> None:
    rc = main(["ocp", "transfer", "--N", "10", "--objective", "tau", "--starts", "law",
               "--max-iter", "1"])
    err = capsys.readouterr().err
    assert rc == EXIT_SOLVE and err.count("\n") == 1
    assert "Maximum_Iterations_Exceeded" in err and "raise --max-iter (now 1)" in err
    assert "relax" not in err


def test_the_painting_objective_is_stated_once(capsys) -> None:
    from spraybench.studies.ocp.paint import comparison_table

    statement = describe_objective(PaintConfig())
    assert statement == "∫(τᵀτ + q̈ᵀq̈)"  # ocp/paint/model.py: sumsqr(tau) + qdd_weight·sumsqr(qdd)
    with pytest.raises(SystemExit):
        main(["ocp", "paint", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    note = comparison_table([]).note
    assert f"Minimises {statement} over the whole motion" in help_text
    assert f"Minimises {statement} over the whole motion" in note
    assert "∫τᵀτ and" not in help_text
    assert describe_objective(PaintConfig(qdd_weight=0.0)) == "∫τᵀτ"
    assert describe_objective(PaintConfig(qdd_weight=0.5)) == "∫(τᵀτ + 0.5·q̈ᵀq̈)"
    assert describe_objective(PaintConfig(objective="qdd")) == "∫q̈ᵀq̈"


def test_roundoff_residuals_print_the_same_on_two_machines() -> None:
    # the cross-check residual of issue 12 item 14, here and in the committed report
    assert roundoff(-4.379399621e-12) == roundoff(-4.37940309e-12) == "< 1e-11"
    assert roundoff(-7.212802335e-10) == "< 1e-9"
    assert roundoff(5.1e-9) == 5.1e-9  # above the round-off level: a number
    assert roundoff_bound(1e-14) == "< 1e-13"  # strictly above
    assert roundoff_bound(4.04e-28) == "< 1e-16"  # the floor
    assert roundoff_bound(0.0) == "0"
    assert roundoff_text(3.7e-13, ".1e") == "< 1e-12"
    assert roundoff_text(0.25, ".1e") == "2.5e-01"
    assert decade_bound(3e-15) == 1e-14 and decade_bound(0.0) == 1e-16


def test_the_cross_check_table_prints_its_residual_as_a_bound(monkeypatch) -> None:
    from spraybench.studies.coating import overlap

    beta = overlap.HEADLINE_BETA
    monkeypatch.setattr(overlap, "cv_from_2d",
                        lambda b, ov, res, max_step: (0.1 + 4.3794e-12, 0.1))
    table = overlap.cross_check_table({beta: SimpleNamespace(overlap=0.3)}, quick=True)
    assert [row[-1] for row in table.rows] == ["< 1e-11"]
