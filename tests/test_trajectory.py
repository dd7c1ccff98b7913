"""The joint-trajectory contract: the quintic Hermite interpolant and polynomial references."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.trajectory import JointTrajectory, PolynomialTrajectory, SampledTrajectory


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
