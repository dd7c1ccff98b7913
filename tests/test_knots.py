"""Knot files and time scaling: the CSV format, every bad-file case, chord length, (5.15–5.16)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paths.knots import (
    KNOT_HEADER,
    KnotSet,
    chord_parameter,
    knot_times,
    knots_csv_text,
    parse_knots,
    read_knots,
    write_knots,
)
from spraybench.models.paths.path_trajectory import SEED_BRANCH
from spraybench.models.paths.teach import TeachOptions, knot_joint_angles

HEADER = ",".join(KNOT_HEADER)
GOOD_ROWS = [
    "1.0,1.5,0.6,-1,0,0,0,0.866,-0.5",
    "0.9,1.5,0.6,-1,0,0,0,0.866,-0.5",
    "0.8,1.5,0.6,-1,0,0,0,0.866,-0.5",
]


def csv(*rows: str, header: str = HEADER) -> str:
    return "\n".join([header, *rows]) + "\n"


def test_round_trip(tmp_path) -> None:
    k = parse_knots(csv(*GOOD_ROWS), "good.csv")
    assert len(k) == 3 and k.name == "good" and k.lines == (2, 3, 4)
    # the seed's three-digit frame is accepted and made exactly orthonormal
    np.testing.assert_allclose(np.linalg.norm(k.normals, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(k.normals[0], [0, math.sqrt(3) / 2, -0.5], atol=5e-5)
    np.testing.assert_allclose(k.binormals, np.cross(k.normals, k.tangents))
    path = write_knots(tmp_path / "k.csv", k)
    again = read_knots(path)
    assert path.read_text() == knots_csv_text(again)
    np.testing.assert_allclose(again.points, k.points, atol=1e-12)
    np.testing.assert_allclose(again.normals, k.normals, atol=1e-12)
    assert path.read_text().splitlines()[0] == HEADER


def test_blank_lines_are_skipped() -> None:
    k = parse_knots("\n" + HEADER + "\n\n" + GOOD_ROWS[0] + "\n  \n" + GOOD_ROWS[1] + "\n\n",
                    "b.csv")
    assert len(k) == 2 and k.lines == (4, 6)


BAD = [
    ("", "is empty"),
    (HEADER + "\n", "needs at least 2 knots, got 0"),
    (csv(GOOD_ROWS[0]), "needs at least 2 knots, got 1"),
    (csv(*GOOD_ROWS, header="x,y,z,tx,ty,tz,nx,ny"), "line 1: the header must be exactly"),
    (csv(*GOOD_ROWS, header="X,Y,Z,tx,ty,tz,nx,ny,nz"), "line 1: the header must be exactly"),
    (csv(GOOD_ROWS[0], "0.9,1.5,0.6,-1,0,0,0,0.866"), "row 2 \\(line 3\\): has 8 values"),
    (csv(GOOD_ROWS[0], GOOD_ROWS[1] + ",7"), "row 2 \\(line 3\\): has 10 values"),
    (csv(GOOD_ROWS[0], "0.9,abc,0.6,-1,0,0,0,0.866,-0.5"), "row 2 \\(line 3\\): column y is "
                                                           "not a number: 'abc'"),
    (csv(GOOD_ROWS[0], "0.9,1.5,,-1,0,0,0,0.866,-0.5"), "column z is not a number"),
    (csv(GOOD_ROWS[0], "0.9,1.5,nan,-1,0,0,0,0.866,-0.5"), "column z is not a finite number"),
    (csv(GOOD_ROWS[0], "0.9,1.5,0.6,-1,0,0,0,inf,-0.5"), "column ny is not a finite number"),
    (csv(GOOD_ROWS[0], "0.9,1.5,0.6,-1.01,0,0,0,0.866,-0.5"),
     "row 2 \\(line 3\\): \\(tx,ty,tz\\) is not a unit vector: its length is 1.01"),
    (csv("1,1.5,0.6,-1,0,0,0,0.9,-0.5", GOOD_ROWS[1]),
     "row 1 \\(line 2\\): \\(nx,ny,nz\\) is not a unit vector"),
    (csv(GOOD_ROWS[0], "0.9,1.5,0.6,-0.99875,0.05,0,0,0.866,-0.5"), "not orthogonal: t·n = "
                                                                    "0.0433"),
    (csv(GOOD_ROWS[0], GOOD_ROWS[0]), "row 2 \\(line 3\\): repeats the previous knot \\(chord "
                                      "0 m"),
    (csv(GOOD_ROWS[0], GOOD_ROWS[1], GOOD_ROWS[1]), "row 3 \\(line 4\\): repeats the previous"),
]


@pytest.mark.parametrize(("content", "match"), BAD)
def test_bad_knot_files(tmp_path, content, match) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(content)
    with pytest.raises(InputError, match=match) as exc:
        read_knots(f)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(str(f))


def test_missing_and_unreadable_files(tmp_path) -> None:
    with pytest.raises(InputError, match="knot file not found"):
        read_knots(tmp_path / "none.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputError, match="cannot read"):
        read_knots(tmp_path / "bin.csv")


def _radial_knots(x: np.ndarray) -> KnotSet:
    """Knots along x at y = z = 0 with the gun straight down (see test_path_trajectory)."""
    p = np.stack([x, 0 * x, 0 * x], axis=1)
    return KnotSet("radial", p, np.tile([1.0, 0, 0], (len(x), 1)),
                   np.tile([0, 0, -1.0], (len(x), 1)), "radial.csv", tuple(range(2, 2 + len(x))))


def test_knot_out_of_reach_says_by_how_much(seed_robot) -> None:
    """The wrist of a knot at x is √(x² + 0.3²) − 2.2 m outside the reach (exact geometry)."""
    knots = _radial_knots(np.array([1.0, 1.5, 3.0, 3.1]))
    outside_mm = (math.hypot(3.0, 0.3) - 2.2) * 1000
    with pytest.raises(InputError) as exc:
        knot_joint_angles(seed_robot, knots, TeachOptions(speed=0.5, branch=SEED_BRANCH))
    msg = str(exc.value)
    assert msg.startswith("radial.csv: row 3 (line 4): knot out of reach on branch "
                          "front/elbow-/wrist+")
    assert f"{outside_mm:.1f} mm outside the workspace" in msg
    assert "\n" not in msg


def test_knot_reachable_on_another_branch_gets_a_hint(seed_robot) -> None:
    """The far end of the seed's parabola is out of reach with sin q5 > 0, not with sin q5 < 0."""
    from spraybench.models.paths.geometry.seed_curves import seed_parabola

    path = seed_parabola()
    fr = path.frame(np.array([1.0, path.length]))
    k = KnotSet("p", fr.p, fr.t, fr.n, "p.csv", (2, 3))
    with pytest.raises(InputError, match=r"row 2 \(line 3\): knot out of reach on branch "
                                         r"front/elbow-/wrist\+.*; branch front/elbow\+/"
                                         r"wrist- reaches it"):
        knot_joint_angles(seed_robot, k, TeachOptions(speed=0.5, branch=SEED_BRANCH))


