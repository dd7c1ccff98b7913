"""Tables of the teach-in on the helix: its deviation per scheme, and the junction jumps.

The teach-in on the conic helix measured against the analytic IK trajectory (the seed calls
the deviations "infinitesimal"); the junction jumps of the overlapped cubics against a C2
spline and the seed's unjoined cubics, with a halving test of continuity.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from spraybench.models.paths.joint_splines import CubicSplineC2, OverlappedCubics, SwitchedCubics
from spraybench.models.paths.scenarios import SCENARIO_SPEED
from spraybench.models.paths.teach import TaughtTrajectory
from spraybench.models.paths.trajectory_info import path_info
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import Table
from spraybench.studies.io import decade_bound, roundoff
from spraybench.studies.paths.measure import step_changes, teach_deviation

#: Sample steps of the continuity (halving) check [s]: much finer than the shortest knot
#: interval (10 mm at 0.5 m/s = 0.02 s), so that a jump shows against the regular change.
HALVING_DT = 1e-4
#: The default interpolant's label, and the spline's and the seed's.
DEFAULT_SCHEME = "overlapped cubics (default)"
SPLINE_SCHEME = "C2 spline, not-a-knot"
UNJOINED_SCHEME = "seed's cubics without a joining rule"


def helix_schemes(taught: TaughtTrajectory) -> dict[str, Any]:
    """The interpolants through the helix's knots that the study compares, by label."""
    t_k, q_k = taught.knot_times, taught.knot_q
    return {
        DEFAULT_SCHEME: taught.interpolant,
        "overlapped, forward variant": OverlappedCubics(t_k, q_k, "forward"),
        SPLINE_SCHEME: CubicSplineC2(t_k, q_k),
        "C2 spline, natural": CubicSplineC2(t_k, q_k, "natural"),
    }


def _helix_note(taught: TaughtTrajectory, reference: SampledTrajectory) -> str:
    gaps = np.diff(taught.chord)
    return (
        f"{len(taught.knots)} knots (chords {gaps.min() * 1000:.0f}–{gaps.max() * 1000:.0f} "
        f"mm), {SCENARIO_SPEED:g} m/s over the chord length {taught.path_length:.6f} m "
        f"(arc {path_info(reference).arc_length_m:.6f} m), so the taught task takes "
        f"{taught.duration:.5f} s against {reference.duration:.5f} s. 'Joint error', "
        "'spot position error' and 'orientation error' compare at equal normalised time "
        "t/T, which includes the chord-versus-arc timing; 'same point' compares with the "
        "analytic configuration at the helix point nearest to the taught spot (the "
        "interpolation error alone). The speed error is of the spot speed |v| against "
        f"S = {SCENARIO_SPEED:g} m/s. The largest errors are on the first interval, the longest "
        "chord, where a single cubic covers it in every scheme. The seed calls these "
        "deviations 'infinitesimal': they are below a millimetre and a hundredth of a "
        "degree.")


def teach_helix_table(robot: Robot, taught: TaughtTrajectory, reference: SampledTrajectory,
                      schemes: dict[str, Any]) -> tuple[Table, dict[str, float]]:
    """The teach-in on the helix against the analytic IK trajectory, per scheme.

    Args:
        robot: the robot.
        taught: the teach-in on the helix.
        reference: the analytic IK trajectory along the helix.
        schemes: the interpolants to compare (:func:`helix_schemes`).

    Returns:
        The table and its key numbers.
    """
    rows = []
    devs = {}
    for label, interp in schemes.items():
        dv = teach_deviation(robot, taught, reference, interp)
        devs[label] = dv
        rows.append([label, dv["joint_rad"], dv["joint_same_point_rad"], dv["position_mm"],
                     dv["path_deviation_mm"], dv["speed_pct"], dv["orientation_deg"],
                     dv["orientation_same_point_deg"]])
    d0 = devs[DEFAULT_SCHEME]
    key = {
        "teach_helix_max_joint_error_rad": d0["joint_rad"],
        "teach_helix_max_joint_error_same_point_rad": d0["joint_same_point_rad"],
        "teach_helix_max_position_error_mm": d0["position_mm"],
        "teach_helix_max_path_deviation_mm": d0["path_deviation_mm"],
        "teach_helix_max_speed_error_pct": d0["speed_pct"],
        "teach_helix_max_orientation_error_deg": d0["orientation_deg"],
        "teach_helix_max_orientation_error_same_point_deg": d0["orientation_same_point_deg"],
        "teach_helix_spline_max_path_deviation_mm": devs[SPLINE_SCHEME]["path_deviation_mm"],
        "teach_helix_chord_length_m": taught.path_length,
    }
    table = Table(
        "teach_helix", "Teach-in on the conic helix against the analytic IK trajectory",
        ["scheme", "max joint error [rad]", "max joint error, same point [rad]",
         "max spot position error [mm]", "max distance from the helix [mm]",
         "max spot speed error [%]", "max orientation error [deg]",
         "max orientation error, same point [deg]"], rows,
        note=_helix_note(taught, reference))
    return table, key


