"""Joint-space reference trajectories: the contract between paths, control, OCP and coating.

Anything that produces a joint reference (IK along a space curve, teach-in cubics, an OCP
solution) is a :class:`JointTrajectory`: a duration and a vectorised ``sample(t)`` that returns
positions, velocities and accelerations. Consumers (the computed-torque simulation, the OCP
warm start, the coating model through FK) only use this interface.

A motion known at samples — a path's IK, an OCP's reconstruction, an MPC run, a simulation's
reference, a painting motion — is one type, :class:`JointMotion` (``t, q, q̇, q̈`` and optional
``τ``, ``u``; :data:`SampledTrajectory` is its older name). The classes that report such a
motion hold a :class:`JointMotion` and add their own extras (solve times, masks, errors).
:func:`clipped` restricts any trajectory to a window and re-bases it; :meth:`JointMotion.clipped`
restricts the samples of a motion and keeps their times.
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


def _check_samples(t: np.ndarray, *arrays: np.ndarray | None) -> None:
    if t.ndim != 1 or t.size < 2:
        raise InputError("trajectory samples", "need at least two sample times")
    if not np.all(np.diff(t) > 0):
        raise InputError("trajectory samples", "sample times must be strictly increasing")
    for a in arrays:
        if a is not None and np.shape(a) != (t.size, 6):
            raise InputError("trajectory samples",
                             f"arrays must be ({t.size}, 6), got {np.shape(a)}")


@dataclass(frozen=True)
class JointMotion:
    """A joint motion known at samples: the one container of ``(t, q, q̇, q̈[, τ][, u])``.

    Between two samples it is interpolated by quintic Hermite segments (:meth:`sample`): each
    joint is the unique quintic matching position, velocity and acceleration at both ends, so
    the interpolant is C2 and reproduces the samples exactly. It is a
    :class:`JointTrajectory` whose time 0 is the first sample ``t[0]``.

    ``tau`` and ``u`` are keyword-only: ``JointMotion(name, t, q, qd, qdd, tau=..., u=...)``.

    Attributes:
        name: identifier (where the motion comes from).
        t: sample times (n,) [s], strictly increasing, n ≥ 2 (usually starting at 0).
        q: positions (n, 6) [rad].
        qd: velocities (n, 6) [rad/s].
        qdd: accelerations (n, 6) [rad/s^2].
        meta: what the producer knows besides the samples, a frozen info object (for a
            trajectory along a path :class:`models.paths.trajectory_info.TrajectoryInfo`), or
            ``None``; not compared.
        tau: joint torques (n, 6) [N m], or ``None``.
        u: decoupled input q̈ − q̈_d (n, 6) [rad/s^2], or ``None``.

    Raises:
        InputError: fewer than two samples, times not strictly increasing, or an array that
            is not (n, 6).
    """

    name: str
    t: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    qd: np.ndarray = field(repr=False)
    qdd: np.ndarray = field(repr=False)
    meta: Any = field(default=None, compare=False)
    tau: np.ndarray | None = field(default=None, repr=False, kw_only=True)
    u: np.ndarray | None = field(default=None, repr=False, kw_only=True)

    def __post_init__(self) -> None:
        _check_samples(np.asarray(self.t), np.asarray(self.q), np.asarray(self.qd),
                       np.asarray(self.qdd), self.tau, self.u)

    @property
    def duration(self) -> float:
        """Length of the motion, t[-1] − t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def signal(self, name: str) -> np.ndarray:
        """The optional array ``"tau"`` (n, 6) [N m] or ``"u"`` (n, 6) [rad/s²].

        Raises:
            InputError: unknown name, or the motion does not carry it.
        """
        if name not in ("u", "tau"):
            raise InputError("JointMotion.signal", f"must be 'u' or 'tau', got {name!r}")
        v = self.u if name == "u" else self.tau
        if v is None:
            raise InputError("JointMotion.signal", f"motion '{self.name}' has no {name}")
        return v

    def peak_torque(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Max |τ_i| per joint over the samples (or a boolean mask of them) (6,) [N m].

        Raises:
            InputError: if the motion has no torques.
        """
        tau = self.signal("tau")
        return np.abs(tau if mask is None else tau[mask]).max(axis=0)

    def effort(self, signal: str = "u") -> float:
        """∫vᵀv dt of ``signal`` ``"u"`` [rad²/s³] or ``"tau"`` [N²m²s], trapezoid on the samples.

        Raises:
            InputError: unknown signal, or the motion does not carry it.
        """
        v = self.signal(signal)
        return float(np.trapezoid(np.sum(v ** 2, axis=1), self.t))

    def at(self, time: float) -> int:
        """Index of the sample closest to ``time`` [s] (on the axis of ``t``)."""
        return int(np.argmin(np.abs(self.t - time)))

    def clipped(self, t0: float, t1: float) -> JointMotion:
        """The samples with t0 ≤ t ≤ t1 (times on the axis of ``t``), **not re-based**.

        The result keeps the absolute times of the kept samples (its ``t[0]`` is the first
        sample at or after t0), every array restricted the same way and the same ``meta``. As a
        :class:`JointTrajectory` its time 0 is that first sample, and between the kept samples
        :meth:`sample` agrees with this motion's (the same quintic segments). No sample is
        interpolated at t0 or t1: clip at sample times for an exact cut.

        Raises:
            InputError: if t1 ≤ t0 or fewer than two samples lie in [t0, t1].
        """
        if not t1 > t0:
            raise InputError("JointMotion.clipped", f"need t0 < t1, got [{t0:g}, {t1:g}]")
        keep = (self.t >= t0) & (self.t <= t1)
        if np.count_nonzero(keep) < 2:
            raise InputError("JointMotion.clipped",
                             f"fewer than two samples of '{self.name}' in [{t0:g}, {t1:g}] s")
        return JointMotion(self.name, self.t[keep], self.q[keep], self.qd[keep], self.qdd[keep],
                           self.meta, tau=None if self.tau is None else self.tau[keep],
                           u=None if self.u is None else self.u[keep])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate the quintic Hermite interpolant at times ``t`` [s] after ``t[0]``.

        Times outside ``[0, duration]`` are clipped to it.
        """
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


class HoldsMotion:
    """Mixin of a result that holds its :class:`JointMotion` in ``motion``: the arrays by name.

    ``tau`` and ``u`` raise :class:`InputError` if the motion does not carry them.
    """

    motion: JointMotion

    @property
    def name(self) -> str:
        """The motion's name."""
        return self.motion.name

    @property
    def t(self) -> np.ndarray:
        """Sample times (n,) [s]."""
        return self.motion.t

    @property
    def q(self) -> np.ndarray:
        """Positions (n, 6) [rad]."""
        return self.motion.q

    @property
    def qd(self) -> np.ndarray:
        """Rates (n, 6) [rad/s]."""
        return self.motion.qd

    @property
    def qdd(self) -> np.ndarray:
        """Accelerations (n, 6) [rad/s²]."""
        return self.motion.qdd

    @property
    def tau(self) -> np.ndarray:
        """Torques (n, 6) [N m]."""
        return self.motion.signal("tau")

    @property
    def u(self) -> np.ndarray:
        """Decoupled input q̈ − q̈_d (n, 6) [rad/s²]."""
        return self.motion.signal("u")


#: The name the samplers of paths, teach-in and OCPs have always used: a :class:`JointMotion`.
SampledTrajectory = JointMotion


@dataclass(frozen=True)
class ClippedTrajectory:
    """A trajectory restricted to [t0, t1] of another and **re-based**: its time 0 is t0.

    ``sample(s)`` is ``inner.sample(t0 + s)`` with s clipped to ``[0, t1 − t0]``, so sampling
    past the end holds the state at t1 (the simulator runs for ``duration``). It carries no
    ``meta`` (no knot times reach the simulator's shrinking horizon).

    Attributes:
        inner: the trajectory cut.
        t0: start on the inner trajectory's time axis [s].
        t1: end on the inner trajectory's time axis [s].
    """

    inner: JointTrajectory
    t0: float
    t1: float

    def __post_init__(self) -> None:
        if not self.t1 > self.t0:
            raise InputError("clipped", f"need t0 < t1, got [{self.t0:g}, {self.t1:g}]")

    @property
    def name(self) -> str:
        """The inner trajectory's name."""
        return self.inner.name

    @property
    def duration(self) -> float:
        """t1 − t0 [s]."""
        return self.t1 - self.t0

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inner trajectory at t0 + t, t clipped to [0, t1 − t0]."""
        return self.inner.sample(np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
                                 + self.t0)


def clipped(trajectory: JointTrajectory, t0: float, t1: float) -> ClippedTrajectory:
    """``trajectory`` restricted to [t0, t1] and re-based (see :class:`ClippedTrajectory`)."""
    return ClippedTrajectory(trajectory, float(t0), float(t1))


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
