"""Sweeps: the spec and its seeded samples, the batched closed loop, the store, the cluster."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paths.scenarios import reference_trajectory
from spraybench.models.robot.model import Robot
from spraybench.models.robot.variants import with_mass_scale
from spraybench.ocp.control.simulate import SimConfig, Simulator
from spraybench.studies.cli import main
from spraybench.studies.sweep.run import run_sweep
from spraybench.studies.sweep.spec import expand, load_spec, parse_spec
from spraybench.studies.sweep.store import ResultStore
from spraybench.studies.sweep.tasks import base_duration, make_tasks

SPEC = """base = "helix"
samples = 4
seed = 7
batch = 2
[params]
mass_scale = { uniform = [0.8, 1.2] }
noise_std_rad = { values = [0.0, 1e-4] }
horizon_s = { grid = [0.05, 0.0015] }
"""


def _spec(tmp_path: Path, text: str = SPEC) -> Path:
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


# ------------------------------------------------------------------ spec and samples

@pytest.mark.parametrize(("data", "match"), [
    ({"samples": 3, "seed": 1}, "missing key 'base'"),
    ({"base": "helix", "samples": 0, "seed": 1}, "samples"),
    ({"base": "helix", "samples": 3, "seed": 1, "colour": 1}, "unknown key"),
    ({"base": "helix", "samples": 3, "seed": 1, "params": {"mass": {"uniform": [1, 2]}}},
     "unknown parameter 'mass'"),
    ({"base": "helix", "samples": 3, "seed": 1,
      "params": {"mass_scale": {"uniform": [1.2, 0.8]}}}, "low <= high"),
    ({"base": "helix", "samples": 3, "seed": 1,
      "params": {"mass_scale": {"normal": [1, 0.1]}}}, "one of"),
    ({"base": "helix", "samples": 3, "seed": 1,
      "params": {"rate_hz": {"uniform": [500, 1000]}}}, "changes the compiled loop"),
    ({"base": "helix", "samples": 3, "seed": 1,
      "params": {"noise_std_rad": {"values": [-1e-4]}}}, ">= 0"),
])
def test_bad_spec_is_one_line(data: dict, match: str) -> None:
    with pytest.raises(InputError, match=match) as e:
        parse_spec(data)
    assert "\n" not in str(e.value)


def test_samples_depend_on_seed_and_index_only(tmp_path: Path) -> None:
    spec = load_spec(_spec(tmp_path))
    runs = expand(spec)
    assert len(runs) == 8 and [r.run for r in runs] == list(range(8))
    again = expand(load_spec(_spec(tmp_path)))
    assert runs == again
    # the grid cells see the same samples (common random numbers)
    for a, b in zip(runs[:4], runs[4:], strict=True):
        assert a.get("mass_scale") == b.get("mass_scale") and a.noise_seed == b.noise_seed
        assert a.get("horizon_s") == 0.05 and b.get("horizon_s") == 0.0015
    ms = [r.get("mass_scale") for r in runs[:4]]
    assert all(0.8 <= m <= 1.2 for m in ms) and len(set(ms)) == 4
    # more samples keep the first ones: draws depend on (seed, sample), not on the count
    more = expand(parse_spec({**_raw(), "samples": 6}))
    assert [r.get("mass_scale") for r in more[:4]] == ms
    other = expand(parse_spec({**_raw(), "seed": 8}))
    assert [r.get("mass_scale") for r in other[:4]] != ms


def _raw() -> dict:
    import tomllib

    return tomllib.loads(SPEC)


def test_tasks_do_not_depend_on_the_cluster(tmp_path: Path) -> None:
    spec = load_spec(_spec(tmp_path))
    runs = expand(spec)
    tasks = make_tasks(spec, runs, base_duration(spec.base, None))
    assert [r.run for t in tasks for r in t.runs] == list(range(8))
    assert len({t.key for t in tasks}) == len(tasks) == 4
    assert [t.key for t in make_tasks(spec, runs, base_duration(spec.base, None))] == [
        t.key for t in tasks]


def test_a_missing_job_file_base_is_one_line_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"job\.toml"):
        base_duration(str(tmp_path / "job.toml"), None)


def test_a_job_file_base_runs_as_simulate_runs_it(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """A job file as the base (relative to the sweep file): its robot and its taught path; a
    row equals what ``simulate JOB --mass-scale F --duration S --json`` prints."""
    import shutil

    from spraybench.models.robot.robot_file import data_file

    shutil.copy(data_file("teach-helix.csv"), tmp_path / "knots.csv")
    (tmp_path / "job.toml").write_text('[path]\nkind = "knots"\nknots = "knots.csv"\n')
    (tmp_path / "spec.toml").write_text(
        'base = "job.toml"\nsamples = 2\nseed = 3\n[params]\n'
        'mass_scale = { values = [0.9, 1.1] }\nduration_s = { values = [0.3] }\n')
    spec = load_spec(tmp_path / "spec.toml")
    assert spec.base == str((tmp_path / "job.toml").resolve())
    run_sweep(spec, tmp_path / "out", workers=1, progress=False, figures=False)
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert main(["simulate", str(tmp_path / "job.toml"), "--mass-scale",
                 repr(rows[0]["mass_scale"]), "--duration", "0.3", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    for key in ("wall_s", "real_time_factor", "build_s"):
        printed.pop(key)
    printed.pop("scenario")  # the path as typed
    assert {k: rows[0][k] for k in printed} == printed


# ------------------------------------------------------------------ the batched closed loop

def test_batch_equals_single_runs(seed_robot: Robot) -> None:
    traj = reference_trajectory("line", seed_robot)
    sim = Simulator(seed_robot, SimConfig())
    configs = [SimConfig(horizon_s=0.05, mass_scale=1.1),
               SimConfig(horizon_s=0.03, noise_q_rad=1e-4, seed=3),
               SimConfig(horizon_s=0.05, mass_scale=0.85, noise_q_rad=1e-4, seed=4)]
    batch = sim.run_batch(traj, configs, duration_s=0.7)
    for cfg, res in zip(configs, batch, strict=True):
        one = Simulator(seed_robot, cfg).run(traj, duration_s=0.7)
        assert not isinstance(res, Exception)
        np.testing.assert_array_equal(res.q, one.q)
        np.testing.assert_array_equal(res.tau, one.tau)
        assert {k: v for k, v in res.metrics().items() if k != "wall_s"
                and k != "real_time_factor"} == {
            k: v for k, v in one.metrics().items() if k not in ("wall_s", "real_time_factor")}


def test_mass_scale_input_equals_a_scaled_robot(seed_robot: Robot) -> None:
    """The plant's mass scale as an input against a robot file with scaled links."""
    traj = reference_trajectory("line", seed_robot)
    heavy = Robot(with_mass_scale(seed_robot.params, 1.15))
    ref = Simulator(seed_robot, SimConfig(), heavy).run(traj, duration_s=0.5)
    ours = Simulator(seed_robot, SimConfig(mass_scale=1.15)).run(traj, duration_s=0.5)
    nominal = Simulator(seed_robot, SimConfig()).run(traj, duration_s=0.5)
    np.testing.assert_allclose(ours.q, ref.q, rtol=0, atol=1e-11)
    np.testing.assert_allclose(ours.tau, ref.tau, rtol=1e-10, atol=1e-9)
    assert np.abs(nominal.q - ref.q).max() > 1e-6  # the mismatch is visible


