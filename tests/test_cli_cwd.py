"""No command writes into the current directory unless asked (``--out``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from spraybench.studies.cli import main

#: Every command whose output files are optional, without ``--out`` (fast settings).
COMMANDS = [
    ["summary"],
    ["fk", "0.3", "0.5", "-0.7", "0.2", "0.9", "-0.4"],
    ["ik", "--point", "1.8", "0.6", "0.9", "--tangent", "0", "0", "1", "--normal", "1", "0",
     "0", "--deg"],
    ["urdf"],
    ["path", "helix", "--speed", "0.5", "--dt", "0.05"],
    ["teach", "--knots", "teach-plate", "--speed", "0.5", "--dt", "0.05"],
    ["law", "--horizon", "0.1"],
    ["tune", "--bandwidth", "20"],
    ["ocp", "transfer", "--objective", "u"],
    ["simulate", "line", "--horizon", "0.05"],
    ["coat", "overlap"],
    ["coat", "plate", "--source", "ideal", "--resolution-mm", "10"],
    ["coat", "plate", "--source", "ideal", "--resolution-mm", "10", "--json"],
]


@pytest.mark.parametrize("argv", COMMANDS, ids=" ".join)
def test_a_run_without_out_leaves_the_cwd_empty(argv: list[str], tmp_path: Path,
                                                monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 0
    capsys.readouterr()
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_coat_plate_json_keeps_its_keys_without_a_heat_map(tmp_path: Path, monkeypatch,
                                                          capsys) -> None:
    """Without ``--out`` no heat map is written: ``heatmap_png`` is null, the other keys stay."""
    argv = ["coat", "plate", "--source", "ideal", "--resolution-mm", "10", "--json"]
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 0
    without = json.loads(capsys.readouterr().out)
    out_dir = tmp_path / "maps"
    assert main([*argv, "--out", str(out_dir)]) == 0
    with_out = json.loads(capsys.readouterr().out)
    assert list(without) == list(with_out)
    assert without["heatmap_png"] is None
    assert Path(with_out["heatmap_png"]) == out_dir / "coat_plate_ideal.png"
    assert (out_dir / "coat_plate_ideal.png").stat().st_size > 1000
    for key in ("thickness_mean_um", "thickness_cv", "overspray_fraction"):
        assert without[key] == with_out[key]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["maps"]


def test_coat_plate_text_says_where_the_heat_map_goes(tmp_path: Path, monkeypatch,
                                                     capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["coat", "plate", "--resolution-mm", "10"]) == 0
    out = capsys.readouterr().out
    assert "heat map: not written (give --out DIR)" in out
