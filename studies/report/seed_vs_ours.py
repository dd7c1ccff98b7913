"""The "seed vs ours" table of the report index: every number the seed states, against ours.

Rows are computed, never typed in: geometric facts come from the models (the robot file, the
seed's curves, the seed's plate), everything else from the results (key numbers and tables) of
the studies that ran; a row whose study did not run is left out. The verdicts come from the
rules of :mod:`studies.report.verdicts` applied to the same numbers, and the note under the
table states those rules. Only the seed's own statements are constants here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from spraybench.models import load_robot
from spraybench.studies.base import StudyResult, Table
from spraybench.studies.io import roundoff_bound
from spraybench.studies.report.verdicts import (
    CONTINUITY_TOL,
    POSITION_NEGLIGIBLE_MM,
    SPEED_NEGLIGIBLE_RAD_S,
    Verdict,
    at_most,
    corrected,
    decreasing,
    matches,
    measured,
    near,
    over,
    printed,
    rules_note,
    share,
    unit,
    worst,
)

Studies = dict[str, StudyResult]
#: One line of the table: quantity, seed, ours, verdict, note.
Line = tuple[str, str, str, Verdict, str]

#: The seed's statements (the numbers it prints), by equation, table or chapter.
SEED_LINK_LENGTHS_CM = (30, 100, 120, 30, 30, 10)  # Table 7.1
SEED_LINK_MASSES_KG = (20, 20, 20, 4, 4, 1)  # Table 7.1
SEED_LINE_COSINES = (-0.72075, 0.52855, 0.44847)  # (7.2)
ERRATUM_2_COSINES = (-0.72076, 0.52855, 0.44847)  # erratum 2 of the seed notes
SEED_LINE_ENDS = ((1.0, 1.54, 0.0), (0.1, 2.2, 0.56))  # P1, P2 (7.1)
SEED_HAND_40DEG = ((-1.0, 0.0, 0.0), (0.0, 0.76604, 0.64279), (0.0, 0.64279, -0.76604))  # t b n
SEED_HELIX_Z = 0.577  # (7.3): the cone's z = 0.577 eᵗ
SEED_HELIX_CONSTANT = 2.33  # (7.13), κ = √2 / (2.33 eᵗ)
SEED_HELIX_LENGTH_M = 1.363  # (7.18)
SEED_PARABOLA = (2.0, 0.7)  # (7.19): y = 2(t − 0.7)² + 1, the a and t0 of a(t − t0)² + c
SEED_ZETA = 0.82  # (4.11)
SEED_GAINS = (6.0, 4.0)  # (4.9): kp·T², kd·T; (4.10) is ë + (4/T)ė + (6/T²)e = 0
SEED_HELIX_KNOTS = 16  # (7.5)
#: (7.6): knots, plate [cm] × [cm], passes, pattern width [cm], speed [m/s].
SEED_PLATE = (44, 30, 50, 3, 30, 0.5)
#: (7.30–7.32): T, B, N_H of the plate, as printed.
SEED_PLATE_FRAME = ((0.0, -1.0, 0.0), (0.0, 0.5, 0.866), (0.0, 0.866, -0.5))
SEED_LE_MULTIPLICATIONS = 2000  # ch. 4, after Lee
SEED_OVERLAP = 0.5  # ch. II
SEED_ARC45_WASTE = 0.65  # ch. II, [1]
#: The scenarios study's start-up test: the largest torque, in the transient, over this
#: multiple of the largest torque when started on the path.
STARTUP_TORQUE_RATIO = 1.5


@dataclass(frozen=True)
class Row:
    """One seed statement.

    Attributes:
        quantity: what is compared.
        seed: the seed's statement (with its equation, table or figure).
        needs: the studies whose results the row uses.
        ours: builds (our value, verdict) from the study results.
        note: why they differ, or how ours was measured.
    """

    quantity: str
    seed: str
    needs: tuple[str, ...]
    ours: Callable[[Studies], tuple[str, Verdict]]
    note: str = ""


def _k(s: Studies, study: str, name: str) -> float:
    return s[study].key_numbers[name]


def _table(s: Studies, study: str, name: str) -> Table:
    return next(t for t in s[study].tables if t.name == name)


def _column(tab: Table, header: str) -> dict[str, float]:
    """One numeric column of a study table, by the row's first cell."""
    j = tab.columns.index(header)
    return {str(r[0]): float(r[j]) for r in tab.rows}


