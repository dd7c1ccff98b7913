"""Running job files end to end: stages, trajectory.csv, the film, the CLI and its JSON keys."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.studies.cli import main
from spraybench.studies.jobs import load_job, run_job
from spraybench.studies.jobs.geometry import job_plate, pass_spacing
from spraybench.studies.jobs.run import robot_for
from spraybench.studies.motion_csv import REPLAY_COLUMNS, read_motion_csv

ROOT = Path(__file__).resolve().parent.parent
COAT_KEYS = ("thickness_mean_um", "thickness_cv", "thickness_min_um", "thickness_max_um",
             "coverage", "overspray_fraction")
PLATE_JOB = """
[part]
mesh = "seed-plate"
[path]
overlap = 0.3
margin_m = 0.05
[process]
speed_m_s = 0.5
standoff_m = 0.2
[stages]
run = [{stages}]
"""


def _job(tmp_path: Path, stages: str, name: str = "plate.toml", extra: str = "") -> Path:
    p = tmp_path / name
    p.write_text(PLATE_JOB.format(stages=stages) + extra)
    return p


@pytest.fixture(scope="module")
def full_run(tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("job")
    job = load_job(_job(tmp, '"teach", "closed_loop", "ocp", "coat"'))
    return run_job(job, tmp / "out", quick=True, dt=0.02, show_progress=False)


def test_all_stages_run_and_report_their_metrics(full_run) -> None:
    st = full_run.stages
    assert list(st) == ["teach", "closed_loop", "ocp", "coat"]
    for k in COAT_KEYS:
        assert isinstance(st["coat"][k], float), k
    assert set(st["coat"]["by_motion"]) == {"teach", "closed_loop", "ocp"}
    assert st["coat"]["motion"] == "ocp"
    assert st["ocp"]["status"] == "success"
    assert st["teach"]["branch"] and st["teach"]["singularity_margins"]["min_abs_sin_q5"] > 0.1
    assert all(len(st[s]["peak_torque_Nm"]) == 6 for s in ("teach", "closed_loop", "ocp"))
    saved = json.loads((full_run.out_dir / "result.json").read_text())
    assert saved["stages"]["coat"]["thickness_cv"] == pytest.approx(st["coat"]["thickness_cv"])
    for f in ("trajectory.csv", "thickness.ply", "scene.png", "thickness_ocp.png"):
        assert (full_run.out_dir / f).is_file(), f


def test_film_mean_is_flow_over_speed_times_spacing(full_run) -> None:
    """Closed form: a raster at speed v, spacing d and solids flow Q lays Q/(v d) on average."""
    job = full_run.job
    gun = job.gun.gun(job.process.standoff_m)
    expected = gun.flow_rate / (job.process.speed_m_s * pass_spacing(job, gun)) * 1e6
    for stage, m in full_run.stages["coat"]["by_motion"].items():
        assert m["thickness_mean_um"] == pytest.approx(expected, rel=0.05), stage
        assert m["coverage"] == pytest.approx(1.0)
        assert m["deposited_on_part_ml"] < m["emitted_ml"]


def test_trajectory_csv_reads_back_and_sprays_on_the_part(full_run) -> None:
    out = full_run.out_dir
    motion, on = read_motion_csv(out / "trajectory.csv")
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == REPLAY_COLUMNS
    assert motion.tau is not None and on is not None
    steps = np.diff(motion.t)  # every step --dt, the last one up to the motion's end
    assert np.allclose(steps[:-1], 0.02, atol=1e-9) and 0 < steps[-1] <= 0.02 + 1e-12
    assert on.any() and not on.all()  # passes on, ramp-up and turnarounds off
    robot = robot_for(full_run.job)
    plate = job_plate(full_run.job)
    fr = robot.fk_nozzle(motion.q[on])
    spots = fr[:, :3, 3] + full_run.job.process.standoff_m * fr[:, :3, 2]
    local = plate.to_local(spots)
    assert np.abs(local[:, 2]).max() < 2e-3  # the spot on the plate's plane
    margin = full_run.job.path.margin_m + 1e-3
    assert local[:, 0].min() > -margin and local[:, 0].max() < plate.size_u + margin
    for stage in ("teach", "closed_loop", "ocp"):
        m, _ = read_motion_csv(out / f"trajectory_{stage}.csv")
        assert m.t.size > 10


def test_cli_run_json_keys(capsys, tmp_path: Path) -> None:
    job = _job(tmp_path, '"teach", "coat"', extra="[outputs]\nfigures = false\n")
    rc = main(["run", str(job), "--out", str(tmp_path / "o"), "--json", "--quick",
               "--animation"])
    out, _ = capsys.readouterr()
    assert rc == 0
    data = json.loads(out)
    assert set(data["stages"]) == {"teach", "coat"}
    for k in COAT_KEYS:
        assert k in data["stages"]["coat"], k
    assert (tmp_path / "o" / "thickness.ply").read_bytes().startswith(b"ply")
    assert b"thickness_um" in (tmp_path / "o" / "thickness.ply").read_bytes()[:400]
    from PIL import Image

    with Image.open(tmp_path / "o" / "painting.gif") as gif:
        assert gif.n_frames > 2
    assert "painting.gif" in data["files"] and "scene.png" not in data["files"]


def test_knot_csv_job(tmp_path: Path) -> None:
    knots = ROOT / "models/data/teach-plate.csv"
    p = tmp_path / "knots.toml"
    p.write_text(f'[path]\nkind = "knots"\nknots = "{knots}"\n[stages]\nrun = ["teach", '
                 '"closed_loop", "coat"]\n[outputs]\nfigures = false\n')
    res = run_job(load_job(p), tmp_path / "o", quick=True, show_progress=False)
    from spraybench.models.paths.knots import read_knots

    chord = read_knots(knots).chord_parameter()[-1]
    assert res.stages["teach"]["path_length_m"] == pytest.approx(chord)
    assert res.stages["coat"]["motion"] == "closed_loop"
    _, on = read_motion_csv(tmp_path / "o" / "trajectory.csv")
    assert on is not None and on.all()  # a knot file sprays along all of it
    p.write_text(p.read_text().replace('"closed_loop", "coat"', '"ocp"'))
    with pytest.raises(InputError, match=r"knots.toml: \[stages\] run: the \"ocp\" stage"):
        run_job(load_job(p), tmp_path / "o2", quick=True, show_progress=False)
    assert not (tmp_path / "o2" / "trajectory.csv").exists()  # refused before any stage


def test_unreachable_stretches_are_named(tmp_path: Path) -> None:
    p = _job(tmp_path, '"teach"', extra="")
    p.write_text(p.read_text().replace('mesh = "seed-plate"',
                                       'mesh = "seed-plate"\nposition = [0.0, 2.5, 0.8]'))
    with pytest.raises(InputError) as err:
        run_job(load_job(p), tmp_path / "o", show_progress=False)
    msg = str(err.value)
    assert "\n" not in msg
    assert "no IK branch reaches the whole path" in msg
    assert "pass 3 from 0.000 to 0.600 m: out of reach" in msg


def test_simulate_job_writes_trajectory_csv(capsys, tmp_path: Path) -> None:
    job = _job(tmp_path, '"teach"')
    rc = main(["simulate", str(job), "--out", str(tmp_path / "s"), "--dt", "0.05", "--json"])
    out, _ = capsys.readouterr()
    assert rc == 0
    assert "trajectory.csv" in json.loads(out)["files"]
    motion, on = read_motion_csv(tmp_path / "s" / "trajectory.csv")
    assert motion.tau is not None and on is not None and on.any() and not on.all()
    assert np.diff(motion.t)[:-1] == pytest.approx(0.05)
    # a trajectory file goes back in as the reference
    rc = main(["simulate", str(tmp_path / "s" / "trajectory.csv"), "--json"])
    assert rc == 0
    assert json.loads(capsys.readouterr()[0])["max_position_error_rad"] < 0.05


def test_simulate_scenario_out_writes_trajectory_csv(capsys, tmp_path: Path) -> None:
    rc = main(["simulate", "line", "--out", str(tmp_path), "--json"])
    capsys.readouterr()
    assert rc == 0
    motion, on = read_motion_csv(tmp_path / "trajectory.csv")
    assert on is not None and on.all() and motion.tau is not None


def test_ocp_paint_job_writes_trajectory_csv(capsys, tmp_path: Path) -> None:
    job = _job(tmp_path, '"ocp"')
    rc = main(["ocp", "paint", str(job), "--step", "0.1", "--no-compare", "--out",
               str(tmp_path / "p"), "--json"])
    out, _ = capsys.readouterr()
    assert rc == 0, out
    assert json.loads(out)["files"] == ["trajectory.csv"]
    motion, on = read_motion_csv(tmp_path / "p" / "trajectory.csv")
    assert motion.tau is not None and on is not None and on.any() and not on.all()


def test_ocp_paint_refuses_a_knot_file(capsys) -> None:
    rc = main(["ocp", "paint", str(ROOT / "models/data/teach-plate.csv")])
    _, err = capsys.readouterr()
    assert rc == 2 and "job file" in err and err.count("\n") == 1


def test_coat_job_with_a_trajectory(capsys, tmp_path: Path) -> None:
    job = _job(tmp_path, '"teach"')
    assert main(["simulate", str(job), "--out", str(tmp_path / "s")]) == 0
    capsys.readouterr()
    rc = main(["coat", "job", str(job), "--trajectory", str(tmp_path / "s" / "trajectory.csv"),
               "--out", str(tmp_path / "c"), "--json"])
    data = json.loads(capsys.readouterr()[0])
    assert rc == 0
    assert data["thickness_mean_um"] > 0 and 0 <= data["overspray_fraction"] < 1
    assert data["files"] == ["thickness.ply", "thickness.png"]


def test_simulate_job_takes_its_controller_section(capsys, tmp_path: Path) -> None:
    """The job's [controller] gives what the command line does not; an option given wins."""
    job = _job(tmp_path, '"teach"', extra='[controller]\nrate_hz = 500.0\npolicy = "period"\n'
                                          'period_s = 0.25\nhorizon_s = 0.08\n')
    assert main(["simulate", str(job), "--json"]) == 0
    data = json.loads(capsys.readouterr()[0])
    assert (data["rate_hz"], data["policy"], data["horizon_s"]) == (500.0, "period", 0.08)
    expected = int(np.ceil(data["duration_s"] / 0.25))
    assert abs(data["model_updates"] - expected) <= 1  # one J and k update every 0.25 s
    assert main(["simulate", str(job), "--rate", "1000", "--policy", "every-step",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr()[0])
    assert (data["rate_hz"], data["policy"], data["horizon_s"]) == (1000.0, "every-step", 0.08)


def test_coat_job_takes_a_bare_knot_csv(capsys) -> None:
    knots = ROOT / "models/data/teach-plate.csv"
    rc = main(["coat", "job", str(knots), "--json"])
    data = json.loads(capsys.readouterr()[0])
    assert rc == 0 and data["job"] == "teach-plate"
    assert data["coverage"] > 0.9 and data["thickness_mean_um"] > 0


def test_reach_names_a_branch_without_numerical_solution() -> None:
    """A numerical-IK branch with no solution (outside_m = inf) is named as such, not as
    "inf mm outside the workspace"; a finite excess is still given in mm."""
    from spraybench.models.paths.branch_choice import BranchCheck
    from spraybench.studies.jobs.reach import _reason

    n = 4
    chk = BranchCheck(np.zeros((n, 6)), np.ones(n), np.ones(n),
                      np.array([np.inf, np.inf, 0.05, -1.0]), np.ones(n))
    tols = (0.01, 0.01, 0.01)
    assert _reason(chk, np.arange(2), tols) == "no numerical IK solution on this branch"
    assert "50 mm outside" in _reason(chk, np.arange(4), tols)
    assert "inf" not in _reason(chk, np.arange(4), tols)
