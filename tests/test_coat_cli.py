"""The ``spraybench coat`` subcommand group: JSON contract and one-line errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from spraybench.studies.cli import main


def run_cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse exits on usage errors
        rc = int(exc.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("beta", ["1", "1.5", "3"])
def test_overlap_json_contract(capsys: pytest.CaptureFixture[str], beta: str) -> None:
    rc, out, _ = run_cli(capsys, ["coat", "overlap", "--beta", beta, "--json"])
    assert rc == 0
    data = json.loads(out)
    assert 0.05 <= data["optimal_overlap"] <= 0.5
    assert 0.0 < data["cv_at_optimum"] <= data["cv_at_50pct"]
    assert data["beta"] == float(beta)
    assert data["pass_spacing_at_optimum_m"] == pytest.approx(
        (1 - data["optimal_overlap"]) * data["pattern_width_m"])


def test_overlap_text_output(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run_cli(capsys, ["coat", "overlap", "--beta", "1.5"])
    assert rc == 0
    assert "optimal overlap in 5–50 %" in out and "50 % rule" in out


@pytest.mark.parametrize(("argv", "match"), [
    (["coat", "overlap", "--beta", "0"], "--beta must be a finite number > 0"),
    (["coat", "overlap", "--beta", "-1.5"], "--beta must be a finite number > 0"),
    (["coat", "overlap", "--beta", "nan"], "--beta must be a finite number > 0"),
    (["coat", "overlap", "--beta", "abc"], "--beta must be a number"),
    (["coat", "overlap", "--standoff", "0"], "--standoff must be a finite number > 0"),
    (["coat", "overlap", "--standoff", "-0.2"], "--standoff must be a finite number > 0"),
    (["coat", "overlap", "--half-angle-deg", "0"], "--half-angle-deg: must lie strictly"),
    (["coat", "overlap", "--half-angle-deg", "90"], "--half-angle-deg: must lie strictly"),
    (["coat", "overlap", "--half-angle-deg", "120"], "got 120°"),
    (["coat", "plate", "--half-angle-deg", "-5"], "coat plate --half-angle-deg"),
    (["coat", "plate", "--flow-ml-min", "0"], "--flow-ml-min must be a finite number > 0"),
    (["coat", "plate", "--source", "nonsense"], "invalid choice"),
    (["coat", "plate", "--overlap", "1.2"], r"must lie in \[0, 1\)"),
    (["coat", "plate", "--resolution-mm", "0.01"], "--resolution-mm"),
    (["coat", "plate", "--passes", "0"], "--passes must be >= 1"),
])
def test_bad_options_get_one_line_and_exit_2(capsys: pytest.CaptureFixture[str],
                                             argv: list[str], match: str) -> None:
    rc, out, err = run_cli(capsys, argv)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert re.search(match, lines[0]), lines[0]


def test_plate_ideal_json_and_heat_map(capsys: pytest.CaptureFixture[str],
                                       tmp_path: Path) -> None:
    rc, out, _ = run_cli(capsys, ["coat", "plate", "--source", "ideal", "--resolution-mm",
                                  "10", "--out", str(tmp_path), "--json"])
    assert rc == 0
    data = json.loads(out)
    for key in ("thickness_mean_um", "thickness_cv", "overspray_fraction", "wall_s"):
        assert isinstance(data[key], float)
    assert 0.0 < data["overspray_fraction"] < 1.0
    assert data["thickness_mean_um"] > 1.0
    png = Path(data["heatmap_png"])
    assert png.parent == tmp_path and png.stat().st_size > 1000
    assert abs(data["mass_balance_residual"]) < 1e-3


def test_coat_without_a_subcommand_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, err = run_cli(capsys, ["coat"])
    assert rc == 2 and "missing WHAT: choose one of optimize, overlap, plate" in err


def test_plate_from_the_painting_ocp(capsys: pytest.CaptureFixture[str],
                                     tmp_path: Path) -> None:
    """``--source ocp`` coats the teach-plate painting OCP's gun motion."""
    png = tmp_path / "coat_plate_ocp.png"
    rc, out, _ = run_cli(capsys, ["coat", "plate", "--source", "ocp", "--resolution-mm", "10",
                                  "--out", str(tmp_path), "--json"])
    assert rc == 0
    data = json.loads(out)
    assert data["source"] == "ocp"
    assert 0.0 < data["thickness_cv"] < 0.5
    assert 0.0 < data["overspray_fraction"] < 1.0
    assert abs(data["mass_balance_residual"]) < 1e-3
    assert png.exists()
