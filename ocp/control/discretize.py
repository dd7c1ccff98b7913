"""Exact zero-order-hold discretisation of the error model and the sampled loop (seed DISCR3).

The error model ẋ = A x + B u of :mod:`ocp.control.law`, held over each sample period h, is
x_{k+1} = Φ x_k + Γ u_k with Φ = [[1, h], [0, 1]], Γ = [−h²/2, −h]ᵀ; with the sampled law
u_k = K x_k the loop Φ + ΓK depends on σ = h/T only. Results: the loop is stable for
0 < σ < 1/2, from the symbolic Jury conditions (:func:`jury_analysis`) and numerically
(:func:`stability_limit_numeric`); it is well damped (equivalent ζ ≥ ``zeta_min`` of a
:class:`DampingCriterion`, default 0.7) for 0 < σ ≤ σ_wd = 0.3411 (:func:`well_damped_range`).
The derivation, the equivalent damping of a discrete pole and the closed form of σ_wd are in
``docs/control-law.md``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import control
import numpy as np
from scipy.optimize import brentq

from spraybench.models import tolerances as tol
from spraybench.models.exceptions import InputError
from spraybench.ocp.control.law import (
    MinEnergyLaw,
    characteristic_polynomial,
    error_model_matrices,
    nilpotent_expm,
)


def error_model_ss() -> control.StateSpace:
    """The continuous error model (4.6)–(4.7) as a python-control state-space system.

    Returns:
        ``StateSpace(A, B, I, 0)`` with state and output x = (e [rad], ė [rad/s]) and input u
        [rad/s²].
    """
    A, B = error_model_matrices()
    return control.ss(A, B, np.eye(2), np.zeros((2, 1)))


def _check_h(h: float, where: str) -> float:
    hv = float(h)
    if not math.isfinite(hv) or hv <= 0.0:
        raise InputError(where, f"the sample period must be a finite number > 0, got {hv}")
    return hv


def zoh(h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation of the error model with python-control ``c2d`` (the DISCR3).

    Args:
        h: sample period [s].

    Returns:
        ``(Φ [2×2], Γ [2×1])`` with x_{k+1} = Φ x_k + Γ u_k.

    Raises:
        InputError: if h is not a finite number > 0.
    """
    hv = _check_h(h, "zoh")
    sysd = control.c2d(error_model_ss(), hv, method="zoh")
    return np.asarray(sysd.A, dtype=float), np.asarray(sysd.B, dtype=float)


def symbolic_zoh(h: ca.SX) -> tuple[ca.SX, ca.SX]:
    """The same discretisation in CasADi SX, from the block exponential of [[A, B], [0, 0]].

    Args:
        h: sample period, a symbol or a number [s].

    Returns:
        ``(Φ, Γ)`` as SX expressions.
    """
    A, B = error_model_matrices()
    M = np.block([[A, B], [np.zeros((1, 3))]])
    E = nilpotent_expm(M, h)
    return E[:2, :2], E[:2, 2:]


def sampled_loop_matrix(h_over_T: float, horizon: float = 1.0) -> np.ndarray:
    """The sampled closed loop Φ + ΓK for u_k = K x_k with the minimum-energy gains.

    Args:
        h_over_T: sample period over horizon σ = h/T [-].
        horizon: horizon T [s] (the eigenvalues depend on σ only).

    Returns:
        The 2×2 loop matrix.
    """
    law = MinEnergyLaw(horizon)
    Phi, Gamma = zoh(_check_h(h_over_T, "sampled_loop_matrix: h/T") * law.horizon)
    return Phi + Gamma @ law.gain_row()


