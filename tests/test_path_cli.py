"""The ``path`` and ``teach`` commands: JSON keys, trajectory.csv, one-line errors, exit codes."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from spraybench.models.paths.branch_choice import BRANCH_RULE, EXPLICIT_RULE
from spraybench.models.paths.knots import KNOT_HEADER, write_knots
from spraybench.models.paths.scenarios import paint_path
from spraybench.studies.cli import main
from spraybench.studies.cli.model.path_cmd import DEFAULT_BRANCH_CHOICE, TRAJECTORY_HEADER
from tests.test_teach import tilted_raster_knots


def run(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        rc = main(list(argv))
    except SystemExit as e:  # argparse errors
        rc = int(e.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


def read_csv(path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_header() -> None:
    assert TRAJECTORY_HEADER == ["t", "q1", "q2", "q3", "q4", "q5", "q6", "qd1", "qd2", "qd3",
                                 "qd4", "qd5", "qd6", "qdd1", "qdd2", "qdd3", "qdd4", "qdd5",
                                 "qdd6"]


@pytest.mark.parametrize("name", ["line", "helix", "parabola"])
def test_path_json_and_csv(capsys, tmp_path, name) -> None:
    rc, out, err = run(capsys, "path", name, "--json", "--out", str(tmp_path), "--dt", "0.02")
    assert rc == 0, err
    data = json.loads(out)
    for key in ("arc_length_m", "duration_s", "min_abs_sin_q5", "max_cond_jacobian"):
        assert isinstance(data[key], float)
    assert data["arc_length_m"] == pytest.approx(paint_path(name).length, abs=1e-12)
    assert data["duration_s"] == pytest.approx(data["arc_length_m"] / 0.5)
    header, rows = read_csv(tmp_path / "trajectory.csv")
    assert header == TRAJECTORY_HEADER
    np.testing.assert_allclose(np.diff(rows[:-1, 0]), 0.02, atol=1e-12)
    assert rows[-1, 0] == pytest.approx(data["duration_s"], abs=1e-11)
    assert rows.shape == (data["samples"], 19)


def test_path_options(capsys) -> None:
    rc, out, _ = run(capsys, "path", "helix", "--json", "--speed", "1.0", "--standoff", "0.25",
                     "--branch", "front/elbow+/wrist+")
    data = json.loads(out)
    assert rc == 0 and data["speed_m_s"] == 1.0 and data["standoff_m"] == 0.25
    assert data["branch"] == "front/elbow+/wrist+"
    rc, out, _ = run(capsys, "path", "line")
    assert rc == 0 and "arc length 1.248679 m" in out


def test_teach_json_and_csv(capsys, tmp_path) -> None:
    rc, out, err = run(capsys, "teach", "--knots", "teach-helix", "--speed", "0.5", "--json",
                       "--out", str(tmp_path))
    assert rc == 0, err
    data = json.loads(out)
    for key in ("duration_s", "path_length_m", "knot_times_s", "max_junction_jump"):
        assert key in data
    assert isinstance(data["knot_times_s"], list) and len(data["knot_times_s"]) == 16
    assert data["duration_s"] == pytest.approx(data["path_length_m"] / 0.5)
    assert set(data["max_junction_jump"]) >= {"position", "velocity", "acceleration"}
    assert max(data["max_junction_jump"][k] for k in ("position", "velocity",
                                                      "acceleration")) < 1e-10
    header, rows = read_csv(tmp_path / "trajectory.csv")
    assert header == TRAJECTORY_HEADER
    np.testing.assert_allclose(np.diff(rows[:-1, 0]), 0.01, atol=1e-12)


def test_teach_from_a_file_with_time(capsys, tmp_path) -> None:
    f = tmp_path / "k.csv"
    f.write_text(",".join(KNOT_HEADER) + "\n" + "\n".join(
        f"{x},1.5,0.6,-1,0,0,0,0.866,-0.5" for x in (0.3, 0.2, 0.1, 0.0, -0.1)) + "\n")
    rc, out, err = run(capsys, "teach", "--knots", str(f), "--time", "2", "--json",
                       "--scheme", "spline")
    assert rc == 0, err
    data = json.loads(out)
    assert data["duration_s"] == 2.0 and data["path_length_m"] == pytest.approx(0.4)
    np.testing.assert_allclose(data["knot_times_s"], [0, 0.5, 1.0, 1.5, 2.0])
    assert data["scheme"] == "spline"


def test_teach_bad_file_is_one_line_exit_2(capsys, tmp_path) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(",".join(KNOT_HEADER) + "\n1,1.5,0.6,-1,0,0,0,0.866,-0.5\n"
                                         "1,1.5,0.6,-1,0,0,0,0.866,-0.5\n")
    rc, out, err = run(capsys, "teach", "--knots", str(f), "--speed", "0.5")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1
    assert f"{f}: row 2 (line 3): repeats the previous knot" in err
    far = tmp_path / "far.csv"
    far.write_text(",".join(KNOT_HEADER) + "\n1,0,0,1,0,0,0,0,-1\n3,0,0,1,0,0,0,0,-1\n")
    rc, _, err = run(capsys, "teach", "--knots", str(far), "--speed", "0.5")
    assert rc == 2 and err.count("\n") == 1 and "row 2 (line 3): knot out of reach" in err
    assert "815.0 mm outside" in err  # √(3² + 0.3²) − 2.2 m
    rc, _, err = run(capsys, "teach", "--knots", str(tmp_path / "missing.csv"), "--speed", "1")
    assert rc == 2 and "knot file not found" in err and "teach-helix" in err


@pytest.mark.parametrize("argv", [
    ["path", "spiral"],
    ["path", "helix", "--speed", "0"],
    ["path", "helix", "--speed", "-1"],
    ["path", "helix", "--dt", "0"],
    ["path", "helix", "--dt", "abc"],
    ["path", "helix", "--branch", "sideways"],
    ["teach", "--knots", "teach-helix"],
    ["teach", "--knots", "teach-helix", "--speed", "1", "--time", "2"],
    ["teach", "--knots", "teach-helix", "--time", "-2"],
    ["teach", "--knots", "teach-helix", "--speed", "1", "--dt", "-0.1"],
    ["teach", "--speed", "1"],
])
def test_bad_options_exit_2_with_one_line(capsys, argv) -> None:
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "error" in err


def test_teach_picks_a_branch_for_the_tilted_raster_and_says_why(capsys, tmp_path) -> None:
    f = tmp_path / "tilted.csv"
    write_knots(f, tilted_raster_knots())
    rc, out, err = run(capsys, "teach", "--knots", str(f), "--speed", "0.5", "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert data["branch_rule"] == BRANCH_RULE and DEFAULT_BRANCH_CHOICE == "auto"
    tried = {o["branch"]: o for o in data["branches_tried"]}
    assert len(tried) == 8 and tried[data["branch"]]["feasible"]
    seed = tried["front/elbow-/wrist+"]
    assert not seed["feasible"] and "joint 6 cannot stay within its limits" in seed["reason"]
    for key in ("scheme", "samples", "min_abs_sin_q5", "max_junction_jump"):  # kept
        assert key in data
    rc, _, err = run(capsys, "teach", "--knots", str(f), "--speed", "0.5", "--branch",
                     "front/elbow-/wrist+")
    assert rc == 2 and err.count("\n") == 1 and "joint 6 cannot stay within its limits" in err


def test_builtin_scenarios_keep_their_branch_unless_told(capsys) -> None:
    rc, out, _ = run(capsys, "path", "helix", "--json", "--dt", "0.02")
    data = json.loads(out)
    assert rc == 0 and data["branch"] == "front/elbow-/wrist+"
    assert data["branch_rule"] == EXPLICIT_RULE and len(data["branches_tried"]) == 1
    rc, out, _ = run(capsys, "path", "helix", "--json", "--dt", "0.02", "--branch", "auto")
    data = json.loads(out)
    assert rc == 0 and data["branch_rule"] == BRANCH_RULE and len(data["branches_tried"]) == 8
    rc, out, _ = run(capsys, "teach", "--knots", "teach-plate", "--speed", "0.5", "--json")
    assert rc == 0 and json.loads(out)["branch"] == "front/elbow-/wrist+"