def _seed_list(values: tuple[float, ...]) -> str:
    return ", ".join(f"{x:g}" for x in values)


def _robot_lines() -> list[Line]:
    p = load_robot().params
    lengths = [100 * x for x in (p.links[0].d, p.links[1].a, p.links[2].a, p.links[3].a)]
    tool_cm = 100 * p.tool.length
    seed_dh = [*SEED_LINK_LENGTHS_CM[:4], SEED_LINK_LENGTHS_CM[5]]  # link 5 is not a DH length
    masses = [lk.mass for lk in p.links]
    return [(
        "Table 7.1: link lengths [cm]", _seed_list(SEED_LINK_LENGTHS_CM),
        ", ".join(f"{x:g}" for x in lengths) + f", n/a, {tool_cm:g}",
        printed([*lengths, tool_cm], seed_dh, 0),
        "d1, a2, a3, a4 from the DH table; link 5's 30 cm is not a DH length (a5 = d5 = 0): "
        "it is the wrist housing, present only through its inertia; link 6 is the gun, "
        "tool.length.",
    ), (
        "Table 7.1: link masses [kg]", _seed_list(SEED_LINK_MASSES_KG),
        ", ".join(f"{m:g}" for m in masses), printed(masses, SEED_LINK_MASSES_KG, 0),
        "models/data/paint6r.toml",
    )]


def _line_lines() -> list[Line]:
    from spraybench.models.paths.geometry.seed_curves import seed_line

    line = seed_line()
    cosines = line.curve.frenet(np.array([0.0])).T[0]
    z_end = float(line.curve.position(np.array([line.curve.u_max]))[0, 2])
    length = float(np.linalg.norm(np.subtract(*SEED_LINE_ENDS[::-1])))
    tol = unit(5)
    # (7.2) as printed: the cosines, and z = 0.44847 (constant), which misses P2
    by_cosines = corrected(float(np.abs(cosines - SEED_LINE_COSINES).max()),
                           float(np.abs(cosines - ERRATUM_2_COSINES).max()), tol, "erratum 2")
    by_z = corrected(abs(SEED_LINE_COSINES[2] - z_end),
                     abs(SEED_LINE_COSINES[2] * length - z_end), tol, "erratum 2")
    frame = line.frame(np.array([0.0]))
    t, n = frame.t[0], frame.n[0]
    hand = np.concatenate([t, np.cross(n, t), n])
    return [(
        "line (7.2): direction cosines", "(" + ", ".join(
            f"{c:.5f}".replace("-", "−") for c in SEED_LINE_COSINES) + ")",
        "(" + ", ".join(f"{c:.5f}" for c in cosines) + ")", worst(by_cosines, by_z),
        "The seed writes the z-component as the constant 0.44847 (erratum 2): it is 0.44847·s. "
        "The x-cosine −0.720756 rounds to −0.72076; the seed truncates it.",
    ), (
        "line: hand orientation at α = 40°", "t = (−1, 0, 0), b = (0, .76604, .64279), "
        "n = (0, .64279, −.76604)",
        "t = (" + ", ".join(f"{x:.5f}" for x in t) + "), n = ("
        + ", ".join(f"{x:.5f}" for x in n) + ")",
        printed(hand, np.concatenate(SEED_HAND_40DEG), 5), "b = n × t; the frame is right-handed.",
    )]


def _helix_line() -> Line:
    from spraybench.models.paths.geometry.seed_curves import seed_helix

    helix = seed_helix()
    u = np.linspace(helix.curve.u_min, helix.curve.u_max, 7)
    kap = helix.curve.frenet(u).kappa
    constant = 2.0 + SEED_HELIX_Z ** 2
    seed_k = math.sqrt(2.0) / (constant * np.exp(u))
    dev = float(np.abs(kap / seed_k - 1.0).max())
    return (
        "helix curvature (7.13)", "κ = √2 / (2.33 eᵗ)",
        f"AD curvature / formula − 1 {roundoff_bound(dev)}",
        worst(matches(dev), printed(constant, SEED_HELIX_CONSTANT, 2)),
        "With 2.33 read as 2 + 0.577² = 2.332929 (the seed's rounding).",
    )


