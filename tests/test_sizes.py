"""Absurd sizes are refused in one line (exit 2) before anything is allocated (issue 12, item 1).

The CLI runs in a subprocess under a 4 GB address-space limit, so that a regression fails the
test instead of taking the machine down.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
import tracemalloc

import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.validate import (
    MAX_SAMPLES_ENV,
    PATH_SAMPLE_BYTES,
    SIM_STEP_BYTES,
    sample_budget,
)

LIMIT_BYTES = 4 * 1024 ** 3
TIME_LIMIT_S = 60.0  # the refusals take a few seconds (imports); the timeout only guards


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def _run(*argv: str, env: dict[str, str] | None = None) -> tuple[subprocess.CompletedProcess,
                                                                  float]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "spraybench.studies.cli", *argv],
                          capture_output=True, text=True, timeout=TIME_LIMIT_S,
                          preexec_fn=_limit, env={**os.environ, **(env or {})})
    return proc, time.perf_counter() - t0


@pytest.mark.parametrize("argv, option", [
    (("simulate", "helix", "--rate", "1e9"), "simulate --rate"),
    (("simulate", "helix", "--rate", "1e7"), "simulate --rate"),
    (("simulate", "helix", "--substeps", "100000"), "simulate --substeps"),
    (("path", "helix", "--dt", "1e-9"), "path --dt"),
    (("teach", "--knots", "teach-helix", "--speed", "0.5", "--dt", "1e-9"), "teach --dt"),
    (("coat", "plate", "--resolution-mm", "0.001"), "coat plate --resolution-mm"),
    (("coat", "overlap", "--samples", "1000000000"), "coat overlap --samples"),
    (("law", "--horizon", "0.1", "--N-list", "1000000000"), "law --N-list"),
    (("ocp", "transfer", "--N", "100000000"), "ocp transfer --N"),
    (("ocp", "paint", "helix", "--step", "1e-9"), "ocp paint --step"),
    (("ocp", "mpc", "--N", "100000000"), "ocp mpc --N"),
    (("coat", "plate", "--passes", "1000000"), "coat plate --passes"),
])
def test_an_absurd_size_is_refused_in_one_line(argv: tuple[str, ...], option: str) -> None:
    proc, wall = _run(*argv)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0], proc.stderr
    assert wall < TIME_LIMIT_S


def test_the_cap_can_be_raised_and_lowered() -> None:
    # helix at 1 kHz is about 2730 steps: refused under a cap of 1000, run under the default
    proc, _ = _run("simulate", "helix", "--rate", "1000", "--json",
                   env={MAX_SAMPLES_ENV: "1000"})
    assert proc.returncode == 2 and "simulate --rate" in proc.stderr
    assert f"{MAX_SAMPLES_ENV}=1000" in proc.stderr
    with pytest.raises(InputError):
        sample_budget(400_000, "rate_hz")
    os.environ[MAX_SAMPLES_ENV] = "500000"
    try:
        assert sample_budget(400_000, "rate_hz") == 400_000
    finally:
        del os.environ[MAX_SAMPLES_ENV]


def test_a_bad_cap_is_an_input_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(MAX_SAMPLES_ENV, "many")
    with pytest.raises(InputError, match=MAX_SAMPLES_ENV):
        sample_budget(10, "rate_hz")


def test_the_plate_caps_its_total_cells() -> None:
    # 3e-5 m passes the 20000-cells-per-edge check but is 1e8 cells in all
    with pytest.raises(InputError, match="plate resolution"):
        RectangularPlate(resolution=3e-5)


@pytest.mark.parametrize("n", [10_000, 100_000])
def test_the_simulator_estimate_bounds_its_memory(n: int) -> None:
    from spraybench.models.paths.scenarios import reference_trajectory
    from spraybench.models.robot.model import load_robot
    from spraybench.ocp.control.simulate import SimConfig, Simulator

    robot = load_robot(None)
    traj = reference_trajectory("helix", robot)
    sim = Simulator(robot, SimConfig(rate_hz=n / traj.duration, policy="period"))
    tracemalloc.start()
    sim.run(traj).metrics()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak <= n * SIM_STEP_BYTES


@pytest.mark.parametrize("n", [10_000, 100_000])
def test_the_path_estimate_bounds_its_memory(n: int) -> None:
    from spraybench.models.paths.path_trajectory import PathTrajectoryOptions, path_trajectory
    from spraybench.models.paths.scenarios import get_scenario, paint_path
    from spraybench.models.paths.trajectory_info import path_info
    from spraybench.models.robot.model import load_robot

    robot = load_robot(None)
    sc = get_scenario("helix")
    path = paint_path(sc.name)
    dt = path.length / PathTrajectoryOptions().speed / n
    tracemalloc.start()
    path_info(path_trajectory(robot, path, PathTrajectoryOptions(dt=dt, branch=sc.branch)))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak <= n * PATH_SAMPLE_BYTES
