"""Tables of the OCP study: the transfer against the law, coincidence, limits, starts, solvers.

One function per table of :mod:`studies.ocp.transfer`; each returns the table (and, where the
study needs them, its key numbers). Values at solver or round-off level are shown as decade
bounds (:func:`bound`) so that the tables do not differ across machines.
"""

from __future__ import annotations

import math

import numpy as np

from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointTrajectory
from spraybench.ocp.control.law_numeric import observed_order
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.trajectory_eval import reconstruct
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.robot.law_transfer import HOLD_MARGIN, LIMIT_FRACTION, MIN_TORQUE_LIMIT_NM
from spraybench.ocp.robot.mpc import (
    REALTIME_HORIZON_S,
    REALTIME_INTERVALS,
    MPCConfig,
    binding_limits_for_run,
    realtime_config,
    receding_law,
    run_mpc,
)
from spraybench.ocp.robot.starts import RANDOM_AMPLITUDE_RAD, RANDOM_STARTS
from spraybench.ocp.robot.transfer import (
    TRANSFER_RATE_LIMIT,
    SimulatedLaw,
    TransferConfig,
    TransferResult,
    default_reference,
    law_motion,
    solve_transfer,
    structure_summary,
)
from spraybench.studies.base import Table
from spraybench.studies.defaults import keyword_default
from spraybench.studies.io import roundoff, roundoff_text

JOINTS = tuple(f"j{i + 1}" for i in range(6))
#: Two ∫τᵀτ optima within this of the best [%] (1e-6 relative, the solver's tolerance) are
#: the same optimum; the key number counts the starts that reach it (the spread itself, at
#: round-off level, is machine noise and is shown only as a bound).
TAU_AGREE_PCT = 1e-4
#: The receding-horizon settings of the MPC table (the defaults).
MPC = MPCConfig()


def _word(n: int) -> str:
    """A small count in words (``three``), else in digits."""
    words = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
    return words[n] if 0 <= n < len(words) else str(n)


def _exp(x: float) -> str:
    """A number in ``g`` form with a short exponent (``1e-8``, not ``1e-08``)."""
    return f"{x:g}".replace("e-0", "e-")


def sig(x: float, digits: int = 7) -> float:
    """``x`` rounded to ``digits`` significant digits (solver-level noise removed)."""
    return float(f"{x:.{digits}g}")


# ---------------------------------------------------------------------- tables
def transfer_table(u: TransferResult, tau: TransferResult, sims: dict[float, SimulatedLaw]
                    ) -> Table:
    """The transfer on both indices: the OCP, the analytic law and the simulated law."""
    rows: list[list[object]] = []
    for res, label in ((u, "∫uᵀu"), (tau, "∫τᵀτ")):
        obj = res.config.objective
        fo = res.summary()["final_error_ocp"]
        fl = res.summary()["final_error_law"]
        rows.append([label, f"OCP (N = {res.problem.intervals})", res.energy_ocp,
                     *res.ocp.peak_torque(), roundoff(fo["position_rad"], 1e-12),
                     roundoff(fo["rate_rad_s"], 1e-12)])
        rows.append([label, "law, analytic closed loop", res.energy_law,
                     *res.law.peak_torque(), roundoff(fl["position_rad"], 1e-12),
                     roundoff(fl["rate_rad_s"], 1e-12)])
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


