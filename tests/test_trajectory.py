"""The joint-trajectory contract: the quintic Hermite interpolant, the one joint-motion type,
clipping, and polynomial references."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.trajectory import (
    ClippedTrajectory,
    JointMotion,
    JointTrajectory,
    PolynomialTrajectory,
    SampledTrajectory,
    clipped,
)
from tests.tolerances import KIN_ATOL


def _poly(rng) -> PolynomialTrajectory:
    return PolynomialTrajectory("p", rng.uniform(-1, 1, (6, 6)), 2.0)


def test_hermite_reproduces_quintics_exactly(rng) -> None:
    """A quintic per joint sampled anywhere is reproduced exactly (to round-off)."""
    ref = _poly(rng)
    t = np.sort(np.concatenate([[0.0, 2.0], rng.uniform(0, 2, 9)]))
    q, qd, qdd = ref.sample(t)
    tr = SampledTrajectory("s", t, q, qd, qdd)
    tt = np.linspace(0, 2, 301)
    for a, b in zip(tr.sample(tt), ref.sample(tt), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-10)


def test_hermite_interpolates_samples_and_is_c2(rng) -> None:
    t = np.linspace(0, 1, 8)
    q, qd, qdd = (rng.uniform(-1, 1, (8, 6)) for _ in range(3))
    tr = SampledTrajectory("s", t, q, qd, qdd)
    for a, b in zip(tr.sample(t), (q, qd, qdd), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    def jumps(eps: float) -> np.ndarray:
        left = tr.sample(t[1:-1] - eps)
        right = tr.sample(t[1:-1] + eps)
        return np.array([np.abs(a - b).max() for a, b in zip(left, right, strict=True)])

    # a continuous function's jump across a knot shrinks with the gap; a step would not
    ratio = jumps(1e-5) / jumps(1e-6)
    assert np.all(ratio > 9.0), ratio


def test_protocol_and_clipping(rng) -> None:
    ref = _poly(rng)
    assert isinstance(ref, JointTrajectory)
    q_end = ref.sample(np.array([5.0]))[0]
    np.testing.assert_allclose(q_end, ref.sample(np.array([2.0]))[0])


@pytest.mark.parametrize(("t", "match"), [
    (np.array([0.0]), "at least two"),
    (np.array([0.0, 0.5, 0.5]), "strictly increasing"),
])
def test_bad_samples(t, match) -> None:
    z = np.zeros((t.size, 6))
    with pytest.raises(InputError, match=match):
        SampledTrajectory("bad", t, z, z, z)


def _motion(rng, n: int = 11, t0: float = 0.0) -> JointMotion:
    """A motion with torques and inputs at uneven times from t0."""
    t = t0 + np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 0.2, n - 1))])
    q, qd, qdd, tau, u = (rng.uniform(-1, 1, (n, 6)) for _ in range(5))
    return JointMotion("m", t, q, qd, qdd, tau=tau, u=u)


def test_sampled_trajectory_is_the_joint_motion() -> None:
    assert SampledTrajectory is JointMotion


def test_joint_motion_keeps_its_arrays_and_meets_the_protocol(rng) -> None:
    """The arrays come back as given, and sampling at the samples returns them."""
    m = _motion(rng, t0=0.4)
    assert isinstance(m, JointTrajectory)
    assert m.duration == pytest.approx(m.t[-1] - m.t[0])
    for a, b in zip(m.sample(m.t - m.t[0]), (m.q, m.qd, m.qdd), strict=True):
        np.testing.assert_allclose(a, b, atol=KIN_ATOL)
    np.testing.assert_array_equal(m.peak_torque(), np.abs(m.tau).max(axis=0))
    mask = np.arange(m.t.size) % 2 == 0
    np.testing.assert_array_equal(m.peak_torque(mask), np.abs(m.tau[mask]).max(axis=0))
    assert m.at(m.t[3] + 1e-6) == 3
    # the trapezoid of uᵀu, written out
    L = np.sum(m.u ** 2, axis=1)
    expected = float(np.sum(0.5 * (L[1:] + L[:-1]) * np.diff(m.t)))
    assert m.effort("u") == pytest.approx(expected, rel=1e-14)


def test_clipped_motion_agrees_with_direct_sampling(rng) -> None:
    """Cut at two sample times: the cut motion samples as the whole one, times kept."""
    m = _motion(rng, n=21)
    c = m.clipped(m.t[4], m.t[15])
    np.testing.assert_array_equal(c.t, m.t[4:16])
    np.testing.assert_array_equal(c.tau, m.tau[4:16])
    np.testing.assert_array_equal(c.u, m.u[4:16])
    assert c.t[0] == m.t[4]  # not re-based: the times stay on the motion's axis
    s = np.linspace(0.0, c.duration, 97)
    for a, b in zip(c.sample(s), m.sample(m.t[4] - m.t[0] + s), strict=True):
        np.testing.assert_allclose(a, b, atol=KIN_ATOL)


def test_clipped_trajectory_is_rebased_and_holds_the_end(rng) -> None:
    ref = _poly(rng)
    cut = clipped(ref, 0.5, 1.25)
    assert isinstance(cut, ClippedTrajectory) and isinstance(cut, JointTrajectory)
    assert cut.name == ref.name and cut.duration == pytest.approx(0.75)
    s = np.linspace(0.0, 0.75, 31)
    for a, b in zip(cut.sample(s), ref.sample(0.5 + s), strict=True):
        np.testing.assert_allclose(a, b, atol=KIN_ATOL)
    for a, b in zip(cut.sample(np.array([3.0])), ref.sample(np.array([1.25])), strict=True):
        np.testing.assert_allclose(a, b, atol=KIN_ATOL)
    assert not hasattr(cut, "meta")


def test_joint_motion_rejects_bad_shapes_and_missing_signals(rng) -> None:
    m = _motion(rng)
    n = m.t.size
    with pytest.raises(InputError, match=r"\(11, 6\)"):
        JointMotion("bad", m.t, m.q[:, :5], m.qd, m.qdd)
    with pytest.raises(InputError, match=r"\(11, 6\)"):
        JointMotion("bad", m.t, m.q, m.qd, m.qdd, tau=np.zeros((n - 1, 6)))
    with pytest.raises(InputError, match=r"\(11, 6\)"):
        JointMotion("bad", m.t, m.q, m.qd, m.qdd, u=np.zeros(n))
    bare = JointMotion("bare", m.t, m.q, m.qd, m.qdd)
    with pytest.raises(InputError, match="no tau"):
        bare.peak_torque()
    with pytest.raises(InputError, match="no u"):
        bare.effort("u")
    with pytest.raises(InputError, match="'u' or 'tau'"):
        m.effort("qdd")
    with pytest.raises(InputError, match="fewer than two"):
        m.clipped(m.t[2] + 1e-9, m.t[3] - 1e-9)
    with pytest.raises(InputError, match="t0 < t1"):
        m.clipped(1.0, 1.0)
    with pytest.raises(InputError, match="t0 < t1"):
        clipped(_poly(rng), 1.0, 0.5)