def test_chord_parameter_and_time_normalisation() -> None:
    p = np.array([[0, 0, 0], [3, 4, 0], [3, 4, 12.0]])
    u = chord_parameter(p)  # (5.11)–(5.13)
    np.testing.assert_allclose(u, [0, 5, 17])
    np.testing.assert_allclose(knot_times(u, total_time=3.4), [0, 1.0, 3.4])  # (5.15)
    np.testing.assert_allclose(knot_times(u, speed=2.0), [0, 2.5, 8.5])  # (5.16)
    for kw, match in (({}, "exactly one"), ({"speed": 1.0, "total_time": 2.0}, "exactly one"),
                      ({"speed": 0.0}, "speed"), ({"total_time": -1.0}, "total time"),
                      ({"speed": float("inf")}, "speed")):
        with pytest.raises(InputError, match=match):
            knot_times(u, **kw)


def test_knotset_checks_programmatic_input() -> None:
    p = np.zeros((2, 3))
    t = np.tile([1.0, 0, 0], (2, 1))
    n = np.tile([0, 0, 1.0], (2, 1))
    with pytest.raises(InputError, match="knot 2: repeats"):
        KnotSet("k", p, t, n)
    with pytest.raises(InputError, match="at least 2 knots"):
        KnotSet("k", p[:1], t[:1], n[:1])
    with pytest.raises(InputError, match="shape"):
        KnotSet("k", p + np.array([[0, 0, 0], [1, 0, 0]]), t[:1], n)


# ----------------------------------------------------------------------- spreadsheet files

def test_a_spreadsheet_file_with_a_byte_order_mark_and_crlf_is_read(tmp_path) -> None:
    """A 'CSV UTF-8' file saved by a spreadsheet: a UTF-8 BOM and CRLF line ends."""
    f = tmp_path / "sheet.csv"
    f.write_bytes(b"\xef\xbb\xbf" + csv(*GOOD_ROWS).replace("\n", "\r\n").encode("utf-8"))
    k = read_knots(f)
    plain = parse_knots(csv(*GOOD_ROWS), "plain.csv")
    assert len(k) == 3 and k.lines == (2, 3, 4)
    np.testing.assert_array_equal(k.points, plain.points)
    np.testing.assert_array_equal(k.normals, plain.normals)
    # text already decoded without removing the mark (utf-8, not utf-8-sig) parses too
    assert len(parse_knots("\ufeff" + csv(*GOOD_ROWS), "t.csv")) == 3


@pytest.mark.parametrize(("header", "shown"), [
    ("x,y,z,tx,ty,tz,nx,ny,nz\u200b", r"nz\u200b"),     # a zero-width space after nz
    ("x,y,z,\ufefftx,ty,tz,nx,ny,nz", r"\ufefftx"),    # a mark inside is not the BOM
    ("x,y,z,tx,ty,tz,nx,ny,n\xa0z", r"n\xa0z"),        # a non-breaking space
    ("x,y,z,tx,ty,tz,nx,n\u0443,nz", r"n\u0443"),       # Cyrillic у looks like y
    ("x;y;z;tx;ty;tz;nx;ny;nz", "x;y;z"),                # a semicolon-separated export
    ("x,y,z,tx,ty,tz,nx,ny,\tnz\x00", r"\x00"),
])
def test_a_wrong_header_shows_its_invisible_characters(tmp_path, header, shown) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(csv(*GOOD_ROWS, header=header), encoding="utf-8")
    with pytest.raises(InputError, match="line 1: the header must be exactly") as exc:
        read_knots(f)
    msg = str(exc.value)
    assert "\n" not in msg
    assert shown in msg, msg
    assert msg.isprintable(), repr(msg)


def test_a_utf16_file_is_named_as_such(tmp_path) -> None:
    f = tmp_path / "u16.csv"
    f.write_text(csv(*GOOD_ROWS), encoding="utf-16")
    with pytest.raises(InputError, match=r"cannot read the knot file.*UTF-16.*save it as UTF-8"):
        read_knots(f)
