"""Study: the minimum-energy terminal law (seed §4.1.2), derived two ways, sampled, and tuned.

``run(out_dir, quick=False)`` computes five tables (convergence, gains, discretisation, tuning,
lqr_comparison) and four figures; :func:`studies.base.write_study` renders them. No wall times
or other run-dependent values enter the tables, so two runs write identical CSV and Markdown.
``quick`` only thins the h/T rows, the horizons of the tuning table and the figure grids; the
key numbers are computed with the same settings either way (the IPOPT sweep up to N = 320
takes a fraction of a second).
"""

from __future__ import annotations

import math
from pathlib import Path
from types import MappingProxyType

import control
import numpy as np
from matplotlib.figure import Figure as MplFigure

from spraybench.ocp.control.discretize import (
    DampingCriterion,
    analyse_sampled_loop,
    compare_responses,
    jury_analysis,
    sampled_equivalent_damping,
    sampled_spectral_radius,
    stability_limit_numeric,
    well_damped_range,
)
from spraybench.ocp.control.law import MinEnergyLaw, error_model_matrices, verify_gain_constants
from spraybench.ocp.control.law_numeric import (
    DEFAULT_INTERVALS,
    ConvergenceResult,
    convergence_study,
)
from spraybench.ocp.control.tuning import (
    ComparisonRow,
    LoopMetrics,
    closed_loop_tf,
    compare_designs,
    tuning_table,
)
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.defaults import keyword_default
from spraybench.studies.io import roundoff_bound as _bound
from spraybench.studies.io import save_figure
from spraybench.studies.plots import label_axes

#: The control weights over which the gains are checked to be independent of ρ [-].
RHOS: tuple[float, ...] = keyword_default(verify_gain_constants, "rhos")
#: The horizon of the convergence and comparison runs [s].
STUDY_HORIZON = 1.0
#: Initial error of the convergence run: e [rad], ė [rad/s] (the issue's case).
STUDY_E0, STUDY_EDOT0 = 1.0, 0.5
#: What the seed prints, (4.9)–(4.12), and the exact values (erratum 5), for the gains table.
SEED_PRINTED = MappingProxyType({"kp·T²": 6.0, "kd·T": 4.0, "ζ": 0.82, "ωn·T": math.sqrt(6.0)})
CLOSED_FORM = MappingProxyType({"kp·T²": 6.0, "kd·T": 4.0, "ζ": 2.0 / math.sqrt(6.0),
                                "ωn·T": math.sqrt(6.0)})


def _clean(x: float, tol: float = 1e-12) -> float:
    """Round-off-level values (|x| < tol) as exactly 0, so tables do not show machine noise."""
    return 0.0 if abs(x) < tol else x


def _convergence_table(conv: ConvergenceResult) -> Table:
    rows: list[list[object]] = [[r.N, r.u0, r.abs_error, r.midpoint_error, _bound(r.max_violation),
                                 r.iterations] for r in conv.rows]
    rows.append(["observed order", "", conv.observed_order, conv.observed_order_midpoint, "",
                 ""])
    return Table(
        name="convergence", title="Numeric OCP (Opti, multiple shooting, IPOPT) → analytic u0",
        columns=["N", "u0 [rad/s²]", "abs error vs u(t0) [rad/s²]",
                 "abs error vs u(h/2) [rad/s²]",
                 "constraint violation", "IPOPT iterations"],
        rows=rows,
        note=(f"T = {conv.horizon:g} s, e0 = {conv.e0:g} rad, ė0 = {conv.edot0:g} rad/s; "
              f"analytic u(t0) = kp·e0 + kd·ė0 = {conv.analytic_u0:.10g} rad/s². The discrete "
              "optimum is the analytic open-loop control at the interval midpoints up to "
              "O(h²), so u0 converges to u(t0) at first order (error ≈ ½h·u̇) and to "
              "u(h/2) at second order. The observed order is the least-squares slope of "
              "log error against log N."))