@functools.cache
def _loop_function() -> ca.Function:
    """σ ↦ Φ(σ) + Γ(σ)K at T = 1 s from :func:`symbolic_zoh` and the symbolic law, compiled.

    The scans evaluate it at hundreds of σ without a ``c2d`` per point (tests: against
    :func:`sampled_loop_matrix`).
    """
    from spraybench.ocp.control.law import derive_min_energy_law

    law = derive_min_energy_law()
    sigma = ca.SX.sym("sigma")
    Phi, Gamma = symbolic_zoh(sigma)
    K = ca.substitute(law.gain, ca.vertcat(law.T, law.rho), ca.vertcat(1.0, 1.0))
    return ca.Function("sampled_loop", [sigma], [Phi + Gamma @ K])


def sampled_spectral_radius(h_over_T: np.ndarray) -> np.ndarray:
    """Spectral radius of Φ + ΓK for many σ = h/T at once (symbolic ZOH, compiled).

    Args:
        h_over_T: values of σ [-].

    Returns:
        max |z| for each σ [-].
    """
    s = np.atleast_1d(np.asarray(h_over_T, dtype=float))
    M = np.asarray(_loop_function().map(s.size)(s.reshape(1, -1)))
    mats = M.reshape(2, s.size, 2).transpose(1, 0, 2)
    return np.abs(np.linalg.eigvals(mats)).max(axis=1)


def sampled_equivalent_damping(h_over_T: np.ndarray) -> np.ndarray:
    """Smallest equivalent damping ratio of Φ + ΓK for many σ at once (T = 1 s).

    Args:
        h_over_T: values of σ [-].

    Returns:
        min over the poles of ζ = −Re s/|s|, s = ln(z)/h, for each σ [-].
    """
    s = np.atleast_1d(np.asarray(h_over_T, dtype=float))
    M = np.asarray(_loop_function().map(s.size)(s.reshape(1, -1)))
    poles = np.linalg.eigvals(M.reshape(2, s.size, 2).transpose(1, 0, 2))
    return np.array([equivalent_damping(p, h).min() for p, h in zip(poles, s, strict=True)])


@dataclass(frozen=True)
class DampingCriterion:
    """What "well damped" means for the sampled loop.

    Attributes:
        zeta_min: smallest acceptable equivalent damping ratio over the loop's poles [-], in
            (0, 1]. 0.7 is about 5 % overshoot of a standard second-order pair; the continuous
            law has 2/√6 ≈ 0.816.
    """

    zeta_min: float = 0.7

    def __post_init__(self) -> None:
        z = float(self.zeta_min)
        if not math.isfinite(z) or not 0.0 < z <= 1.0:
            raise InputError("DampingCriterion.zeta_min", f"must lie in (0, 1], got {z}")


def equivalent_damping(poles: np.ndarray, h: float) -> np.ndarray:
    """Equivalent damping ratio of discrete poles, ζ = −Re s/|s| with s = ln(z)/h.

    As python-control's ``damp``; a pole at z = 0 (infinitely fast) gets ζ = 1.

    Args:
        poles: discrete-time poles z [-].
        h: sample period [s].

    Returns:
        ζ for each pole [-] (negative for |z| > 1).
    """
    z = np.asarray(poles, dtype=complex)
    out = np.ones(z.shape)
    nz = np.abs(z) > tol.NONZERO_FLOOR
    s = np.log(z[nz]) / h
    out[nz] = -s.real / np.abs(s)
    return out


@dataclass(frozen=True)
class SampledLoopPoint:
    """The sampled loop at one σ = h/T.

    Attributes:
        h_over_T: σ [-].
        poles: eigenvalues of Φ + ΓK [-].
        spectral_radius: max |z| [-].
        zeta_equivalent: smallest equivalent damping ratio of the poles [-].
        stable: spectral radius < 1 − :data:`models.tolerances.STABILITY_TOL` (a pole on the
            unit circle, as at σ = 1/2, is marginal and counts as not stable).
        well_damped: stable and ζ ≥ the criterion's ``zeta_min``.
    """

    h_over_T: float
    poles: tuple[complex, ...]
    spectral_radius: float
    zeta_equivalent: float
    stable: bool
    well_damped: bool


