"""Teach-in: the trajectory passes through its knots, is C2, converges, and keeps its branch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError, UnreachablePose, WristSingularity
from spraybench.models.parts.plate import PLATE_CENTER, RectangularPlate
from spraybench.models.paths.branch_choice import BRANCH_RULE
from spraybench.models.paths.geometry.plate_raster import raster_knots, raster_path
from spraybench.models.paths.geometry.seed_curves import seed_helix, seed_parabola
from spraybench.models.paths.knots import KnotSet
from spraybench.models.paths.path_trajectory import SEED_BRANCH
from spraybench.models.paths.scenarios import scenario_knots
from spraybench.models.paths.teach import (
    DEFAULT_CHORD_CHECKS,
    TeachOptions,
    chord_samples,
    teach_info,
    teach_trajectory,
)
from spraybench.models.robot.ik import ALL_BRANCHES, Branch, wrist_pose_from_paint_point
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointTrajectory
from tests.tolerances import POSE_ATOL


@pytest.fixture(scope="module")
def taught(seed_robot):
    return {(name, scheme): teach_trajectory(seed_robot, scenario_knots(name),
                                             TeachOptions(speed=0.5, scheme=scheme))
            for name in ("teach-helix", "teach-plate") for scheme in ("overlapped", "spline")}


@pytest.mark.parametrize("scheme", ["overlapped", "spline"])
@pytest.mark.parametrize("name", ["teach-helix", "teach-plate"])
def test_passes_through_its_knots(seed_robot, taught, name, scheme) -> None:
    """FK at the knot times gives the knot's surface point and tool frame."""
    tr = taught[(name, scheme)]
    q = tr.sample(tr.knot_times)[0]
    np.testing.assert_allclose(q, tr.knot_q, atol=1e-12)
    T = seed_robot.fk(q)
    k = tr.knots
    np.testing.assert_allclose(T[:, :3, 3] + tr.lever * T[:, :3, 2], k.points, atol=POSE_ATOL)
    np.testing.assert_allclose(T[:, :3, 0], k.tangents, atol=POSE_ATOL)
    np.testing.assert_allclose(T[:, :3, 2], k.normals, atol=POSE_ATOL)
    # the sampled form too, exactly at the knots
    st = tr.sampled(seed_robot)
    assert np.all(np.isin(tr.knot_times, st.t))
    np.testing.assert_allclose(st.sample(tr.knot_times)[0], tr.knot_q, atol=1e-12)


def test_knot_times_follow_the_chord_length(taught) -> None:
    tr = taught[("teach-helix", "overlapped")]
    chords = np.linalg.norm(np.diff(tr.knots.points, axis=0), axis=1)
    np.testing.assert_allclose(np.diff(tr.knot_times), chords / 0.5, atol=1e-12)  # (5.15–5.16)
    assert tr.path_length == pytest.approx(chords.sum(), rel=1e-14)


def test_total_time_option(seed_robot) -> None:
    k = scenario_knots("teach-helix")
    a = teach_trajectory(seed_robot, k, TeachOptions(total_time=4.0))
    assert a.duration == 4.0
    np.testing.assert_allclose(a.knot_times, 4.0 * a.chord / a.chord[-1], atol=1e-14)


@pytest.mark.parametrize("scheme", ["overlapped", "spline"])
@pytest.mark.parametrize("name", ["teach-helix", "teach-plate"])
def test_continuity_by_halving_dt(taught, name, scheme) -> None:
    """Per-sample changes of velocity and acceleration halve with the step: no jumps."""
    tr = taught[(name, scheme)]
    changes = []
    for dt in (2e-4, 1e-4):
        t = tr.time_grid(dt)
        _, qd, qdd = tr.sample(t)
        changes.append([np.abs(np.diff(qd, axis=0)).max(), np.abs(np.diff(qdd, axis=0)).max()])
    ratio = np.array(changes[0]) / np.array(changes[1])
    assert np.all((ratio > 1.8) & (ratio < 2.2)), ratio
    jj = tr.junction_jumps()
    assert jj["position"] < 1e-12 and jj["velocity"] < 1e-12 and jj["acceleration"] < 1e-10


def test_sampled_trajectory_is_the_contract(seed_robot, taught) -> None:
    """Exact at its samples; between them the quintic Hermite interpolant of the exact C3
    function converges at O(dt⁴) (its fourth derivative jumps at the knots)."""
    tr = taught[("teach-plate", "overlapped")]
    st = tr.sampled(seed_robot, dt=0.01)
    assert isinstance(st, JointTrajectory) and isinstance(tr, JointTrajectory)
    np.testing.assert_allclose(st.qd, tr.sample(st.t)[1], atol=1e-14)
    np.testing.assert_allclose(st.qdd, tr.sample(st.t)[2], atol=1e-12)
    t = np.linspace(0, tr.duration, 7777)
    exact = tr.sample(t)[0]
    errs = [np.abs(tr.sampled(seed_robot, dt=dt).sample(t)[0] - exact).max()
            for dt in (0.01, 0.005)]
    assert errs[0] / errs[1] > 10.0, errs
    m = st.meta
    assert m.path_length_m == pytest.approx(1.8, abs=1e-9)
    assert len(m.knot_times_s) == 44
    assert set(m.max_junction_jump) == {"position", "velocity", "acceleration", "jerk"}