@pytest.mark.parametrize("name", ["puma560", "paint6r"])
def test_mass_scale_keeps_the_drives_unscaled(name: str) -> None:
    """With drives (PUMA 560: armature and friction), the plant's mass-scale input scales the
    links only: it equals the forward dynamics of a robot file with scaled links."""
    from spraybench.models.robot.model import load_robot
    from spraybench.models.robot.robot_file import data_file
    from spraybench.ocp.control.computed_torque import plant_ode

    robot = load_robot(data_file(f"{name}.toml"))
    scaled = Robot(with_mass_scale(robot.params, 1.15))
    rng = np.random.default_rng(7)
    ode, ref = plant_ode(robot), plant_ode(scaled)
    for _ in range(5):
        x = rng.uniform(-1.0, 1.0, 12)
        tau = rng.uniform(-20.0, 20.0, 6)
        ours = np.asarray(ode(x, tau, [1.15])).ravel()
        want = np.asarray(ref(x, tau, [1.0])).ravel()
        np.testing.assert_allclose(ours, want, rtol=1e-9, atol=1e-9)
    assert (robot.params.drive_list is not None) == (name == "puma560")


def test_diverged_run_in_a_batch_does_not_spoil_the_others(seed_robot: Robot) -> None:
    traj = reference_trajectory("line", seed_robot)
    sim = Simulator(seed_robot, SimConfig())
    out = sim.run_batch(traj, [SimConfig(horizon_s=0.0015), SimConfig()], duration_s=0.5)
    assert "diverged" in str(out[0])
    one = Simulator(seed_robot, SimConfig()).run(traj, duration_s=0.5)
    np.testing.assert_array_equal(out[1].q, one.q)  # type: ignore[union-attr]


def test_batch_refuses_other_build_fields(seed_robot: Robot) -> None:
    traj = reference_trajectory("line", seed_robot)
    sim = Simulator(seed_robot, SimConfig())
    with pytest.raises(InputError, match="rate_hz"):
        sim.run_batch(traj, [SimConfig(rate_hz=500.0)])


# ------------------------------------------------------------------ sweeps on a local cluster

@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    tmp = tmp_path_factory.mktemp("sweep")
    spec = load_spec(_spec(tmp))
    return tmp, run_sweep(spec, tmp / "out", workers=2, progress=False)


