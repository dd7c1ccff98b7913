"""Job files: parsing, defaults from the library's dataclasses, one-line errors naming the field."""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.ocp.control.simulate import SimConfig
from spraybench.studies.jobs import load_job
from spraybench.studies.jobs.spec import SECTIONS, TOP_LEVEL

ROOT = Path(__file__).resolve().parent.parent

ISSUE_EXAMPLE = """
robot = "paint6r"
[part]
mesh = "seed-plate"
position = [0.0, 1.3, 0.8]
rpy_deg = [60.0, 0.0, 0.0]
[path]
kind = "raster"
direction = [1.0, 0.0, 0.0]
overlap = 0.3
margin_m = 0.05
[process]
speed_m_s = 0.5
standoff_m = 0.2
[stages]
run = ["teach", "closed_loop", "coat"]
"""


def _write(tmp_path: Path, text: str, name: str = "job.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_issue_example_parses(tmp_path: Path) -> None:
    job = load_job(_write(tmp_path, ISSUE_EXAMPLE))
    assert job.robot == "paint6r" and job.part.mesh == "seed-plate"
    assert job.path.overlap == 0.3 and job.path.margin_m == 0.05
    assert job.part.rpy_deg == (60.0, 0.0, 0.0)
    assert job.stages.run == ("teach", "closed_loop", "coat")


def test_defaults_are_the_library_defaults(tmp_path: Path) -> None:
    job = load_job(_write(tmp_path, "[part]\nmesh = \"seed-plate\"\n"))
    gun, sim = SprayGun(), SimConfig()
    assert job.process.standoff_m == gun.standoff
    assert math.isclose(math.radians(job.gun.half_angle_deg), gun.half_angle)
    assert job.gun.gun(job.process.standoff_m) == gun
    assert (job.controller.horizon_s, job.controller.rate_hz, job.controller.policy) == (
        sim.horizon_s, sim.rate_hz, sim.policy)
    assert job.name == "job"


def test_stages_run_in_their_order(tmp_path: Path) -> None:
    job = load_job(_write(tmp_path, "[stages]\nrun = [\"coat\", \"ocp\", \"teach\"]\n"))
    assert job.stages.run == ("teach", "ocp", "coat")


def test_files_are_relative_to_the_job(tmp_path: Path) -> None:
    sub = tmp_path / "cell"
    sub.mkdir()
    (sub / "k.csv").write_text((ROOT / "models/data/teach-plate.csv").read_text())
    job = load_job(_write(sub, "[path]\nkind = \"knots\"\nknots = \"k.csv\"\n"))
    assert Path(job.path.knots or "") == sub / "k.csv"


BAD = [
    ("[process]\nspeed_ms = 0.5\n", "[process] speed_ms", "did you mean 'speed_m_s'"),
    ("[proces]\nspeed_m_s = 0.5\n", "proces", "did you mean 'process'"),
    ("robt = \"paint6r\"\n", "robt", "did you mean 'robot'"),
    ("[path]\noverlap = 1.2\n", "[path] overlap", "[0, 1)"),
    ("[path]\noverlap = 0.3\nspacing_m = 0.1\n", "[path] spacing_m", "not both"),
    ("[path]\nkind = \"spiral\"\n", "[path] kind", "'raster', 'knots'"),
    ("[path]\nkind = \"knots\"\n", "[path] knots", "required"),
    ("[path]\nkind = \"knots\"\nknots = \"none.csv\"\n", "[path] knots", "does not exist"),
    ("[path]\nknots = \"x.csv\"\n", "[path] knots", "no effect"),
    ("[path]\ndirection = [1.0, 0.0]\n", "[path] direction", "3 numbers"),
    ("[path]\ndirection = [0.0, 0.0, 0.0]\n", "[path] direction", "zero vector"),
    ("[process]\nspeed_m_s = -0.5\n", "[process] speed_m_s", "> 0"),
    ("[process]\nstandoff_m = \"20 cm\"\n", "[process] standoff_m", "a number"),
    ("[gun]\nhalf_angle_deg = 95.0\n", "[gun] half_angle_deg", "(0, 90)"),
    ("[controller]\npolicy = \"sometimes\"\n", "[controller] policy", "every-step"),
    ("[stages]\nrun = [\"teach\", \"paint\"]\n", "[stages] run", "unknown stage 'paint'"),
    ("[stages]\nrun = []\n", "[stages] run", "non-empty"),
    ("[part]\nmesh = \"panel.stl\"\n", "[part] mesh", "does not exist"),
    ("[part]\nunits = \"m\"\n", "[part] mesh", "required"),
    ("[part]\nmesh = \"seed-plate\"\nunits = \"mm\"\n", "[part] units", "seed plate is in m"),
    ("robot = \"nosuchbot\"\n", "robot", "unknown robot"),
    ("[part\nmesh = 1\n", "", "not valid TOML"),
    ("part = 3\n", "[part]", "must be a table"),
]


@pytest.mark.parametrize(("text", "field", "reason"), BAD)
def test_a_bad_field_is_one_line_naming_file_field_and_reason(
        tmp_path: Path, text: str, field: str, reason: str) -> None:
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_job(p)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(str(p))
    assert field in msg and reason in msg, msg


def test_a_mesh_needs_units_and_position(tmp_path: Path) -> None:
    (tmp_path / "panel.stl").write_text("solid x\nendsolid x\n")
    with pytest.raises(InputError, match=r"\[part\] units: is required"):
        load_job(_write(tmp_path, "[part]\nmesh = \"panel.stl\"\nposition = [0, 1.5, 0.6]\n"))
    with pytest.raises(InputError, match=r"\[part\] position: is required"):
        load_job(_write(tmp_path, "[part]\nmesh = \"panel.stl\"\nunits = \"mm\"\n"))


def test_a_missing_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot read the job file"):
        load_job(tmp_path / "none.toml")


def test_every_field_is_documented_with_its_unit() -> None:
    doc = (ROOT / "docs/job-file.md").read_text()
    missing = []
    for key in TOP_LEVEL:
        if f"| `{key}` |" not in doc:
            missing.append(key)
    for sec, cls in SECTIONS.items():
        body = doc.split(f"## `[{sec}]`", 1)[-1].split("\n## ", 1)[0] if f"## `[{sec}]`" in doc \
            else ""
        for f in fields(cls):
            row = next((line for line in body.splitlines() if line.startswith(f"| `{f.name}`")),
                       None)
            if row is None or f"| {f.metadata['unit']} |" not in row:
                missing.append(f"[{sec}] {f.name}")
    assert not missing, f"fields without a row (name, unit) in docs/job-file.md: {missing}"
