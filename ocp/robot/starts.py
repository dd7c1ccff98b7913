"""The initial guesses of the transfer's multi-start, as motions.

∫τᵀτ is non-convex (gravity): :func:`ocp.robot.transfer.solve_transfer` solves it from the
law, a linear interpolation, gravity compensation and seeded random perturbations of the law.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.problem import N_JOINTS, OCPProblem
from spraybench.ocp.robot.forms import Motion
from spraybench.ocp.robot.law_transfer import law_motion

#: Starts of the ∫τᵀτ multi-start, in order ("random" expands to RANDOM_STARTS seeded ones).
TAU_STARTS: tuple[str, ...] = ("law", "linear", "gravity", "random")
RANDOM_STARTS = 3
#: Standard deviation of the random perturbation amplitudes [rad] and their seed.
RANDOM_AMPLITUDE_RAD = 0.05
RANDOM_SEED = 7


def _perturbed(base: Motion, horizon: float, amplitude: np.ndarray) -> Motion:
    """Base + a·sin²(πt/T) on q (with consistent q̇, q̈): same boundary states."""
    def motion(t: np.ndarray) -> dict[str, np.ndarray]:
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        mo = dict(base(ts))
        w = math.pi / horizon
        s2 = np.sin(w * ts) ** 2
        ds = w * np.sin(2 * w * ts)
        dds = 2 * w * w * np.cos(2 * w * ts)
        mo["q"] = mo["q"] + s2[:, None] * amplitude
        mo["qd"] = mo["qd"] + ds[:, None] * amplitude
        mo["qdd"] = mo["qdd"] + dds[:, None] * amplitude
        mo["u"] = mo["u"] + dds[:, None] * amplitude
        return mo
    return motion


def start_motions(problem: OCPProblem, kinds: Sequence[str] = TAU_STARTS, *,
                  seed: int = RANDOM_SEED, n_random: int = RANDOM_STARTS,
                  amplitude_rad: float = RANDOM_AMPLITUDE_RAD) -> dict[str, Motion]:
    """The initial guesses of a multi-start, as motions.

    - ``"law"``: the law's closed loop;
    - ``"linear"``: q and q̇ interpolated linearly between the boundary states (inconsistent
      with the dynamics on purpose), q̈ the mean acceleration, τ = RNEA;
    - ``"gravity"``: the arm held at rest at q(0) by τ = g(q(0)) (gravity compensation);
    - ``"random"``: ``n_random`` perturbations law + a·sin²(πt/T), a ~ N(0, amplitude²) per
      joint from ``numpy.random.default_rng(seed)`` (same boundary states).

    Returns:
        ``{name: motion}`` (random ones named ``random-1``…).
    """
    robot, f_tool, T = problem.robot, problem.tool_force(), problem.horizon
    law = law_motion(problem)
    qT = problem.terminal.q if problem.terminal is not None else problem.initial.q
    qdT = problem.terminal.qd if problem.terminal is not None else problem.initial.qd
    q0, qd0 = problem.initial.q, problem.initial.qd

    def linear(t: np.ndarray) -> dict[str, np.ndarray]:
        s = (np.atleast_1d(np.asarray(t, dtype=float)) / T)[:, None]
        q = (1 - s) * q0 + s * qT
        qd = (1 - s) * qd0 + s * qdT
        qdd = np.broadcast_to((qdT - qd0) / T, q.shape).copy()
        _, _, qddr = problem.reference_samples(t)
        return {"q": q, "qd": qd, "qdd": qdd, "tau": robot.rnea(q, qd, qdd, f_tool),
                "u": qdd - qddr}

    def gravity(t: np.ndarray) -> dict[str, np.ndarray]:
        n = np.atleast_1d(np.asarray(t, dtype=float)).size
        q = np.tile(q0, (n, 1))
        z = np.zeros_like(q)
        _, _, qddr = problem.reference_samples(t)
        return {"q": q, "qd": z, "qdd": z.copy(), "tau": robot.rnea(q, z, z, f_tool),
                "u": -qddr}

    out: dict[str, Motion] = {}
    rng = np.random.default_rng(seed)
    for kind in kinds:
        if kind == "law":
            out["law"] = law
        elif kind == "linear":
            out["linear"] = linear
        elif kind == "gravity":
            out["gravity"] = gravity
        elif kind == "random":
            for i in range(n_random):
                amp = rng.normal(0.0, amplitude_rad, N_JOINTS)
                out[f"random-{i + 1}"] = _perturbed(law, T, amp)
        else:
            raise InputError("start", f"unknown start {kind!r}; use law, linear, gravity or "
                             "random")
    return out


__all__ = ["RANDOM_AMPLITUDE_RAD", "RANDOM_SEED", "RANDOM_STARTS", "TAU_STARTS",
           "start_motions"]