def _gains_table() -> tuple[Table, dict[str, float], float]:
    c = verify_gain_constants()
    derived = {"kp·T²": c.kp_T2, "kd·T": c.kd_T, "ζ": c.zeta, "ωn·T": c.omega_n_T}
    rows: list[list[object]] = [
        [k, derived[k], CLOSED_FORM[k], SEED_PRINTED[k], _bound(derived[k] - CLOSED_FORM[k])]
        for k in derived]
    # Inverse optimality: python-control's LQR with Q = diag(kp², kd² − 2kp), R = 1.
    A, B = error_model_matrices()
    lqr_err = 0.0
    for T in c.horizons:
        law = MinEnergyLaw(T)
        Q, R = law.lqr_weights()
        K, _, _ = control.lqr(A, B, Q, R)
        lqr_err = max(lqr_err, float(np.abs(-np.asarray(K).ravel() - [law.kp, law.kd]).max()
                                     / max(law.kp, law.kd)))
    note = (f"Derived in CasADi SX (Gramian by Van Loan's block exponential, symbolic inverse), "
            f"checked over {len(c.horizons)} horizons in [{min(c.horizons):g}, "
            f"{max(c.horizons):g}] s and ρ ∈ {{{', '.join(f'{r:g}' for r in RHOS)}}}: the largest "
            f"|∂ln(·)/∂ln T| of the four constants is {_bound(c.max_log_sensitivity_T)}, the "
            f"largest |∂ln(kp, kd)/∂ln ρ| is {_bound(c.max_log_sensitivity_rho)} (ρ drops out), "
            "and the Van Loan and Gauss–Legendre Gramians agree to "
            f"{_bound(c.max_gramian_mismatch)} "
            "(relative). The closed-loop polynomial is s² + (kd·T/T)s + kp·T²/T² = "
            f"s² + ({c.kd_T:.10g}/T)s + {c.kp_T2:.10g}/T². The seed prints ζ = "
            f"{SEED_PRINTED['ζ']:g}; the exact value is 2/√6 = {CLOSED_FORM['ζ']:.6f}. Inverse "
            "optimality: python-control's lqr with "
            "Q = diag(36/T⁴, 4/T²), R = 1 reproduces (kp, kd) to a relative "
            f"{_bound(lqr_err)} over the same horizons.")
    table = Table(name="gains", title="Symbolic gains against the closed forms (4.9)–(4.12)",
                  columns=["quantity", "symbolic", "closed form", "seed (printed)",
                           "abs difference"], rows=rows, note=note, digits=10)
    # Round-off-level residuals stay out of the key numbers (they differ across machines);
    # the tests assert them directly.
    keys = {"kp_times_T2": c.kp_T2, "kd_times_T": c.kd_T, "zeta": c.zeta,
            "omega_n_times_T": c.omega_n_T}
    return table, keys, lqr_err


def _discretisation(sigmas: list[float], criterion: DampingCriterion
                    ) -> tuple[Table, dict[str, float]]:
    jury = jury_analysis()
    limit = stability_limit_numeric()
    _, wd_max = well_damped_range(criterion, stability_limit=limit)
    rows: list[list[object]] = []
    for s in sigmas:
        p = analyse_sampled_loop(s, criterion=criterion)
        cmp = compare_responses(s)
        rows.append([s, p.spectral_radius, _clean(p.zeta_equivalent), p.stable, p.well_damped,
                     cmp.overshoot_sampled_pct, cmp.max_abs_difference])
    poly = jury.polynomials

    def show(c: tuple[float, ...]) -> str:
        terms = [f"{v:+.6g}·σ^{k}" for k, v in enumerate(c) if v != 0.0]
        return " ".join(terms) if terms else "0"

    note = (f"Sampled loop x_(k+1) = (Φ + ΓK)x_k with exact ZOH (python-control c2d), σ = h/T. "
            f"Jury conditions, derived symbolically: P(1) = {show(poly['P(1)'])}, "
            f"P(−1) = {show(poly['P(-1)'])}, 1 − a0 = {show(poly['1-a0'])}, "
            f"1 + a0 = {show(poly['1+a0'])}; all positive for 0 < σ < {jury.limit:.10g} "
            f"(analytic limit). Numerically (spectral radius = 1): σ* = {limit:.10g}. "
            f"Well damped means stable with equivalent ζ ≥ {criterion.zeta_min:g} for every "
            "pole (s = ln z / h); it holds for 0 < σ ≤ "
            f"{wd_max:.6g}. Past σ = 1/3 one pole turns negative real (ringing at the Nyquist "
            "frequency); its weight in the response is small at first, so the sampled "
            "overshoot stays low until σ approaches the limit. The last column is the largest "
            "gap between the sampled and the continuous error responses from "
            f"e0 = {keyword_default(compare_responses, 'e0'):g}, ė0 = 0 "
            "(relative to e0), inter-sample values included.")
    table = Table(name="discretisation", title="Sampled loop (DISCR3): stability and damping",
                  columns=["h/T", "spectral radius", "equivalent ζ", "stable", "well damped",
                           "sampled overshoot [%]", "max gap sampled vs continuous / e0"],
                  rows=rows, note=note)
    keys = {"h_over_T_stability_limit": limit, "h_over_T_stability_limit_analytic": jury.limit,
            "h_over_T_well_damped_max": wd_max}
    return table, keys


