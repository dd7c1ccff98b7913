"""The robot-model CLI: fk, ik, urdf, summary — outputs and one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from spraybench.studies.cli import main


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_help_lists_commands(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for cmd in ("fk", "ik", "urdf", "summary", "bench"):
        assert cmd in out


def test_fk_json(capsys, seed_robot) -> None:
    q = [0.3, 0.5, -0.7, 0.2, 0.9, -0.4]
    rc, out, _ = run(capsys, "fk", "--json", *map(str, q))
    assert rc == 0
    data = json.loads(out)
    np.testing.assert_allclose(data["T_frame6"], seed_robot.fk(np.array(q)), atol=1e-15)
    np.testing.assert_allclose(data["nozzle_m"], seed_robot.fk_nozzle(np.array(q))[:3, 3])


def test_fk_degrees(capsys, seed_robot) -> None:
    rc, out, _ = run(capsys, "fk", "--deg", "--json", "10", "20", "30", "40", "50", "60")
    assert rc == 0
    np.testing.assert_allclose(json.loads(out)["q_rad"], np.radians([10, 20, 30, 40, 50, 60]))


def test_ik_paint_point_json(capsys, seed_robot) -> None:
    rc, out, _ = run(capsys, "ik", "--json", "--point", "1.8", "0.6", "0.9", "--tangent", "0",
                     "0", "1", "--normal", "1", "0", "0")
    assert rc == 0
    data = json.loads(out)
    assert len(data["solutions_rad"]) == 8
    assert max(data["fk_residual"]) < 1e-12
    assert len(set(data["branches"])) == 8


def test_ik_pose_round_trip(capsys, seed_robot) -> None:
    q = np.array([0.3, 0.5, -0.7, 0.2, 0.9, -0.4])
    T = seed_robot.fk(q)
    rc, out, _ = run(capsys, "ik", "--json", "--pose", *map(repr, T.ravel().tolist()))
    assert rc == 0
    sols = np.array(json.loads(out)["solutions_rad"])
    assert np.abs(sols - q).max(axis=1).min() < 1e-9


@pytest.mark.parametrize(("argv", "match"), [
    (["ik", "--point", "9", "0", "1", "--tangent", "0", "0", "1", "--normal", "1", "0", "0"],
     "mm outside the workspace"),
    (["ik", "--point", "1.8", "0.6", "0.9", "--tangent", "0", "0", "2", "--normal", "1", "0",
      "0"], "must be unit vectors"),
    (["ik", "--point", "1.8", "0.6", "0.9", "--tangent", "1", "0", "0", "--normal", "1", "0",
      "0"], "must be orthogonal"),
    (["ik", "--pose", "1", "2", "3"], "needs 16 numbers"),
    (["ik"], "give either --pose"),
    (["fk", "--robot", "/nonexistent.toml", "0", "0", "0", "0", "0", "0"], "does not exist"),
])
def test_errors_are_one_line(capsys, argv, match) -> None:
    rc, _, err = run(capsys, *argv)
    assert rc == 2
    assert err.count("\n") == 1 and match in err and "Traceback" not in err


def test_argparse_errors_are_one_line(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["fk", "1", "2", "x", "4", "5", "6"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "see 'spraybench fk --help'" in err


def test_urdf_to_file(capsys, tmp_path) -> None:
    f = tmp_path / "robot.urdf"
    rc, _, _ = run(capsys, "urdf", "--out", str(f))
    assert rc == 0 and "<robot" in f.read_text()
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left behind


def test_summary(capsys) -> None:
    rc, out, _ = run(capsys, "summary", "--json")
    assert rc == 0
    assert json.loads(out)["total_mass_kg"] == 69.0


@pytest.mark.parametrize("n", [0, 5, 7])
def test_fk_with_the_wrong_number_of_angles_says_what_it_expects(capsys, n) -> None:
    rc, _, err = run(capsys, "fk", *map(str, np.linspace(0.1, 0.7, n)))
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"expects 6 joint angles q1 ... q6, got {n}" in err
    assert "radians" in err and "--deg" in err


def test_ik_pose_checks_are_the_api_checks(capsys) -> None:
    """The CLI's --pose check and the API's are one check: same rule, same tolerance."""
    rc, _, err = run(capsys, "ik", "--pose", *["1"] * 16)
    assert rc == 2 and err.count("\n") == 1
    assert "ik --pose: the bottom row must be [0 0 0 1]" in err
    scaled = np.diag([1.1, 1.1, 1.1, 1.0])
    scaled[:3, 3] = [1.5, 0.2, 0.8]
    rc, _, err = run(capsys, "ik", "--pose", *map(str, scaled.ravel()))
    assert rc == 2 and "ik --pose: the rotation part must be orthonormal" in err
