"""Actuator limits of the robot file (max_speed_deg_s, max_torque_Nm): parse, URDF, Limits,
the OCPs' rows, the closed loop's metrics and the teach/path check."""

from __future__ import annotations

import math
import re
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from spraybench.models.exceptions import InputError, LimitWarning, RobotFileError
from spraybench.models.robot.limits import Limits, check_motion_limits
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import (
    parse_robot,
    read_robot_file,
    robot_to_toml,
    seed_robot_path,
)
from spraybench.models.robot.urdf import URDF_NO_EFFORT_LIMIT, URDF_NO_VELOCITY_LIMIT
from spraybench.models.trajectory import PolynomialTrajectory
from spraybench.ocp.control.simulate import SimConfig, simulate
from spraybench.ocp.robot.forms import build_stage_model
from spraybench.ocp.robot.transfer import (
    TRANSFER_RATE_LIMIT,
    TransferConfig,
    default_reference,
    transfer_problem,
)
from spraybench.studies.cli import main

SPEED_DEG_S = 180.0
#: Torque limits of joints 1-3 [N m] (above what the seed robot's moderate motions need);
#: joints 4-6 have none.
TORQUE_NM = (1000.0, 1000.0, 1000.0)


def _with_limits(text: str, speeds: list[float | None], torques: list[float | None]) -> str:
    """The robot file ``text`` with the given limits appended to each [[link]]."""
    head, *links = text.split("[[link]]")
    out = head
    for body, s, tq in zip(links, speeds, torques, strict=True):
        extra = (f"max_speed_deg_s = {s!r}\n" if s is not None else "") + (
            f"max_torque_Nm = {tq!r}\n" if tq is not None else "")
        out += "[[link]]" + body.rstrip("\n") + "\n" + extra + "\n"
    return out


