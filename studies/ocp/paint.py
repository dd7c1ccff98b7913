"""Issue 7, problem 2: the painting scenarios as OCPs against the reference in closed loop.

``run(out_dir, quick=False)`` solves the painting OCP (:mod:`ocp.paint.solve`) of ``line``,
``helix``, ``parabola`` and ``teach-plate`` — from rest at q_d(0), a free ramp-up with the gun off,
the spray spot on the path at the standoff, the gun axis within 1° of the surface normal, the roll
free, the spot speed constant on the painting segments, minimum ∫τᵀτ — and sets each next to the
scenario's reference (IK of the curve at constant speed, or the overlapped-cubic teach-in) as
planned and as executed by the computed-torque closed loop from rest (the seed's situation). On
the helix the cubic teach-in of 16 knots (``teach-helix``) runs through the same loop too. Every
error is measured the same way, with the robot's FK on 1 ms samples (:mod:`ocp.paint.evaluate`).

A second table shows what the free roll and the free ramp-up buy (the same OCP with the path
frame's roll imposed, and with a fixed 0.3 s ramp-up), and what other starts find.

Key numbers come from ``line`` with the same settings in quick and full mode; quick mode solves
``line`` only and skips the levers table.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from spraybench.models.paths.scenarios import HELIX_KNOTS, SCENARIO_SPEED
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.spot import spot_kinematics
from spraybench.models.trajectory import SampledTrajectory
from spraybench.ocp.paint.compare import (
    CLOSED_LOOP_HORIZON_S,
    CLOSED_LOOP_RATE_HZ,
    PaintComparison,
    closed_loop_motion,
    compare_paint,
    motion_row,
)
from spraybench.ocp.paint.evaluate import DENSE_DT_S, DenseMotion
from spraybench.ocp.paint.phases import PhaseOptions
from spraybench.ocp.paint.problem import PaintProblem, describe_objective
from spraybench.ocp.paint.scenario import PaintConfig, paint_problem
from spraybench.ocp.paint.solve import PaintResult, solve_paint
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.defaults import field_default
from spraybench.studies.io import roundoff, save_figure
from spraybench.studies.progress import progress

NAME = "paint_ocp"
SCENARIOS = ("line", "helix", "parabola", "teach-plate")
QUICK_SCENARIOS = ("line",)
#: Scenarios of the levers table (full mode).
LEVER_SCENARIOS = ("line", "helix")
#: The fixed ramp-up of the levers table [s] (the phase options' default guess).
FIXED_RAMP_S = 0.3
#: Other initial guesses of the free ramp-up in the levers table [s], per scenario (on the
#: line every guess measured ends at the same optimum; the helix has two).
RAMP_GUESSES_S: dict[str, tuple[float, ...]] = {"line": (), "helix": (0.05,)}
#: The closed loop's start-up transient is over after this [s] (the scenarios study's).
TRANSIENT_S = 0.5
JOINTS = tuple(f"j{i + 1}" for i in range(6))


def _sig(x: float, digits: int = 6) -> float:
    return float(f"{x:.{digits}g}")


def _after_transient(motion: DenseMotion, skip_s: float) -> DenseMotion:
    """The motion with its first painting window starting ``skip_s`` later."""
    from dataclasses import replace

    from spraybench.ocp.paint.evaluate import PaintWindow

    w0 = motion.windows[0]
    t0 = min(w0.t0 + skip_s, w0.t1)
    s0 = float(w0.planned_s(np.array([t0]))[0])
    return replace(motion, windows=(PaintWindow(t0, w0.t1, s0, w0.s1), *motion.windows[1:]))


def _row(scenario: str, label: str, r: dict[str, Any], ramp: float, after: float | None
         ) -> list[Any]:
    return [scenario, label, r["duration_s"], ramp, r["energy_J"], r["effort_N2m2s"],
            r["max_path_error_m"] * 1e3, 100 * r["speed_error_rel"],
            "" if after is None else 100 * after, 100 * r["speed_error_rms_rel"],
            r["max_orientation_error_deg"], *r["peak_torque_Nm"]]


COLUMNS = ["scenario", "motion", "duration [s]", "ramp-up [s]", "energy [J]", "∫τᵀτ [N²m²s]",
           "max path error [mm]", "max speed error [%]",
           f"max speed error after {TRANSIENT_S:g} s [%]", "rms speed error [%]",
           "max gun-axis error [deg]", *(f"peak |τ| {j} [N m]" for j in JOINTS)]


def _closed_loop(problem: PaintProblem, reference: SampledTrajectory
                 ) -> tuple[dict[str, Any], float]:
    """Another reference on the same path (the helix's teach-in) through the closed loop.

    Returns its metrics and its speed error after the transient.
    """
    motion, _ = closed_loop_motion(problem, reference)
    return motion_row(problem, motion), _speed_after_transient(problem, motion)


def _speed_after_transient(problem: PaintProblem, motion: DenseMotion) -> float:
    """The largest speed error once the closed loop's start-up transient is over [-]."""
    return float(motion_row(problem, _after_transient(motion, TRANSIENT_S))["speed_error_rel"])


def _figure(cmp: PaintComparison, cl_motion: DenseMotion, path: Path) -> None:
    """Spot speed and joint-1–3 torques of the OCP and the closed loop, painting from t = 0."""
    res = cmp.ocp
    robot = res.problem.robot
    S = res.problem.speed
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for motion, ls, label, shift in ((res.motion, "-", "OCP", res.ramp_up_s),
                                     (cl_motion, "--", "closed loop from rest", 0.0)):
        v = spot_kinematics(robot, motion.q, motion.qd, robot.params.tool.standoff,
                            origin="nozzle").v
        t = motion.t - shift
        axes[0].plot(t, np.linalg.norm(v, axis=1), ls=ls, lw=1.2, label=label)
        for j, c in zip(range(3), ("tab:blue", "tab:orange", "tab:green"), strict=True):
            axes[1].plot(t, motion.tau[:, j], ls=ls, color=c, lw=1.1,
                         label=f"{label}, joint {j + 1}")
    axes[0].axhline(S, color="k", lw=0.6, ls=":")
    axes[0].set_ylabel("spray-spot speed [m/s]")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("torque [N m]")
    axes[1].set_xlabel("time from the start of painting [s] (the OCP's ramp-up is at t < 0)")
    axes[1].legend(fontsize=7, ncol=2)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"Painting OCP '{res.scenario}' against its reference in closed loop",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _levers(robot: Any, base: dict[str, PaintResult]) -> Table:
    """What the free roll and the free ramp-up buy, and what other starts find."""
    rows: list[list[Any]] = []
    for name in progress(LEVER_SCENARIOS, desc="paint levers"):
        b = base[name]
        ref_cost = b.solution.objective
        cases: list[tuple[str, PaintConfig]] = [
            ("roll imposed (path frame, 1°)", PaintConfig(roll="path")),
            (f"ramp-up fixed at {FIXED_RAMP_S:g} s", PaintConfig(
                phases=PhaseOptions(ramp_up_s=FIXED_RAMP_S))),
            *((f"free ramp-up, guess {g:g} s", PaintConfig(phases=PhaseOptions(ramp_guess_s=g)))
              for g in RAMP_GUESSES_S[name])]
        results: list[tuple[str, PaintResult | None, str]] = [
            (f"baseline: roll free, ramp-up free (guess {PhaseOptions().ramp_guess_s:g} s)", b,
             "success")]
        for label, cfg in cases:
            try:
                results.append((label, solve_paint(name, robot, cfg), "success"))
            except Exception as err:
                from spraybench.models.exceptions import SolveFailed

                if not isinstance(err, SolveFailed):
                    raise
                results.append((label, None, str(err).split(";")[0]))
        for label, r, status in results:
            row: list[Any]
            if r is None:
                row = [name, label, status, *([""] * 7)]
                rows.append(row)
                continue
            s = r.summary()
            rows.append([name, label, s["status"], r.solution.objective,
                         100 * (r.solution.objective / ref_cost - 1), s["energy_J"],
                         s["ramp_up_s"], max(s["peak_torque_Nm"][:3]),
                         s["peak_torque_Nm"][5], s["iterations"]])
    return Table(
        "levers", "What the free roll and the free ramp-up buy (and other starts)",
        ["scenario", "case", "status", "objective ∫(τᵀτ + q̈ᵀq̈) [-]", "vs baseline [%]",
         "energy [J]", "ramp-up [s]", "max peak |τ| j1–j3 [N m]", "peak |τ| j6 [N m]",
         "iterations"], rows, digits=6,
        note=("Each case is the same OCP with one change, warm-started from the same reference. "
              "Imposing the roll can only cost more (the feasible set shrinks) and so can fixing "
              "the ramp-up inside its free bounds; a free-ramp start that ends higher than the "
              "baseline is another local optimum (∫τᵀτ is non-convex)."))


def _line_key(o: dict[str, Any], cl: dict[str, Any]) -> dict[str, float]:
    """The key numbers of the line: the OCP's measures and the closed loop's effort."""
    return {
        "paint_line_ocp_energy_J": _sig(o["energy_J"]),
        "paint_line_ocp_effort_N2m2s": _sig(o["effort_N2m2s"]),
        "paint_line_ocp_max_path_error_mm": _sig(1e3 * o["max_path_error_m"], 3),
        "paint_line_ocp_speed_error_pct": _sig(100 * o["speed_error_rel"], 3),
        "paint_line_ocp_axis_error_deg": _sig(o["max_orientation_error_deg"], 4),
        "paint_line_closed_loop_effort_N2m2s": _sig(cl["effort_N2m2s"]),
        "paint_line_peak_torque_ratio_closed_loop_over_ocp": _sig(
            max(cl["peak_torque_Nm"]) / max(o["peak_torque_Nm"]), 4),
    }


def scenario_rows(name: str, robot: Robot, fig_dir: Path
                  ) -> tuple[list[list[Any]], PaintResult, Figure, dict[str, float]]:
    """Solve one scenario's painting OCP and measure it against the reference.

    Returns:
        Its rows of the comparison table, the OCP result, its figure and, for ``line``, the
        key numbers (else none).
    """
    cmp = compare_paint(name, robot)
    res = cmp.ocp
    assert cmp.closed_loop is not None and cmp.closed_loop_motion is not None
    cl, cl_motion = cmp.closed_loop, cmp.closed_loop_motion
    o = motion_row(res.problem, res.motion, (res.energy, res.energy_painting))
    rows = [_row(name, f"OCP ({res.solution.iterations} it, "
                       f"{res.problem.intervals} intervals)", o, res.ramp_up_s, None),
            _row(name, "reference as planned (no controller)", cmp.reference, 0.0, None),
            _row(name, "reference + computed torque from rest", cl, 0.0,
                 _speed_after_transient(res.problem, cl_motion))]
    if name == "helix":
        th, th_after = _closed_loop(res.problem, paint_problem("teach-helix", robot)[1])
        rows.append(_row(name, f"cubic teach-in ({HELIX_KNOTS} knots) + computed torque", th,
                         0.0, th_after))
    fname = f"{NAME}_{name}.png"
    _figure(cmp, cl_motion, fig_dir / fname)
    figure = Figure(fname, f"'{name}': spray-spot speed and joint 1–3 torques of the "
                           "painting OCP (solid) and of the reference in closed loop "
                           "from rest (dashed).")
    return rows, res, figure, (_line_key(o, cl) if name == "line" else {})


def comparison_table(rows: list[list[Any]]) -> Table:
    """The painting OCPs against the reference through computed torque."""
    cfg = PaintConfig()
    low, high = cfg.phases.ramp_bounds_s
    tol_mm = field_default(PaintProblem, "position_tol_m") * 1e3
    return Table(
        "comparison", "Painting OCPs against the reference through computed torque",
        COLUMNS, [[roundoff(c) if isinstance(c, float) else c for c in r] for r in rows],
        digits=5,
        note=(f"OCP: from rest at q_d(0), free ramp-up (gun off, {low:g}–{high:g} s), then the "
              f"spot on the path within {tol_mm:g} mm at the nodes and interval midpoints, the "
              f"gun axis within {cfg.axis_tol_deg:g}° of the normal, the roll free, the spot "
              f"speed S = {SCENARIO_SPEED:g} m/s at the segment ends and "
              "pinned between them by the node positions; on the plate the turnarounds between "
              f"passes are free (gun off). Minimises {describe_objective(cfg)} over the whole "
              "motion. "
              "Reference + computed torque: the scenario study's closed loop "
              f"(T = {CLOSED_LOOP_HORIZON_S * 1e3:g} ms, {CLOSED_LOOP_RATE_HZ / 1e3:g} kHz "
              "sample and hold) from rest, painting from t = 0 as the seed's robot does, so its "
              "largest speed error (100 %) is the start-up at rest. Energy is the positive "
              "mechanical work Σ∫max(τᵢq̇ᵢ, 0) dt; the errors are over the painting windows, "
              f"by FK on {DENSE_DT_S * 1e3:g} ms samples: path error is the spot's distance to "
              "the path, speed "
              "error |v_spot|/S − 1, gun-axis error the angle to the normal (the roll is not "
              "an error)."))


def _intro(line: PaintResult, rows: list[list[Any]]) -> str:
    lc = [r for r in rows if r[0] == "line"]
    return (
        "Issue 7, problem 2. The seed paints by planning a joint reference (IK of the curve, or "
        "cubics through taught knots) and tracking it with computed torque, starting from rest "
        "on the path. As an optimal-control problem on the full robot, the same painting task "
        "keeps what matters to the film — the spot on the path at the standoff, the gun axis "
        "on the normal, a constant speed while spraying — and leaves free what does not: the "
        "roll about the axisymmetric cone, the ramp-up before the first stroke and, on the "
        "plate, the turnarounds. "
        f"On the line the OCP paints with a largest path error of "
        f"{1e3 * line.measures['max_path_error_m']:.3g} mm, speed within "
        f"{100 * line.measures['speed_error_rel']:.2g} % and peak torque "
        f"{max(line.motion.peak_torque()):.4g} N m, against {max(lc[2][11:]):.4g} N m for the "
        "closed loop's start-up from rest. Solver statistics: reports/performance.md and "
        "`spraybench ocp paint SCENARIO`.")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the painting-OCP study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: report directory.
        quick: ``line`` only, no levers table (the key numbers do not change).

    Returns:
        The :class:`studies.base.StudyResult`.
    """
    robot = load_robot()
    rows: list[list[Any]] = []
    figures: list[Figure] = []
    base: dict[str, PaintResult] = {}
    key: dict[str, float] = {}
    for name in progress(QUICK_SCENARIOS if quick else SCENARIOS, desc="paint OCPs"):
        scenario, base[name], figure, numbers = scenario_rows(name, robot,
                                                              Path(out_dir) / "figures")
        rows += scenario
        figures.append(figure)
        key.update(numbers)
    tables = [comparison_table(rows)]
    if not quick:
        tables.append(_levers(robot, base))
    return StudyResult(name=NAME, title="Painting OCPs on the full robot (problem 2)",
                       intro=_intro(base["line"], rows), tables=tables, figures=figures,
                       key_numbers=key)


__all__ = ["run"]
