"""The seed's minimum-energy terminal control law, derived in CasADi's symbolic layer (SX).

Error model (seed (4.5)–(4.7), sign corrected by erratum 4): with e = q_d − q and the commanded
acceleration q̈ = q̈_d + u, the error obeys ë = −u, so x = (e, ė) evolves as

    ẋ = A x + B u,   A = [[0, 1], [0, 0]],   B = [0, −1]ᵀ.

The problem (4.8): minimise J = ½∫ρu² dt over [t0, t0 + T] subject to x(t0 + T) = 0 (both the
error and its rate). Its solution is the minimum-norm control that steers x(t0) to the origin:

    u*(t) = −ρ⁻¹ Bᵀ e^{Aᵀ(t0+T−t)} W(T)⁻¹ e^{AT} x(t0),
    W(T) = ∫₀ᵀ e^{As} B ρ⁻¹ Bᵀ e^{Aᵀs} ds     (controllability Gramian),

which also follows from the costates: H = ½ρu² + λᵀ(Ax + Bu) gives u = −ρ⁻¹Bᵀλ and
λ̇ = −Aᵀλ. Read as a receding-horizon law (constant T, re-planned at every instant), the control
applied at t0 is the feedback u = K x(t0), K = −ρ⁻¹ Bᵀ e^{AᵀT} W⁻¹ e^{AT}. Nothing here types in
the seed's 6 and 4: ``e^{At}`` is the finite series of the nilpotent A, W comes from Van Loan's
block exponential (also nilpotent, so a finite series), and W⁻¹ is the symbolic inverse. The
result is kp = 6/T², kd = 4/T (4.9); the closed loop ë + kd ė + kp e = 0 (4.10) has ζ = 2/√6
(the seed rounds it to 0.82, erratum 5) and ωn = √6/T (4.11)–(4.12). ρ cancels: scaling the
cost does not move its minimiser. The law is also inverse optimal: it is the LQR gain of the same
double integrator for Q = diag(kp², kd² − 2kp) = diag(36/T⁴, 4/T²), R = 1.

What T means (receding or shrinking horizon) is the closed-loop simulator's choice; this module
gives the gains for any T > 0.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.validate import positive


def error_model_matrices() -> tuple[np.ndarray, np.ndarray]:
    """The decoupled per-joint error model ẋ = A x + B u with x = (e, ė), ë = −u.

    Implements (4.6)–(4.7) with the sign of erratum 4 (the disturbance term γ cancels against
    the feedforward q̈_d of the computed-torque law).

    Returns:
        ``(A, B)``: A [2×2] and B [2×1], fresh arrays (safe to modify).
    """
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [-1.0]])


def nilpotent_expm(M: ca.SX | ca.DM | np.ndarray, t: ca.SX | float) -> ca.SX:
    """Exact matrix exponential e^{M t} of a nilpotent matrix as a finite power series.

    For nilpotent M of size n, M^n = 0, so e^{Mt} = Σ_{k<n} (Mt)^k / k! exactly. Nilpotency is
    checked symbolically (CasADi's structural zero test) rather than assumed.

    Args:
        M: square matrix, constant or symbolic (e.g. containing ρ) [1/s].
        t: time, a symbol or a number [s].

    Returns:
        The n×n SX expression of e^{Mt}.

    Raises:
        InputError: if M is not square or not (structurally) nilpotent.
    """
    Ms = ca.SX(M)
    n = Ms.size1()
    if Ms.size2() != n:
        raise InputError("nilpotent_expm", f"M must be square, got {Ms.size1()}×{Ms.size2()}")
    power = ca.SX.eye(n)
    result = ca.SX.eye(n)
    for k in range(1, n + 1):
        power = power @ Ms
        if power.is_zero():
            return result
        if k < n:
            result = result + power * (t**k) / math.factorial(k)
    raise InputError(
        "nilpotent_expm",
        f"M^{n} is not identically zero, so M is not nilpotent; use a general expm instead",
    )


def controllability_gramian(A: np.ndarray, B: np.ndarray, t: ca.SX | float,
                            rho: ca.SX | float = 1.0) -> ca.SX:
    """Controllability Gramian W(t) = ∫₀ᵗ e^{As} B ρ⁻¹ Bᵀ e^{Aᵀs} ds by Van Loan's method.

    With C = [[−A, Bρ⁻¹Bᵀ], [0, Aᵀ]], e^{Ct} = [[F₁, G], [0, F₂]] has F₂ = e^{Aᵀt} and
    W(t) = F₂ᵀ G (Van Loan 1978). For nilpotent A, C is nilpotent too, so the block exponential
    is exact (see :func:`nilpotent_expm`).

    Args:
        A: state matrix [n×n], nilpotent [1/s].
        B: input matrix [n×m].
        t: horizon, symbol or number [s].
        rho: control weight ρ of (4.8), symbol or number [-].

    Returns:
        The n×n SX expression of W(t).
    """
    As, Bs = ca.SX(ca.DM(A)), ca.SX(ca.DM(B))
    n = As.size1()
    C = ca.vertcat(ca.horzcat(-As, Bs @ Bs.T / rho), ca.horzcat(ca.SX(n, n), As.T))
    E = nilpotent_expm(C, t)
    return E[n:, n:].T @ E[:n, n:]


def gramian_by_quadrature(A: np.ndarray, B: np.ndarray, t: ca.SX | float,
                          rho: ca.SX | float = 1.0) -> ca.SX:
    """The same Gramian by Gauss–Legendre quadrature, exact for the polynomial integrand.

    For nilpotent A the integrand e^{As}Bρ⁻¹Bᵀe^{Aᵀs} is a polynomial in s of degree ≤ 2(n − 1),
    which n Gauss–Legendre nodes integrate exactly. An independent cross-check of
    :func:`controllability_gramian`.

    Args:
        A: state matrix [n×n], nilpotent [1/s].
        B: input matrix [n×m].
        t: horizon, symbol or number [s].
        rho: control weight ρ [-].

    Returns:
        The n×n SX expression of W(t).
    """
    As, Bs = ca.SX(ca.DM(A)), ca.SX(ca.DM(B))
    n = As.size1()
    s = ca.SX.sym("s")
    eAs = nilpotent_expm(As, s)
    integrand = ca.Function("integrand", [s], [eAs @ Bs @ Bs.T @ eAs.T])
    nodes, weights = np.polynomial.legendre.leggauss(n)
    W = ca.SX(n, n)
    for xi, w in zip(nodes, weights, strict=True):
        W = W + float(w) * integrand(t * (1.0 + float(xi)) / 2.0)
    return W * t / 2.0 / rho


def characteristic_polynomial(M: ca.SX) -> list[ca.SX]:
    """Coefficients of det(sI − M) by the Faddeev–LeVerrier recursion, highest power first.

    Args:
        M: square matrix, symbolic or constant.

    Returns:
        ``[1, c_{n−1}, …, c_0]`` as SX scalars, so that det(sI − M) = sⁿ + c_{n−1}sⁿ⁻¹ + … + c₀.
    """
    Ms = ca.SX(M)
    n = Ms.size1()
    coeffs = [ca.SX(1.0)]
    Mk = ca.SX(n, n)
    for k in range(1, n + 1):
        Mk = Ms @ Mk + coeffs[-1] * ca.SX.eye(n)
        coeffs.append(-ca.trace(Ms @ Mk) / k)
    return coeffs


@dataclass(frozen=True)
class SymbolicLaw:
    """The minimum-energy law as CasADi SX expressions in the horizon T and the weight ρ.

    Attributes:
        T: horizon symbol [s].
        rho: control-weight symbol ρ of (4.8) [-].
        t: symbol for the time since t0, for the open-loop solution [s].
        x0: 2×1 symbol of the initial error state (e [rad], ė [rad/s]).
        gramian: W(T), the ρ-weighted controllability Gramian.
        gain: 1×2 row K = [kp, kd] of the feedback u = K x at t0, (4.9).
        kp: position gain [1/s²].
        kd: velocity gain [1/s].
        polynomial: closed-loop characteristic polynomial ``[1, c1, c0]`` of A + BK, (4.10).
        zeta: damping ratio c1/(2√c0), (4.11) [-].
        omega_n: natural frequency √c0, (4.12) [rad/s].
        u_open_loop: optimal open-loop control u*(t) on [0, T] from x0 [rad/s²].
        x_open_loop: the resulting 2×1 state x*(t).
    """

    T: ca.SX
    rho: ca.SX
    t: ca.SX
    x0: ca.SX
    gramian: ca.SX
    gain: ca.SX
    kp: ca.SX
    kd: ca.SX
    polynomial: list[ca.SX]
    zeta: ca.SX
    omega_n: ca.SX
    u_open_loop: ca.SX
    x_open_loop: ca.SX


@functools.cache
def derive_min_energy_law() -> SymbolicLaw:
    """Derive the minimum-energy terminal law symbolically (computed once, then reused).

    Implements (4.6)–(4.12): Gramian, optimal open-loop control, its value at t0 as the
    feedback gain, the closed-loop polynomial, ζ and ωn. See the module docstring.

    Returns:
        The :class:`SymbolicLaw` (immutable SX expressions).
    """
    A, B = error_model_matrices()
    T, rho, t = ca.SX.sym("T"), ca.SX.sym("rho"), ca.SX.sym("t")
    x0 = ca.SX.sym("x0", 2)
    As, Bs = ca.SX(ca.DM(A)), ca.SX(ca.DM(B))
    W = controllability_gramian(A, B, T, rho)
    eAT = nilpotent_expm(As, T)
    # Costate multiplier ν = W⁻¹ e^{AT} x0; u*(t) = −ρ⁻¹ Bᵀ e^{Aᵀ(T−t)} ν.
    W_inv = ca.inv(W)
    nu = W_inv @ eAT @ x0
    e_go = nilpotent_expm(As, T - t)
    u_ol = -(Bs.T @ e_go.T @ nu) / rho
    K = -(Bs.T @ eAT.T @ W_inv @ eAT) / rho
    # x*(t) = e^{At} x0 + ∫₀ᵗ e^{A(t−τ)} B u*(τ) dτ = e^{At}(x0 − V(t) e^{AᵀT} ν) with
    # V(t) = ∫₀ᵗ e^{−Aτ} B ρ⁻¹ Bᵀ e^{−Aᵀτ} dτ, the Gramian of −A (also nilpotent, so exact).
    W_t = controllability_gramian(-A, B, t, rho)
    x_ol = nilpotent_expm(As, t) @ (x0 - W_t @ eAT.T @ nu)
    poly = characteristic_polynomial(As + Bs @ K)
    omega_n = ca.sqrt(poly[2])
    zeta = poly[1] / (2.0 * omega_n)
    return SymbolicLaw(T=T, rho=rho, t=t, x0=x0, gramian=W, gain=K, kp=K[0], kd=K[1],
                       polynomial=poly, zeta=zeta, omega_n=omega_n, u_open_loop=u_ol,
                       x_open_loop=x_ol)


@functools.cache
def _law_function() -> ca.Function:
    law = derive_min_energy_law()
    return ca.Function("min_energy_law", [law.T, law.rho],
                       [law.kp, law.kd, law.zeta, law.omega_n],
                       ["T", "rho"], ["kp", "kd", "zeta", "omega_n"])


@functools.cache
def _open_loop_function() -> ca.Function:
    law = derive_min_energy_law()
    return ca.Function("min_energy_open_loop", [law.t, law.x0, law.T, law.rho],
                       [law.u_open_loop, law.x_open_loop],
                       ["t", "x0", "T", "rho"], ["u", "x"])


@dataclass(frozen=True)
class MinEnergyLaw:
    """The minimum-energy terminal law u = kp·e + kd·ė for one horizon T (receding horizon).

    The gains are evaluated from the symbolic derivation :func:`derive_min_energy_law`, not
    from typed-in constants. Implements (4.9)–(4.12).

    Args:
        horizon: time-to-go T > 0 [s].
        rho: control weight ρ > 0 of (4.8) [-]; it drops out of the gains.

    Attributes:
        kp: position gain 6/T² [1/s²].
        kd: velocity gain 4/T [1/s].
        zeta: closed-loop damping ratio 2/√6 [-].
        omega_n: closed-loop natural frequency √6/T [rad/s].

    Raises:
        InputError: if horizon or rho is not a finite number > 0.
    """

    horizon: float
    rho: float = 1.0
    kp: float = field(init=False)
    kd: float = field(init=False)
    zeta: float = field(init=False)
    omega_n: float = field(init=False)

    def __post_init__(self) -> None:
        T = positive(self.horizon, "MinEnergyLaw.horizon", unit="s")
        rho = positive(self.rho, "MinEnergyLaw.rho")
        object.__setattr__(self, "horizon", T)
        object.__setattr__(self, "rho", rho)
        kp, kd, zeta, omega_n = (float(v) for v in _law_function()(T, rho))
        object.__setattr__(self, "kp", kp)
        object.__setattr__(self, "kd", kd)
        object.__setattr__(self, "zeta", zeta)
        object.__setattr__(self, "omega_n", omega_n)

    def gains(self) -> tuple[float, float]:
        """The feedback gains ``(kp [1/s²], kd [1/s])`` of (4.9)."""
        return self.kp, self.kd

    def gain_row(self) -> np.ndarray:
        """The 1×2 feedback row K = [kp, kd] with u = K x, x = (e, ė)."""
        return np.array([[self.kp, self.kd]])

    def control(self, e: float | np.ndarray, edot: float | np.ndarray) -> float | np.ndarray:
        """Evaluate u = kp·e + kd·ė, (4.9).

        Args:
            e: position error q_d − q [rad] (scalar or array, e.g. six joints).
            edot: velocity error q̇_d − q̇ [rad/s], same shape.

        Returns:
            The corrective acceleration u [rad/s²], added to q̈_d by computed torque.
        """
        return self.kp * e + self.kd * edot

    def closed_loop_matrix(self) -> np.ndarray:
        """A + BK of the error loop ë + kd ė + kp e = 0, (4.10) [2×2]."""
        A, B = error_model_matrices()
        return A + B @ self.gain_row()

    def closed_loop_polynomial(self) -> np.ndarray:
        """Coefficients ``[1, kd, kp]`` of s² + kd s + kp, (4.10)."""
        return np.array([1.0, self.kd, self.kp])

    def lqr_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Weights for which this law is the LQR gain (inverse optimality), R = 1.

        For the double integrator with R = 1 and Q = diag(q1, q2), the Riccati solution gives
        |K| = [√q1, √(q2 + 2√q1)]. Inverting: q1 = kp², q2 = kd² − 2kp (here 36/T⁴ and 4/T²).

        Returns:
            ``(Q [2×2], R [1×1])``.

        Raises:
            InputError: if kd² < 2kp (no diagonal Q ≥ 0 reproduces the gains).
        """
        q2 = self.kd**2 - 2.0 * self.kp
        if q2 < 0.0:
            raise InputError("MinEnergyLaw.lqr_weights",
                             f"kd² − 2kp = {q2:.3g} < 0: no diagonal Q ≥ 0 gives these gains")
        return np.diag([self.kp**2, q2]), np.eye(1)

    def open_loop(self, t: float | np.ndarray, e0: float, edot0: float
                  ) -> tuple[np.ndarray, np.ndarray]:
        """The optimal open-loop solution on [t0, t0 + T] from x(t0) = (e0, ė0).

        Args:
            t: time(s) since t0, in [0, T] [s].
            e0: initial position error [rad].
            edot0: initial velocity error [rad/s].

        Returns:
            ``(u, x)``: u*(t) with shape (len(t),) [rad/s²] and x*(t) with shape (2, len(t)).
        """
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        f = _open_loop_function().map(ts.size)
        u, x = f(ts.reshape(1, -1), np.tile([[e0], [edot0]], (1, ts.size)), self.horizon,
                 self.rho)
        return np.asarray(u).ravel(), np.asarray(x)


@dataclass(frozen=True)
class GainConstants:
    """The T-free constants of the law, recovered from the symbolic derivation.

    Attributes:
        kp_T2: kp·T² (the seed's 6) [-].
        kd_T: kd·T (the seed's 4) [-].
        zeta: damping ratio (2/√6; the seed prints 0.82) [-].
        omega_n_T: ωn·T (√6) [-].
        max_log_sensitivity_T: largest |∂ ln(·)/∂ ln T| of kp·T², kd·T, ζ, ωn·T over the grid;
            zero up to round-off means "independent of T".
        max_log_sensitivity_rho: largest |∂ ln(·)/∂ ln ρ| of kp, kd over the grid (ρ drops out).
        max_gramian_mismatch: largest relative difference between the Van Loan and the
            quadrature Gramians over the grid.
        horizons: the grid of horizons checked [s].
    """

    kp_T2: float
    kd_T: float
    zeta: float
    omega_n_T: float
    max_log_sensitivity_T: float
    max_log_sensitivity_rho: float
    max_gramian_mismatch: float
    horizons: tuple[float, ...]


def verify_gain_constants(horizons: np.ndarray | None = None,
                          rhos: tuple[float, ...] = (0.01, 1.0, 100.0)) -> GainConstants:
    """Show symbolically that kp·T², kd·T, ζ and ωn·T are constants, and ρ drops out.

    Takes the symbolic logarithmic derivatives ∂ ln(kp·T²)/∂ ln T etc. and evaluates them over
    a grid of T and ρ; they must vanish (up to round-off). The constants themselves are the
    values at the first grid point.

    Args:
        horizons: grid of horizons [s] (default: 41 points log-spaced in [1e-3, 1e2]).
        rhos: grid of control weights ρ [-].

    Returns:
        The :class:`GainConstants`.
    """
    Ts = np.logspace(-3, 2, 41) if horizons is None else np.asarray(horizons, dtype=float)
    if Ts.size == 0 or len(rhos) == 0:
        raise InputError("verify_gain_constants", "give at least one horizon and one rho")
    law = derive_min_energy_law()
    T, rho = law.T, law.rho
    invariants = ca.vertcat(law.kp * T**2, law.kd * T, law.zeta, law.omega_n * T)
    log_dT = T * ca.jacobian(invariants, T) / invariants
    log_drho = rho * ca.jacobian(ca.vertcat(law.kp, law.kd), rho) / ca.vertcat(law.kp, law.kd)
    A, B = error_model_matrices()
    W_q = gramian_by_quadrature(A, B, T, rho)
    mismatch = ca.mmax(ca.fabs(law.gramian - W_q)) / ca.mmax(ca.fabs(W_q))
    f = ca.Function("verify", [T, rho], [invariants, log_dT, log_drho, mismatch])
    sens_T = sens_rho = gram = 0.0
    first: np.ndarray | None = None
    for Tv in Ts:
        for r in rhos:
            inv, dT, drho, mm = (np.asarray(v, dtype=float).ravel() for v in f(Tv, r))
            if first is None:
                first = inv
            sens_T = max(sens_T, float(np.abs(dT).max()))
            sens_rho = max(sens_rho, float(np.abs(drho).max()))
            gram = max(gram, float(mm[0]))
    if first is None:  # pragma: no cover - excluded by the check above
        raise InputError("verify_gain_constants", "empty grid")
    return GainConstants(kp_T2=float(first[0]), kd_T=float(first[1]), zeta=float(first[2]),
                         omega_n_T=float(first[3]), max_log_sensitivity_T=sens_T,
                         max_log_sensitivity_rho=sens_rho, max_gramian_mismatch=gram,
                         horizons=tuple(float(x) for x in Ts))
