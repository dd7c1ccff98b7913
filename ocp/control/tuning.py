"""Gain tuning of the minimum-energy law with python-control, and its place among other designs.

LQR and pole-placement designs of the same double integrator are the comparison. With computed
torque every joint is the decoupled double integrator q̈ = q̈_d + u + d, where d is an
unmodelled acceleration (model mismatch, payload); the law u = kp·e + kd·ė, e = q_d − q, gives
per joint

- reference → position without feedforward: T(s) = (kd s + kp)/(s² + kd s + kp);
- sensitivity S(s) = 1/(1 + L(s)) = s²/(s² + kd s + kp), with loop L = (kd s + kp)/s²;
- disturbance → error: E(s)/D(s) = −1/(s² + kd s + kp), so a constant d leaves e_ss = −d/kp.

For the law, kp = 6/T² and kd = 4/T, so T(s; T) = T(sT; 1): every frequency scales as 1/T and
every time as T, while ζ, the overshoots and Ms do not depend on T. Because the law is an LQR
gain (:meth:`ocp.control.law.MinEnergyLaw.lqr_weights`), Kalman's return-difference inequality
|1 + L(jω)| ≥ 1 gives Ms = 1 (approached as ω → ∞). A PD design of a double integrator has
Ms > 1 exactly when kd² < 2kp, i.e. ζ < 1/√2; diagonal-Q LQR designs never get there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import control
import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq, minimize_scalar

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.law import MinEnergyLaw, error_model_matrices


def _check_gains(kp: float, kd: float, where: str) -> None:
    if not (math.isfinite(kp) and math.isfinite(kd)) or kp <= 0.0 or kd <= 0.0:
        raise InputError(where, f"gains must be finite and > 0 for a stable loop, got "
                         f"kp = {kp}, kd = {kd}")


def closed_loop_tf(kp: float, kd: float) -> control.TransferFunction:
    """Reference → position transfer function without feedforward, (kd s + kp)/(s² + kd s + kp).

    The denominator is the closed-loop polynomial of (4.10).

    Args:
        kp: position gain [1/s²].
        kd: velocity gain [1/s].

    Returns:
        The python-control transfer function.
    """
    _check_gains(kp, kd, "closed_loop_tf")
    return control.tf([kd, kp], [1.0, kd, kp])


def sensitivity_tf(kp: float, kd: float) -> control.TransferFunction:
    """Sensitivity S = s²/(s² + kd s + kp) of the per-joint loop.

    Args:
        kp: position gain [1/s²].
        kd: velocity gain [1/s].

    Returns:
        The python-control transfer function.
    """
    _check_gains(kp, kd, "sensitivity_tf")
    return control.tf([1.0, 0.0, 0.0], [1.0, kd, kp])


def disturbance_tf(kp: float, kd: float) -> control.TransferFunction:
    """Constant-acceleration disturbance d [rad/s²] → error e [rad]: −1/(s² + kd s + kp).

    Args:
        kp: position gain [1/s²].
        kd: velocity gain [1/s].

    Returns:
        The python-control transfer function.
    """
    _check_gains(kp, kd, "disturbance_tf")
    return control.tf([-1.0], [1.0, kd, kp])


def sensitivity_peak(kp: float, kd: float) -> tuple[float, float]:
    """Peak of |S(jω)|, including its high-frequency limit |S(∞)| = 1.

    A log-spaced grid over [1e-3, 1e3]·ωn finds the largest interior value, which a bounded
    scalar search then refines.

    Args:
        kp: position gain [1/s²].
        kd: velocity gain [1/s].

    Returns:
        ``(Ms [-], ω at the peak [rad/s])``; the frequency is ``inf`` when the supremum is the
        high-frequency limit.
    """
    S = sensitivity_tf(kp, kd)
    wn = math.sqrt(kp)
    log_w = np.linspace(-3.0, 3.0, 1201) + math.log10(wn)
    mag = np.asarray(S.frequency_response(10.0**log_w).magnitude).ravel()
    i = int(np.argmax(mag))
    peak, w_peak = float(mag[i]), float(10.0 ** log_w[i])
    if 0 < i < log_w.size - 1:
        res = minimize_scalar(lambda lw: -abs(complex(S(1j * 10.0**lw))),
                              bounds=(log_w[i - 1], log_w[i + 1]), method="bounded",
                              options={"xatol": 1e-12})
        if -res.fun > peak:
            peak, w_peak = float(-res.fun), float(10.0**res.x)
    num, den = S.num[0][0], S.den[0][0]
    high = abs(float(num[0]) / float(den[0])) if len(num) == len(den) else 0.0
    if high >= peak:
        return high, math.inf
    return peak, w_peak


@dataclass(frozen=True)
class LoopMetrics:
    """Frequency- and time-domain figures of one per-joint design u = kp·e + kd·ė.

    Attributes:
        label: what the design is.
        kp: position gain [1/s²].
        kd: velocity gain [1/s].
        zeta: damping ratio kd/(2√kp) [-].
        omega_n: natural frequency √kp [rad/s].
        bandwidth: −3 dB bandwidth of T(s) [rad/s].
        sensitivity_peak: Ms = sup |S(jω)| [-].
        sensitivity_peak_frequency: where it is reached [rad/s] (``inf``: the limit ω → ∞).
        overshoot_pct: step overshoot of T(s), which has the zero of the derivative kick [%].
        settling_time: 2 % settling time of T(s) [s].
        overshoot_no_kick_pct: step overshoot of kp/(s² + kd s + kp), i.e. the decay of an
            initial error e0 with ė0 = 0 [%].
        steady_error_per_disturbance: |e_ss|/|d| = 1/kp for a constant acceleration d [s²].
    """

    label: str
    kp: float
    kd: float
    zeta: float
    omega_n: float
    bandwidth: float
    sensitivity_peak: float
    sensitivity_peak_frequency: float
    overshoot_pct: float
    settling_time: float
    overshoot_no_kick_pct: float
    steady_error_per_disturbance: float


def _exact_step(tf: control.TransferFunction) -> Callable[[float], float]:
    """y(t) of the unit step response, exactly: C A⁻¹(e^{At} − I)B + D (A invertible)."""
    ss = control.ss(tf)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
    A_inv_B = np.linalg.solve(A, B)

    def y(t: float) -> float:
        return float((C @ (expm(A * t) @ A_inv_B - A_inv_B) + D)[0, 0])

    return y


def _refined_step_info(tf: control.TransferFunction, t: np.ndarray,
                       threshold: float = 0.02) -> tuple[float, float]:
    """Overshoot [%] and settling time [s] of the unit step response.

    python-control's ``step_info`` on the grid ``t`` gives both, then they are refined on the
    exact response: the peak by a bounded search, the last exit from the ±threshold band by
    Brent's method.
    """
    info = control.step_info(tf, timepts=t, SettlingTimeThreshold=threshold)
    y = _exact_step(tf)
    final = float(control.dcgain(tf))
    dt = float(t[1] - t[0])
    tp = float(info["PeakTime"])
    peak = float(info["Peak"])
    if tp > 0.0:
        res = minimize_scalar(lambda s: -y(s), bounds=(max(0.0, tp - dt), tp + dt),
                              method="bounded", options={"xatol": 1e-12 * max(1.0, tp)})
        peak = max(peak, float(-res.fun))
    overshoot = max(0.0, 100.0 * (peak - final) / final)
    ts = float(info["SettlingTime"])

    def band(s: float) -> float:
        return abs(y(s) - final) - threshold * abs(final)

    if ts > 0.0 and band(ts - dt) > 0.0 > band(ts + dt):
        ts = float(brentq(band, ts - dt, ts + dt, xtol=1e-12 * max(1.0, ts)))
    return overshoot, ts


def loop_metrics(kp: float, kd: float, label: str = "") -> LoopMetrics:
    """Compute the :class:`LoopMetrics` of the gains with python-control.

    Overshoot and 2 % settling time come from python-control's ``step_info`` on 2001 points
    over max(20/ωn, 10/(ζωn)), refined on the exact step response (matrix exponential).

    Args:
        kp: position gain [1/s²].
        kd: velocity gain [1/s].
        label: a name for the design.

    Returns:
        The metrics.
    """
    Tcl = closed_loop_tf(kp, kd)
    wn = math.sqrt(kp)
    zeta = kd / (2.0 * wn)
    t = np.linspace(0.0, max(20.0 / wn, 10.0 / (zeta * wn)), 2001)
    overshoot, settling = _refined_step_info(Tcl, t)
    overshoot_nk, _ = _refined_step_info(control.tf([kp], [1.0, kd, kp]), t)
    ms, w_ms = sensitivity_peak(kp, kd)
    return LoopMetrics(
        label=label, kp=float(kp), kd=float(kd), zeta=zeta, omega_n=wn,
        bandwidth=float(control.bandwidth(Tcl)), sensitivity_peak=ms,
        sensitivity_peak_frequency=w_ms, overshoot_pct=overshoot, settling_time=settling,
        overshoot_no_kick_pct=overshoot_nk,
        steady_error_per_disturbance=float(abs(control.dcgain(disturbance_tf(kp, kd)))),
    )


def law_metrics(horizon: float) -> LoopMetrics:
    """:func:`loop_metrics` of the minimum-energy law for horizon T.

    Args:
        horizon: T [s].

    Returns:
        The metrics, labelled ``"min-energy T = … s"``.
    """
    law = MinEnergyLaw(horizon)
    return loop_metrics(law.kp, law.kd, f"min-energy T = {law.horizon:g} s")


def tuning_table(horizons: Sequence[float]) -> list[tuple[float, LoopMetrics]]:
    """The law's metrics as functions of the horizon.

    Args:
        horizons: the horizons T [s].

    Returns:
        ``(T, metrics)`` pairs, in the given order.
    """
    return [(float(T), law_metrics(T)) for T in horizons]


def choose_horizon_for_bandwidth(omega_b: float) -> float:
    """The horizon T whose law has the −3 dB bandwidth ω_b.

    Time scaling gives ω_b(T) = ω_b(1 s)·(1 s)/T, with ω_b(1 s) computed by python-control's
    ``bandwidth`` on the law's T(s) (about 5.40 rad/s).

    Args:
        omega_b: the wanted closed-loop bandwidth [rad/s].

    Returns:
        T [s].

    Raises:
        InputError: if omega_b is not a finite number > 0.
    """
    if not math.isfinite(omega_b) or omega_b <= 0.0:
        raise InputError("choose_horizon_for_bandwidth",
                         f"the bandwidth must be a finite number > 0 [rad/s], got {omega_b}")
    law = MinEnergyLaw(1.0)
    wb_unit = float(control.bandwidth(closed_loop_tf(law.kp, law.kd)))
    return wb_unit * law.horizon / omega_b


def choose_horizon_for_error_budget(e_max: float, disturbance_accel: float, *,
                                    bound: Literal["steady", "peak"] = "steady") -> float:
    """The largest horizon T whose error under a constant acceleration disturbance is ≤ e_max.

    Model: q̈ = q̈_d + u + d with constant d (e.g. an inertia or payload error seen through the
    computed torque), so ë + kd ė + kp e = −d and e_ss = −d/kp = −d·T²/6. ``"steady"`` bounds
    |e_ss|; ``"peak"`` bounds the transient peak after a step in d, which is larger by the
    no-kick overshoot factor (1 + 1.18 % for ζ = 2/√6).

    Args:
        e_max: error budget [rad].
        disturbance_accel: magnitude of the constant disturbance |d| [rad/s²].
        bound: ``"steady"`` or ``"peak"``.

    Returns:
        T [s].

    Raises:
        InputError: if e_max or the disturbance is not a finite number > 0, or bound is unknown.
    """
    for name, v in (("e_max", e_max), ("disturbance_accel", disturbance_accel)):
        if not math.isfinite(v) or v <= 0.0:
            raise InputError("choose_horizon_for_error_budget",
                             f"{name} must be a finite number > 0, got {v}")
    if bound not in ("steady", "peak"):
        raise InputError("choose_horizon_for_error_budget",
                         f"bound must be 'steady' or 'peak', got {bound!r}")
    law = MinEnergyLaw(1.0)
    kp_T2 = law.kp * law.horizon**2
    factor = 1.0
    if bound == "peak":
        factor += loop_metrics(law.kp, law.kd).overshoot_no_kick_pct / 100.0
    return math.sqrt(kp_T2 * e_max / (abs(disturbance_accel) * factor))


def lqr_gains(q1: float, q2: float, r: float = 1.0) -> tuple[float, float]:
    """LQR gains of the error model for Q = diag(q1, q2), R = r, with python-control ``lqr``.

    Args:
        q1: weight on e² [1/s⁴ in the law's units].
        q2: weight on ė² [1/s²].
        r: weight on u² [-].

    Returns:
        ``(kp [1/s²], kd [1/s])`` with u = kp·e + kd·ė (python-control's u = −Kx, and B = [0, −1]ᵀ,
        so [kp, kd] = −K).

    Raises:
        InputError: if q1 ≤ 0, q2 < 0 or r ≤ 0.
    """
    if not (q1 > 0.0 and q2 >= 0.0 and r > 0.0):
        raise InputError("lqr_gains", f"need q1 > 0, q2 >= 0, r > 0, got {q1}, {q2}, {r}")
    A, B = error_model_matrices()
    K, _, _ = control.lqr(A, B, np.diag([q1, q2]), np.array([[r]]))
    k = -np.asarray(K, dtype=float).ravel()
    return float(k[0]), float(k[1])


def pole_placement_gains(zeta: float, omega_n: float) -> tuple[float, float]:
    """Gains placing the error loop's poles at s² + 2ζωn s + ωn² = 0 (python-control ``acker``).

    Args:
        zeta: damping ratio > 0 [-].
        omega_n: natural frequency > 0 [rad/s].

    Returns:
        ``(kp [1/s²], kd [1/s])``.

    Raises:
        InputError: if zeta or omega_n is not a finite number > 0.
    """
    if not (math.isfinite(zeta) and math.isfinite(omega_n)) or zeta <= 0.0 or omega_n <= 0.0:
        raise InputError("pole_placement_gains",
                         f"need zeta > 0 and omega_n > 0, got {zeta}, {omega_n}")
    A, B = error_model_matrices()
    poles = np.roots([1.0, 2.0 * zeta * omega_n, omega_n**2])
    K = control.acker(A, B, poles)
    k = -np.asarray(K, dtype=float).ravel()
    return float(k[0]), float(k[1])


@dataclass(frozen=True)
class ComparisonRow:
    """One design of the comparison at a given horizon.

    Attributes:
        family: ``"min-energy"``, ``"LQR"`` or ``"pole placement"``.
        parameters: the design parameters, as text.
        metrics: its :class:`LoopMetrics`.
    """

    family: str
    parameters: str
    metrics: LoopMetrics


def compare_designs(horizon: float, *, q1_factors: Sequence[float] = (1 / 16, 1.0, 16.0),
                    q2_ratios: Sequence[float] = (0.0, 1 / 3, 2 / 3, 2.0, 6.0),
                    zetas: Sequence[float] = (0.4, 0.5, 1 / math.sqrt(2), 1.0, 1.5)
                    ) -> list[ComparisonRow]:
    """The law among LQR designs (a range of Q/R) and pole placements at its ωn.

    LQR: R = 1, Q = diag(q1, q2) with q1 = f·kp² for f in ``q1_factors`` and q2 = r·√q1 for r
    in ``q2_ratios`` (for the double integrator ζ = √(r + 2)/2 and ωn = q1^{1/4}, so the law
    is the member f = 1, r = kd²/kp − 2 = 2/3). Pole placement: ζ in ``zetas`` at the law's ωn.

    Args:
        horizon: T [s].
        q1_factors: multiples of kp² for q1.
        q2_ratios: q2/√q1 values.
        zetas: damping ratios for pole placement.

    Returns:
        Rows: the law first, then LQR, then pole placement.
    """
    law = MinEnergyLaw(horizon)
    rows = [ComparisonRow("min-energy", f"T = {law.horizon:g} s",
                          loop_metrics(law.kp, law.kd, "min-energy"))]
    for f in q1_factors:
        q1 = f * law.kp**2
        for r in q2_ratios:
            q2 = r * math.sqrt(q1)
            kp, kd = lqr_gains(q1, q2)
            rows.append(ComparisonRow("LQR", f"q1 = {q1:.6g}, q2 = {q2:.6g}, R = 1",
                                      loop_metrics(kp, kd, "LQR")))
    for z in zetas:
        kp, kd = pole_placement_gains(z, law.omega_n)
        rows.append(ComparisonRow("pole placement", f"zeta = {z:.6g}, omega_n = "
                                  f"{law.omega_n:.6g} rad/s",
                                  loop_metrics(kp, kd, "pole placement")))
    return rows