@pytest.fixture(scope="module")
def limited_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The seed robot with 180 deg/s on every joint and 1000 N m on joints 1-3."""
    path = tmp_path_factory.mktemp("limited") / "limited.toml"
    path.write_text(_with_limits(seed_robot_path().read_text(), [SPEED_DEG_S] * 6,
                                 [*TORQUE_NM, None, None, None]))
    return path


@pytest.fixture(scope="module")
def limited_robot(limited_file: Path) -> Robot:
    return load_robot(limited_file)


def _seed_data() -> dict:
    return tomllib.loads(seed_robot_path().read_text())


# ------------------------------------------------------------------------- robot file
def test_parse_gives_si_units_and_round_trips(limited_file: Path) -> None:
    params = read_robot_file(limited_file)
    assert params.rate_limits == pytest.approx(np.full(6, math.radians(SPEED_DEG_S)))
    assert params.torque_limits[:3] == pytest.approx(TORQUE_NM)
    assert np.all(np.isinf(params.torque_limits[3:]))
    again = parse_robot(tomllib.loads(robot_to_toml(params)))
    assert again.links == params.links


def test_seed_robot_has_no_actuator_limits() -> None:
    params = read_robot_file(None)
    assert params.rate_limits is None and params.torque_limits is None


# (field, value, message)
BAD_LIMITS = [
    ("max_speed_deg_s", 0.0, "must be > 0 deg/s, got 0"),
    ("max_speed_deg_s", -90.0, "must be > 0 deg/s, got -90"),
    ("max_speed_deg_s", math.inf, "must be finite, got inf"),
    ("max_speed_deg_s", math.nan, "must be finite, got nan"),
    ("max_speed_deg_s", "fast", "must be a number, got str 'fast'"),
    ("max_torque_Nm", 0, "must be > 0 N m, got 0"),
    ("max_torque_Nm", -1.5, "must be > 0 N m, got -1.5"),
    ("max_torque_Nm", -math.inf, "must be finite, got -inf"),
    ("max_torque_Nm", True, "must be a number, got bool True"),
    ("max_torque_Nm", [100.0], "must be a number, got list [100.0]"),
]


@pytest.mark.parametrize(("field", "value", "message"), BAD_LIMITS)
def test_bad_actuator_limit_is_one_line_naming_file_and_field(field, value, message) -> None:
    data = _seed_data()
    data["link"][2][field] = value
    with pytest.raises(RobotFileError) as info:
        parse_robot(data, Path("my.toml"))
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"my.toml: link[3].{field}: {message}"), text


def test_a_misspelt_limit_is_an_unknown_field_naming_the_optional_ones() -> None:
    data = _seed_data()
    data["link"][0]["max_speed_rad_s"] = 3.0
    with pytest.raises(RobotFileError, match=r"link\[1\]\.max_speed_rad_s: unknown field; "
                                             r"allowed fields are .*max_speed_deg_s, "
                                             r"max_torque_Nm"):
        parse_robot(data)


# ------------------------------------------------------------------------- URDF
def test_urdf_exports_the_limits_and_placeholders_where_absent(limited_robot: Robot) -> None:
    root = ET.fromstring(limited_robot.to_urdf())
    for i in range(1, 7):
        lim = root.find(f"joint[@name='joint{i}']/limit")
        assert lim is not None
        assert float(lim.get("velocity")) == pytest.approx(math.radians(SPEED_DEG_S), rel=1e-15)
        if i <= 3:
            assert float(lim.get("effort")) == TORQUE_NM[i - 1]
        else:
            assert lim.get("effort") == URDF_NO_EFFORT_LIMIT


def test_urdf_of_the_seed_robot_keeps_the_placeholders(seed_robot: Robot) -> None:
    root = ET.fromstring(seed_robot.to_urdf())
    lims = root.findall("joint[@type='revolute']/limit")
    assert len(lims) == 6
    assert {(x.get("effort"), x.get("velocity")) for x in lims} == {
        (URDF_NO_EFFORT_LIMIT, URDF_NO_VELOCITY_LIMIT)}


# ------------------------------------------------------------------------- Limits
def test_limits_from_robot_take_the_file_limits(limited_robot: Robot, seed_robot: Robot
                                                ) -> None:
    lim = Limits.from_robot(limited_robot)
    assert lim.rate == pytest.approx(np.full(6, math.radians(SPEED_DEG_S)))
    assert lim.torque[:3] == pytest.approx(TORQUE_NM) and np.all(np.isinf(lim.torque[3:]))
    # a problem's own limits tighten the file's, never loosen them
    mine = Limits.from_robot(limited_robot, torque=np.full(6, 500.0), rate=np.full(6, 10.0))
    assert mine.torque == pytest.approx([500.0] * 6)
    assert mine.rate == pytest.approx(np.full(6, math.radians(SPEED_DEG_S)))
    # a robot file without them: as before
    plain = Limits.from_robot(seed_robot)
    assert plain.rate is None and plain.torque is None
    with pytest.raises(InputError, match=r"Limits\.rate"):
        Limits.from_robot(limited_robot, rate=np.ones(5))


def test_check_motion_names_joint_time_value_and_limit() -> None:
    lim = Limits(rate=np.full(6, 2.0), torque=np.array([10.0] * 5 + [math.inf]))
    t = np.linspace(0.0, 1.0, 11)
    qd = np.zeros((11, 6))
    qd[7, 2] = -3.0  # joint 3 at t = 0.7 s
    tau = np.zeros((11, 6))
    tau[4, 0] = 12.0  # joint 1 at t = 0.4 s
    tau[:, 5] = 1e9  # no limit on joint 6
    found = lim.check_motion(t, np.zeros((11, 6)), qd, tau)
    assert [(v.name, v.joint, v.time, v.value, v.limit) for v in found] == [
        ("rate limit", 3, pytest.approx(0.7), -3.0, 2.0),
        ("torque limit", 1, pytest.approx(0.4), 12.0, 10.0)]
    assert found[0].message() == ("joint 3 exceeds its rate limit at t = 0.7 s: |qd3| = 3 "
                                  "rad/s > 2 rad/s (1.5x)")
    on_the_limit = lim.check_motion(t, np.zeros((11, 6)), np.full((11, 6), 2.0))
    assert on_the_limit == []


def test_check_motion_limits_warns_or_raises(limited_robot: Robot) -> None:
    t = np.linspace(0.0, 1.0, 5)
    q = np.tile([0.3, 0.8, -1.2, 0.4, 1.0, 0.2], (5, 1))
    qd = np.zeros((5, 6))
    qd[2, 4] = 4.0  # joint 5 over pi rad/s at t = 0.5 s
    with pytest.warns(LimitWarning, match=r"^teach: joint 5 exceeds its rate limit at "
                                          r"t = 0.5 s: \|qd5\| = 4 rad/s > 3.14159 rad/s"):
        check_motion_limits(limited_robot, t, q, qd, np.zeros((5, 6)), where="teach")
    with pytest.raises(InputError, match=r"^teach: joint 5 exceeds its rate limit"):
        check_motion_limits(limited_robot, t, q, qd, np.zeros((5, 6)), strict=True,
                            where="teach")


# ------------------------------------------------------------------------- OCPs
def test_transfer_problem_takes_the_file_limits_as_rows(limited_robot: Robot,
                                                        seed_robot: Robot) -> None:
    ref = default_reference()
    problem = transfer_problem(limited_robot, ref, TransferConfig())
    assert problem.limits.rate == pytest.approx(np.full(6, math.radians(SPEED_DEG_S)))
    assert problem.limits.torque[:3] == pytest.approx(TORQUE_NM)
    rows = {pc.name: pc for pc in build_stage_model(problem).path}
    assert rows["rate limit"].upper == pytest.approx(np.full(6, math.radians(SPEED_DEG_S)))
    assert rows["torque limit"].labels == ("joint 1", "joint 2", "joint 3")
    assert rows["torque limit"].upper == pytest.approx(TORQUE_NM)
    # explicit limits are kept (tightened to the file's); the seed robot is unchanged
    mine = transfer_problem(limited_robot, ref, TransferConfig(rate_limits=np.full(6, 1.0)))
    assert mine.limits.rate == pytest.approx(np.ones(6))
    plain = transfer_problem(seed_robot, ref, TransferConfig())
    assert plain.limits.rate == pytest.approx(np.full(6, TRANSFER_RATE_LIMIT))
    assert plain.limits.torque is None
    assert "torque limit" not in {pc.name for pc in build_stage_model(plain).path}


# ------------------------------------------------------------------------- closed loop
@pytest.fixture(scope="module")
def short_cubic() -> PolynomialTrajectory:
    """The first 0.2 s of the transfer's quintic reference."""
    return PolynomialTrajectory("short", default_reference().coeffs, 0.2)