def _tuning_table(table_rows: list[tuple[float, LoopMetrics]]) -> Table:
    rows: list[list[object]] = [
        [T, m.kp, m.kd, m.bandwidth, m.bandwidth * T, m.sensitivity_peak, m.overshoot_pct,
         m.overshoot_no_kick_pct, m.settling_time, m.settling_time / T,
         m.steady_error_per_disturbance] for T, m in table_rows]
    return Table(
        name="tuning", title="Gain tuning per joint (python-control) as a function of T",
        columns=["T [s]", "kp [1/s²]", "kd [1/s]", "bandwidth [rad/s]", "bandwidth·T",
                 "Ms", "overshoot [%]", "overshoot, no kick [%]", "settling 2 % [s]",
                 "settling / T", "steady error per unit d [s²]"],
        rows=rows,
        note=("T(s) = (kd s + kp)/(s² + kd s + kp) (reference → position, no feedforward; its "
              "zero gives the derivative-kick overshoot), S(s) = s²/(s² + kd s + kp). "
              "'No kick' is kp/(s² + kd s + kp), the decay of an initial error. Everything "
              "scales with T: bandwidth·T, settling/T, the overshoots and Ms are constants, "
              "so T = (bandwidth·T)/ω_b picks a bandwidth and T = √(6·e_max/|d|) an error "
              "budget under a constant acceleration disturbance d (e_ss = d·T²/6). Ms = 1 is "
              "the supremum of |S| as ω → ∞ (Kalman's inequality for an LQR gain)."))


def _comparison_table(rows_in: list[ComparisonRow]) -> Table:
    rows: list[list[object]] = [
        [r.family, r.parameters, r.metrics.kp, r.metrics.kd, r.metrics.zeta, r.metrics.omega_n,
         r.metrics.overshoot_pct, r.metrics.sensitivity_peak, r.metrics.bandwidth]
        for r in rows_in]
    return Table(
        name="lqr_comparison",
        title=f"The law among LQR and pole-placement designs (T = {STUDY_HORIZON:g} s)",
        columns=["family", "parameters", "kp [1/s²]", "kd [1/s]", "ζ", "ωn [rad/s]",
                 "overshoot [%]", "Ms", "bandwidth [rad/s]"],
        rows=rows,
        note=("LQR (python-control lqr) on the same double integrator with R = 1 and "
              "Q = diag(q1, q2): ωn = q1^(1/4) and ζ = √(q2/√q1 + 2)/2 ≥ 1/√2, with Ms = 1 for "
              "every member. The law is the member q1 = 36/T⁴, q2 = 4/T² (q2/√q1 = 2/3). "
              "Pole placement (python-control acker) at the law's ωn reaches ζ < 1/√2, where "
              "Ms > 1 and the overshoot grows."))


def _figure_convergence(conv: ConvergenceResult, path: Path) -> None:
    fig = MplFigure(figsize=(6.0, 4.0))
    ax = fig.add_subplot()
    N = np.array([r.N for r in conv.rows], dtype=float)
    ax.loglog(N, [r.abs_error for r in conv.rows], "o-", label="|u0 − u(t0)|")
    ax.loglog(N, [r.midpoint_error for r in conv.rows], "s-", label="|u0 − u(t0 + h/2)|")
    ax.loglog(N, conv.rows[0].abs_error * N[0] / N, "k:", label="slope −1")
    ax.loglog(N, conv.rows[0].midpoint_error * (N[0] / N) ** 2, "k--", label="slope −2")
    ax.set_xlabel("intervals N")
    ax.set_ylabel("error [rad/s²]")
    ax.set_title(f"First control of the transcribed OCP, T = {conv.horizon:g} s")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)