def _geometry_lines() -> list[Line]:
    return [*_robot_lines(), *_line_lines(), _helix_line()]


def _n_knots(name: str) -> int:
    from spraybench.models.paths.scenarios import scenario_knots

    return len(scenario_knots(name).points)


def _parabola_closed_form() -> float:
    """Arc length of the seed's parabola [m] in closed form.

    With y = a(t − t0)² + c: |r'| = √(1 + x²), x = 2a(t − t0), and
    ∫√(1 + x²) dx = (x√(1 + x²) + asinh x)/2.
    """
    from spraybench.models.paths.geometry.seed_curves import seed_parabola

    c = seed_parabola().curve
    a, t0 = SEED_PARABOLA
    x0, x1 = 2.0 * a * (c.u_min - t0), 2.0 * a * (c.u_max - t0)

    def primitive(x: float) -> float:
        return 0.5 * (x * math.sqrt(1.0 + x * x) + math.asinh(x)) / (2.0 * a)

    return primitive(x1) - primitive(x0)


def _law_gains(s: Studies) -> tuple[str, Verdict]:
    kp, kd = _k(s, "law", "kp_times_T2"), _k(s, "law", "kd_times_T")
    # the error equation with sign σ (ë = σu) under u = kp e + kd ė gives
    # ë − σ kd ė − σ kp e = 0; the seed's own (4.10) is ë + kd ė + kp e = 0 with its gains.
    # σ = +1 as printed in (4.6), σ = −1 by erratum 4.
    def miss(sign: float) -> float:
        return float(np.abs(np.array([-sign * kp, -sign * kd]) - SEED_GAINS).max())

    return (f"{kp:g}/T², {kd:g}/T",
            worst(printed((kp, kd), SEED_GAINS, 0),
                  corrected(miss(+1.0), miss(-1.0), unit(0), "erratum 4")))


def _plate(s: Studies) -> tuple[str, Verdict]:
    from spraybench.models.paths.scenarios import SCENARIO_SPEED, teach_plate

    plate = teach_plate()
    knots = _k(s, "paths", "teach_plate_knots")
    spacing = _k(s, "paths", "teach_plate_pass_spacing_m")
    overlap = _k(s, "paths", "teach_plate_overlap_pct")
    across, along = sorted(plate.size)
    passes = round(across / spacing) + 1
    pattern = spacing / (1.0 - overlap / 100.0)
    ours = (knots, 100 * across, 100 * along, passes, 100 * pattern, SCENARIO_SPEED)
    # (7.30): T = −ĵ is not orthogonal to the N_H of (7.32); erratum 3: T = −î is, and our
    # plate's stroke axis and gun axis are that frame
    t_seed, _, nh_seed = (np.array(v) for v in SEED_PLATE_FRAME)
    seed_miss = abs(float(t_seed @ nh_seed))
    ours_miss = max(abs(float(plate.u_axis @ nh_seed)),
                    float(np.abs(plate.gun_axis - nh_seed).max()))
    text = (f"{knots:g} knots; {100 * across:g} × {100 * along:g} cm; {passes} passes, "
            f"{100 * spacing:g} cm apart ({overlap:g} % overlap); {SCENARIO_SPEED:g} m/s")
    return text, worst(printed(ours, SEED_PLATE, (0, 0, 0, 0, 0, 1)),
                       corrected(seed_miss, ours_miss, unit(3), "erratum 3"))


def _teach_helix(s: Studies) -> tuple[str, Verdict]:
    p = s["paths"].key_numbers
    text = (f"max {p['teach_helix_max_joint_error_rad']:.1e} rad, "
            f"{p['teach_helix_max_position_error_mm']:.2f} mm, speed "
            f"{p['teach_helix_max_speed_error_pct']:.2f} %, "
            f"{p['teach_helix_max_orientation_error_deg']:.3f}°")
    return text, at_most({"teach-helix": p["teach_helix_max_position_error_mm"]},
                         POSITION_NEGLIGIBLE_MM, "mm")