def test_closed_loop_metrics_report_the_ratios(limited_robot: Robot, seed_robot: Robot,
                                               short_cubic: PolynomialTrajectory) -> None:
    cfg = SimConfig(horizon_s=0.05, rate_hz=500.0, codegen=False, start_at_rest=False)
    res = simulate(limited_robot, short_cubic, cfg)
    m = res.metrics()
    rate = math.radians(SPEED_DEG_S)
    assert m["max_rate_ratio"] == pytest.approx(float(np.abs(res.qd).max()) / rate, rel=1e-12)
    torque = np.array([*TORQUE_NM, math.inf, math.inf, math.inf])
    assert m["max_torque_ratio"] == pytest.approx(float((np.abs(res.tau) / torque).max()),
                                                  rel=1e-12)
    assert 0.0 < m["max_torque_ratio"] < 1.0
    plain = simulate(seed_robot, short_cubic, cfg).metrics()
    assert "max_rate_ratio" not in plain and "max_torque_ratio" not in plain
    assert set(plain) < set(m)


def test_closed_loop_saturates_at_the_file_torque_limits(
        tmp_path: Path, short_cubic: PolynomialTrajectory) -> None:
    tight = tmp_path / "tight.toml"
    tight.write_text(_with_limits(seed_robot_path().read_text(), [None] * 6,
                                  [None, 5.0, None, None, None, None]))
    robot = load_robot(tight)
    cfg = SimConfig(horizon_s=0.05, rate_hz=500.0, codegen=False)
    res = simulate(robot, short_cubic, cfg)
    assert np.abs(res.tau[:, 1]).max() == pytest.approx(5.0, rel=1e-12)
    assert res.metrics()["max_torque_ratio"] == pytest.approx(1.0, rel=1e-12)
    assert "max_rate_ratio" not in res.metrics()


# ------------------------------------------------------------------------- CLI
def _run(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        rc = main(list(argv))
    except SystemExit as e:
        rc = int(e.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


def test_teach_too_fast_warns_naming_joint_and_value(capsys, limited_file: Path) -> None:
    rc, out, err = _run(capsys, "teach", "--robot", str(limited_file), "--knots",
                        "teach-helix", "--speed", "1000")
    assert rc == 0 and out
    lines = err.strip().splitlines()
    rate = [ln for ln in lines if "rate limit" in ln]
    assert rate and all(ln.startswith("spraybench: warning: teach: joint ") for ln in lines)
    hit = re.search(r"joint (\d) exceeds its rate limit at t = \S+ s: \|qd\d\| = (\S+) rad/s "
                    r"> 3.14159 rad/s", rate[0])
    assert hit and float(hit.group(2)) > 100.0
    assert any("torque limit" in ln for ln in lines)


def test_teach_at_a_sane_speed_and_the_seed_robot_do_not_warn(capsys, limited_file: Path
                                                                ) -> None:
    rc, _, err = _run(capsys, "teach", "--robot", str(limited_file), "--knots",
                      "teach-helix", "--speed", "0.1")
    assert rc == 0 and err == ""
    rc, _, err = _run(capsys, "teach", "--knots", "teach-helix", "--speed", "1000")
    assert rc == 0 and err == ""


def test_strict_limits_fail_with_exit_2_and_write_nothing(capsys, tmp_path: Path,
                                                          limited_file: Path) -> None:
    out_dir = tmp_path / "out"
    rc, out, err = _run(capsys, "teach", "--robot", str(limited_file), "--knots",
                        "teach-helix", "--speed", "1000", "--strict-limits", "--out",
                        str(out_dir))
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert re.match(r"spraybench: error: teach: joint \d exceeds its rate limit at t = \S+ s: "
                    r"\|qd\d\| = \S+ rad/s > 3.14159 rad/s", err), err
    assert not (out_dir / "trajectory.csv").exists()
    rc, _, err = _run(capsys, "path", "helix", "--robot", str(limited_file), "--speed", "50",
                      "--strict-limits")
    assert rc == 2 and re.match(r"spraybench: error: path helix: joint \d exceeds its", err)
    rc, _, err = _run(capsys, "path", "helix", "--robot", str(limited_file), "--strict-limits")
    assert rc == 0 and err == ""
