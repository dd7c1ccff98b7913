"""Study: full nonlinear optimal control of the 6R robot against the seed's law (problems 1, 3).

``run(out_dir, quick=False)`` solves the terminal transfer (rest at q_d(0) onto the reference at
T = 0.3 s) on the full robot and compares it with the law run in closed loop on the same
boundary conditions. Tables: ``transfer`` (energy, peak torque per joint, final error: OCP,
analytic law, simulated law), ``coincidence`` (∫uᵀu without limits: OCP = law up to
discretisation, against N), ``torque_limited`` (limits that bind: where OCP and law part),
``tau_multistart`` (∫τᵀτ from several starts: spread), ``solvers`` (IPOPT against fatrop),
``mpc`` (problem 3: the law's fixed time-to-go against a nonlinear MPC) and, in full mode,
``tau_levers`` (what formulation, scaling and start do to ∫τᵀτ). No timings: they go to the
benchmark (:mod:`studies.bench.ocp.groups`).

Key numbers are computed with the same settings in quick and full mode; values at solver- or
round-off level enter them as decade bounds, so they do not differ across machines.
"""


from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from spraybench.models.robot.model import Robot, load_robot
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import solve
from spraybench.ocp.robot.transfer import (
    SimulatedLaw,
    TransferConfig,
    TransferResult,
    binding_torque_limits,
    default_reference,
    law_motion,
    motion_trajectory,
    simulate_law,
    solve_transfer,
    transfer_problem,
)
from spraybench.studies.base import StudyResult, Table
from spraybench.studies.ocp.transfer_figures import transfer_figures
from spraybench.studies.ocp.transfer_tables import (
    coincidence_table,
    levers_table,
    limited_table,
    mpc_table,
    multistart_table,
    sig,
    solvers_table,
    transfer_table,
)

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
#: Length of the receding-horizon runs [s] (quick: shorter).
MPC_DURATION_S = 1.5
QUICK_MPC_DURATION_S = 0.3
#: IPOPT and fatrop "agree" when their objectives differ by less than this (relative).
SOLVER_AGREEMENT = 1e-6


@dataclass(frozen=True)
class Transfers:
    """The transfers the tables share.

    Attributes:
        free: ∫uᵀu without torque limits, N = :data:`STUDY_N`.
        lim: ∫uᵀu with the binding torque limits.
        limits: those limits (6,) [N m].
        binding: how many joints the law's peak torque exceeds the limits on.
        tau_keys: ∫τᵀτ at N = :data:`TAU_N_KEYS` (the key numbers, both modes).
        tau: ∫τᵀτ of the tables (N = :data:`TAU_N_FULL` in full mode).
    """

    free: TransferResult
    lim: TransferResult
    limits: np.ndarray
    binding: int
    tau_keys: TransferResult
    tau: TransferResult


def solve_transfers(robot: Robot, *, quick: bool) -> Transfers:
    """Solve the free, the torque-limited and the ∫τᵀτ transfers of the default reference."""
    ref = default_reference()
    free = solve_transfer(robot, ref, TransferConfig(intervals=STUDY_N))
    problem = transfer_problem(robot, ref, TransferConfig(intervals=STUDY_N))
    law = motion_trajectory(problem, law_motion(problem), "law")
    limits = binding_torque_limits(problem, law)
    lim = solve_transfer(robot, ref, TransferConfig(intervals=STUDY_N, torque_limits=limits))
    tau_keys = solve_transfer(robot, ref, TransferConfig(intervals=TAU_N_KEYS, objective="tau"))
    tau = tau_keys if quick else solve_transfer(
        robot, ref, TransferConfig(intervals=TAU_N_FULL, objective="tau"))
    return Transfers(free=free, lim=lim, limits=limits,
                     binding=int(np.sum(law.peak_torque() > limits)), tau_keys=tau_keys,
                     tau=tau)


def _solver_comparison(tr: Transfers, *, quick: bool) -> tuple[Table, dict[str, float]]:
    """The solver table and its key numbers (from the pair present in both modes)."""
    lim, tau = tr.lim, tr.tau
    pairs: list[tuple[str, TransferResult, OCPSolution]] = [
        (f"∫uᵀu with limits, N = {STUDY_N}", lim, solve(lim.nlp, lim.law_guess, "fatrop"))]
    _, worst, detected = solvers_table(pairs)  # the key numbers: the same pair in both modes
    if not quick:
        pairs.append((f"∫τᵀτ, N = {tau.problem.intervals}, from the law", _from_law(tau),
                      solve(tau.nlp, tau.law_guess, "fatrop")))
    table, _, _ = solvers_table(pairs)
    return table, {"ipopt_fatrop_objectives_agree": 1.0 if worst < SOLVER_AGREEMENT else 0.0,
                   "fatrop_structure_detected": 1.0 if detected else 0.0}


def _simulated_laws(tr: Transfers, *, quick: bool
                    ) -> tuple[dict[float, SimulatedLaw], SimulatedLaw]:
    """The law in the simulator at each rate, and saturated at the limits (first rate)."""
    rates = QUICK_SIM_RATES if quick else SIM_RATES
    sims = {r: simulate_law(tr.free.problem, rate_hz=r) for r in rates}
    return sims, simulate_law(tr.free.problem, rate_hz=rates[0], torque_limits=tr.limits)


INTRO = (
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
    robot = load_robot()
    tr = solve_transfers(robot, quick=quick)
    free, lim = tr.free, tr.lim
    sims, saturated = _simulated_laws(tr, quick=quick)
    Ns = QUICK_COINCIDENCE_N if quick else COINCIDENCE_N
    coincidence, keys_c, series = coincidence_table(robot, Ns)
    multistart, _ = multistart_table(tr.tau)
    _, keys_t = multistart_table(tr.tau_keys)
    solvers, keys_s = _solver_comparison(tr, quick=quick)
    tables = [transfer_table(free, tr.tau, sims), coincidence,
              limited_table(free, lim, saturated), multistart, solvers,
              mpc_table(robot, QUICK_MPC_DURATION_S if quick else MPC_DURATION_S)]
    if not quick:
        tables.append(levers_table(robot))
    figures = transfer_figures(lim, Ns, series, tr.tau, Path(out_dir) / "figures")
    key_numbers = {
        "transfer_u_energy_ratio_ocp_over_law": sig(free.energy_ocp / free.energy_law, 9),
        "transfer_u_energy_law": sig(free.energy_law, 10),
        "transfer_u_limited_energy_ratio_ocp_over_law": sig(lim.energy_ocp / lim.energy_law),
        "transfer_u_limited_binding_joints": float(tr.binding),
        **keys_t,
        **keys_c,
        **keys_s,
    }
    return StudyResult(
        name="ocp", title="Full nonlinear optimal control of the 6R robot (problem 1)",
        intro=INTRO, tables=tables, figures=figures, key_numbers=key_numbers)


def _from_law(res: TransferResult) -> TransferResult:
    """The result as seen from the law start (for a like-for-like solver comparison)."""
    law_start = next(s for s in res.starts if s.start == "law")
    return replace(res, best=law_start.solution)