def _junction_key(jumps: dict[str, np.ndarray]) -> dict[str, float]:
    """Decade bounds of the largest junction jumps per scheme, and the raw spline/seed jumps."""
    def worst(label: str, k: int) -> float:
        return max(float(v[k]) for name, v in jumps.items() if name.endswith(label))

    key: dict[str, float] = {}
    for k, what in enumerate(("position", "velocity", "acceleration")):
        key[f"max_junction_jump_{what}_bound"] = decade_bound(worst(DEFAULT_SCHEME, k))
        key[f"spline_max_junction_jump_{what}_bound"] = decade_bound(worst(SPLINE_SCHEME, k))
    key["spline_max_junction_jump_jerk"] = float(jumps[f"teach-helix|{SPLINE_SCHEME}"][3])
    key["unjoined_cubics_max_junction_jump_velocity"] = worst(UNJOINED_SCHEME, 1)
    return key


def junctions_table(helix: TaughtTrajectory, plate: TaughtTrajectory
                    ) -> tuple[Table, dict[str, float]]:
    """Junction jumps at the interior knots and the halving test, on both knot sets.

    Args:
        helix: the teach-in on the helix.
        plate: the teach-in on the plate.

    Returns:
        The table and its key numbers.
    """
    rows = []
    jumps: dict[str, np.ndarray] = {}
    dt = HALVING_DT
    for set_name, tt in (("teach-helix", helix), ("teach-plate", plate)):
        for label, interp in ((DEFAULT_SCHEME, tt.interpolant),
                              (SPLINE_SCHEME, CubicSplineC2(tt.knot_times, tt.knot_q)),
                              (UNJOINED_SCHEME, SwitchedCubics(tt.knot_times, tt.knot_q))):
            j = interp.junction_jumps()
            jumps[f"{set_name}|{label}"] = j
            v1, a1 = step_changes(interp, tt.duration, dt)
            v2, a2 = step_changes(interp, tt.duration, dt / 2)
            rows.append([set_name, label, *(roundoff(float(x)) for x in j[:4]), v1 / v2, a1 / a2])
    table = Table(
        "junctions", "Junction jumps at the interior knots: overlapped cubics against the C2 "
                     "spline and the seed's unjoined cubics",
        ["knots", "scheme", "position [rad]", "velocity [rad/s]", "acceleration [rad/s²]",
         "jerk [rad/s³]", "Δqd ratio, dt / dt/2", "Δqdd ratio, dt / dt/2"], rows, digits=3,
        note="Jumps: max over the interior knots and the joints of |left limit − right limit|, "
             "each side evaluated from its own interval. Ratios: the largest per-sample change "
             f"of velocity (acceleration) on a {HALVING_DT:g} s grid over that on a "
             f"{HALVING_DT / 2:g} s grid; about 2 for a continuous function, about 1 where it "
             "jumps. The overlapped cubics are C2 "
             "(even C3: the jerk jumps are round-off too); the spline's jerk jumps; the seed's "
             "cubics as printed, switched at the knots without a rule, jump in velocity.")
    return table, _junction_key(jumps)


__all__ = ["HALVING_DT", "helix_schemes", "junctions_table", "teach_helix_table"]
