"""Shared fixtures: the seed robot, a second robot with full inertia tensors, random states."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from spraybench.models import load_robot
from spraybench.models.robot.model import Robot
from spraybench.models.robot.robot_file import data_file

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def seed_robot() -> Robot:
    return load_robot()


@pytest.fixture(scope="session")
def heavy_wrist_robot() -> Robot:
    return load_robot(data_file("heavy_wrist.toml"))


@pytest.fixture(scope="session", params=["seed", "heavy_wrist"])
def any_robot(request: pytest.FixtureRequest, seed_robot: Robot,
              heavy_wrist_robot: Robot) -> Robot:
    return seed_robot if request.param == "seed" else heavy_wrist_robot


@pytest.fixture(scope="session")
def pin() -> ModuleType:
    """Pinocchio, the independent reference. Only the tests that take this fixture skip (with
    the reason) when it is missing; a module-level importorskip would drop every test of the
    module, the Lagrange, finite-difference and energy checks among them."""
    return pytest.importorskip("pinocchio", reason="Pinocchio (pip 'pin') is the independent "
                                                   "reference")


@pytest.fixture(scope="session")
def pin_reference(pin: ModuleType) -> ModuleType:
    """:mod:`studies.robot.pin_reference` (it imports Pinocchio), skipped with ``pin``."""
    from spraybench.studies.robot import pin_reference

    return pin_reference


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """The whole quick report, run once per session: (directory, {study name: result})."""
    from spraybench.studies.report.build import run_report

    out = tmp_path_factory.mktemp("quick_report")
    results = run_report(out, quick=True, jobs=2)
    return out, {r.name: r for r in results}


@pytest.fixture(scope="session")
def quick_report_again(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A second quick report, in this process (the first ran in two worker processes): the
    determinism check also shows that the output does not depend on ``jobs``."""
    from spraybench.studies.report.build import run_report

    out = tmp_path_factory.mktemp("quick_report_again")
    run_report(out, quick=True, jobs=1)
    return out


def random_states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random (q, qd, qdd) batches with O(1) magnitudes."""
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    qd = rng.uniform(-2.0, 2.0, (n, 6))
    qdd = rng.uniform(-5.0, 5.0, (n, 6))
    return q, qd, qdd