def test_sweep_records_failed_runs_and_goes_on(swept: tuple[Path, object]) -> None:
    tmp, outcome = swept
    t = pq.read_table(tmp / "out" / "runs.parquet")
    assert t.column("run").to_pylist() == list(range(8))
    status = t.column("status").to_pylist()
    assert status == ["ok"] * 4 + ["failed"] * 4  # h/T = 0.67 > 1/2 diverges
    assert all("diverged" in r for r in t.column("reason").to_pylist()[4:])
    assert outcome.completed == 4 and outcome.failed == 4 and outcome.computed == 8  # type: ignore[attr-defined]
    assert (tmp / "out" / "summary.csv").read_text().startswith("metric,count,mean,min,q05")


def test_sweep_row_equals_simulate_json(swept: tuple[Path, object],
                                        capsys: pytest.CaptureFixture[str]) -> None:
    tmp, _ = swept
    rows = pq.read_table(tmp / "out" / "runs.parquet").to_pylist()
    checked = 0
    for row in rows[:4]:
        if row["noise_std_rad"] == 0.0 and checked == 1:
            continue
        args = ["simulate", "helix", "--mass-scale", repr(row["mass_scale"]),
                "--horizon", repr(row["horizon_s"]), "--json"]
        if row["noise_std_rad"] > 0:
            args += ["--noise-std-rad", repr(row["noise_std_rad"]), "--seed",
                     str(row["noise_seed"])]
        assert main(args) == 0
        printed = json.loads(capsys.readouterr().out)
        for key in ("wall_s", "real_time_factor", "build_s"):
            printed.pop(key)
        assert {k: row[k] for k in printed} == printed
        checked += 1
    assert checked >= 2


def test_rerun_computes_only_what_is_missing(swept: tuple[Path, object], tmp_path: Path) -> None:
    tmp, first = swept
    spec = load_spec(_spec(tmp))
    tasks = make_tasks(spec, expand(spec), base_duration(spec.base, None))
    store = ResultStore(tmp / "out")
    store.path(tasks[1].key).unlink()
    again = run_sweep(spec, tmp / "out", workers=1, progress=False)
    assert again.computed == len(tasks[1].runs) == 2
    assert again.table.equals(first.table)  # type: ignore[attr-defined]
    assert run_sweep(spec, tmp / "out", progress=False, figures=False).computed == 0


def test_killed_worker_loses_and_duplicates_nothing(tmp_path: Path) -> None:
    text = SPEC.replace("samples = 4", "samples = 12").replace(
        "horizon_s = { grid = [0.05, 0.0015] }", "")
    spec = load_spec(_spec(tmp_path, text))
    killed: list[int] = []

    def kill_one(conn: object, stored: int) -> None:
        if killed:
            return
        pids = conn.client.run(os.getpid)  # type: ignore[attr-defined]
        busy = conn.client.processing()  # type: ignore[attr-defined]
        addr = next((a for a, ts in busy.items() if ts), next(iter(pids)))
        killed.append(pids[addr])
        os.kill(pids[addr], signal.SIGKILL)

    out = run_sweep(spec, tmp_path / "out", workers=2, progress=False, on_stored=kill_one,
                    figures=False)
    assert killed
    t = pq.read_table(tmp_path / "out" / "runs.parquet")
    assert t.column("run").to_pylist() == list(range(12))
    assert out.completed == 12 and out.failed == 0 and out.computed == 12
    assert not list((tmp_path / "out" / "tasks").glob(".*"))  # no temporary files left


def test_ctrl_c_stops_the_cluster_and_keeps_finished_tasks(tmp_path: Path) -> None:
    text = SPEC.replace("samples = 4", "samples = 400").replace(
        "horizon_s = { grid = [0.05, 0.0015] }", "")
    spec = _spec(tmp_path, text)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "spraybench.studies.cli", "sweep",
                             str(spec), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while not list((out / "tasks").glob("*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None
    import psutil

    children = psutil.Process(proc.pid).children(recursive=True)
    os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C on a terminal does
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err.decode()
    assert time.monotonic() - t0 < 15
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not alive
    stored = list((out / "tasks").glob("*.parquet"))
    assert stored and not list((out / "tasks").glob(".*"))
    for f in stored:
        assert pq.read_table(f).num_rows >= 1  # whole tasks only
    assert not (out / "runs.parquet").exists()


@pytest.mark.parametrize(("extra", "spec_text", "match"), [
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], SPEC, "no effect"),
    ([], SPEC.replace('base = "helix"', 'base = "job.toml"'), "job.toml"),  # a missing job file
    ([], SPEC.replace('base = "helix"', 'base = "spiral"'), "unknown scenario"),
    ([], SPEC.replace("samples = 4", "samples = -1"), "samples"),
])
def test_sweep_cli_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                       extra: list[str], spec_text: str, match: str) -> None:
    rc = main(["sweep", str(_spec(tmp_path, spec_text)), "--out", str(tmp_path / "o"), *extra])
    err = capsys.readouterr().err
    assert rc == 2 and match in err and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists()


def test_unreachable_scheduler_is_one_line(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["sweep", str(_spec(tmp_path)), "--out", str(tmp_path / "o"), "--scheduler",
               "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot connect" in err and err.count("\n") == 1, err