def _cubics(s: Studies) -> tuple[str, Verdict]:
    ours = max(_k(s, "paths", f"max_junction_jump_{d}_bound")
               for d in ("position", "velocity", "acceleration"))
    seed = _k(s, "paths", "unjoined_cubics_max_junction_jump_velocity")
    text = (f"junction jumps ≤ {_k(s, 'paths', 'max_junction_jump_acceleration_bound'):.0e}"
            " rad/s² with our blend; the seed's unjoined cubics jump by "
            f"{seed:.2f} rad/s")
    return text, corrected(seed, ours, CONTINUITY_TOL, "erratum 8")


def _slugs() -> dict[str, str]:
    from spraybench.models.paths.scenarios import scenario_names

    return {n: n.replace("-", "_") for n in scenario_names()}


def _closed_loop_position(s: Studies) -> tuple[str, Verdict]:
    sc = s["scenarios_study"].key_numbers
    text = (f"after the start-up: max |e| {sc['worst_position_error_after_transient_rad']:.1e}"
            f" rad, nozzle within {sc['worst_nozzle_error_after_transient_mm']:.2f} mm")
    after = {n: sc[f"{slug}_nozzle_error_after_transient_mm"] for n, slug in _slugs().items()}
    return text, at_most(after, POSITION_NEGLIGIBLE_MM, "mm", "after the start-up")


def _closed_loop_speed(s: Studies) -> tuple[str, Verdict]:
    from spraybench.studies.control.scenarios import TRANSIENT_S

    tab = _table(s, "scenarios_study", "closed_loop")
    after = _column(tab, f"max |ė|, t ≥ {TRANSIENT_S} s [rad/s]")
    whole = _column(tab, "max |ė| [rad/s]")
    name = max(after, key=lambda n: after[n])
    rest = max(v for n, v in after.items() if n != name)
    text = (f"after the start-up: max |ė| {after[name]:.1e} rad/s ({name}), ≤ {rest:.1e} "
            f"rad/s in the other scenarios; up to {max(whole.values()):.2f} rad/s during it")
    return text, at_most(after, SPEED_NEGLIGIBLE_RAD_S, "rad/s", "after the start-up")


def _torque_claim(s: Studies) -> tuple[str, Verdict]:
    from spraybench.studies.control.scenarios import TRANSIENT_S

    sc = s["scenarios_study"].key_numbers
    slugs = _slugs()
    ratio = {n: sc[f"{slug}_peak_torque_ratio_rest_over_on_path"] for n, slug in slugs.items()}
    # the scenarios study's test: the largest torque comes in the start-up transient and is
    # more than STARTUP_TORQUE_RATIO × the largest torque when started on the path
    holds = {n: sc[f"{slug}_peak_torque_time_s"] < TRANSIENT_S
             and ratio[n] > STARTUP_TORQUE_RATIO for n, slug in slugs.items()}
    startup = [ratio[n] for n, ok in holds.items() if ok]
    n_start = int(sc["scenarios_with_startup_torque_peak"])
    text = (f"largest torque in the start-up transient in {n_start} of {len(slugs)} scenarios"
            + (f", {min(startup):.1f}–{max(startup):.1f}× the largest torque when started on "
               "the path" if startup else ""))
    return text, share(holds)


def _strata(s: Studies) -> tuple[str, Verdict]:
    tab = _table(s, "strata_study", "strata_absolute")
    j_lo, j_hi, j_th = (tab.columns.index(c) for c in ("r from [m]", "r to [m]", "thickness [m]"))
    first, last = tab.rows[0], tab.rows[-1]
    text = (f"{float(first[j_th]):.3f} m innermost (r = {float(first[j_lo]):.3f}–"
            f"{float(first[j_hi]):.3f} m) → {float(last[j_th]):.3f} m outermost (r = "
            f"{float(last[j_lo]):.3f}–{float(last[j_hi]):.3f} m), {len(tab.rows)} strata")
    return text, decreasing([float(r[j_th]) for r in tab.rows], "absolute rule")


