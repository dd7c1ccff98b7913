"""``coat optimize JOB.toml``: the job's robot, gun, standoff and plate; one line for a mesh."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.studies.cli import main
from spraybench.studies.cli.coat.optimize_cmd import _inputs

DATA = Path(__file__).resolve().parent.parent / "models" / "data"

JOB = """
robot = "paint6r"
name = "coat-job"
[part]
mesh = "seed-plate"
[process]
standoff_m = 0.22
[gun]
flow_ml_min = 150.0
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "job.toml"
    p.write_text(text)
    return p


def test_a_job_gives_its_robot_gun_and_plate(tmp_path: Path) -> None:
    part, robot, gun, label = _inputs(str(_write(tmp_path, JOB)), None)
    assert label == "coat-job"
    assert gun.standoff == pytest.approx(0.22)
    assert gun.flow_rate == pytest.approx(150.0 * 1e-6 / 60.0)
    assert robot.params is not None
    plate, *_ = _inputs("plate", None)
    assert part.size == pytest.approx(plate.size)
    assert np.allclose(part.point(np.array([0.1]), np.array([0.2])),
                       plate.point(np.array([0.1]), np.array([0.2])))


def test_a_moved_plate_moves_the_part(tmp_path: Path) -> None:
    moved = _write(tmp_path, JOB.replace("mesh = \"seed-plate\"\n", "mesh = \"seed-plate\"\n"
                                         "position = [0.05, 1.3, 0.8]\n"))
    part, *_ = _inputs(str(moved), None)
    c = part.point(np.array([part.size[0] / 2]), np.array([part.size[1] / 2])).ravel()
    assert c == pytest.approx([0.05, 1.3, 0.8])


def test_a_mesh_job_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(DATA / "curved-panel.stl", tmp_path / "panel.stl")
    job = _write(tmp_path, "[part]\nmesh = \"panel.stl\"\nunits = \"mm\"\n"
                           "position = [0.0, 1.3, 0.8]\n")
    rc = main(["coat", "optimize", str(job), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "[part] mesh" in err[0] and "seed-plate" in err[0], err
    assert not (tmp_path / "out" / "trajectory.csv").exists()


def test_a_job_with_robot_option_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="names its robot"):
        _inputs(str(_write(tmp_path, JOB)), "paint6r")


def test_an_unknown_scenario_is_one_line(capsys: pytest.CaptureFixture[str],
                                         tmp_path: Path) -> None:
    rc = main(["coat", "optimize", "teapot", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "job file" in err[0]


def test_coat_optimize_runs_a_job(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """End to end on a job (two iterations, deterministic): two iterations do not meet every
    row to 1e-3, so the run ends with exit 3 and one line naming the job (its name labels the
    run) and the binding row group, and writes no trajectory.csv."""
    job = _write(tmp_path, JOB)
    rc = main(["coat", "optimize", str(job), "--max-iter", "2", "--out", str(tmp_path / "o"),
               "--json"])
    _, err = capsys.readouterr()
    assert rc == 3, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "coat optimize coat-job" in lines[0], err
    assert "binding limit" in lines[0]
    assert not (tmp_path / "o" / "trajectory.csv").exists()
