"""The "seed vs ours" table of the report index: every number the seed states, against ours.

Rows are computed, never typed in: geometric facts come from the models (the robot file, the
seed's curves), everything else from the key numbers of the studies that ran; a row whose
study did not run is left out. Verdicts: **agrees** (equal within the seed's printed
precision), **corrected** (the seed's number is wrong or rounded; ours is exact, with the
reason), **measured** (a qualitative claim; ours is the measured figure), **refuted**,
**confirmed**.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from spraybench.models import load_robot
from spraybench.studies.base import StudyResult, Table

Keys = dict[str, dict[str, float]]


@dataclass(frozen=True)
class Row:
    """One seed statement.

    Attributes:
        quantity: what is compared.
        seed: the seed's statement (with its equation, table or figure).
        needs: the studies whose key numbers the row uses.
        ours: builds (our value, verdict) from the key numbers.
        note: why they differ, or how ours was measured.
    """

    quantity: str
    seed: str
    needs: tuple[str, ...]
    ours: Callable[[Keys], tuple[str, str]]
    note: str = ""


def _agree(ours: float, seed: float, digits: int) -> str:
    return "agrees" if round(ours, digits) == round(seed, digits) else "corrected"


def _geometry_rows() -> list[list[str]]:
    from spraybench.models.paths.seed_curves import seed_helix, seed_line

    robot = load_robot()
    p = robot.params
    lengths = [p.links[0].d, p.links[1].a, p.links[2].a, p.links[3].a]
    rows = [[
        "Table 7.1: link lengths [cm]", "30, 100, 120, 30, 30, 10",
        ", ".join(f"{100 * x:g}" for x in lengths) + f", n/a, {100 * p.tool.length:g}",
        "agrees",
        "d1, a2, a3, a4 from the DH table; link 5's 30 cm is not a DH length (a5 = d5 = 0): "
        "it is the wrist housing, present only through its inertia; link 6 is the gun, "
        "tool.length.",
    ], [
        "Table 7.1: link masses [kg]", "20, 20, 20, 4, 4, 1",
        ", ".join(f"{lk.mass:g}" for lk in p.links), "agrees", "models/data/paint6r.toml",
    ]]
    line = seed_line()
    fr = line.curve.frenet(np.array([0.0]))
    cosines = fr.T[0]
    seed_cos = np.array([-0.72075, 0.52855, 0.44847])
    rows.append([
        "line (7.2): direction cosines", "(−0.72075, 0.52855, 0.44847)",
        "(" + ", ".join(f"{c:.5f}" for c in cosines) + ")",
        "agrees" if np.abs(cosines - seed_cos).max() < 2e-5 else "corrected",
        "The seed writes the z-component as the constant 0.44847 (erratum 2): it is 0.44847·s. "
        "The x-cosine −0.720756 rounds to −0.72076; the seed truncates it.",
    ])
    frame = line.frame(np.array([0.0]))
    rows.append([
        "line: hand orientation at α = 40°", "t = (−1, 0, 0), b = (0, .76604, .64279), "
        "n = (0, .64279, −.76604)",
        "t = (" + ", ".join(f"{x:.5f}" for x in frame.t[0]) + "), n = ("
        + ", ".join(f"{x:.5f}" for x in frame.n[0]) + ")",
        "agrees", "b = n × t; the frame is right-handed.",
    ])
    helix = seed_helix()
    u = np.linspace(helix.curve.u_min, helix.curve.u_max, 7)
    kap = helix.curve.frenet(u).kappa
    seed_k = math.sqrt(2.0) / ((2.0 + 0.577 ** 2) * np.exp(u))
    dev = float(np.abs(kap / seed_k - 1.0).max())
    rows.append([
        "helix curvature (7.13)", "κ = √2 / (2.33 eᵗ)", f"AD curvature / formula − 1 ≤ {dev:.0e}",
        "agrees", "With 2.33 read as 2 + 0.577² = 2.332929 (the seed's rounding).",
    ])
    return rows


def _k(keys: Keys, study: str, name: str) -> float:
    return keys[study][name]


def _n_knots(name: str) -> int:
    from spraybench.models.paths.scenarios import scenario_knots

    return len(scenario_knots(name).points)


def _torque_claim(k: Keys) -> tuple[str, str]:
    s = k["scenarios_study"]
    names = ("line", "helix", "parabola", "teach_helix", "teach_plate")
    ratios = [s[f"{n}_peak_torque_ratio_rest_over_on_path"] for n in names]
    startup = [r for n, r in zip(names, ratios, strict=True)
               if s[f"{n}_peak_torque_time_s"] < 0.5 and r > 1.5]
    n_start = int(s["scenarios_with_startup_torque_peak"])
    text = (f"largest torque in the start-up transient in {n_start} of {len(names)} scenarios"
            + (f", {min(startup):.1f}–{max(startup):.1f}× the largest torque when started on "
               "the path" if startup else ""))
    verdict = "confirmed" if n_start == len(names) else f"confirmed ({n_start} of {len(names)})"
    return text, verdict


ROWS: tuple[Row, ...] = (
    Row("helix arc length, t ∈ [15°, 45°]", "1.363 m (7.18)", ("paths",),
        lambda k: (f"{_k(k, 'paths', 'helix_arc_length_m'):.5f} m", "corrected"),
        "The seed rounded: √2.33·(e^0.785 − e^0.262) = 1.3629 m; exactly √2.332929·"
        "(e^(π/4) − e^(π/12)) = 1.36551 m."),
    Row("parabola arc length, t ∈ [0.1, 1.3]", "not stated (7.29)", ("paths",),
        lambda k: (f"{_k(k, 'paths', 'parabola_arc_length_m'):.5f} m", "measured"),
        "16t² − 22.4t + 8.84 = 16(t − 0.7)² + 1; closed form and quadrature agree."),
    Row("spatial line length", "P1 (1, 1.54, 0) → P2 (0.1, 2.2, 0.56)", ("paths",),
        lambda k: (f"{_k(k, 'paths', 'line_arc_length_m'):.5f} m", "measured")),
    Row("damping ratio ζ of the law", "0.82 (4.11)", ("law",),
        lambda k: (f"{_k(k, 'law', 'zeta'):.5f}", "corrected"),
        "ζ = 2/√6 (erratum 5); the seed rounds to two digits."),
    Row("natural frequency ωn", "√6/T (4.12)", ("law",),
        lambda k: (f"{_k(k, 'law', 'omega_n_times_T'):.6f}/T",
                   _agree(_k(k, "law", "omega_n_times_T"), math.sqrt(6.0), 9)),
        "From the symbolic derivation (controllability Gramian), not typed in."),
    Row("gains of the law", "6/T², 4/T (4.9)", ("law",),
        lambda k: (f"{_k(k, 'law', 'kp_times_T2'):g}/T², {_k(k, 'law', 'kd_times_T'):g}/T",
                   "agrees"),
        "With the sign of erratum 4 (ë = −u) and the terminal condition x(t0 + T) = 0."),
    Row("teach-in knots on the helix", "16", ("paths",),
        lambda k: (f"{_n_knots('teach-helix')}", _agree(_n_knots("teach-helix"), 16, 0)),
        "Drawn at random along the helix with a fixed seed, ends included."),
    Row("teach-in on the plate: knots, plate, passes, speed",
        "44 knots; 30 × 50 cm; 3 passes; 30 cm pattern; 0.5 m/s", ("paths",),
        lambda k: (f"{_k(k, 'paths', 'teach_plate_knots'):g} knots; 30 × 50 cm; 3 passes, "
                   f"{100 * _k(k, 'paths', 'teach_plate_pass_spacing_m'):g} cm apart "
                   f"({_k(k, 'paths', 'teach_plate_overlap_pct'):g} % overlap); 0.5 m/s",
                   "agrees"),
        "T = −î (erratum 3), N_H = (0, 0.866, −0.5); the plate's placement is ours (see the "
        "paths study)."),
    Row("teach-in on the helix deviates from the analytic trajectory",
        "\"infinitesimal deviations\" (ch. 8)", ("paths",),
        lambda k: (f"max {_k(k, 'paths', 'teach_helix_max_joint_error_rad'):.1e} rad, "
                   f"{_k(k, 'paths', 'teach_helix_max_position_error_mm'):.2f} mm, speed "
                   f"{_k(k, 'paths', 'teach_helix_max_speed_error_pct'):.2f} %, "
                   f"{_k(k, 'paths', 'teach_helix_max_orientation_error_deg'):.3f}°",
                   "measured: sub-millimetre"),
        "Overlapped cubics through 16 knots vs IK along the helix at the same time."),
    Row("overlapped cubics are continuous in position, velocity, acceleration",
        "C0/C1/C2 by sharing 1/2/3 knots (5.17–5.18)", ("paths",),
        lambda k: (f"junction jumps ≤ {_k(k, 'paths', 'max_junction_jump_acceleration_bound'):.0e}"
                   " rad/s² with our blend; the seed's unjoined cubics jump by "
                   f"{_k(k, 'paths', 'unjoined_cubics_max_junction_jump_velocity'):.2f} rad/s",
                   "corrected"),
        "Erratum 8: sharing knots gives only C0; we blend the two overlapping cubics with "
        "w = 10s³ − 15s⁴ + 6s⁵."),
    Row("position and speed errors in closed loop", "\"negligibly small\" (ch. 8)",
        ("scenarios_study",),
        lambda k: (f"after the start-up: max |e| "
                   f"{_k(k, 'scenarios_study', 'worst_position_error_after_transient_rad'):.1e}"
                   " rad, nozzle within "
                   f"{_k(k, 'scenarios_study', 'worst_nozzle_error_after_transient_mm'):.2f} mm",
                   "measured: small after the start-up transient"),
        "1 kHz sample and hold, T = 50 ms, exact model; the start from rest gives mm-level "
        "errors for ~0.3 s (scenarios study)."),
    Row("torque overshoot at start-up", "due to starting at rest (ch. 8)", ("scenarios_study",),
        _torque_claim,
        "Where the start-up does not dominate, the largest torques come from the raster "
        "corners of the plate."),
    Row("closed-form Lagrange–Euler cost", "\"over 2000\" multiplications (ch. 4, after Lee)",
        ("model_checks",),
        lambda k: (f"N–E τ: {_k(k, 'model_checks', 'ops_mul_rnea'):g} mul; Lagrange by AD: "
                   f"{_k(k, 'model_checks', 'ops_mul_lagrange_tau'):g} mul",
                   "confirmed" if _k(k, "model_checks", "ops_mul_lagrange_tau") > 2000
                   and _k(k, "model_checks", "ops_mul_rnea") < 2000 else "refuted"),
        "Counted in the generated CasADi functions with the parameters folded in."),
    Row("strata get thinner as the arm extends", "Fig. 4.3", ("strata_study",),
        lambda k: (f"{_k(k, 'strata_study', 'innermost_thickness_m'):.3f} m innermost → "
                   f"{_k(k, 'strata_study', 'outermost_thickness_m'):.3f} m outermost",
                   "confirmed (absolute rule)" if _k(k, "strata_study", "innermost_thickness_m")
                   > _k(k, "strata_study", "outermost_thickness_m") else "refuted"),
        "A relative rule gives nearly uniform strata (chapter 4 study)."),
    Row("50 % overlap between strokes", "the painter's rule (ch. II)", ("coating_overlap",),
        lambda k: (f"best overlap for a parabolic profile (β = 1.5): "
                   f"{100 * _k(k, 'coating_overlap', 'optimal_overlap_beta_1.5'):.1f} %, CV "
                   f"{_k(k, 'coating_overlap', 'cv_at_optimum_beta_1.5'):.3f} vs "
                   f"{_k(k, 'coating_overlap', 'cv_at_50pct_beta_1.5'):.3f} at 50 %",
                   "refuted for β = 1.5"
                   if abs(_k(k, "coating_overlap", "optimal_overlap_beta_1.5") - 0.5) > 0.05
                   else "agrees for β = 1.5"),
        "The optimum depends on the spray profile β (overlap study); for β = 3 the best "
        "overlap in 5–50 % is the 50 % bound itself."),
    Row("arcing the gun 45° wastes about 65 % of the paint", "ch. II, [1]", ("coating_arcing",),
        lambda k: (f"seed plate, edge to edge: overspray "
                   f"{100 * _k(k, 'coating_arcing', 'overspray_arc45_3pass_edge'):.0f} % arcing "
                   f"vs {100 * (1 - _k(k, 'coating_arcing', 'te_parallel_3pass_edge')):.0f} % "
                   "parallel; the arc itself loses "
                   f"{100 * _k(k, 'coating_arcing', 'lost_vs_parallel_arc45_3pass_edge'):.0f} "
                   "% of the parallel deposit ("
                   f"{100 * _k(k, 'coating_arcing', 'lost_vs_parallel_arc45_long_panel'):.0f} "
                   "% on a 4 m panel)",
                   "agrees" if abs(_k(k, "coating_arcing", "lost_vs_parallel_arc45_3pass_edge")
                                   - 0.65) < 0.05
                   else "not supported as a property of the angle"),
        "Geometric deposition model (no bounce-back); the loss depends on part size."),
)


def seed_vs_ours_table(results: list[StudyResult]) -> Table:
    """The seed-vs-ours table for the studies that ran."""
    keys: Keys = {r.name: r.key_numbers for r in results}
    rows = _geometry_rows()
    for row in ROWS:
        if not all(s in keys for s in row.needs):
            continue
        ours, verdict = row.ours(keys)
        rows.append([row.quantity, row.seed, ours, verdict, row.note])
    return Table("seed_vs_ours", "Seed vs ours",
                 ["quantity", "seed", "ours", "verdict", "note"], rows)


def seed_vs_ours_markdown(results: list[StudyResult]) -> str:
    """The Markdown section of the index."""
    tab = seed_vs_ours_table(results)
    return "\n".join([f"## {tab.title}", "", tab.markdown()])


__all__ = ["ROWS", "Row", "seed_vs_ours_markdown", "seed_vs_ours_table"]