@pytest.mark.parametrize("scheme", ["overlapped", "spline"])
def test_path_deviation_converges(seed_robot, scheme) -> None:
    """Uniform knots on the helix, twice as dense: the spot's distance from the helix drops
    more than 8 times (order > 3; measured 10.7 from 17 to 33 knots, and 12.7 from 33 to 65,
    on the way to the order 4 of chord-length cubic interpolation)."""
    from spraybench.models.robot.spot import spot_kinematics
    from spraybench.studies.paths.study import nearest_on_polyline

    path = seed_helix()
    s_dense = np.linspace(0, path.length, 40001)
    dense = path.frame(s_dense).p
    devs = []
    for n in (17, 33):
        fr = path.frame(np.linspace(0, path.length, n))
        tr = teach_trajectory(seed_robot, KnotSet(f"h{n}", fr.p, fr.t, fr.n),
                              TeachOptions(speed=0.5, scheme=scheme))
        q, qd, _ = tr.sample(np.linspace(0, tr.duration, 4001))
        p, _, _ = spot_kinematics(seed_robot, q, qd, tr.lever)
        devs.append(nearest_on_polyline(p, dense, s_dense)[0].max())
    assert devs[0] / devs[1] > 8.0, devs


def test_branch_and_chord_checks(seed_robot) -> None:
    """Knots on the seed's parabola either side of its wrist singularity: each knot is fine on
    the wrist- branch, the chord between them is not."""
    path = seed_parabola()
    fr = path.frame(np.array([1.0, 1.45]))
    k = KnotSet("p", fr.p, fr.t, fr.n, "p.csv", (2, 3))
    opt = TeachOptions(speed=0.5, branch=Branch(0, -1, -1))
    with pytest.raises((WristSingularity, UnreachablePose)) as exc:
        teach_trajectory(seed_robot, k, opt)
    assert "p.csv" in str(exc.value) and ("chord between knots 1 and 2" in str(exc.value)
                                          or "interpolated trajectory" in str(exc.value))


def test_chord_samples_include_the_knots() -> None:
    k = scenario_knots("teach-helix")
    p, t, n = chord_samples(k, 4)
    np.testing.assert_allclose(p[::4], k.points, atol=1e-15)
    np.testing.assert_allclose(n[::4], k.normals, atol=1e-15)
    np.testing.assert_allclose(np.sum(t * n, axis=1), 0, atol=1e-15)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({}, "exactly one"), ({"speed": 1.0, "total_time": 1.0}, "exactly one"),
    ({"speed": -1.0}, "speed"), ({"speed": 1.0, "scheme": "bezier"}, "scheme"),
    ({"speed": 1.0, "dt": 0.0}, "dt"), ({"speed": 1.0, "chord_checks": 0}, "chord_checks"),
    ({"speed": 1.0, "standoff": -1.0}, "standoff"),
])
def test_bad_options(kwargs, match) -> None:
    with pytest.raises(InputError, match=match):
        TeachOptions(**kwargs)


# ---- the IK branch: "auto" by default (issue 12, item 7)

def tilted_raster_knots() -> KnotSet:
    """A two-pass raster on a 50 × 30 cm plate tilted 20° from the horizontal, facing up and
    towards the robot, taught with the stroke tangent +î: joint 6 sits near ±180° on the
    wrist+ front branches, so the seed's branch front/elbow-/wrist+ cannot stay in its limits."""
    a = math.radians(20.0)
    plate = RectangularPlate.from_center(PLATE_CENTER, (-1.0, 0.0, 0.0),
                                         (0.0, -math.cos(a), -math.sin(a)), (0.5, 0.3), "tilted")
    return raster_knots(raster_path(plate, 2, name="tilted"))


def _brute_force_scores(robot, knots, branch, m=DEFAULT_CHORD_CHECKS):
    """(min(|sin q5|, |sin q3|), Σ|Δq|) along the chords, straight from the closed-form IK."""
    p, t, n = chord_samples(knots, m)
    lever = robot.params.tool.standoff + robot.params.tool.length
    T = wrist_pose_from_paint_point(robot.params, p, t, n)
    assert np.allclose(T[:, :3, 3], p - lever * n)
    q = np.unwrap(robot.ik_branch(T, branch)["q"], axis=0)
    margin = np.minimum(np.abs(np.sin(q[:, 4])), np.abs(np.sin(q[:, 2]))).min()
    return float(margin), float(np.abs(np.diff(q, axis=0)).sum())