def coincidence_table(robot: Robot, Ns: tuple[int, ...]) -> tuple[Table, dict[str, float],
                                                             dict[str, list[float]]]:
    """∫uᵀu without limits: OCP = law up to the discretisation, against N (FOH and ZOH).

    Returns:
        The table, its key numbers and the series of the coincidence figure.
    """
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
            rows.append([hold, N, roundoff(d_q, tiny), roundoff(d_v, tiny), roundoff(g, tiny),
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
    keys = {"coincidence_zoh_energy_order_20_40": sig(
        math.log2(series["zoh_gap"][i20] / series["zoh_gap"][i40]), 4)}
    table = Table(name="coincidence", title="∫uᵀu without limits: OCP and law coincide",
                  columns=["hold", "N", "max |q_OCP − q_law| [rad]",
                           "max |q̇_OCP − q̇_law| [rad/s]", "energy OCP/law − 1", "iterations"],
                  rows=rows, note=note)
    return table, keys, series


def limited_table(free: TransferResult, lim: TransferResult, saturated: SimulatedLaw
                   ) -> Table:
    """Binding torque limits: where the OCP and the law (free and saturated) part."""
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
    note = (f"∫uᵀu, N = {lim.problem.intervals}. Limits: {LIMIT_FRACTION:g} × the law's peak "
            f"torque, but at least {HOLD_MARGIN:g} × the torque that holds the arm at rest along "
            f"the law's path and at least {MIN_TORQUE_LIMIT_NM:g} N m; they bind on the joints "
            "marked 'yes'. The law, unconstrained, "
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


def mpc_table(robot: Robot, duration: float) -> Table:
    """Problem 3: the law's fixed time-to-go against NMPC, over ``duration`` [s].

    IPOPT and fatrop, without and with binding limits.
    """
    ref = default_reference()
    T = MPC.horizon_s
    rate = keyword_default(receding_law, "rate_hz")
    lim = binding_limits_for_run(robot, ref, T, duration)
    rows: list[list[object]] = []
    for label, limits in (("none", None), ("binding", lim)):
        law = receding_law(robot, ref, horizon_s=T, duration_s=duration, torque_limits=limits)
        rows.append([f"law, fixed T (simulator {rate:g} Hz)", label, law["max_tracking_error_rad"],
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
    rows += _realtime_rows(robot, ref, duration, rate)
    note = (f"The seed's start-up over {duration:g} s of the reference: the law with the fixed "
            f"time-to-go T = {T:g} s (receding horizon; with 'binding' limits its computed "
            "torque saturates) against a nonlinear MPC that solves the terminal OCP over "
            f"[t, t + {T:g} s] (∫uᵀu, inverse form, {MPC.intervals} intervals) every "
            f"{MPC.period_s * 1000:g} ms on the full "
            "robot and applies the first interval (plant: exact computed torque). Binding "
            f"limits: {np.round(lim, 1).tolist()} N m — the transfer's set raised to 1.1 × the "
            "torque that tracks the reference itself over the run (else the reference becomes "
            "infeasible later on). Without limits the MPC is the law up to the re-planning "
            "period (first order in it, tests/test_ocp_mpc.py); with them it rides the joint-1 "
            "limit instead of saturating. The '100 Hz' rows re-plan every 10 ms: T = "
            f"{REALTIME_HORIZON_S:g} s and N = {REALTIME_INTERVALS} keep the NLP of the 50 Hz "
            "rows (N = 30 at T = 0.3 s would double it), against the law with the same fixed "
            "T; its binding limits are computed for that T. Time per solve: the benchmark "
            "(in the virtual machine and compiled).")
    return Table(name="mpc", title="Receding horizon: the law's fixed T against NMPC",
                 columns=["controller", "torque limits", "max |e| [rad]", "final |e| [rad]",
                          "∫uᵀu [rad²/s³]", "∫τᵀτ [N²m²s]", "peak |τ1| [N m]",
                          "peak |τ2| [N m]", "limit excess [N m]", "iterations (mean)",
                          "solves"], rows=rows, note=note)


def _realtime_rows(robot: Robot, ref: JointTrajectory, duration: float, rate: float
                   ) -> list[list[object]]:
    """The 100 Hz rows: the law with T = 0.15 s against the real-time NMPC (fatrop)."""
    T = REALTIME_HORIZON_S
    lim = binding_limits_for_run(robot, ref, T, duration)
    rows: list[list[object]] = []
    for label, limits in (("none", None), ("binding", lim)):
        law = receding_law(robot, ref, horizon_s=T, duration_s=duration, torque_limits=limits)
        rows.append([f"100 Hz: law, fixed T = {T:g} s (simulator {rate:g} Hz)", label,
                     law["max_tracking_error_rad"], law["final_tracking_error_rad"],
                     law["energy_u"], law["energy_tau"], *law["peak_torque_Nm"][:2],
                     law["max_torque_limit_excess_Nm"], "", ""])
        s = run_mpc(robot, ref, realtime_config(duration_s=duration, torque_limits=limits,
                                                jit=False)).summary()
        rows.append([f"100 Hz: NMPC, fatrop, T = {T:g} s, N = {REALTIME_INTERVALS}", label,
                     s["max_tracking_error_rad"], s["final_tracking_error_rad"], s["energy_u"],
                     s["energy_tau"], *s["peak_torque_Nm"][:2],
                     s["max_torque_limit_excess_Nm"], s["iterations_mean"], s["solves"]])
    return rows


def _excess(res: TransferResult) -> str:
    v = res.ocp_model_violations.get("torque limit")
    return "0" if v is None or v.amount == 0.0 else f"{v.amount:.2g}"


def multistart_table(tau: TransferResult) -> tuple[Table, dict[str, float]]:
    """∫τᵀτ from every start: status, cost and the spread of the optima, with key numbers."""
    best = tau.best
    q_best = best.output("q")
    rows: list[list[object]] = []
    for s in tau.starts:
        sol = s.solution
        q = sol.output("q")
        rows.append([s.start, "success" if sol.success else sol.status, sol.objective,
                     sol.objective / tau.energy_law, sol.iterations,
                     roundoff(float(np.abs(q - q_best)[:, :3].max()), 1e-9),
                     roundoff(float(np.abs(q - q_best)[:, 3:].max()), 1e-9)])
    ok = [s for s in tau.starts if s.solution.success]
    spread = tau.spread_pct
    shown = roundoff_text(spread, ".3g")
    saving = 100 * (1 - tau.energy_ocp / tau.energy_law)
    note = (f"∫τᵀτ, N = {tau.problem.intervals}, one NLP solved from every start (law's closed "
            "loop; linear interpolation of the boundary states; gravity compensation at rest "
            f"at q(0); {_word(RANDOM_STARTS)} seeded random perturbations a·sin²(πt/T) of the law, "
            f"a ~ N(0, {RANDOM_AMPLITUDE_RAD:g}² rad²)). {len(ok)} of {len(tau.starts)} starts "
            "converge; spread of their "
            f"optima (max − min)/min = {shown} %. The law is a feasible point and "
            f"costs {tau.energy_law:.8g}; the optimum is {saving:.3g} % lower."
            " ∫τᵀτ is non-convex (gravity) and nearly flat in the wrist: joints 4–6 carry "
            "little torque, so their trajectories differ more between starts than the cost "
            "does (last two columns). The optimum moves the wrist at its rate limit "
            f"|q̇| ≤ {TRANSFER_RATE_LIMIT:g} rad/s (an assumption, see ocp/robot/transfer.py) to "
            "shift the wrist's mass and ease joints 2–3 (figure), so the saving depends on that "
            "limit; without it the wrist runs at ~85 rad/s (levers table). Path constraints "
            "are also imposed at the interval midpoints.")
    lowest = min(s.solution.objective for s in ok)
    agree = [s for s in ok if 100 * (s.solution.objective - lowest) / lowest <= TAU_AGREE_PCT]
    keys = {"transfer_tau_starts_agree": float(len(agree)),
            "transfer_tau_energy_ratio_ocp_over_law": sig(tau.energy_ocp / tau.energy_law),
            "transfer_tau_starts_converged": float(len(ok))}
    table = Table(name="tau_multistart", title="∫τᵀτ from several starts",
                  columns=["start", "status", "∫τᵀτ [N²m²s]", "/ law", "iterations",
                           "max |q − q_best| j1–j3 [rad]", "max |q − q_best| j4–j6 [rad]"],
                  rows=rows, note=note)
    return table, keys


def solvers_table(pairs: list[tuple[str, TransferResult, OCPSolution]]
                   ) -> tuple[Table, float, bool]:
    """IPOPT against fatrop on the same NLPs.

    Returns:
        The table, the largest relative objective difference and whether fatrop detected the
        stage structure on every pair.
    """
    rows: list[list[object]] = []
    worst, detected = 0.0, True
    for label, ip, fs in pairs:
        rel = abs(fs.objective / ip.best.objective - 1.0)
        dx = float(np.abs(fs.x - ip.best.x).max())
        st = structure_summary(fs, ip.problem.intervals)
        detected &= bool(st["detected"])
        worst = max(worst, rel)
        rows.append([label, ip.best.iterations, fs.iterations, ip.best.objective,
                     roundoff(rel, 1e-6), roundoff(dx, 1e-9),
                     f"N = {st['N']}, nx = {st['nx_first']}, nu = {st['nu_first']}"])
    note = ("The same NLP (same variables, rows and scaling, SX graph) solved by IPOPT "
            "(MUMPS) and by fatrop (Riccati-based), both from the law and at tol = "
            f"{_exp(SolverOptions().tol)}. "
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


def levers_table(robot: Robot) -> Table:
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


__all__ = [
    "JOINTS",
    "TAU_AGREE_PCT",
    "coincidence_table",
    "levers_table",
    "limited_table",
    "mpc_table",
    "multistart_table",
    "sig",
    "solvers_table",
    "transfer_table",
]