def _figure_discretisation(grid: np.ndarray, limit: float, wd_max: float,
                           criterion: DampingCriterion, path: Path) -> None:
    radius = sampled_spectral_radius(grid)
    zeta = sampled_equivalent_damping(grid)
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    ax1.plot(grid, radius, label="spectral radius")
    ax1.plot(grid, zeta, label="equivalent ζ")
    ax1.axhline(1.0, color="k", lw=0.6)
    ax1.axhline(criterion.zeta_min, color="C1", ls=":", lw=0.8,
                label=f"ζ_min = {criterion.zeta_min:g}")
    ax1.axvline(limit, color="r", ls="--", lw=0.8, label=f"stability limit {limit:.3g}")
    ax1.axvline(wd_max, color="g", ls="--", lw=0.8, label=f"well damped ≤ {wd_max:.3g}")
    ax1.set_xlabel("h/T")
    ax1.set_ylim(-0.2, 1.4)
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    ax1.set_title("Sampled loop Φ + ΓK")
    for k, s in enumerate((0.1, 0.3, 0.45)):
        c = compare_responses(s, duration_over_T=4.0)
        if k == 0:
            ax2.plot(c.t, 1.0 - c.e_continuous, "k", lw=1.5, label="continuous")
        ax2.plot(c.t, 1.0 - c.e_sampled, lw=1.0, label=f"sampled, h/T = {s:g}")
    label_axes(ax2, xlabel="t/T", ylabel="position 1 − e [rad]",
               title="Response to a unit initial error", legend_size=8)
    fig.tight_layout()
    save_figure(fig, path)


