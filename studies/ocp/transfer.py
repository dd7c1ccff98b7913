"""Study: full nonlinear optimal control of the 6R robot against the seed's law (problems 1, 3).

``run(out_dir, quick=False)`` solves the terminal transfer (rest at q_d(0) onto the reference at
T = 0.3 s) on the full robot and compares it with the law run in closed loop on the same
boundary conditions. Tables: ``transfer`` (energy, peak torque per joint, final error: OCP,
analytic law, simulated law), ``coincidence`` (∫uᵀu without limits: OCP = law up to
discretisation, against N), ``torque_limited`` (limits that bind: where OCP and law part),
``tau_multistart`` (∫τᵀτ from several starts: spread), ``solvers`` (IPOPT against fatrop),
``mpc`` (problem 3: the law's fixed time-to-go against a nonlinear MPC) and, in full mode,
``tau_levers`` (what formulation, scaling and start do to ∫τᵀτ). No timings: they go to the
benchmark (:mod:`studies.bench.ocp`).

Key numbers are computed with the same settings in quick and full mode; values at solver- or
round-off level enter them as decade bounds, so they do not differ across machines.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure as MplFigure

from spraybench.models.robot.model import Robot, load_robot
from spraybench.ocp.control.law_numeric import observed_order
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import solve
from spraybench.ocp.nlp.trajectory_eval import reconstruct
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.robot.transfer import (
    TRANSFER_RATE_LIMIT,
    SimulatedLaw,
    TransferConfig,
    TransferResult,
    binding_torque_limits,
    default_reference,
    law_motion,
    motion_trajectory,
    simulate_law,
    solve_transfer,
    structure_summary,
    transfer_problem,
)
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.io import save_figure

#: The transfer's intervals in the transfer, limited and solver tables.
STUDY_N = 100
#: ∫τᵀτ multi-start for the key numbers (both modes) and in full mode for the tables.
TAU_N_KEYS = 30
TAU_N_FULL = 100
COINCIDENCE_N = (10, 20, 40, 80, 160)
QUICK_COINCIDENCE_N = (20, 40)
#: Simulator rates for the law's closed loop [Hz].
SIM_RATES = (2000.0, 8000.0)
QUICK_SIM_RATES = (2000.0,)
JOINTS = tuple(f"j{i + 1}" for i in range(6))
#: Length of the receding-horizon runs [s] (quick: shorter).
MPC_DURATION_S = 1.5
QUICK_MPC_DURATION_S = 0.3
#: Spreads of the ∫τᵀτ optima below this [%] (1e-6 relative) are at the solver's tolerance:
#: the key number reports this floor instead of machine-dependent noise.
TAU_SPREAD_FLOOR_PCT = 1e-4
#: IPOPT and fatrop "agree" when their objectives differ by less than this (relative).
SOLVER_AGREEMENT = 1e-6


def _bound(x: float) -> str:
    """A round-off-level value as a decade bound (``< 1e-14``), stable across machines."""
    if x == 0.0:
        return "0"
    return f"< 1e{math.ceil(math.log10(abs(x)) + 1e-12)}"


def _sig(x: float, digits: int = 7) -> float:
    """``x`` rounded to ``digits`` significant digits (solver-level noise removed)."""
    return float(f"{x:.{digits}g}")


def _small(x: float, threshold: float = 1e-9) -> object:
    """Solver/round-off-level values as decade bounds, others as numbers."""
    return _bound(x) if abs(x) < threshold else x


# ---------------------------------------------------------------------- tables
def _transfer_table(u: TransferResult, tau: TransferResult, sims: dict[float, SimulatedLaw]
                    ) -> Table:
    rows: list[list[object]] = []
    for res, label in ((u, "∫uᵀu"), (tau, "∫τᵀτ")):
        obj = res.config.objective
        fo = res.summary()["final_error_ocp"]
        fl = res.summary()["final_error_law"]
        rows.append([label, f"OCP (N = {res.problem.intervals})", res.energy_ocp,
                     *res.ocp.peak_torque(), _small(fo["position_rad"], 1e-12),
                     _small(fo["rate_rad_s"], 1e-12)])
        rows.append([label, "law, analytic closed loop", res.energy_law,
                     *res.law.peak_torque(), _small(fl["position_rad"], 1e-12),
                     _small(fl["rate_rad_s"], 1e-12)])
        for rate, s in sims.items():
            energy = s.energy_u if obj == "u" else s.energy_tau
            rows.append([label, f"law, simulator {rate:g} Hz", energy, *s.peak_torque,
                         s.final_position_error, s.final_rate_error])
    note = (f"Terminal transfer of the seed's start-up: at rest at q_d(0), onto "
            f"(q_d(T), q̇_d(T)) at T = {u.problem.horizon:g} s, reference "
            f"'{u.problem.reference.name if u.problem.reference else ''}' (q̇_d(0) up to "
            "0.5 rad/s, nozzle 0.5–0.9 m/s). Energy on each row's own index: ∫uᵀu [rad²/s³] "
            "(the seed's (4.8) with ρ = 1, without the ½) or ∫τᵀτ [N²m²s]. OCP: inverse-dynamics "
            "form, first-order hold, RK4 multiple shooting, IPOPT, warm-started from the law; "
            f"joint limits of the robot file and |q̇| ≤ {TRANSFER_RATE_LIMIT:g} rad/s; no torque "
            "limits. Law: shrinking horizon T − t; analytic = exact computed torque (q = q_d − "
            "e(t), τ = RNEA); simulator = ocp.control.simulate, continuous computed torque, "
            "the horizon floored at one period (first order in the period). Peak torques on a "
            "dense grid reconstructed with the robot's own functions; final errors against "
            "q_d(T), q̇_d(T).")
    return Table(name="transfer", title="Terminal transfer: OCP against the law",
                 columns=["index", "method", "energy", *(f"peak |τ| {j} [N m]" for j in JOINTS),
                          "final |q − q_d| [rad]", "final |q̇ − q̇_d| [rad/s]"],
                 rows=rows, note=note)


def _coincidence(robot: Robot, Ns: tuple[int, ...]) -> tuple[Table, dict[str, float],
                                                             dict[str, list[float]]]:
    rows: list[list[object]] = []
    series: dict[str, list[float]] = {}
    for hold in ("foh", "zoh"):
        dq, dv, gap = [], [], []
        for N in Ns:
            # the invariant check decides itself: the law is infeasible for the ZOH NLP
            res = solve_transfer(robot, None, TransferConfig(intervals=N, hold=hold))
            law_nodes = law_motion(res.problem)(res.problem.node_times())
            d_q = float(np.abs(res.best.output("q") - law_nodes["q"]).max())
            d_v = float(np.abs(res.best.output("qd") - law_nodes["qd"]).max())
            g = res.energy_ocp / res.energy_law - 1.0
            dq.append(d_q)
            dv.append(d_v)
            gap.append(g)
            # FOH: solver-level differences as decade bounds; ZOH: discretisation errors
            tiny = 1e-6 if hold == "foh" else 1e-12
            rows.append([hold, N, _small(d_q, tiny), _small(d_v, tiny), _small(g, tiny),
                         res.best.iterations])
        if hold == "zoh":
            rows.append([hold, "observed order", observed_order(Ns, dq), observed_order(Ns, dv),
                         observed_order(Ns, gap), ""])
        series[f"{hold}_q"] = dq
        series[f"{hold}_gap"] = gap
    note = ("∫uᵀu without torque limits, OCP (inverse form, RK4 shooting) against the law's "
            "analytic closed loop at the nodes. With a first-order hold (u piecewise linear) "
            "the law's affine u(t) is inside the transcription and RK4 integrates ë = −u "
            "exactly: the OCP *is* the law, at every N, to solver precision (shown as decade "
            "bounds). With a zero-order hold (u piecewise constant) the law is not "
            "representable: the ZOH optimum costs more than the law (energy gap > 0, a "
            "restriction of the control space can only cost more) and converges to it at "
            "second order in h. The ZOH gap is not a violation of 'OCP ≤ law': the law is not "
            "a feasible point of the ZOH NLP; the invariant is checked on the FOH rows.")
    i20, i40 = Ns.index(20), Ns.index(40)
    keys = {"coincidence_zoh_energy_order_20_40": _sig(
        math.log2(series["zoh_gap"][i20] / series["zoh_gap"][i40]), 4)}
    table = Table(name="coincidence", title="∫uᵀu without limits: OCP and law coincide",
                  columns=["hold", "N", "max |q_OCP − q_law| [rad]",
                           "max |q̇_OCP − q̇_law| [rad/s]", "energy OCP/law − 1", "iterations"],
                  rows=rows, note=note)
    return table, keys, series


def _limited_table(free: TransferResult, lim: TransferResult, saturated: SimulatedLaw
                   ) -> Table:
    limits = lim.problem.torque_limits
    assert limits is not None
    law_peak, ocp_peak = lim.law.peak_torque(), lim.ocp.peak_torque()
    law_nodes = law_motion(lim.problem)(lim.problem.node_times())
    dq = np.abs(lim.best.output("q") - law_nodes["q"]).max(axis=0)
    rows: list[list[object]] = []
    for j in range(6):
        rows.append([JOINTS[j], limits[j], law_peak[j], ocp_peak[j],
                     max(law_peak[j] - limits[j], 0.0), "yes" if law_peak[j] > limits[j]
                     else "no", dq[j]])
    sat = saturated
    note = (f"∫uᵀu, N = {lim.problem.intervals}. Limits: 0.8 × the law's peak torque, but at "
            "least 1.1 × the torque that holds the arm at rest along the law's path and at "
            "least 5 N m; they bind on the joints marked 'yes'. The law, unconstrained, "
            "exceeds them (it is then not a feasible point, and the OCP must cost more): "
            f"energy law {free.energy_law:.8g}, OCP without limits {free.energy_ocp:.8g}, OCP "
            f"with limits {lim.energy_ocp:.8g} (ratio {lim.energy_ocp / lim.energy_law:.6f}). "
            "The OCP rides the limits and redistributes the catch-up: the last column is the "
            "largest joint-position difference from the law's closed loop. The law with its "
            "torque saturated at the same limits (simulator, "
            f"{sat.rate_hz:g} Hz) misses the terminal state: final |q − q_d| = "
            f"{sat.final_position_error:.3g} rad, |q̇ − q̇_d| = "
            f"{sat.final_rate_error:.3g} rad/s, ∫uᵀu = {sat.energy_u:.6g}. "
            "Between the nodes the OCP's torque, recomputed with the robot's RNEA on a dense "
            f"grid, exceeds a limit by at most {_excess(lim)} N m.")
    return Table(name="torque_limited", title="Binding torque limits: where OCP and law part",
                 columns=["joint", "limit [N m]", "law peak [N m]", "OCP peak [N m]",
                          "law excess [N m]", "binding", "max |q_OCP − q_law| [rad]"],
                 rows=rows, note=note)


def _mpc_table(robot: Robot, duration: float) -> Table:
    from spraybench.ocp.robot.mpc import MPCConfig, binding_limits_for_run, receding_law, run_mpc

    ref = default_reference()
    T = 0.3
    lim = binding_limits_for_run(robot, ref, T, duration)
    rows: list[list[object]] = []
    for label, limits in (("none", None), ("binding", lim)):
        law = receding_law(robot, ref, horizon_s=T, duration_s=duration, torque_limits=limits)
        rows.append(["law, fixed T (simulator 2000 Hz)", label, law["max_tracking_error_rad"],
                     law["final_tracking_error_rad"], law["energy_u"], law["energy_tau"],
                     *law["peak_torque_Nm"][:2], law["max_torque_limit_excess_Nm"], "", ""])
        for solver in ("ipopt", "fatrop"):
            r = run_mpc(robot, ref, MPCConfig(horizon_s=T, duration_s=duration,
                                              torque_limits=limits, solver=solver))
            s = r.summary()
            rows.append([f"NMPC, {solver}", label, s["max_tracking_error_rad"],
                         s["final_tracking_error_rad"], s["energy_u"], s["energy_tau"],
                         *s["peak_torque_Nm"][:2], s["max_torque_limit_excess_Nm"],
                         s["iterations_mean"], s["solves"]])
    note = (f"The seed's start-up over {duration:g} s of the reference: the law with the fixed "
            f"time-to-go T = {T:g} s (receding horizon; with 'binding' limits its computed "
            "torque saturates) against a nonlinear MPC that solves the terminal OCP over "
            f"[t, t + {T:g} s] (∫uᵀu, inverse form, 15 intervals) every 20 ms on the full "
            "robot and applies the first interval (plant: exact computed torque). Binding "
            f"limits: {np.round(lim, 1).tolist()} N m — the transfer's set raised to 1.1 × the "
            "torque that tracks the reference itself over the run (else the reference becomes "
            "infeasible later on). Without limits the MPC is the law up to the re-planning "
            "period (first order in it, tests/test_ocp_mpc.py); with them it rides the joint-1 "
            "limit instead of saturating. Time per solve: the benchmark.")
    return Table(name="mpc", title="Receding horizon: the law's fixed T against NMPC",
                 columns=["controller", "torque limits", "max |e| [rad]", "final |e| [rad]",
                          "∫uᵀu [rad²/s³]", "∫τᵀτ [N²m²s]", "peak |τ1| [N m]",
                          "peak |τ2| [N m]", "limit excess [N m]", "iterations (mean)",
                          "solves"], rows=rows, note=note)


def _excess(res: TransferResult) -> str:
    v = res.ocp_model_violations.get("torque limit")
    return "0" if v is None or v.amount == 0.0 else f"{v.amount:.2g}"


def _multistart_table(tau: TransferResult) -> tuple[Table, dict[str, float]]:
    best = tau.best
    q_best = best.output("q")
    rows: list[list[object]] = []
    for s in tau.starts:
        sol = s.solution
        q = sol.output("q")
        rows.append([s.start, "success" if sol.success else sol.status, sol.objective,
                     sol.objective / tau.energy_law, sol.iterations,
                     _small(float(np.abs(q - q_best)[:, :3].max()), 1e-9),
                     _small(float(np.abs(q - q_best)[:, 3:].max()), 1e-9)])
    ok = [s for s in tau.starts if s.solution.success]
    spread = tau.spread_pct
    shown = _bound(spread) if spread < 1e-9 else f"{spread:.3g}"
    saving = 100 * (1 - tau.energy_ocp / tau.energy_law)
    note = (f"∫τᵀτ, N = {tau.problem.intervals}, one NLP solved from every start (law's closed "
            "loop; linear interpolation of the boundary states; gravity compensation at rest "
            "at q(0); three seeded random perturbations a·sin²(πt/T) of the law, a ~ N(0, "
            f"0.05² rad²)). {len(ok)} of {len(tau.starts)} starts converge; spread of their "
            f"optima (max − min)/min = {shown} %. The law is a feasible point and "
            f"costs {tau.energy_law:.8g}; the optimum is {saving:.3g} % lower."
            " ∫τᵀτ is non-convex (gravity) and nearly flat in the wrist: joints 4–6 carry "
            "little torque, so their trajectories differ more between starts than the cost "
            "does (last two columns). The optimum moves the wrist at its rate limit "
            f"|q̇| ≤ {TRANSFER_RATE_LIMIT:g} rad/s (an assumption, see ocp/robot/transfer.py) to "
            "shift the wrist's mass and ease joints 2–3 (figure), so the saving depends on that "
            "limit; without it the wrist runs at ~85 rad/s (levers table). Path constraints "
            "are also imposed at the interval midpoints.")
    keys = {"transfer_tau_spread_pct": (TAU_SPREAD_FLOOR_PCT if spread <= TAU_SPREAD_FLOOR_PCT
                                        else _sig(spread, 2)),
            "transfer_tau_energy_ratio_ocp_over_law": _sig(tau.energy_ocp / tau.energy_law),
            "transfer_tau_starts_converged": float(len(ok))}
    table = Table(name="tau_multistart", title="∫τᵀτ from several starts",
                  columns=["start", "status", "∫τᵀτ [N²m²s]", "/ law", "iterations",
                           "max |q − q_best| j1–j3 [rad]", "max |q − q_best| j4–j6 [rad]"],
                  rows=rows, note=note)
    return table, keys


def _solvers_table(pairs: list[tuple[str, TransferResult, OCPSolution]]
                   ) -> tuple[Table, float, bool]:
    rows: list[list[object]] = []
    worst, detected = 0.0, True
    for label, ip, fs in pairs:
        rel = abs(fs.objective / ip.best.objective - 1.0)
        dx = float(np.abs(fs.x - ip.best.x).max())
        st = structure_summary(fs, ip.problem.intervals)
        detected &= bool(st["detected"])
        worst = max(worst, rel)
        rows.append([label, ip.best.iterations, fs.iterations, ip.best.objective,
                     _small(rel, 1e-6), _small(dx, 1e-9),
                     f"N = {st['N']}, nx = {st['nx_first']}, nu = {st['nu_first']}"])
    note = ("The same NLP (same variables, rows and scaling, SX graph) solved by IPOPT "
            "(MUMPS) and by fatrop (Riccati-based), both from the law and at tol = 1e-8. "
            "fatrop's structure_detection 'auto' read N stages of nx states and nu controls "
            "from the Jacobian's sparsity (last column): the transcription's stage structure. "
            "The objectives agree to the tolerance; the states to about √tol where an "
            "inequality is active with a small multiplier (at tol = 1e-10 they agree to "
            "1e-5, see tests/test_ocp_transfer.py).")
    table = Table(name="solvers", title="IPOPT against fatrop",
                  columns=["problem", "IPOPT iterations", "fatrop iterations", "objective",
                           "relative difference", "max state difference", "fatrop structure"],
                  rows=rows, note=note)
    return table, worst, detected


def _levers_table(robot: Robot) -> Table:
    """∫τᵀτ: what scaling, formulation and the initial guess do to the solver (N = 20)."""
    N = 20
    default = TranscriptionOptions(path_inside=True)
    variants = [
        ("inverse, FOH, Gauss cost, scaled (default)", "inverse", "foh", default, True),
        ("… cost at the RK4 stages", "inverse", "foh",
         TranscriptionOptions(path_inside=True, quadrature="rk4"), True),
        ("… unscaled", "inverse", "foh", TranscriptionOptions(path_inside=True, scale=False),
         True),
        ("… no rate limits", "inverse", "foh", default, False),
        ("forward, ZOH τ, Gauss cost, scaled", "forward", "zoh", default, True),
        ("forward, ZOH τ, RK4 cost, unscaled, nodes only", "forward", "zoh",
         TranscriptionOptions(quadrature="rk4", scale=False), True),
    ]
    rows: list[list[object]] = []
    for label, dynamics, hold, trans, rate in variants:
        cfg = TransferConfig(intervals=N, objective="tau", dynamics=dynamics, hold=hold,
                             transcription=trans,
                             rate_limits=np.full(6, TRANSFER_RATE_LIMIT) if rate else None)
        res = solve_transfer(robot, None, cfg, starts=("law", "linear"))
        for st in res.starts:
            sol = st.solution
            dense = reconstruct(res.problem, sol.x, sol.w).energy("tau")
            rows.append([label, st.start, "success" if sol.success else sol.status,
                         sol.iterations, sol.objective / res.energy_law,
                         dense / res.energy_law, float(np.abs(sol.output("qd")).max())])
    note = (f"∫τᵀτ, N = {N}, starts from the law and from a linear interpolation. Levers that "
            "bring the iteration count down honestly: the inverse form (linear dynamics; the "
            "nonlinearity only in the cost and the torque rows), scaling (:mod:`ocp.nlp.scaling`: "
            "states and controls by the law's magnitudes rounded to powers of two, torque rows "
            "by the limits, the cost by the law's), a cost quadrature on the trajectory "
            "(Gauss points; the RK4-stage quadrature evaluates the cost at Euler-predicted "
            "states, which the optimiser exploits at coarse N — compare the NLP's and the "
            "dense model value), and the rate limit, without which the nearly cost-free wrist "
            "runs at tens of rad/s. '/ law (dense)' recomputes the cost of the returned "
            "trajectory with the robot's RNEA on a dense grid. Timings: the benchmark.")
    return Table(name="tau_levers", title="∫τᵀτ: formulation, scaling and start",
                 columns=["variant", "start", "status", "iterations", "∫τᵀτ / law (NLP)",
                          "∫τᵀτ / law (dense)", "max |q̇| [rad/s]"], rows=rows, note=note)


# ---------------------------------------------------------------------- figures
def _figure_limited(lim: TransferResult, path: Path) -> None:
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    limits = lim.problem.torque_limits
    for data, style, name in ((lim.law, "--", "law"), (lim.ocp, "-", "OCP")):
        order = np.argsort(data.t)
        for j, color in ((0, "C0"), (1, "C1")):
            ax1.plot(data.t[order], data.tau[order, j], style, color=color,
                     label=f"{name} τ{j + 1}")
    if limits is not None:
        for j, color in ((0, "C0"), (1, "C1")):
            ax1.axhline(limits[j], color=color, lw=0.6, ls=":")
            ax1.axhline(-limits[j], color=color, lw=0.6, ls=":")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("torque [N m]")
    ax1.set_title("Torque-limited transfer, joints 1–2 (limits dotted)")
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=7)
    qr = lim.problem.reference_samples
    for data, style in ((lim.law, "--"), (lim.ocp, "-")):
        order = np.argsort(data.t)
        e = qr(data.t[order])[0] - data.q[order]
        for j in range(3):
            ax2.plot(data.t[order], e[:, j], style, color=f"C{j}",
                     label=f"{'law' if style == '--' else 'OCP'} e{j + 1}")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("e = q_d − q [rad]")
    ax2.set_title("Tracking error during the transfer")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)


def _figure_coincidence(Ns: tuple[int, ...], series: dict[str, list[float]], path: Path) -> None:
    fig = MplFigure(figsize=(6.0, 4.0))
    ax = fig.add_subplot()
    floor = 1e-16
    ax.loglog(Ns, np.maximum(series["zoh_q"], floor), "o-", label="ZOH: max |q_OCP − q_law|")
    ax.loglog(Ns, np.maximum(series["zoh_gap"], floor), "s-", label="ZOH: energy OCP/law − 1")
    ax.loglog(Ns, np.maximum(np.abs(series["foh_q"]), floor), "o--",
              label="FOH: max |q_OCP − q_law|")
    ref = series["zoh_gap"][0] * (np.asarray(Ns, dtype=float) / Ns[0]) ** -2.0
    ax.loglog(Ns, ref, "k:", lw=0.8, label="slope −2")
    ax.set_xlabel("N")
    ax.set_title("∫uᵀu without limits: OCP → law")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def _figure_tau(tau: TransferResult, path: Path) -> None:
    fig = MplFigure(figsize=(10.0, 4.0))
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for data, style, name in ((tau.law, "--", "law"), (tau.ocp, "-", "∫τᵀτ optimum")):
        order = np.argsort(data.t)
        for j in range(3):
            ax1.plot(data.t[order], data.tau[order, j], style, color=f"C{j}",
                     label=f"{name} τ{j + 1}")
        for j in range(3, 6):
            ax2.plot(data.t[order], data.qd[order, j], style, color=f"C{j}",
                     label=f"{name} q̇{j + 1}")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("torque [N m]")
    ax1.set_title("Joints 1–3: torques of the ∫τᵀτ optimum and the law")
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=7, ncol=2)
    ax2.axhline(TRANSFER_RATE_LIMIT, color="k", lw=0.6, ls=":")
    ax2.axhline(-TRANSFER_RATE_LIMIT, color="k", lw=0.6, ls=":")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("rate [rad/s]")
    ax2.set_title("Wrist rates (limit dotted)")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)


# ---------------------------------------------------------------------- run
def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the OCP study and save its figures under ``out_dir/figures/``.

    Args:
        out_dir: report directory.
        quick: fewer N in the coincidence table, one simulator rate, the ∫τᵀτ tables at
            N = 30 instead of 100, no ∫τᵀτ row in the solver table, no levers table; the key
            numbers do not change.

    Returns:
        The :class:`studies.base.StudyResult`.
    """
    out = Path(out_dir)
    robot = load_robot()
    ref = default_reference()
    free = solve_transfer(robot, ref, TransferConfig(intervals=STUDY_N))
    problem = transfer_problem(robot, ref, TransferConfig(intervals=STUDY_N))
    law = motion_trajectory(problem, law_motion(problem), "law")
    limits = binding_torque_limits(problem, law)
    lim = solve_transfer(robot, ref, TransferConfig(intervals=STUDY_N, torque_limits=limits))
    tau_keys_run = solve_transfer(robot, ref, TransferConfig(intervals=TAU_N_KEYS,
                                                             objective="tau"))
    tau = tau_keys_run if quick else solve_transfer(
        robot, ref, TransferConfig(intervals=TAU_N_FULL, objective="tau"))
    rates = QUICK_SIM_RATES if quick else SIM_RATES
    sims = {r: simulate_law(free.problem, rate_hz=r) for r in rates}
    saturated = simulate_law(free.problem, rate_hz=rates[0], torque_limits=limits)
    Ns = QUICK_COINCIDENCE_N if quick else COINCIDENCE_N
    coincidence, keys_c, series = _coincidence(robot, Ns)
    multistart, keys_t = _multistart_table(tau)
    _, keys_t = _multistart_table(tau_keys_run)
    pairs = [(f"∫uᵀu with limits, N = {STUDY_N}", lim, solve(lim.nlp, lim.law_guess, "fatrop"))]
    _, worst, detected = _solvers_table(pairs)  # the key numbers: the same pair in both modes
    if not quick:
        pairs.append((f"∫τᵀτ, N = {tau.problem.intervals}, from the law", _from_law(tau),
                      solve(tau.nlp, tau.law_guess, "fatrop")))
    solvers, _, _ = _solvers_table(pairs)
    tables = [_transfer_table(free, tau, sims), coincidence,
              _limited_table(free, lim, saturated), multistart, solvers,
              _mpc_table(robot, QUICK_MPC_DURATION_S if quick else MPC_DURATION_S)]
    if not quick:
        tables.append(_levers_table(robot))
    figs = out / "figures"
    _figure_limited(lim, figs / "ocp_torque_limited.png")
    _figure_coincidence(Ns, series, figs / "ocp_coincidence.png")
    _figure_tau(tau, figs / "ocp_tau.png")
    binding = int(np.sum(law.peak_torque() > limits))
    key_numbers = {
        "transfer_u_energy_ratio_ocp_over_law": _sig(free.energy_ocp / free.energy_law, 9),
        "transfer_u_energy_law": _sig(free.energy_law, 10),
        "transfer_u_limited_energy_ratio_ocp_over_law": _sig(lim.energy_ocp / lim.energy_law),
        "transfer_u_limited_binding_joints": float(binding),
        **keys_t,
        **keys_c,
        "ipopt_fatrop_objectives_agree": 1.0 if worst < SOLVER_AGREEMENT else 0.0,
        "fatrop_structure_detected": 1.0 if detected else 0.0,
    }
    intro = (
        "Issue 7, problem 1: the seed's start-up (robot at rest at q_d(0) while the reference "
        "moves) as an optimal-control problem on the complete nonlinear robot (RNEA/ABA), "
        "solved with CasADi Opti and IPOPT or fatrop, against the seed's minimum-energy law "
        "run in closed loop on the same boundary conditions with the time-to-go T − t. "
        "Under exact computed torque each joint's error obeys ë = −u (erratum 4), so for the "
        "seed's own index ∫uᵀu the law is the exact optimum of the nonlinear problem as long "
        "as no limit binds — the OCP reproduces it — and the nonlinearity only shows through "
        "the torque: binding torque limits, and the actuator-effort index ∫τᵀτ. On the same "
        "index the OCP never costs more than the law when the law is feasible (checked in "
        "code on every solve). Timings: reports/performance.md.")
    return StudyResult(
        name="ocp", title="Full nonlinear optimal control of the 6R robot (problem 1)",
        intro=intro, tables=tables,
        figures=[
            Figure("ocp_torque_limited.png", "Torque-limited transfer: the OCP rides the limits "
                   "of joints 1–2 where the law exceeds them, and catches up differently."),
            Figure("ocp_coincidence.png", "∫uᵀu without limits: the FOH transcription is the "
                   "law to solver precision; the ZOH one converges to it at second order."),
            Figure("ocp_tau.png", "∫τᵀτ optimum against the law: torques of joints 1–3 and the "
                   "wrist rates (limit dotted)."),
        ],
        key_numbers=key_numbers)


def _from_law(res: TransferResult) -> TransferResult:
    """The result as seen from the law start (for a like-for-like solver comparison)."""
    from dataclasses import replace

    law_start = next(s for s in res.starts if s.start == "law")
    return replace(res, best=law_start.solution)
