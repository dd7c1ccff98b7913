"""``trajectory.csv``, the one motion file format (studies/motion_csv.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.trajectory import JointMotion
from spraybench.studies.motion_csv import (
    MOTION_COLUMNS,
    REPLAY_COLUMNS,
    read_motion_csv,
    write_motion_csv,
)


def _motion(tau: bool) -> JointMotion:
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 7)
    q, qd, qdd, torque = (rng.normal(size=(7, 6)) for _ in range(4))
    return JointMotion("m", t, q, qd, qdd, tau=torque if tau else None)


def test_a_kinematic_motion_round_trips_with_the_teach_columns(tmp_path: Path) -> None:
    m = _motion(tau=False)
    path = write_motion_csv(tmp_path / "trajectory.csv", m)
    assert path.read_text().splitlines()[0] == ",".join(MOTION_COLUMNS)
    back, gun = read_motion_csv(path)
    assert gun is None and back.tau is None
    for a in ("t", "q", "qd", "qdd"):
        np.testing.assert_allclose(getattr(back, a), getattr(m, a), rtol=1e-11, atol=1e-12)


def test_torques_and_the_gun_state_round_trip(tmp_path: Path) -> None:
    m = _motion(tau=True)
    on = np.array([0, 1, 1, 0, 1, 1, 0], dtype=bool)
    path = write_motion_csv(tmp_path / "trajectory.csv", m, gun_on=on)
    assert path.read_text().splitlines()[0] == ",".join(REPLAY_COLUMNS)
    back, gun = read_motion_csv(path)
    assert back.tau is not None
    np.testing.assert_allclose(back.tau, m.tau, rtol=1e-11, atol=1e-12)
    np.testing.assert_array_equal(gun, on)


def test_a_bad_cell_names_its_row_and_column(tmp_path: Path) -> None:
    path = write_motion_csv(tmp_path / "trajectory.csv", _motion(tau=False))
    lines = path.read_text().splitlines()
    cells = lines[3].split(",")
    cells[2] = "abc"
    lines[3] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="row 4, column q2"):
        read_motion_csv(path)


def test_a_missing_column_is_named(tmp_path: Path) -> None:
    path = tmp_path / "x.csv"
    path.write_text("t,q1\n0,0\n")
    with pytest.raises(InputError, match="missing columns q2"):
        read_motion_csv(path)


def test_gun_state_must_have_one_value_per_sample(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="one value per sample"):
        write_motion_csv(tmp_path / "t.csv", _motion(tau=True), gun_on=np.ones(3))
