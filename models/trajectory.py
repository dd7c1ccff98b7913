"""Joint-space reference trajectories: the contract between paths, control, OCP and coating.

Anything that produces a joint reference (IK along a space curve, teach-in cubics, an OCP
solution) is a :class:`JointTrajectory`: a duration and a vectorised ``sample(t)`` that returns
positions, velocities and accelerations. Consumers (the computed-torque simulation, the OCP
warm start, the coating model through FK) only use this interface.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from spraybench.models.exceptions import InputError


@runtime_checkable
class JointTrajectory(Protocol):
    """A joint reference q_d(t) on ``[0, duration]``.

    Attributes:
        name: a short identifier (a scenario name such as ``"helix"``).
        duration: length of the trajectory [s].
    """

    @property
    def name(self) -> str:
        """A short identifier (a scenario name such as ``"helix"``)."""
        ...

    @property
    def duration(self) -> float:
        """Length of the trajectory [s]."""
        ...

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at times ``t`` [s] (clipped to ``[0, duration]``).

        Returns:
            ``(q, qd, qdd)``, each (N, 6) [rad, rad/s, rad/s^2].
        """
        ...


def _check_samples(t: np.ndarray, *arrays: np.ndarray) -> None:
    if t.ndim != 1 or t.size < 2:
        raise InputError("trajectory samples", "need at least two sample times")
    if not np.all(np.diff(t) > 0):
        raise InputError("trajectory samples", "sample times must be strictly increasing")
    for a in arrays:
        if a.shape != (t.size, 6):
            raise InputError("trajectory samples", f"arrays must be ({t.size}, 6), got {a.shape}")


@dataclass(frozen=True)
class SampledTrajectory:
    """A trajectory known at samples, interpolated by quintic Hermite segments.

    Between two samples, each joint is the unique quintic matching position, velocity and
    acceleration at both ends, so the interpolant is C2 and reproduces the samples exactly.

    Attributes:
        name: identifier.
        t: sample times [s], strictly increasing, starting at 0.
        q: positions (N, 6) [rad].
        qd: velocities (N, 6) [rad/s].
        qdd: accelerations (N, 6) [rad/s^2].
        meta: what the producer knows besides the samples, a frozen info object (for a
            trajectory along a path :class:`models.paths.trajectory_info.TrajectoryInfo`), or
            ``None``.
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    meta: Any = field(default=None, compare=False)

    def __post_init__(self) -> None:
        _check_samples(np.asarray(self.t), np.asarray(self.q), np.asarray(self.qd),
                       np.asarray(self.qdd))

    @property
    def duration(self) -> float:
        """Length of the trajectory [s]."""
        return float(self.t[-1] - self.t[0])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate the quintic Hermite interpolant at times ``t`` [s]."""
        ts = np.clip(np.atleast_1d(np.asarray(t, dtype=float)) + self.t[0], self.t[0],
                     self.t[-1])
        k = np.clip(np.searchsorted(self.t, ts, side="right") - 1, 0, len(self.t) - 2)
        h = (self.t[k + 1] - self.t[k])[:, None]
        s = ((ts - self.t[k])[:, None]) / h
        p0, p1 = self.q[k], self.q[k + 1]
        v0, v1 = self.qd[k] * h, self.qd[k + 1] * h
        a0, a1 = self.qdd[k] * h * h, self.qdd[k + 1] * h * h
        s2, s3, s4, s5 = s * s, s ** 3, s ** 4, s ** 5
        # quintic Hermite basis on [0, 1]
        h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
        h1 = s - 6 * s3 + 8 * s4 - 3 * s5
        h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
        h3 = 0.5 * s3 - s4 + 0.5 * s5
        h4 = -4 * s3 + 7 * s4 - 3 * s5
        h5 = 10 * s3 - 15 * s4 + 6 * s5
        q = h0 * p0 + h1 * v0 + h2 * a0 + h3 * a1 + h4 * v1 + h5 * p1
        d0 = -30 * s2 + 60 * s3 - 30 * s4
        d1 = 1 - 18 * s2 + 32 * s3 - 15 * s4
        d2 = s - 4.5 * s2 + 6 * s3 - 2.5 * s4
        d3 = 1.5 * s2 - 4 * s3 + 2.5 * s4
        d4 = -12 * s2 + 28 * s3 - 15 * s4
        d5 = 30 * s2 - 60 * s3 + 30 * s4
        qd = (d0 * p0 + d1 * v0 + d2 * a0 + d3 * a1 + d4 * v1 + d5 * p1) / h
        e0 = -60 * s + 180 * s2 - 120 * s3
        e1 = -36 * s + 96 * s2 - 60 * s3
        e2 = 1 - 9 * s + 18 * s2 - 10 * s3
        e3 = 3 * s - 12 * s2 + 10 * s3
        e4 = -24 * s + 84 * s2 - 60 * s3
        e5 = 60 * s - 180 * s2 + 120 * s3
        qdd = (e0 * p0 + e1 * v0 + e2 * a0 + e3 * a1 + e4 * v1 + e5 * p1) / (h * h)
        return q, qd, qdd


@dataclass(frozen=True)
class PolynomialTrajectory:
    """q_d(t) = Σ_k c_k t^k per joint (tests and analytic cases).

    Attributes:
        name: identifier.
        coeffs: (K, 6) coefficients, row k multiplies t^k.
        duration: length [s].
    """

    name: str
    coeffs: np.ndarray
    duration: float

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate the polynomials and their first two derivatives."""
        ts = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.duration)[:, None]
        c = np.asarray(self.coeffs, dtype=float)
        K = c.shape[0]
        q = sum(c[k] * ts ** k for k in range(K))
        qd = sum(k * c[k] * ts ** (k - 1) for k in range(1, K)) if K > 1 else 0 * q
        qdd = sum(k * (k - 1) * c[k] * ts ** (k - 2) for k in range(2, K)) if K > 2 else 0 * q
        return q, qd + 0 * q, qdd + 0 * q