def test_tilted_raster_succeeds_by_default_and_says_which_branch(seed_robot) -> None:
    knots = tilted_raster_knots()
    tr = teach_trajectory(seed_robot, knots, TeachOptions(speed=0.5))
    sel = tr.selection
    assert sel is not None and sel.rule == BRANCH_RULE
    assert tr.branch == sel.branch == tr.options.branch
    assert [o.branch for o in sel.tried] == list(ALL_BRANCHES)
    seed = next(o for o in sel.tried if o.branch == SEED_BRANCH)
    assert not seed.feasible and "joint 6 cannot stay within its limits" in str(seed.reason)
    summary = sel.summary()
    assert summary["branch"] == sel.branch.label and summary["branch_rule"] == BRANCH_RULE
    assert len(summary["branches_tried"]) == 8
    info = teach_info(tr.sampled(seed_robot))
    assert info.branch == sel.branch.label
    # the chosen branch really is followed: FK at the knots gives the knots
    T = seed_robot.fk(tr.knot_q)
    np.testing.assert_allclose(T[:, :3, 3] + tr.lever * T[:, :3, 2], knots.points,
                               atol=POSE_ATOL)


def test_an_explicit_infeasible_branch_still_fails_with_its_reason(seed_robot) -> None:
    with pytest.raises(InputError, match=r"joint 6 cannot stay within its limits \[-180, 180\] "
                                         r"deg over the knots on branch front/elbow-/wrist\+; "
                                         r"choose another branch"):
        teach_trajectory(seed_robot, tilted_raster_knots(),
                         TeachOptions(speed=0.5, branch=SEED_BRANCH))


def test_no_feasible_branch_lists_each_branch_and_its_reason(seed_robot) -> None:
    """The seed's parabola either side of its wrist singularity: the far knot is out of reach
    with sin q5 > 0, the chord is singular with sin q5 < 0 (one line, every branch named)."""
    path = seed_parabola()
    fr = path.frame(np.array([1.0, path.length]))
    k = KnotSet("p", fr.p, fr.t, fr.n, "p.csv", (2, 3))
    with pytest.raises(InputError) as exc:
        teach_trajectory(seed_robot, k, TeachOptions(speed=0.5))
    msg = str(exc.value)
    assert msg.startswith("p.csv: no IK branch is feasible: ") and "\n" not in msg
    for br in ALL_BRANCHES:
        assert f"{br.label}: " in msg or f"{br.label}, " in msg
        with pytest.raises((InputError, WristSingularity, UnreachablePose)) as one:
            teach_trajectory(seed_robot, k, TeachOptions(speed=0.5, branch=br))
        kind = "knot out of reach" if br.wrist > 0 else "wrist singularity"
        assert kind in str(one.value)
    assert msg.count("knot out of reach") == 4  # the wrist+ branches, by name
    assert "wrist singularity" in msg and "choose it for all knots" not in msg


def test_the_choice_is_the_stated_rule_and_deterministic(seed_robot) -> None:
    """Brute force over the branches: feasible ones by planning each explicitly, their scores
    from the closed-form IK along the chords; then the rule by hand."""
    knots = tilted_raster_knots()
    scores = {}
    for br in ALL_BRANCHES:
        try:
            teach_trajectory(seed_robot, knots, TeachOptions(speed=0.5, branch=br))
        except InputError:
            continue
        scores[br] = _brute_force_scores(seed_robot, knots, br)
    assert len(scores) == 4
    best_margin = max(m for m, _ in scores.values())
    tied = [br for br in ALL_BRANCHES if br in scores and scores[br][0] >= best_margin - 1e-9]
    least = min(scores[br][1] for br in tied)
    expected = next(br for br in tied if scores[br][1] <= least + 1e-9)
    a = teach_trajectory(seed_robot, knots, TeachOptions(speed=0.5)).selection
    b = teach_trajectory(seed_robot, knots, TeachOptions(speed=0.5)).selection
    assert a is not None and b is not None
    assert a.branch == expected and a.summary() == b.summary()
    for o in a.tried:
        assert o.feasible == (o.branch in scores)
        if o.feasible:
            np.testing.assert_allclose((o.min_margin, o.travel_rad), scores[o.branch],
                                       rtol=1e-12)


def test_a_joint_crossing_180_deg_is_shifted_into_limits_that_allow_it(seed_robot) -> None:
    """With joint 6 limited to [0, 360] deg the seed's branch follows the tilted raster: its
    roll crosses ±180° and fits once shifted by 2π."""
    p = seed_robot.params
    links = list(p.links)
    links[5] = dataclasses.replace(links[5], limits=(0.0, 2.0 * math.pi))
    robot = Robot(dataclasses.replace(p, links=tuple(links)))
    tr = teach_trajectory(robot, tilted_raster_knots(), TeachOptions(speed=0.5,
                                                                     branch=SEED_BRANCH))
    q6 = tr.knot_q[:, 5]
    assert q6.min() < math.pi < q6.max() and 0.0 <= q6.min() and q6.max() <= 2.0 * math.pi