def analyse_sampled_loop(h_over_T: float, *, criterion: DampingCriterion | None = None,
                         horizon: float = 1.0) -> SampledLoopPoint:
    """Poles, spectral radius and equivalent damping of the sampled loop at σ = h/T.

    Args:
        h_over_T: σ = h/T > 0 [-].
        criterion: the "well damped" threshold (default :class:`DampingCriterion`).
        horizon: horizon T [s]; the result depends on σ only.

    Returns:
        The :class:`SampledLoopPoint`.
    """
    crit = criterion or DampingCriterion()
    sigma = _check_h(h_over_T, "analyse_sampled_loop: h/T")
    poles = np.linalg.eigvals(sampled_loop_matrix(sigma, horizon))
    poles = poles[np.lexsort((poles.imag, poles.real))]
    rho = float(np.abs(poles).max())
    zeta = float(equivalent_damping(poles, sigma * horizon).min())
    stable = rho < 1.0 - tol.STABILITY_TOL
    return SampledLoopPoint(h_over_T=sigma, poles=tuple(complex(p) for p in poles),
                            spectral_radius=rho, zeta_equivalent=zeta, stable=stable,
                            well_damped=stable and zeta >= crit.zeta_min)


def _taylor_coefficients(expr: ca.SX, x: ca.SX, degree: int) -> np.ndarray:
    """Coefficients c_0…c_degree of the Taylor series of expr(x) at 0 (lowest first)."""
    terms = [expr]
    for _ in range(degree):
        terms.append(ca.jacobian(terms[-1], x))
    f = ca.Function("taylor", [x], [ca.vertcat(*terms)])
    values = np.asarray(f(0.0), dtype=float).ravel()
    return np.array([values[k] / math.factorial(k) for k in range(degree + 1)])


@dataclass(frozen=True)
class JuryAnalysis:
    """The analytic stability range of the sampled loop in σ = h/T.

    Attributes:
        polynomials: each Jury quantity as a polynomial in σ, coefficients lowest power first:
            ``"P(1)"`` = 1 + a₁ + a₀, ``"P(-1)"`` = 1 − a₁ + a₀, ``"1-a0"``, ``"1+a0"``; stable
            iff all are > 0.
        limit: the largest σ* such that the loop is stable for all 0 < σ < σ* [-].
        max_T_sensitivity: largest |∂a/∂T| of the loop coefficients at fixed σ over a grid
            (zero: the loop depends on σ only).
    """

    polynomials: dict[str, tuple[float, ...]]
    limit: float
    max_T_sensitivity: float


