"""Teach-in: the trajectory passes through its knots, is C2, converges, and keeps its branch."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError, UnreachablePose, WristSingularity
from spraybench.models.paths.knots import KnotSet
from spraybench.models.paths.scenarios import scenario_knots
from spraybench.models.paths.seed_curves import seed_helix, seed_parabola
from spraybench.models.paths.teach import TeachOptions, chord_samples, teach_trajectory
from spraybench.models.robot.ik import Branch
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
