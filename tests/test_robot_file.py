"""Robot TOML files: the schema round-trips and every bad file gets its one-line message."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from spraybench.models import RobotFileError, load_robot
from spraybench.models.robot.robot_file import (
    parse_robot,
    read_robot_file,
    robot_to_toml,
    seed_robot_path,
)


def seed_doc() -> dict:
    return tomllib.loads(seed_robot_path().read_text())


def test_seed_robot_matches_tables_3_1_and_7_1(seed_robot) -> None:
    p = seed_robot.params
    assert [lk.d for lk in p.links] == [0.30, 0, 0, 0, 0, 0]
    assert [lk.a for lk in p.links] == [0, 1.00, 1.20, 0.30, 0, 0]
    assert [round(lk.alpha * 180 / 3.141592653589793, 9) for lk in p.links] == [
        90, 0, 0, -90, 90, 0]
    assert [lk.mass for lk in p.links] == [20, 20, 20, 4, 4, 1]
    assert p.tool.length == 0.10
    assert p.ik_unsupported_reason() is None


def test_toml_round_trip(any_robot) -> None:
    text = robot_to_toml(any_robot.params)
    again = parse_robot(tomllib.loads(text))
    assert again.links == any_robot.params.links
    assert again.tool == any_robot.params.tool


def _mutate(path: tuple, value) -> dict:
    doc = seed_doc()
    node = doc
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


BAD = [
    (("name",), KeyError, r"name: missing required field"),
    (("colour",), "red", r"colour: unknown field"),
    (("tool", "nozzle"), 1.0, r"tool\.nozzle: unknown field"),
    (("tool", "standoff"), 0.0, r"tool\.standoff: must be > 0 m"),
    (("tool", "length"), "long", r"tool\.length: must be a number"),
    (("gravity",), [0.0, -9.81], r"gravity: must have 3 numbers"),
    (("link", 2, "mass"), -1.0, r"link\[3\]\.mass: must be > 0 kg"),
    (("link", 0, "mass"), 0, r"link\[1\]\.mass: must be > 0 kg"),
    (("link", 1, "a"), True, r"link\[2\]\.a: must be a number"),
    (("link", 1, "com"), [0.0, 0.0], r"link\[2\]\.com: must have 3 numbers"),
    (("link", 4, "inertia"), [0.1, 0.1, -0.1, 0, 0, 0],
     r"link\[5\]\.inertia: .*not positive definite"),
    (("link", 4, "inertia"), [0.01, 0.01, 0.5, 0, 0, 0],
     r"link\[5\]\.inertia: .*triangle inequality"),
    (("link", 3, "limits_deg"), [10.0, -10.0],
     r"link\[4\]\.limits_deg: lower limit must be < upper"),
    (("link", 0, "gravity"), 1.0, r"link\[1\]\.gravity: unknown field"),
    (("link", 5, "alpha_deg"), KeyError, r"link\[6\]\.alpha_deg: missing required field"),
]


@pytest.mark.parametrize(("path", "value", "match"), BAD)
def test_bad_field_is_named(path, value, match) -> None:
    with pytest.raises(RobotFileError, match=match):
        parse_robot(_mutate(path, value), Path("bad.toml"))


def test_wrong_link_count() -> None:
    doc = seed_doc()
    doc["link"] = doc["link"][:5]
    with pytest.raises(RobotFileError, match=r"link: needs exactly 6 \[\[link\]\] tables.*got 5"):
        parse_robot(doc, Path("five.toml"))


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(RobotFileError, match="does not exist"):
        read_robot_file(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(RobotFileError, match=r"bad\.toml: file: is not valid TOML"):
        read_robot_file(bad)


def test_ik_unsupported_structure_still_allows_fk_and_dynamics(tmp_path: Path) -> None:
    doc = seed_doc()
    doc["link"][1]["d"] = 0.12  # a shoulder offset the closed form does not handle
    f = tmp_path / "offset.toml"
    f.write_text(robot_to_toml(parse_robot(doc)))
    robot = load_robot(f)
    assert "link[2].d" in robot.params.ik_unsupported_reason()
    q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert robot.fk(q).shape == (4, 4)
    assert robot.rnea(q, q, q).shape == (6,)
    from spraybench.models import IKUnsupported

    with pytest.raises(IKUnsupported, match=r"closed-form IK unavailable: link\[2\]\.d"):
        load_robot(f, ik_method="closed-form").ik(robot.fk(q))
    assert not robot.closed_form  # "auto": the numerical search (tests/test_ik_numeric.py)


def test_cli_bad_file_is_one_line_without_traceback(tmp_path: Path) -> None:
    f = tmp_path / "neg.toml"
    f.write_text(robot_to_toml(parse_robot(seed_doc())).replace("mass = 20.0", "mass = -3.0", 1))
    proc = subprocess.run([sys.executable, "-m", "spraybench.studies.cli", "fk", "--robot", str(f),
                           "0", "0", "0", "0", "0", "0"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert "neg.toml: link[1].mass: must be > 0 kg" in proc.stderr
    assert "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "spraybench.studies.cli", "--debug", "fk",
                           "--robot", str(f), "0", "0", "0", "0", "0", "0"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" in proc.stderr


def test_a_file_with_a_byte_order_mark_and_crlf_loads(tmp_path: Path) -> None:
    """An editor's 'UTF-8 with BOM' and Windows line ends read as the plain file."""
    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + seed_robot_path().read_bytes().replace(b"\n", b"\r\n"))
    seed = read_robot_file(None)
    assert read_robot_file(f) == dataclasses.replace(seed, source=str(f))


def test_a_utf16_file_is_named_as_such(tmp_path: Path) -> None:
    f = tmp_path / "u16.toml"
    f.write_text(seed_robot_path().read_text(), encoding="utf-16")
    with pytest.raises(RobotFileError, match=r"file: is not UTF-8 text.*UTF-16.*save it as UTF-8"):
        read_robot_file(f)


def test_an_unknown_field_shows_its_invisible_characters(tmp_path: Path) -> None:
    text = seed_robot_path().read_text().replace("standoff =", '"standoff\\u200b" =', 1)
    f = tmp_path / "zw.toml"
    f.write_text(text)
    with pytest.raises(RobotFileError, match=r"tool\.standoff\\u200b: unknown field") as exc:
        read_robot_file(f)
    assert str(exc.value).isprintable()