def jury_analysis() -> JuryAnalysis:
    """Derive the stability limit of the sampled loop from the Jury conditions, symbolically.

    The limit is the first sign change, past 0, of any Jury quantity, each an exact polynomial
    in σ of degree ≤ 4 (the method: ``docs/control-law.md``).

    Returns:
        The :class:`JuryAnalysis`.

    Raises:
        InputError: if a Jury quantity is not a polynomial of degree ≤ 4 (a derivation error).
    """
    from spraybench.ocp.control.law import derive_min_energy_law

    law = derive_min_energy_law()
    sigma = ca.SX.sym("sigma")
    Phi, Gamma = symbolic_zoh(sigma * law.T)
    K = ca.substitute(law.gain, law.rho, ca.SX(1.0))
    _, a1, a0 = characteristic_polynomial(Phi + Gamma @ K)
    dT = ca.Function("dT", [sigma, law.T], [ca.jacobian(ca.vertcat(a1, a0), law.T)])
    sens = max(float(np.abs(np.asarray(dT(s, T))).max())
               for s in (0.1, 0.3, 0.7) for T in (0.01, 1.0, 10.0))
    quantities = {"P(1)": 1 + a1 + a0, "P(-1)": 1 - a1 + a0, "1-a0": 1 - a0, "1+a0": 1 + a0}
    polys: dict[str, tuple[float, ...]] = {}
    for name, q in quantities.items():
        q1 = ca.substitute(q, law.T, ca.SX(1.0))
        c = _taylor_coefficients(q1, sigma, 5)
        if abs(c[5]) > tol.POLY_COEFF_TOL_REL * max(1.0, float(np.abs(c).max())):
            raise InputError("jury_analysis", f"{name} is not a polynomial of degree ≤ 4 in h/T")
        c = np.where(np.abs(c) < tol.ROUNDOFF_REL * max(1.0, float(np.abs(c).max())), 0.0, c)
        polys[name] = tuple(float(v) for v in c[:5])
    # Breakpoints: real positive roots of every Jury polynomial.
    roots: list[float] = []
    for low_first in polys.values():
        coeffs = np.trim_zeros(np.array(low_first[::-1]), "f")
        if coeffs.size > 1:
            roots += [float(r.real) for r in np.roots(coeffs)
                      if abs(r.imag) < tol.ROOT_IMAG_TOL and r.real > tol.ROOT_POSITIVE_MIN]
    roots = sorted(set(roots))

    def stable_at(s: float) -> bool:
        return all(np.polyval(np.array(c[::-1]), s) > 0.0 for c in polys.values())

    limit = math.inf
    lo = 0.0
    for r in [*roots, math.inf]:
        mid = lo + 1.0 if math.isinf(r) else 0.5 * (lo + r)
        if not stable_at(mid):
            limit = lo
            break
        lo = r
    return JuryAnalysis(polynomials=polys, limit=limit, max_T_sensitivity=sens)


def stability_limit_numeric(*, sigma_max: float = 2.0, points: int = 401,
                            xtol: float = 1e-13) -> float:
    """The stability limit σ* = h/T found numerically from the spectral radius.

    Scans ρ(Φ + ΓK) on (0, sigma_max] and refines the first crossing of 1 (Brent).

    Args:
        sigma_max: upper end of the scan [-].
        points: grid points of the scan.
        xtol: absolute tolerance of the refinement [-].

    Returns:
        σ* [-], or ``inf`` if the loop stays stable on the whole scan.
    """
    grid = np.linspace(sigma_max / points, sigma_max, points)
    excess = sampled_spectral_radius(grid) - 1.0
    above = np.flatnonzero(excess >= 0.0)
    if above.size == 0:
        return math.inf
    i = int(above[0])
    if i == 0:
        return float(grid[0])
    return float(brentq(lambda s: float(sampled_spectral_radius(np.array([s]))[0]) - 1.0,
                        float(grid[i - 1]), float(grid[i]), xtol=xtol))


def well_damped_range(criterion: DampingCriterion | None = None, *, points: int = 401,
                      xtol: float = 1e-12, stability_limit: float | None = None
                      ) -> tuple[float, float]:
    """The range 0 < σ ≤ σ_wd in which the sampled loop is stable and well damped.

    Scans ζ over (0, σ*) and refines its first drop below ``zeta_min`` (Brent); the lower end is
    0, where the continuous ζ = 2/√6 must meet the criterion (``docs/control-law.md``).

    Args:
        criterion: the threshold (default :class:`DampingCriterion`).
        points: grid points of the scan.
        xtol: absolute tolerance of the refinement [-].
        stability_limit: σ* if already known (default: :func:`stability_limit_numeric`).

    Returns:
        ``(0.0, σ_wd)`` [-].

    Raises:
        InputError: if even the continuous law (σ → 0) fails the criterion.
    """
    crit = criterion or DampingCriterion()
    limit = stability_limit_numeric() if stability_limit is None else float(stability_limit)
    grid = np.linspace(limit / points, limit * (1.0 - 1.0 / points), points)
    margin = sampled_equivalent_damping(grid) - crit.zeta_min
    if margin[0] < 0.0:
        raise InputError("well_damped_range",
                         f"zeta_min = {crit.zeta_min} exceeds the continuous law's damping; "
                         "choose zeta_min ≤ 0.8")
    below = np.flatnonzero(margin < 0.0)
    if below.size == 0:
        return 0.0, limit
    i = int(below[0])

    def f(s: float) -> float:
        return float(sampled_equivalent_damping(np.array([s]))[0]) - crit.zeta_min

    return 0.0, float(brentq(f, float(grid[i - 1]), float(grid[i]), xtol=xtol))


