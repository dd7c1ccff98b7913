"""The minimum-energy terminal problem transcribed with CasADi Opti and solved with IPOPT.

Multiple shooting on N equal intervals of the horizon T, piecewise-constant control u_k, the
error model ẋ = A x + B u of :mod:`ocp.control.law` discretised exactly (python-control ZOH, the
seed's DISCR3) or by one RK4 step per interval (which is exact here too, since A² = 0 and u is
held). The cost ½∫ρu² dt is integrated exactly for piecewise-constant u: ½ρ h Σ u_k².

The first control u_0 approximates the analytic feedback u(t0) = kp·e0 + kd·ė0 of (4.9). The
discrete optimum is u_k = ū(t_k + h/2) + O(h²), where ū is the analytic open-loop control (the
kernel Bᵀe^{Aᵀ(T−t)} is affine in t, so its interval mean is its midpoint value, and the discrete
Gramian is the midpoint rule of the continuous one). Hence u_0 − u(t0) = ½ h u̇ + O(h²): first
order in N, and second order against the midpoint value.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.validate import LAW_INTERVAL_BYTES, sample_budget
from spraybench.ocp.control.discretize import zoh
from spraybench.ocp.control.law import MinEnergyLaw, error_model_matrices


@dataclass(frozen=True)
class IpoptOptions:
    """IPOPT settings for the transcribed problem (always quiet).

    Attributes:
        max_iter: iteration limit.
        tol: IPOPT's overall convergence tolerance.
    """

    max_iter: int = 50
    tol: float = 1e-10

    def as_dicts(self) -> tuple[dict[str, bool | int | float | str],
                                dict[str, bool | int | float | str]]:
        """The ``(plugin options, IPOPT options)`` passed to ``Opti.solver``."""
        return ({"print_time": False},
                {"print_level": 0, "sb": "yes", "max_iter": int(self.max_iter),
                 "tol": float(self.tol)})


@dataclass(frozen=True)
class MinEnergyOCP:
    """The minimum-energy problem (4.6)–(4.8) with x(t0 + T) = 0, on N intervals.

    Attributes:
        horizon: T [s].
        intervals: N, the number of shooting intervals.
        e0: initial position error [rad].
        edot0: initial velocity error [rad/s].
        rho: control weight ρ [-].
        discretisation: ``"zoh"`` (python-control c2d) or ``"rk4"`` (one RK4 step per interval,
            built on the CasADi symbolic dynamics).

    Raises:
        InputError: on a non-positive horizon, N < 1, non-finite initial state, ρ ≤ 0 or an
            unknown discretisation.
    """

    horizon: float
    intervals: int
    e0: float = 1.0
    edot0: float = 0.5
    rho: float = 1.0
    discretisation: Literal["zoh", "rk4"] = "zoh"

    def __post_init__(self) -> None:
        if not math.isfinite(self.horizon) or self.horizon <= 0.0:
            raise InputError("MinEnergyOCP.horizon", f"must be a finite T > 0 [s], got "
                             f"{self.horizon}")
        if int(self.intervals) != self.intervals or self.intervals < 1:
            raise InputError("MinEnergyOCP.intervals", f"N must be an integer >= 1, got "
                             f"{self.intervals}")
        sample_budget(self.intervals, "intervals", per_sample_bytes=LAW_INTERVAL_BYTES,
                      what="intervals", hint="use fewer intervals")
        if not (math.isfinite(self.e0) and math.isfinite(self.edot0)):
            raise InputError("MinEnergyOCP.e0/edot0", "the initial error must be finite")
        if not math.isfinite(self.rho) or self.rho <= 0.0:
            raise InputError("MinEnergyOCP.rho", f"must be a finite number > 0, got {self.rho}")
        if self.discretisation not in ("zoh", "rk4"):
            raise InputError("MinEnergyOCP.discretisation",
                             f"use 'zoh' or 'rk4', got {self.discretisation!r}")

    @property
    def step(self) -> float:
        """The interval length h = T/N [s]."""
        return self.horizon / self.intervals


@dataclass(frozen=True)
class OCPSolution:
    """A solved :class:`MinEnergyOCP`.

    Attributes:
        problem: the problem.
        status: IPOPT's return status.
        iterations: IPOPT iterations.
        wall_s: wall time of the solve [s].
        t: the N + 1 node times [s].
        x: states at the nodes, shape (2, N + 1) (e [rad], ė [rad/s]).
        u: the N controls [rad/s²].
        objective: ½ρ h Σ u_k² [rad²/s³].
        max_violation: largest residual of the initial, dynamics and terminal constraints,
            recomputed from x and u (not taken from the solver).
    """

    problem: MinEnergyOCP
    status: str
    iterations: int
    wall_s: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    objective: float
    max_violation: float

    @property
    def u0(self) -> float:
        """The first control u_0 [rad/s²], the receding-horizon feedback."""
        return float(self.u[0])


def _zoh_step(h: float) -> ca.Function:
    """One exact ZOH step x_{k+1} = Φ x_k + Γ u_k (python-control c2d, the seed's DISCR3)."""
    Phi, Gamma = zoh(h)
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u")
    return ca.Function("zoh_step", [x, u], [ca.DM(Phi) @ x + ca.DM(Gamma) @ u])


def _rk4_step(h: float) -> ca.Function:
    """One RK4 step x_{k+1} = F(x_k, u_k) of the symbolic error dynamics, held u."""
    A, B = error_model_matrices()
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u")
    f = ca.Function("f", [x, u], [ca.DM(A) @ x + ca.DM(B) @ u])
    k1 = f(x, u)
    k2 = f(x + h / 2 * k1, u)
    k3 = f(x + h / 2 * k2, u)
    k4 = f(x + h * k3, u)
    return ca.Function("rk4_step", [x, u], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def solve_min_energy_ocp(problem: MinEnergyOCP,
                         options: IpoptOptions | None = None) -> OCPSolution:
    """Transcribe (multiple shooting) and solve the minimum-energy problem with IPOPT.

    Implements (4.6)–(4.8) with the terminal condition x(t0 + T) = 0 (erratum 4).

    Args:
        problem: the :class:`MinEnergyOCP`.
        options: IPOPT settings (default :class:`IpoptOptions`).

    Returns:
        The :class:`OCPSolution`.

    Raises:
        SolveFailed: if IPOPT does not report success; ``result`` is the Opti stats dict.
    """
    opts = options or IpoptOptions()
    N, h = int(problem.intervals), problem.step
    step = _zoh_step(h) if problem.discretisation == "zoh" else _rk4_step(h)
    shoot = step.map(N)
    x0 = np.array([problem.e0, problem.edot0])
    opti = ca.Opti()
    X = opti.variable(2, N + 1)
    U = opti.variable(1, N)
    opti.subject_to(X[:, 0] == x0)
    opti.subject_to(X[:, 1:] == shoot(X[:, :N], U))
    opti.subject_to(X[:, N] == 0)
    opti.minimize(0.5 * problem.rho * h * ca.sumsqr(U))
    plugin, ipopt = opts.as_dicts()
    opti.solver("ipopt", plugin, ipopt)
    start = time.perf_counter()
    try:
        sol = opti.solve_limited()
    except RuntimeError as e:
        raise SolveFailed(f"minimum-energy OCP (T = {problem.horizon:g} s, N = {N}): CasADi "
                          f"could not run IPOPT: {e}; check the problem data", None) from e
    wall = time.perf_counter() - start
    stats = opti.stats()
    status = str(stats.get("return_status", "unknown"))
    if not stats.get("success", False):
        raise SolveFailed(
            f"minimum-energy OCP (T = {problem.horizon:g} s, N = {N}): IPOPT status {status} "
            f"after {stats.get('iter_count', '?')} iterations; raise max_iter or loosen tol",
            stats)
    x = np.asarray(sol.value(X), dtype=float).reshape(2, N + 1)
    u = np.asarray(sol.value(U), dtype=float).reshape(N)
    residuals = [np.abs(x[:, 0] - x0).max(),
                 np.abs(x[:, 1:] - np.asarray(shoot(x[:, :N], u.reshape(1, N)))).max(),
                 np.abs(x[:, N]).max()]
    return OCPSolution(problem=problem, status=status, iterations=int(stats.get("iter_count", 0)),
                       wall_s=wall, t=np.linspace(0.0, problem.horizon, N + 1), x=x, u=u,
                       objective=float(0.5 * problem.rho * h * np.sum(u**2)),
                       max_violation=float(max(residuals)))


def observed_order(intervals: ArrayLike, errors: ArrayLike) -> float:
    """Least-squares slope p of log(error) ≈ c − p·log(N).

    Args:
        intervals: the N values (at least two distinct).
        errors: the errors at those N (all > 0).

    Returns:
        The observed order p [-], or ``nan`` if it is undefined (fewer than two distinct N, or
        an error that is zero or not finite).
    """
    n = np.asarray(intervals, dtype=float)
    err = np.asarray(errors, dtype=float)
    if n.size < 2 or np.unique(n).size < 2 or not np.all(np.isfinite(err)) or np.any(err <= 0):
        return math.nan
    slope = np.polyfit(np.log(n), np.log(err), 1)[0]
    return float(-slope)


@dataclass(frozen=True)
class ConvergenceRow:
    """One N of a convergence study.

    Attributes:
        N: number of intervals.
        u0: numeric first control [rad/s²].
        abs_error: |u0 − u(t0)| against the analytic feedback (4.9) [rad/s²].
        midpoint_error: |u0 − ū(h/2)| against the analytic open-loop control at the first
            interval's midpoint [rad/s²].
        max_violation: largest constraint residual of the solution.
        iterations: IPOPT iterations.
    """

    N: int
    u0: float
    abs_error: float
    midpoint_error: float
    max_violation: float
    iterations: int


@dataclass(frozen=True)
class ConvergenceResult:
    """The first control of the transcribed problem converging to the analytic one.

    Attributes:
        horizon: T [s].
        e0: initial position error [rad].
        edot0: initial velocity error [rad/s].
        analytic_u0: kp·e0 + kd·ė0 from :class:`ocp.control.law.MinEnergyLaw` [rad/s²].
        rows: one :class:`ConvergenceRow` per N, increasing.
        observed_order: fitted order of ``abs_error`` in N [-].
        observed_order_midpoint: fitted order of ``midpoint_error`` in N [-].
    """

    horizon: float
    e0: float
    edot0: float
    analytic_u0: float
    rows: tuple[ConvergenceRow, ...]
    observed_order: float
    observed_order_midpoint: float


DEFAULT_INTERVALS: tuple[int, ...] = (5, 10, 20, 40, 80, 160, 320)


def convergence_study(horizon: float, intervals: Sequence[int] = DEFAULT_INTERVALS, *,
                      e0: float = 1.0, edot0: float = 0.5, rho: float = 1.0,
                      discretisation: Literal["zoh", "rk4"] = "zoh",
                      options: IpoptOptions | None = None) -> ConvergenceResult:
    """Solve the transcribed problem for increasing N and compare u_0 with the analytic law.

    Args:
        horizon: T [s].
        intervals: the N values (sorted and de-duplicated here).
        e0: initial position error [rad].
        edot0: initial velocity error [rad/s].
        rho: control weight ρ [-].
        discretisation: ``"zoh"`` or ``"rk4"``.
        options: IPOPT settings.

    Returns:
        The :class:`ConvergenceResult`.

    Raises:
        InputError: on an empty ``intervals`` or bad problem data.
        SolveFailed: if any solve fails.
    """
    Ns = sorted({int(n) for n in intervals})
    if not Ns:
        raise InputError("convergence_study: intervals", "give at least one N >= 1")
    law = MinEnergyLaw(horizon, rho)
    analytic = float(law.control(e0, edot0))
    rows = []
    for N in Ns:
        sol = solve_min_energy_ocp(MinEnergyOCP(horizon, N, e0, edot0, rho, discretisation),
                                   options)
        u_mid, _ = law.open_loop(0.5 * sol.problem.step, e0, edot0)
        rows.append(ConvergenceRow(N=N, u0=sol.u0, abs_error=abs(sol.u0 - analytic),
                                   midpoint_error=abs(sol.u0 - float(u_mid[0])),
                                   max_violation=sol.max_violation, iterations=sol.iterations))
    return ConvergenceResult(
        horizon=law.horizon, e0=e0, edot0=edot0, analytic_u0=analytic, rows=tuple(rows),
        observed_order=observed_order([r.N for r in rows], [r.abs_error for r in rows]),
        observed_order_midpoint=observed_order([r.N for r in rows],
                                               [r.midpoint_error for r in rows]))
