"""Likely unit mistakes warn (issue 12, item 11); each rule is tested on both sides of its
threshold (docs/robot-file.md states the rules)."""

from __future__ import annotations

import math
import tomllib
import warnings

import numpy as np
import pytest

from spraybench.models.exceptions import (
    LimitWarning,
    SprayBenchWarning,
    UnitWarning,
    UnreachablePose,
)
from spraybench.models.robot.robot_file import parse_robot, seed_robot_path


def seed_doc() -> dict:
    return tomllib.loads(seed_robot_path().read_text())


def _parse_warnings(edit) -> list[warnings.WarningMessage]:
    doc = seed_doc()
    edit(doc)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_robot(doc)
    return [w for w in caught if issubclass(w.category, SprayBenchWarning)]


def _set(section: str, index: int | None, field: str, value: object):
    def edit(doc: dict) -> None:
        table = doc[section] if index is None else doc[section][index]
        table[field] = value
    return edit


def test_the_seed_robot_loads_without_warnings() -> None:
    assert _parse_warnings(lambda doc: None) == []


# (edit, expected match or None for no warning)
ROBOT_FILE_RULES = [
    # alpha_deg within 1e-3 of the radian value of 45, 90, 135 or 180 degrees
    (_set("link", 0, "alpha_deg", 1.5708), r"link\[1\]\.alpha_deg = 1\.5708 .*radians.*90"),
    (_set("link", 0, "alpha_deg", -1.5708), r"alpha_deg = -1\.5708 .*-90"),
    (_set("link", 3, "alpha_deg", 3.1416), r"link\[4\]\.alpha_deg = 3\.1416 .*180"),
    (_set("link", 3, "alpha_deg", 0.7854), r"alpha_deg = 0\.7854 .*45"),
    (_set("link", 0, "alpha_deg", math.pi / 2 + 0.9e-3), r"alpha_deg"),
    (_set("link", 0, "alpha_deg", math.pi / 2 + 1.1e-3), None),
    (_set("link", 0, "alpha_deg", 1.0), None),
    # limits_deg by the same rule
    (_set("link", 2, "limits_deg", [-3.1416, 3.1416]), r"link\[3\]\.limits_deg.*radians"),
    (_set("link", 2, "limits_deg", [-3.12, 3.12]), None),
    # lengths over 10 m
    (_set("link", 1, "a", 1000.0), r"link\[2\]\.a = 1000 m .*millimetres"),
    (_set("link", 1, "a", 10.5), r"link\[2\]\.a = 10\.5 m"),
    (_set("link", 1, "a", 10.0), None),
    (_set("link", 0, "d", -300.0), r"link\[1\]\.d = -300 m"),
    (_set("link", 0, "d", -9.9), None),
    (_set("link", 0, "com", [0.0, -150.0, 0.0]), r"link\[1\]\.com\[1\] = -150 m"),
    (_set("link", 0, "com", [0.0, -9.0, 0.0]), None),
    (_set("tool", None, "length", 100.0), r"tool\.length = 100 m"),
    (_set("tool", None, "standoff", 200.0), r"tool\.standoff = 200 m"),
    (_set("tool", None, "standoff", 9.0), None),
    # masses over 10 t
    (_set("link", 1, "mass", 20000.0), r"link\[2\]\.mass = 20000 kg .*grams"),
    (_set("link", 1, "mass", 10000.0), None),
]


@pytest.mark.parametrize(("edit", "match"), ROBOT_FILE_RULES)
def test_robot_file_unit_rules(edit, match) -> None:
    caught = _parse_warnings(edit)
    if match is None:
        assert caught == []
    else:
        assert len(caught) == 1 and caught[0].category is UnitWarning
        text = str(caught[0].message)
        assert "\n" not in text
        import re

        assert re.search(match, text), text


def test_warning_names_the_file(tmp_path) -> None:
    from spraybench.models.robot.robot_file import read_robot_file

    f = tmp_path / "mm.toml"
    f.write_text(seed_robot_path().read_text().replace("a = 1.0", "a = 1000.0", 1))
    with pytest.warns(UnitWarning, match=r"mm\.toml: link\[2\]\.a = 1000 m"):
        read_robot_file(f)


# ----------------------------------------------------------------------- fk and limits

def _fk_warnings(robot, q) -> list[warnings.WarningMessage]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot.fk(np.asarray(q, dtype=float))
    return [w for w in caught if issubclass(w.category, SprayBenchWarning)]


def test_fk_within_limits_is_silent(seed_robot, rng) -> None:
    assert _fk_warnings(seed_robot, rng.uniform(-np.pi, np.pi, (50, 6))) == []
    assert _fk_warnings(seed_robot, np.full(6, np.pi)) == []  # on the limit


def test_fk_outside_limits_warns(heavy_wrist_robot) -> None:
    q = np.array([np.radians(175.0), 0.6, -0.9, 0.3, 1.1, -0.5])
    caught = _fk_warnings(heavy_wrist_robot, q)
    assert len(caught) == 1 and caught[0].category is LimitWarning
    assert "joint 1 = 175 deg is outside its limits [-170, 170] deg" in str(caught[0].message)
    assert _fk_warnings(heavy_wrist_robot, np.array([np.radians(169.9), 0, 0, 0, 1, 0])) == []