@dataclass(frozen=True)
class ResponseComparison:
    """Sampled vs continuous response of the error loop from e(0) = e0, ė(0) = 0.

    It is the loop's step response without derivative kick (``docs/control-law.md``).

    Attributes:
        h_over_T: σ [-].
        t: time grid, including the inter-sample points [s].
        e_continuous: e(t) of the continuous law [rad].
        e_sampled: e(t) of the sampled law with ZOH, exact between samples [rad].
        max_abs_difference: max |e_sampled − e_continuous| / |e0| [-].
        overshoot_continuous_pct: max(0, −min e)/|e0| of the continuous loop [%].
        overshoot_sampled_pct: the same for the sampled loop [%].
    """

    h_over_T: float
    t: np.ndarray
    e_continuous: np.ndarray
    e_sampled: np.ndarray
    max_abs_difference: float
    overshoot_continuous_pct: float
    overshoot_sampled_pct: float


def compare_responses(h_over_T: float, *, horizon: float = 1.0, e0: float = 1.0,
                      duration_over_T: float = 5.0, substeps: int = 8) -> ResponseComparison:
    """Compare the sampled loop (ZOH, u_k = K x_k) with the continuous law from x0 = (e0, 0).

    Args:
        h_over_T: σ = h/T > 0 [-].
        horizon: horizon T [s].
        e0: initial position error [rad] (non-zero).
        duration_over_T: simulated time over T [-].
        substeps: evaluation points per sample period (the ZOH solution is exact there).

    Returns:
        The :class:`ResponseComparison`.

    Raises:
        InputError: if e0 is zero or the other arguments are not positive.
    """
    if not math.isfinite(e0) or e0 == 0.0:
        raise InputError("compare_responses: e0", f"must be a finite non-zero error, got {e0}")
    if substeps < 1:
        raise InputError("compare_responses: substeps", f"must be >= 1, got {substeps}")
    law = MinEnergyLaw(horizon)
    h = _check_h(h_over_T, "compare_responses: h/T") * law.horizon
    steps = max(1, math.ceil(_check_h(duration_over_T, "compare_responses: duration/T")
                             * law.horizon / h))
    K = law.gain_row()
    sub = [zoh(h * j / substeps) for j in range(1, substeps + 1)]
    x = np.array([e0, 0.0])
    ts, es = [0.0], [e0]
    for k in range(steps):
        u = float((K @ x)[0])
        for j, (Phi_j, Gam_j) in enumerate(sub, start=1):
            xj = Phi_j @ x + Gam_j[:, 0] * u
            ts.append((k + j / substeps) * h)
            es.append(float(xj[0]))
        x = xj
    t = np.array(ts)
    cl = control.ss(law.closed_loop_matrix(), np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)))
    resp = control.initial_response(cl, timepts=t, X0=[e0, 0.0])
    e_cont = np.asarray(resp.outputs)[0]
    e_samp = np.array(es)
    return ResponseComparison(
        h_over_T=h / law.horizon, t=t, e_continuous=e_cont, e_sampled=e_samp,
        max_abs_difference=float(np.abs(e_samp - e_cont).max() / abs(e0)),
        overshoot_continuous_pct=100.0 * max(0.0, float(-(e_cont / e0).min())),
        overshoot_sampled_pct=100.0 * max(0.0, float(-(e_samp / e0).min())),
    )
