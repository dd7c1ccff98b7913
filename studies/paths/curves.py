"""Tables of the seed's curves: arc lengths and curvature, and the scenarios' margins.

Arc lengths by quadrature and curvature and torsion by AD against the closed forms and the
seed's values; the duration and singularity margins of every scenario.
"""

from __future__ import annotations

import math

import numpy as np

from spraybench.models.exceptions import SprayBenchError
from spraybench.models.paths.geometry.curves import GL_ORDER, GL_PANELS
from spraybench.models.paths.geometry.seed_curves import (
    PARABOLA_TILT_DEG,
    SEED_HELIX_HEIGHT,
    SEED_HELIX_RANGE,
    SEED_LINE_P1,
    SEED_LINE_P2,
    SEED_PARABOLA,
    SEED_PARABOLA_RANGE,
    seed_parabola,
)
from spraybench.models.paths.path_trajectory import (
    DEFAULT_DT,
    SEED_BRANCH,
    PathTrajectoryOptions,
    path_trajectory,
)
from spraybench.models.paths.scenarios import SCENARIO_SPEED, get_scenario, paint_path
from spraybench.models.paths.trajectory_info import trajectory_info
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import Table
from spraybench.studies.io import roundoff


def _pi_over(u: float) -> str:
    """An angle [rad] of the form π/k, written so (π/12 for 15°)."""
    return f"π/{180.0 / math.degrees(u):g}"


def _helix_arc_note(seed_rounding: float) -> str:
    a = SEED_HELIX_HEIGHT
    u0, u1 = SEED_HELIX_RANGE
    return (f"√(2 + {a:g}²)(e^({_pi_over(u1)}) − e^({_pi_over(u0)})); the seed writes √2.33 "
            f"for √{2 + a * a:.6f} and the limits as {round(u0, 3):g} and {round(u1, 3):g} "
            f"rad: √2.33·(e^{round(u1, 3):g} − e^{round(u0, 3):g}) = {seed_rounding:.4f}")


def _parabola_width() -> float:
    """The end of the parabola's range in w = 2a(u − c), rounded to 12 digits (2.4 exactly)."""
    return round(2.0 * SEED_PARABOLA["a"] * (SEED_PARABOLA_RANGE[1] - SEED_PARABOLA["c"]), 12)


def _curvature_rows() -> list[list[object]]:
    """AD curvature and torsion of the helix and the parabola against the closed forms."""
    a = SEED_HELIX_HEIGHT
    u0, u1 = SEED_HELIX_RANGE
    h = paint_path("helix").curve  # type: ignore[attr-defined]
    uu = np.linspace(u0, u1, 101)
    fr = h.frenet(uu)
    kap = math.sqrt(2) / ((2 + a * a) * np.exp(uu))
    tor = a / ((2 + a * a) * np.exp(uu))
    par = seed_parabola().curve
    up = np.linspace(SEED_PARABOLA_RANGE[0], SEED_PARABOLA_RANGE[1], 101)
    frp = par.frenet(up)
    g = up * up - 1.4 * up + 0.5525
    kap_seed = np.sqrt((0.25 * up - 0.175) ** 2 + 0.0625 ** 2) / (4 * g * g)  # (7.26)
    return [
        ["helix curvature κ [1/m]", "AD", "", f"√2/((2+{a:g}²)eᵘ)",
         roundoff(float(np.abs(fr.kappa - kap).max())), "√2/(2.33 eᵗ) (7.13)",
         f"largest |κ_AD − κ_closed| over the range; the seed's 2.33 is "
         f"2 + {a:g}² = {2 + a * a:.6f} rounded"],
        ["helix torsion τ [1/m]", "AD", "", f"{a:g}/((2+{a:g}²)eᵘ)",
         roundoff(float(np.abs(fr.torsion - tor).max())), "not stated",
         "largest |τ_AD − τ_closed|"],
        ["parabola curvature κ [1/m]", "AD", "", "(7.26)",
         roundoff(float(np.abs(frp.kappa - kap_seed).max())), "(7.26)",
         "largest |κ_AD − κ_seed|; the torsion is 0 (a plane curve)"],
    ]


