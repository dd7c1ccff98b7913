"""``spraybench simulate``: JSON contract, output files and one-line errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from spraybench.ocp.control.strata import shoulder
from spraybench.studies.cli import main

KEYS = ("max_position_error_rad", "final_position_error_rad", "max_speed_error_rad_s",
        "peak_torque_Nm", "energy_J", "model_updates", "steps", "wall_s")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_json_contract_and_files(capsys, tmp_path) -> None:
    rc, out, _ = run(capsys, "simulate", "line", "--json", "--out", str(tmp_path))
    assert rc == 0
    data = json.loads(out)
    for k in KEYS:
        assert k in data, k
    assert len(data["peak_torque_Nm"]) == 6
    assert data["steps"] == data["model_updates"] > 2000
    with open(tmp_path / "timeseries.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["t", "q1", "q2"] and len(rows) == data["steps"] + 2
    for name in ("line_q.png", "line_tau.png", "line_e.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_strata_policy_updates_less(capsys) -> None:
    rc, out, _ = run(capsys, "simulate", "helix", "--policy", "strata", "--json")
    assert rc == 0
    data = json.loads(out)
    assert 0 < data["model_updates"] < data["steps"] / 20


def test_strata_boundaries_option(capsys, tmp_path, seed_robot) -> None:
    rc, out, _ = run(capsys, "simulate", "helix", "--policy", "strata",
                     "--strata-boundaries", "1.2,1.6", "--json", "--out", str(tmp_path))
    assert rc == 0
    few = json.loads(out)["model_updates"]
    # independently: the model is updated at the first step and wherever the wrist point
    # (frame-6 origin) crosses a shell around the shoulder, recomputed from the logged q
    with open(tmp_path / "timeseries.csv") as fh:
        rows = list(csv.DictReader(fh))
    q = np.array([[float(r[f"q{i}"]) for i in range(1, 7)] for r in rows])
    radius = np.linalg.norm(seed_robot.fk(q)[:, :3, 3] - shoulder(seed_robot), axis=1)
    crossings = np.flatnonzero(np.diff(np.searchsorted([1.2, 1.6], radius, side="right"))) + 1
    updated = np.flatnonzero([float(r["updated"]) for r in rows])
    assert len(crossings) >= 1
    assert updated.tolist() == [0, *crossings.tolist()] and few == len(updated)
    # two shells give fewer updates than the default strata of the trace rule
    rc, out, _ = run(capsys, "simulate", "helix", "--policy", "strata", "--json")
    assert few < json.loads(out)["model_updates"]


@pytest.mark.parametrize(("argv", "match"), [
    (["simulate", "circle"], "unknown scenario 'circle'"),
    (["simulate", "line", "--horizon", "0"], "--horizon must be a finite number > 0"),
    (["simulate", "line", "--rate", "-1"], "--rate must be a finite number > 0"),
    (["simulate", "line", "--policy", "often"], "invalid choice: 'often'"),
    (["simulate", "line", "--torque-limits", "1,2"], "six positive numbers"),
    (["simulate", "line", "--strata-boundaries", "1.5,1.2", "--policy", "strata"],
     "strictly increasing"),
])
def test_bad_options_one_line(capsys, argv, match) -> None:
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and match in err, err
