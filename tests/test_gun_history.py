"""Gun-pose histories: validation, trapezoid weights, resampling, robot-frame import."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun_history import GunHistory, concatenate

TOL = {"exact": 1e-12, "unit": 1e-12}


def straight(n: int = 5, *, trigger: np.ndarray | None = None) -> GunHistory:
    t = np.linspace(0.0, 1.0, n)
    p = np.column_stack([t * 0.5, np.zeros(n), np.full(n, 0.2)])
    a = np.tile([0.0, 0.0, -1.0], (n, 1))
    e1 = np.tile([0.0, 1.0, 0.0], (n, 1))
    return GunHistory(times=t, nozzle_positions=p, axes=a, pattern_axes=e1, trigger=trigger)


GOOD = {"times": [0.0, 1.0], "nozzle_positions": [[0, 0, 0.2], [0.1, 0, 0.2]],
        "axes": [[0, 0, -1.0], [0, 0, -1.0]]}


@pytest.mark.parametrize(("change", "match"), [
    ({"times": [0.0]}, "at least 2 samples"),
    ({"times": [1.0, 0.0]}, "go back"),
    ({"times": [0.0, float("nan")]}, "not finite"),
    ({"nozzle_positions": [[0, 0, 0.2]]}, "has 1 samples"),
    ({"nozzle_positions": [[0, 0], [0, 0]]}, r"shape \(M, 3\)"),
    ({"axes": [[0, 0, -2.0], [0, 0, -1.0]]}, "normalise the axes"),
    ({"pattern_axes": [[0, 0, 1.0], [0, 1.0, 0]]}, "not a unit vector ⊥ the gun axis"),
    ({"trigger": [0.5, 1.5]}, r"must lie in \[0, 1\]"),
    ({"trigger": [1.0]}, "has 1 samples"),
])
def test_bad_histories_are_rejected(change: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        GunHistory(**{**GOOD, **change})


def test_history_arrays_are_read_only_copies() -> None:
    src = np.array(GOOD["times"])
    h = GunHistory(times=src, nozzle_positions=GOOD["nozzle_positions"], axes=GOOD["axes"])
    src[0] = 5.0
    assert h.times[0] == 0.0
    with pytest.raises(ValueError):
        h.times[0] = 1.0


def test_time_weights_are_the_trapezoid_rule_with_the_trigger() -> None:
    h = straight(5, trigger=np.array([1.0, 1.0, 0.5, 0.0, 0.0]))
    dt = 0.25
    np.testing.assert_allclose(h.time_weights(), [dt / 2, dt, dt / 2, 0.0, 0.0],
                               atol=TOL["exact"])
    assert straight(5).spray_time() == pytest.approx(1.0, abs=TOL["exact"])


def test_repeated_time_stamp_switches_the_trigger_instantly() -> None:
    on, off = straight(3), straight(3, trigger=np.zeros(3))
    shifted = GunHistory(times=off.times + 1.0, nozzle_positions=off.nozzle_positions,
                         axes=off.axes, pattern_axes=off.pattern_axes, trigger=off.trigger)
    joined = concatenate([on, shifted])
    assert joined.spray_time() == pytest.approx(on.spray_time(), abs=TOL["exact"])


def test_resampling_bounds_the_step_and_keeps_the_motion() -> None:
    n = 4
    t = np.linspace(0.0, 1.0, n)
    ang = np.linspace(-0.6, 0.6, n)
    axes = np.column_stack([np.sin(ang), np.zeros(n), -np.cos(ang)])
    pos = np.column_stack([t * 0.3, np.zeros(n), np.full(n, 0.2)])
    e1 = np.tile([0.0, 1.0, 0.0], (n, 1))
    h = GunHistory(times=t, nozzle_positions=pos, axes=axes, pattern_axes=e1,
                   trigger=np.array([1.0, 1.0, 0.0, 0.0]))
    r = h.resampled(0.005, reach=0.2)
    assert r.max_step(0.2) <= 0.005 + 1e-12
    assert h.max_step(0.2) > 0.05
    np.testing.assert_allclose(np.linalg.norm(r.axes, axis=1), 1.0, atol=TOL["unit"])
    np.testing.assert_allclose(np.einsum("ij,ij->i", r.axes, r.pattern_axes), 0.0,
                               atol=TOL["unit"])
    # Original samples survive; slerp gives a constant angular rate inside an interval.
    for k in range(n):
        i = int(np.argmin(np.abs(r.times - t[k])))
        np.testing.assert_allclose(r.nozzle_positions[i], pos[k], atol=TOL["exact"])
        np.testing.assert_allclose(r.axes[i], axes[k], atol=TOL["exact"])
    seg = (r.times >= t[0]) & (r.times <= t[1])
    theta = np.arctan2(r.axes[seg, 0], -r.axes[seg, 2])
    np.testing.assert_allclose(np.diff(theta), np.diff(theta)[0], atol=1e-12)
    # The trapezoid integral of the (piecewise-linear) trigger is unchanged.
    assert r.spray_time() == pytest.approx(h.spray_time(), abs=TOL["exact"])


def test_resampling_rejects_a_bad_step() -> None:
    with pytest.raises(InputError, match="max_step must be > 0"):
        straight().resampled(0.0, reach=0.2)


def test_from_nozzle_frames_reads_position_axis_and_pattern_column() -> None:
    c, s = math.cos(0.3), math.sin(0.3)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])
    T = np.tile(np.eye(4), (3, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = [[0, 0, 0.2], [0.01, 0, 0.2], [0.02, 0, 0.2]]
    h = GunHistory.from_nozzle_frames(np.array([0.0, 0.1, 0.2]), T, pattern_column=1)
    np.testing.assert_allclose(h.axes, np.tile(R[:, 2], (3, 1)), atol=TOL["exact"])
    np.testing.assert_allclose(np.asarray(h.pattern_axes), np.tile(R[:, 1], (3, 1)),
                               atol=TOL["exact"])
    np.testing.assert_allclose(h.nozzle_positions, T[:, :3, 3], atol=TOL["exact"])
    with pytest.raises(InputError, match=r"\(M, 4, 4\)"):
        GunHistory.from_nozzle_frames(np.array([0.0, 1.0]), np.zeros((2, 3, 4)))
