"""The ``spraybench ocp`` command group (studies/cli/motion/ocp_cmd.py)."""

from __future__ import annotations

import json
import re

import pytest

from spraybench.studies.cli import build_parser, main


def run_json(capsys, argv, rc=0):
    code = main(argv)
    captured = capsys.readouterr()
    assert code == rc, captured.err
    return json.loads(captured.out), captured.err


def test_ocp_group_is_registered_with_transfer(capsys):
    args = build_parser().parse_args(["ocp", "transfer", "--objective", "tau"])
    assert (args.command, args.ocp_command, args.objective) == ("ocp", "transfer", "tau")
    assert args.func.__name__ == "cmd_transfer"
    # 'spraybench ocp --help' lists its problems
    with pytest.raises(SystemExit) as exc:
        main(["ocp", "--help"])
    assert exc.value.code == 0
    listed = re.findall(r"^    (\w+)  ", capsys.readouterr().out, flags=re.M)
    assert listed[:1] == ["transfer"] and {"paint", "mpc"} <= set(listed)


def test_transfer_json_default_objective_u(capsys):
    rep, _ = run_json(capsys, ["ocp", "transfer", "--N", "10", "--json"])
    for key in ("status", "objective", "energy_ocp", "energy_law", "iterations", "wall_s",
                "max_violation", "peak_torque_ocp_Nm", "peak_torque_law_Nm", "horizon_s", "N",
                "transcription"):
        assert key in rep, key
    assert rep["status"] == "success" and rep["objective"] == "u" and rep["N"] == 10
    assert rep["law_feasible"] is True
    assert rep["energy_ocp"] <= rep["energy_law_nlp"] * (1 + 1e-7)
    assert rep["energy_ocp"] == pytest.approx(rep["energy_law"], rel=1e-8)


def test_transfer_tau_with_fatrop_and_binding_limits(capsys):
    rep, _ = run_json(capsys, ["ocp", "transfer", "--objective", "tau", "--solver", "fatrop",
                               "--N", "8", "--starts", "law", "gravity", "--json"])
    assert rep["objective"] == "tau" and rep["solver"] == "fatrop"
    assert [s["start"] for s in rep["starts"]] == ["law", "gravity"]
    assert rep["fatrop_structure"]["detected"] is True
    assert rep["energy_ocp"] < rep["energy_law"]
    rep, _ = run_json(capsys, ["ocp", "transfer", "--N", "10", "--torque-limits", "binding",
                               "--json"])
    assert rep["law_feasible"] is False and rep["energy_ocp"] > rep["energy_law"]
    assert rep["law_violation"]["constraint"] == "torque limit"
    # the limits hold at the nodes (the NLP's rows); between the nodes of this coarse grid the
    # dense recomputation with the model's RNEA may find an excess, and reports it
    assert rep["max_violation"]["relative"] < 1e-6
    assert "max_violation_model" in rep


def test_infeasible_transfer_exits_3_with_the_solver_status(capsys):
    rep, err = run_json(capsys, ["ocp", "transfer", "--N", "6", "--torque-limits",
                                 "20,1e4,1e4,1e4,1e4,1e4", "--max-iter", "200", "--json"], rc=3)
    assert rep["status"] not in ("success", "failed")  # the solver's own word
    assert rep["max_violation"]["constraint"] in {"dynamics", "initial state",
                                                  "terminal state"}
    assert "stage" in rep["max_violation"] and "time_s" in rep["max_violation"]
    assert err.startswith("spraybench: error:") and err.count("\n") == 1
    assert "Traceback" not in err


@pytest.mark.parametrize(("argv", "match"), [
    (["--torque-limits", "100"], "holding the arm at rest"),
    (["--horizon", "5"], "leaves the reference"),
    (["--rate-limits", "0.1"], "rate limit"),
])
def test_contradictions_exit_2_before_solving(capsys, argv, match):
    code = main(["ocp", "transfer", "--N", "4", *argv])
    err = capsys.readouterr().err
    assert code == 2 and match in err and err.count("\n") == 1


def test_bad_options_are_one_line_usage_errors(capsys):
    with pytest.raises(SystemExit) as info:
        main(["ocp", "transfer", "--torque-limits", "1,2"])
    assert info.value.code == 2
    assert "--torque-limits needs one or six numbers" in capsys.readouterr().err


def test_text_output(capsys):
    assert main(["ocp", "transfer", "--N", "6"]) == 0
    out = capsys.readouterr().out
    assert "energy  OCP" in out and "peak |tau|" in out and "final error" in out


def test_mpc_json(capsys):
    rep, _ = run_json(capsys, ["ocp", "mpc", "--duration", "0.3", "--N", "5", "--json"])
    for key in ("status", "solves", "time_per_solve_mean_s", "time_per_solve_max_s",
                "iterations_mean", "max_tracking_error_rad", "energy_u", "law"):
        assert key in rep, key
    assert rep["solves"] == 5 and rep["status"] == "success"
    assert rep["law"]["max_tracking_error_rad"] > 0


def test_transfer_on_a_scenario_reference(capsys):
    """Any JointTrajectory plugs in: here the teach-in plate scenario of models.paths.scenarios."""
    rep, _ = run_json(capsys, ["ocp", "transfer", "--reference", "teach-plate", "--N", "10",
                               "--json"])
    assert rep["reference"] == "teach-plate" and rep["status"] == "success"
    assert rep["energy_ocp"] == pytest.approx(rep["energy_law"], rel=1e-8)