ROWS: tuple[Row, ...] = (
    Row("helix arc length, t ∈ [15°, 45°]", f"{SEED_HELIX_LENGTH_M:g} m (7.18)", ("paths",),
        lambda s: (f"{_k(s, 'paths', 'helix_arc_length_m'):.5f} m",
                   corrected(abs(_k(s, "paths", "helix_arc_length_m") - SEED_HELIX_LENGTH_M),
                             abs(_k(s, "paths", "helix_arc_length_seed_rounding_m")
                                 - SEED_HELIX_LENGTH_M), unit(3), "the seed's rounding")),
        "The seed rounded: √2.33·(e^0.785 − e^0.262) = 1.3629 m; exactly √2.332929·"
        "(e^(π/4) − e^(π/12)) = 1.36551 m."),
    Row("parabola arc length, t ∈ [0.1, 1.3]", "not stated (7.29)", ("paths",),
        lambda s: (f"{_k(s, 'paths', 'parabola_arc_length_m'):.5f} m",
                   measured(_k(s, "paths", "parabola_arc_length_m"), _parabola_closed_form())),
        "16t² − 22.4t + 8.84 = 16(t − 0.7)² + 1; closed form and quadrature agree."),
    Row("spatial line length", "P1 (1, 1.54, 0) → P2 (0.1, 2.2, 0.56)", ("paths",),
        lambda s: (f"{_k(s, 'paths', 'line_arc_length_m'):.5f} m",
                   measured(_k(s, "paths", "line_arc_length_m"),
                            float(np.linalg.norm(np.subtract(*SEED_LINE_ENDS)))))),
    Row("damping ratio ζ of the law", f"{SEED_ZETA:g} (4.11)", ("law",),
        lambda s: (f"{_k(s, 'law', 'zeta'):.5f}", printed(_k(s, "law", "zeta"), SEED_ZETA, 2)),
        "ζ = 2/√6 (erratum 5); the seed rounds to two digits."),
    Row("natural frequency ωn", "√6/T (4.12)", ("law",),
        lambda s: (f"{_k(s, 'law', 'omega_n_times_T'):.6f}/T",
                   matches(_k(s, "law", "omega_n_times_T") / math.sqrt(6.0) - 1.0)),
        "From the symbolic derivation (controllability Gramian), not typed in."),
    Row("gains of the law", "6/T², 4/T (4.9)", ("law",), _law_gains,
        "With the sign of erratum 4 (ë = −u) and the terminal condition x(t0 + T) = 0."),
    Row("teach-in knots on the helix", f"{SEED_HELIX_KNOTS}", ("paths",),
        lambda s: (f"{_n_knots('teach-helix')}",
                   printed(_n_knots("teach-helix"), SEED_HELIX_KNOTS, 0)),
        "Drawn at random along the helix with a fixed seed, ends included."),
    Row("teach-in on the plate: knots, plate, passes, speed",
        "44 knots; 30 × 50 cm; 3 passes; 30 cm pattern; 0.5 m/s", ("paths",), _plate,
        "T = −î (erratum 3), N_H = (0, 0.866, −0.5); the plate's placement is ours (see the "
        "paths study)."),
    Row("teach-in on the helix deviates from the analytic trajectory",
        "\"infinitesimal deviations\" (ch. 8)", ("paths",), _teach_helix,
        "Overlapped cubics through 16 knots vs IK along the helix at the same time."),
    Row("overlapped cubics are continuous in position, velocity, acceleration",
        "C0/C1/C2 by sharing 1/2/3 knots (5.17–5.18)", ("paths",), _cubics,
        "Erratum 8: sharing knots gives only C0; we blend the two overlapping cubics with "
        "w = 10s³ − 15s⁴ + 6s⁵."),
    Row("position and speed errors in closed loop", "\"negligibly small\" (ch. 8)",
        ("scenarios_study",), _closed_loop_position,
        "1 kHz sample and hold, T = 50 ms, exact model; the start from rest gives mm-level "
        "errors for ~0.3 s (scenarios study)."),
    Row("speed errors in closed loop", "\"negligibly small\" (ch. 8; Figs 7.14, 7.15, 7.25, "
        "7.27)", ("scenarios_study",), _closed_loop_speed,
        "Joint speed errors q̇_d − q̇ of every scenario, as the seed plots them (rad/s), from "
        "the scenarios study."),
    Row("torque overshoot at start-up", "due to starting at rest (ch. 8)", ("scenarios_study",),
        _torque_claim,
        "Where the start-up does not dominate, the largest torques come from the raster "
        "corners of the plate."),
    Row("closed-form Lagrange–Euler cost", "\"over 2000\" multiplications (ch. 4, after Lee)",
        ("model_checks",),
        lambda s: (f"N–E τ: {_k(s, 'model_checks', 'ops_mul_rnea'):g} mul; Lagrange by AD: "
                   f"{_k(s, 'model_checks', 'ops_mul_lagrange_tau'):g} mul",
                   worst(over({"Lagrange": _k(s, "model_checks", "ops_mul_lagrange_tau")},
                              SEED_LE_MULTIPLICATIONS),
                         at_most({"N–E": _k(s, "model_checks", "ops_mul_rnea")},
                                 SEED_LE_MULTIPLICATIONS, "for N–E"))),
        "Counted in the generated CasADi functions with the parameters folded in."),
    Row("strata get thinner as the arm extends", "Fig. 4.3", ("strata_study",), _strata,
        "A relative rule gives nearly uniform strata (chapter 4 study)."),
    Row("50 % overlap between strokes", "the painter's rule (ch. II)", ("coating_overlap",),
        lambda s: (f"best overlap for a parabolic profile (β = 1.5): "
                   f"{100 * _k(s, 'coating_overlap', 'optimal_overlap_beta_1.5'):.1f} %, CV "
                   f"{_k(s, 'coating_overlap', 'cv_at_optimum_beta_1.5'):.3f} vs "
                   f"{_k(s, 'coating_overlap', 'cv_at_50pct_beta_1.5'):.3f} at 50 %",
                   near({"β = 1.5": _k(s, "coating_overlap", "optimal_overlap_beta_1.5")},
                        SEED_OVERLAP)),
        "The optimum depends on the spray profile β (overlap study); for β = 3 the best "
        "overlap in 5–50 % is the 50 % bound itself."),
    Row("arcing the gun 45° wastes about 65 % of the paint", "ch. II, [1]", ("coating_arcing",),
        lambda s: (f"seed plate, edge to edge: overspray "
                   f"{100 * _k(s, 'coating_arcing', 'overspray_arc45_3pass_edge'):.0f} % arcing "
                   f"vs {100 * (1 - _k(s, 'coating_arcing', 'te_parallel_3pass_edge')):.0f} % "
                   "parallel; the arc itself loses "
                   f"{100 * _k(s, 'coating_arcing', 'lost_vs_parallel_arc45_3pass_edge'):.0f} "
                   "% of the parallel deposit ("
                   f"{100 * _k(s, 'coating_arcing', 'lost_vs_parallel_arc45_long_panel'):.0f} "
                   "% on a 4 m panel)",
                   near({"seed plate": _k(s, "coating_arcing",
                                          "lost_vs_parallel_arc45_3pass_edge"),
                         "4 m panel": _k(s, "coating_arcing",
                                         "lost_vs_parallel_arc45_long_panel")},
                        SEED_ARC45_WASTE)),
        "Geometric deposition model (no bounce-back); the loss depends on part size."),
)