def test_fk_batch_warns_once_with_a_count(seed_robot) -> None:
    q = np.zeros((10, 6))
    q[3, 1] = 4.0
    q[7, 1] = -4.0
    caught = _fk_warnings(seed_robot, q)
    assert len(caught) == 1
    assert "2 of 10 states" in str(caught[0].message) and "joint 2" in str(caught[0].message)


def test_fk_degrees_given_as_radians(seed_robot) -> None:
    caught = _fk_warnings(seed_robot, [10, 20, 30, 40, 50, 60])
    assert len(caught) == 1 and caught[0].category is UnitWarning
    assert "degrees" in str(caught[0].message) and "radians" in str(caught[0].message)
    # just under 2 pi: outside the limits, but not a unit mistake
    caught = _fk_warnings(seed_robot, [0, 0, 0, 0, 0, 6.28])
    assert len(caught) == 1 and caught[0].category is LimitWarning
    caught = _fk_warnings(seed_robot, [0, 0, 0, 0, 0, 6.3])
    assert len(caught) == 1 and caught[0].category is UnitWarning


# ------------------------------------------------------------------ unreachable advice

def _short_forearm_robot():
    """a2 = 1.0, a3 = 0.5, a4 = 0.1: an inner void of radius 0.5 m about joint 2 that no
    branch can leave from a wrist point near the shoulder (a4 < a2 - a3)."""
    from spraybench.models.robot.model import Robot

    doc = seed_doc()
    doc["link"][2]["a"], doc["link"][3]["a"] = 0.5, 0.1
    return Robot(parse_robot(doc))


def test_inner_void_advice() -> None:
    """A wrist point too close to the shoulder is not fixed by moving it closer."""
    robot = _short_forearm_robot()
    T = robot.fk(np.array([0.2, 0.4, 2.0, 0.3, 0.9, 0.1]))
    T[:3, 3] = [0.05, 0.02, robot.params.links[0].d]
    with pytest.raises(UnreachablePose) as exc:
        robot.ik(T, where="test pose")
    msg = str(exc.value)
    assert "inner void" in msg and "farther from" in msg and "closer" not in msg
    assert "test pose" in msg and exc.value.inner
    assert 0.3 < exc.value.distance_m < 0.5


def test_inner_void_advice_along_a_path(seed_robot) -> None:
    """One branch along a path: its wrist point can fall in the inner void."""
    from spraybench.models.paths.branch_choice import check_branch, raise_margin_error
    from spraybench.models.robot.ik import Branch

    q = np.array([0.2, 0.4, np.pi, 0.3, 0.9, 0.1])  # folded elbow: on the inner boundary
    T = seed_robot.fk(q)
    shoulder = np.array([0.0, 0.0, seed_robot.params.links[0].d])
    T[:3, 3] = shoulder + 0.5 * (T[:3, 3] - shoulder)
    chk = check_branch(seed_robot, T[None], Branch(0, 1, 1))
    with pytest.raises(UnreachablePose, match=r"inner void.*farther from") as exc:
        raise_margin_error(chk, 0, "s = 0 m", 1e-6, 1e-6, 1e-6)
    assert "closer" not in str(exc.value)


def test_outer_reach_advice_is_unchanged(seed_robot) -> None:
    T = seed_robot.fk(np.array([0.2, 0.3, -0.4, 0.1, 0.8, 0.2]))
    T[:3, 3] *= 3.0
    with pytest.raises(UnreachablePose, match="outside the workspace; move the target closer"):
        seed_robot.ik(T)


# ------------------------------------------------------------------------- the CLI

def test_cli_prints_a_warning_as_one_line(capsys) -> None:
    from spraybench.studies.cli import main

    rc = main(["fk", "10", "20", "30", "40", "50", "60"])
    err = capsys.readouterr().err
    assert rc == 0
    assert err.startswith("spraybench: warning: ") and err.count("\n") == 1
    assert "radians" in err


def test_half_angle_rule() -> None:
    """A cone half-angle below π/2 "deg" is plausible only in radians."""
    from spraybench.models.validate import degrees_not_radians

    rng = (0.0, math.pi / 2)
    with pytest.warns(UnitWarning, match=r"--half-angle-deg = 0\.6435 deg .*36\.87 deg"):
        degrees_not_radians(0.6435, "--half-angle-deg", radian_range=rng)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        degrees_not_radians(1.58, "--half-angle-deg", radian_range=rng)  # above π/2
        degrees_not_radians(36.87, "--half-angle-deg", radian_range=rng)


def test_cli_half_angle_in_radians_warns(capsys) -> None:
    from spraybench.studies.cli import main

    rc = main(["coat", "overlap", "--half-angle-deg", "0.6435", "--json"])
    err = capsys.readouterr().err
    assert rc == 0
    assert err.startswith("spraybench: warning: coat overlap --half-angle-deg = 0.6435 deg")
    assert err.count("\n") == 1