def arc_length_table() -> tuple[Table, dict[str, float]]:
    """Arc lengths by quadrature and curvature by AD against the closed forms and the seed.

    Returns:
        The table and its key numbers.
    """
    a = SEED_HELIX_HEIGHT
    u0, u1 = SEED_HELIX_RANGE
    helix_exact = math.sqrt(2 + a * a) * (math.exp(u1) - math.exp(u0))
    helix_seed_rounding = math.sqrt(2.33) * (math.exp(round(u1, 3)) - math.exp(round(u0, 3)))
    w = _parabola_width()
    parabola_exact = 2 * (w * math.sqrt(1 + w * w) + math.asinh(w)) / 8
    line_exact = math.dist(SEED_LINE_P1, SEED_LINE_P2)
    rows: list[list[object]] = []
    key: dict[str, float] = {}
    for name, exact, seed, note in (
        ("helix", helix_exact, "1.363 (7.18)", _helix_arc_note(helix_seed_rounding)),
        ("parabola", parabola_exact, "not stated",
         f"[w√(1+w²) + asinh w]/8 over w = {2 * SEED_PARABOLA['a']:g}(u − "
         f"{SEED_PARABOLA['c']:g}) ∈ [−{w:g}, {w:g}]"),
        ("line", line_exact, "P1, P2 only (7.1)", "|P2 − P1|; direction cosines "
         "(−0.72076, 0.52855, 0.44847), erratum 2"),
    ):
        p = paint_path(name)
        curve = p.curve  # type: ignore[attr-defined]
        rows.append([f"{name} arc length [m]", p.length, roundoff(curve.length_error), exact,
                     roundoff(p.length - exact), seed, note])
        key[f"{name}_arc_length_m"] = p.length
    key["helix_arc_length_seed_rounding_m"] = helix_seed_rounding
    rows += _curvature_rows()
    tab = Table("arc_lengths", "Arc lengths and curvature: quadrature and AD against closed forms",
                ["quantity", "ours", "quadrature error estimate [m]", "closed form",
                 "ours − closed", "seed", "note"], rows, digits=10,
                note=f"Composite Gauss–Legendre, {GL_PANELS} panels × {GL_ORDER} nodes; the "
                     f"error estimate is the difference from {GL_PANELS // 2} panels. κ and τ "
                     "come from CasADi AD of r(u).")
    return tab, key


def _seed_parabola_error(robot: Robot) -> str:
    """The error of the seed's own parabola (its horizontal gun axis is singular)."""
    try:
        path_trajectory(robot, seed_parabola(0.0), PathTrajectoryOptions(branch=SEED_BRANCH))
    except SprayBenchError as e:
        return str(e)
    return ""


def scenarios_table(robot: Robot, trajs: dict[str, SampledTrajectory]
                    ) -> tuple[Table, dict[str, float]]:
    """Duration and singularity margins of every scenario.

    Args:
        robot: the robot.
        trajs: the scenarios' reference trajectories, by name.

    Returns:
        The table and its key numbers.
    """
    rows = []
    key: dict[str, float] = {}
    for name, tr in trajs.items():
        m = trajectory_info(tr)
        rows.append([name, m.branch, m.length_m, tr.duration, m.min_abs_sin_q5,
                     m.min_abs_sin_q3, m.max_cond_jacobian, float(np.abs(tr.qd).max()),
                     float(np.abs(tr.qdd).max()), get_scenario(name).description])
        key[f"{name.replace('-', '_')}_duration_s"] = tr.duration
        key[f"{name.replace('-', '_')}_min_abs_sin_q5"] = m.min_abs_sin_q5
        key[f"{name.replace('-', '_')}_max_cond_jacobian"] = m.max_cond_jacobian
    seed_par_error = _seed_parabola_error(robot)
    table = Table(
        "scenarios", f"Scenarios at {SCENARIO_SPEED:g} m/s: duration and singularity margins",
        ["scenario", "branch", "length [m]", "duration [s]", "min |sin q5|", "min |sin q3|",
         "max cond(J)", "max |qd| [rad/s]", "max |qdd| [rad/s²]", "description"], rows,
        note=f"Path scenarios: IK at every sample (dt = {DEFAULT_DT:g} s), θ̇ = J⁻¹V, "
             "θ̈ = J⁻¹(A − J̇θ̇). "
             "Teach-in: chord length (the length column) and overlapped cubics. cond(J) is the "
             "2-norm condition number of the wrist-point Jacobian with rows in m/s and rad/s. "
             "The seed's parabola with its horizontal gun axis (n = +N, no tilt) fails: "
             f"`{seed_par_error}`; the scenario turns the gun {PARABOLA_TILT_DEG:g}° about the "
             "tangent.")
    return table, key


__all__ = ["arc_length_table", "scenarios_table"]