def seed_vs_ours_lines(results: list[StudyResult]) -> list[Line]:
    """The rows for the studies that ran, each with its :class:`Verdict`."""
    studies: Studies = {r.name: r for r in results}
    lines = _geometry_lines()
    for row in ROWS:
        if not all(s in studies for s in row.needs):
            continue
        ours, verdict = row.ours(studies)
        lines.append((row.quantity, row.seed, ours, verdict, row.note))
    return lines


def seed_vs_ours_table(results: list[StudyResult]) -> Table:
    """The seed-vs-ours table for the studies that ran; its note states the verdict rules."""
    rows: list[list[object]] = [[q, seed, ours, str(v), note]
                                for q, seed, ours, v, note in seed_vs_ours_lines(results)]
    return Table("seed_vs_ours", "Seed vs ours", ["quantity", "seed", "ours", "verdict", "note"],
                 rows, note=rules_note())


def seed_vs_ours_markdown(results: list[StudyResult]) -> str:
    """The Markdown section of the index: the table and, under it, the verdict rules."""
    tab = seed_vs_ours_table(results)
    return "\n".join([f"## {tab.title}", "", tab.markdown(), "", tab.note])


__all__ = ["ROWS", "Row", "seed_vs_ours_lines", "seed_vs_ours_markdown", "seed_vs_ours_table"]