def _figure_tuning(table_rows: list[tuple[float, LoopMetrics]], path: Path) -> None:
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    law = MinEnergyLaw(STUDY_HORIZON)
    t = np.linspace(0.0, 5.0 * STUDY_HORIZON, 1001)
    resp = control.step_response(closed_loop_tf(law.kp, law.kd), timepts=t)
    resp_nk = control.step_response(control.tf([law.kp], [1.0, law.kd, law.kp]), timepts=t)
    ax1.plot(t / STUDY_HORIZON, np.asarray(resp.outputs).ravel(),
             label="(kd s + kp)/(s² + kd s + kp)")
    ax1.plot(t / STUDY_HORIZON, np.asarray(resp_nk.outputs).ravel(),
             label="kp/(s² + kd s + kp) (no kick)")
    label_axes(ax1, xlabel="t/T", ylabel="position [rad]",
               title="Step responses (any T, in t/T)", legend_size=8)
    T = np.array([r[0] for r in table_rows])
    ax2.loglog(T, [r[1].bandwidth for r in table_rows], "o-", label="−3 dB bandwidth [rad/s]")
    ax2.loglog(T, [r[1].omega_n for r in table_rows], "s-", label="ωn [rad/s]")
    ax2b = ax2.twinx()
    ax2b.semilogx(T, [r[1].sensitivity_peak for r in table_rows], "k^--", label="Ms")
    ax2b.set_ylim(0.0, 1.5)
    ax2b.set_ylabel("Ms [-]")
    ax2.set_xlabel("horizon T [s]")
    ax2.set_title("Bandwidth and sensitivity peak vs T")
    ax2.grid(True, which="both", alpha=0.3)
    lines = ax2.get_legend_handles_labels()
    lines_b = ax2b.get_legend_handles_labels()
    ax2.legend(lines[0] + lines_b[0], lines[1] + lines_b[1], fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def _figure_design_plane(rows: list[ComparisonRow], path: Path) -> None:
    fig = MplFigure(figsize=(6.0, 4.5))
    ax = fig.add_subplot()
    styles = {"LQR": ("o", "C0"), "pole placement": ("s", "C1"), "min-energy": ("*", "C3")}
    for fam, (marker, color) in styles.items():
        sel = [r.metrics for r in rows if r.family == fam]
        ax.scatter([m.omega_n * STUDY_HORIZON for m in sel], [m.zeta for m in sel],
                   marker=marker, color=color, s=160 if fam == "min-energy" else 40,
                   label=fam, zorder=3 if fam == "min-energy" else 2)
    ax.axhline(1.0 / math.sqrt(2.0), color="k", ls=":", lw=0.8,
               label="ζ = 1/√2 (Ms > 1 below)")
    label_axes(ax, xlabel="ωn·T [-]", ylabel="ζ [-]", title="Designs in the ζ–ωn plane",
               legend_size=8, which="both")
    fig.tight_layout()
    save_figure(fig, path)


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the law study and save its figures under ``out_dir/figures/``.

    Args:
        out_dir: report directory.
        quick: fewer h/T rows, horizons and figure points (a few seconds); the key numbers
            do not change.

    Returns:
        The :class:`studies.base.StudyResult` (tables ``convergence``, ``gains``,
        ``discretisation``, ``tuning``, ``lqr_comparison``).
    """
    out = Path(out_dir)
    criterion = DampingCriterion()
    conv = convergence_study(STUDY_HORIZON, DEFAULT_INTERVALS, e0=STUDY_E0, edot0=STUDY_EDOT0)
    gains, keys_g, _ = _gains_table()
    sigmas = ([0.05, 0.2, 1 / 3, 0.4, 0.49, 0.55] if quick else
              [0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 1 / 3, 0.35, 0.4, 0.45, 0.49,
               0.5, 0.55])
    disc, keys_d = _discretisation(sigmas, criterion)
    horizons = [0.05, 0.2, 1.0] if quick else [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
    tune_rows = tuning_table(horizons)
    comparison = compare_designs(STUDY_HORIZON)
    figs = out / "figures"
    _figure_convergence(conv, figs / "law_convergence.png")
    grid = np.linspace(0.005, 0.6, 120 if quick else 400)
    _figure_discretisation(grid, keys_d["h_over_T_stability_limit"],
                           keys_d["h_over_T_well_damped_max"], criterion,
                           figs / "law_discretisation.png")
    _figure_tuning(tune_rows, figs / "law_tuning.png")
    _figure_design_plane(comparison, figs / "law_design_plane.png")
    m1 = next(m for T, m in tune_rows if T == STUDY_HORIZON)
    key_numbers = {
        **keys_g,
        "analytic_u0": conv.analytic_u0,
        "u0_error_N_max": conv.rows[-1].abs_error,
        "N_max": float(conv.rows[-1].N),
        "observed_order": conv.observed_order,
        "observed_order_midpoint": conv.observed_order_midpoint,
        **keys_d,
        "bandwidth_times_T": m1.bandwidth * STUDY_HORIZON,
        "sensitivity_peak": m1.sensitivity_peak,
        "overshoot_pct": m1.overshoot_pct,
        "overshoot_no_kick_pct": m1.overshoot_no_kick_pct,
        "settling_time_over_T": m1.settling_time / STUDY_HORIZON,
    }
    intro = (
        "The seed's minimum-energy terminal law (§4.1.2, (4.5)–(4.12)) with the sign of "
        "erratum 4: e = q_d − q, q̈ = q̈_d + u, so ë = −u; J = ½∫ρu² over [t0, t0 + T] with "
        "x(t0 + T) = 0. Derived symbolically in CasADi (controllability Gramian), read as a "
        "receding-horizon feedback at t0, it gives u = (6/T²)e + (4/T)ė with ζ = 2/√6 and "
        "ωn = √6/T; ρ drops out. The same problem transcribed with CasADi Opti (multiple "
        "shooting, exact ZOH) and solved with IPOPT converges to it. The seed's DISCR3 "
        "(exact ZOH) sampled loop is stable for h/T < 1/2. Gain tuning, LQR and pole "
        "placement use python-control.")
    return StudyResult(
        name="law", title="Minimum-energy terminal control law", intro=intro,
        tables=[_convergence_table(conv), gains, disc, _tuning_table(tune_rows),
                _comparison_table(comparison)],
        figures=[
            Figure("law_convergence.png", "First control of the transcribed OCP against the "
                   "analytic law: first order in N, second order against the midpoint value."),
            Figure("law_discretisation.png", "Sampled loop: spectral radius and equivalent "
                   "damping vs h/T, and sampled vs continuous responses (no seed figure)."),
            Figure("law_tuning.png", "Step responses in t/T, and bandwidth, ωn and Ms vs T."),
            Figure("law_design_plane.png", "The law among LQR and pole-placement designs in "
                   "the ζ–ωn plane."),
        ],
        key_numbers=key_numbers,
    )
