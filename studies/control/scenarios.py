"""Study: the seed's chapter 7 scenarios — line, helix, parabola, teach-in on the helix and plate.

Each scenario runs the trajectory generation (IK along the path, or teach-in) and the
computed-torque closed loop of :mod:`ocp.control.simulate` with the minimum-energy law (T = 50 ms,
1 kHz sample and hold, RK4, J and k every step), started from rest as the seed's robot. The
figures reproduce the seed's Figs 7.6–7.27 (joint displacements, velocities, torques,
position and speed errors; first three joints and wrist joints) and add a 3-D view.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from spraybench.models import load_robot
from spraybench.models.paths.scenarios import reference_trajectory, scenario_names, teach_plate
from spraybench.models.paths.trajectory_info import trajectory_info
from spraybench.models.robot.model import Robot
from spraybench.ocp.control.simulate import SimConfig, SimResult, Simulator
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.plots import robot_path_3d_figure, simulation_figures
from spraybench.studies.progress import progress

HORIZON_S = 0.05
RATE_HZ = 1000.0
#: After this time the start-up transient (≈ 6 T) is over [s].
TRANSIENT_S = 0.5

#: The seed's figures for each scenario and quantity.
SEED_FIGS: dict[str, dict[str, str]] = {
    "helix": {"q": "7.6/7.7", "qd": "7.8/7.9", "tau": "7.10/7.11", "e": "7.12/7.13",
              "edot": "7.14/7.15"},
    "teach-helix": {"q": "7.16/7.17", "qd": "7.18/7.19"},
    "teach-plate": {"q": "7.20/7.21", "e": "7.22/7.23"},
    "line": {"tau": "7.24", "e": "7.24", "qd": "7.25", "edot": "7.25"},
    "parabola": {"q": "7.26", "qd": "7.26", "e": "7.27", "edot": "7.27", "tau": "7.27"},
}


def nozzle_error_mm(robot: Robot, res: SimResult) -> np.ndarray:
    """Distance between the executed and the reference nozzle positions [mm] at each sample."""
    a = robot.fk_nozzle(res.q)[:, :3, 3]
    b = robot.fk_nozzle(res.q_ref)[:, :3, 3]
    return 1e3 * np.linalg.norm(a - b, axis=1)


def _three_d(robot: Robot, name: str, traj: object, out_dir: Path) -> Figure:
    info = trajectory_info(traj)
    pts = np.asarray(info.points)
    k = max(1, len(pts) // 24)
    frames = (pts[::k], np.asarray(info.tangents)[::k], np.asarray(info.normals)[::k])
    t_show = np.linspace(0.0, traj.duration, 4)  # type: ignore[attr-defined]
    q_show = traj.sample(t_show)[0]  # type: ignore[attr-defined]
    skel = [robot.origins(q) for q in q_show]
    plate = teach_plate().corners() if name == "teach-plate" else None
    fname = f"scenario_{name}_3d.png"
    robot_path_3d_figure(skel, pts, frames=frames, plate_corners=plate,
                         title=f"{name}: path, hand frames (t red, n blue) and the robot at "
                               "four instants", path=out_dir / "figures" / fname)
    return Figure(fname, f"{name}: the painted path with the hand frames [t b n] (t red, gun "
                         "axis n blue), the robot drawn at four instants"
                         + (", and the plate" if plate is not None else "") + ".")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run every scenario: trajectory, closed loop, figures, the seed's claims."""
    out_dir = Path(out_dir)
    robot = load_robot()
    from_rest = Simulator(robot, SimConfig(horizon_s=HORIZON_S, rate_hz=RATE_HZ))
    on_path = Simulator(robot, SimConfig(horizon_s=HORIZON_S, rate_hz=RATE_HZ,
                                         start_at_rest=False))
    geo_rows, loop_rows, claim_rows = [], [], []
    figures: list[Figure] = []
    key: dict[str, float] = {}
    worst_after, worst_noz_after, peak_ratio = 0.0, 0.0, []
    for name in progress(scenario_names(), desc="scenarios", enabled=sys.stderr.isatty()):
        traj = reference_trajectory(name, robot)
        info = trajectory_info(traj)
        res = from_rest.run(traj)
        res_on = on_path.run(traj)
        m, m_on = res.metrics(), res_on.metrics()
        after = res.t >= TRANSIENT_S
        e_after = float(np.abs(res.position_error[after]).max())
        ed_after = float(np.abs(res.speed_error[after]).max())
        noz = nozzle_error_mm(robot, res)
        noz_after = float(noz[after].max())
        peaks, peaks_on = np.array(m["peak_torque_Nm"]), np.array(m_on["peak_torque_Nm"])
        ratio = float(peaks.max() / peaks_on.max())
        t_peak = float(res.t[int(np.argmax(np.abs(res.tau).max(axis=1)))])
        startup_peak = t_peak < TRANSIENT_S and ratio > 1.5
        worst_after = max(worst_after, e_after)
        worst_noz_after = max(worst_noz_after, noz_after)
        peak_ratio.append((name, ratio, t_peak, startup_peak))
        geo_rows.append([name, f"{info.length_m:.5f}", f"{traj.duration:.3f}",
                         info.branch, f"{info.min_abs_sin_q5:.3f}",
                         f"{info.max_cond_jacobian:.2f}"])
        loop_rows.append([name, f"{m['max_position_error_rad']:.3e}", f"{e_after:.3e}",
                          f"{noz.max():.2f}", f"{noz_after:.4f}",
                          f"{m['max_speed_error_rad_s']:.3f}", f"{ed_after:.2e}",
                          ", ".join(f"{x:.0f}" for x in peaks[:4]),
                          ", ".join(f"{x:.0f}" for x in peaks_on[:4]), f"{ratio:.2f}",
                          f"{t_peak:.3f}", f"{m['energy_J']:.1f}"])
        slug = name.replace("-", "_")
        key[f"{slug}_max_position_error_rad"] = float(m["max_position_error_rad"])
        key[f"{slug}_position_error_after_transient_rad"] = e_after
        key[f"{slug}_nozzle_error_after_transient_mm"] = noz_after
        key[f"{slug}_peak_torque_ratio_rest_over_on_path"] = ratio
        key[f"{slug}_peak_torque_time_s"] = t_peak
        key[f"{slug}_energy_J"] = float(m["energy_J"])
        if not quick or name == "helix":
            for fname, caption in simulation_figures(res, out_dir / "figures",
                                                     f"scenario_{name}", SEED_FIGS.get(name)):
                figures.append(Figure(fname, caption))
            figures.append(_three_d(robot, name, traj, out_dir))
    key["worst_position_error_after_transient_rad"] = worst_after
    key["worst_nozzle_error_after_transient_mm"] = worst_noz_after
    at_start = [n for n, _, _, s in peak_ratio if s]
    elsewhere = [f"{n} (at t = {tp:.2f} s, ratio {r:.2f})" for n, r, tp, s in peak_ratio
                 if not s]
    ratios = [r for n, r, _, s in peak_ratio if s]
    key["scenarios_with_startup_torque_peak"] = float(len(at_start))
    torque_text = (f"{', '.join(at_start)}: the largest torque comes in the start-up "
                   f"transient and is {min(ratios):.1f}–{max(ratios):.1f}× the largest torque "
                   "when started on the path" if at_start else "no scenario")
    if elsewhere:
        torque_text += "; " + ", ".join(elsewhere) + ": the largest torque is elsewhere"
    claim_rows = [
        ["Position and speed errors are negligibly small",
         f"after the start-up transient (t ≥ {TRANSIENT_S} s): max |e| {worst_after:.1e} rad, "
         f"nozzle within {worst_noz_after:.3f} mm of the reference",
         "measured: small after the start-up; not during it (see the table)"],
        ["The torque overshoots are because the robot starts at rest and must move at the "
         "desired speed", torque_text,
         "confirmed" if not elsewhere else
         f"confirmed for {len(at_start)} of {len(peak_ratio)} scenarios"],
    ]
    tables = [
        Table("geometry", "Scenarios: trajectory generation (spot speed 0.5 m/s)",
              ["scenario", "arc length [m]", "duration [s]", "IK branch", "min |sin q5|",
               "max cond J"], geo_rows,
              note="The parabola's gun axis is tilted 20° about the tangent: the seed's "
                   "horizontal gun axis meets the wrist singularity at s = 1.19 m "
                   "(see the paths study). Teach-in arc lengths are chord lengths."),
        Table("closed_loop", f"Closed loop from rest (T = {HORIZON_S * 1e3:.0f} ms, "
              f"{RATE_HZ:.0f} Hz sample and hold, RK4, exact model)",
              ["scenario", "max |e| [rad]", f"max |e|, t ≥ {TRANSIENT_S} s [rad]",
               "max nozzle error [mm]", f"nozzle error, t ≥ {TRANSIENT_S} s [mm]",
               "max |ė| [rad/s]", f"max |ė|, t ≥ {TRANSIENT_S} s [rad/s]",
               "peak |τ| j1–4 from rest [N m]", "peak |τ| j1–4 on path [N m]",
               "max-torque ratio rest/on path", "time of max torque [s]", "energy [J]"],
              loop_rows,
              note="e = q_d − q. The nozzle error is the distance between executed and "
                   "reference nozzle positions. 'On path' starts on the reference with its "
                   "velocity instead of at rest. Energy is the positive mechanical work of the "
                   "actuators."),
        Table("claims", "The seed's qualitative claims about its simulations",
              ["seed's claim", "measured", "verdict"], claim_rows),
    ]
    return StudyResult(
        name="scenarios_study", title="Chapter 7: the scenarios in closed loop",
        intro=__doc__.split("\n\n", 1)[1].strip() if __doc__ else "", tables=tables,
        figures=figures, key_numbers=key)
