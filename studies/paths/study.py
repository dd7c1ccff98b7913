"""Study: painting paths and teach-in (seed ch. 5, 7.2–7.6).

Arc lengths against the closed forms and the seed; singularity margins of every scenario; the
teach-in on the conic helix measured against the analytic IK trajectory (the seed calls the
deviations "infinitesimal"); the junction jumps of the overlapped cubics against a C2 spline and
the seed's unjoined cubics; the plate's placement; joint plots in the manner of seed
Figs 7.6–7.9 and 7.16–7.21; a 3-D view of every path with its hand frames.

Key numbers are computed with the same settings in quick and full mode; ``quick`` only lowers
the figure resolution. Round-off residuals (junction jumps) enter the key numbers as decade
bounds (``…_bound``), so that they do not depend on the platform's last bits.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from spraybench.models import load_robot
from spraybench.models.exceptions import SprayBenchError
from spraybench.models.paths.joint_splines import CubicSplineC2, OverlappedCubics, SwitchedCubics
from spraybench.models.paths.path_trajectory import time_grid
from spraybench.models.paths.plate_raster import (
    PLATE_PASSES,
    PLATE_PATTERN_WIDTH,
    pass_spacing,
    pattern_overlap,
)
from spraybench.models.paths.polyline import PolylinePath
from spraybench.models.paths.scenarios import (
    get_scenario,
    paint_path,
    reference_trajectory,
    scenario_names,
    teach_plate,
)
from spraybench.models.paths.seed_curves import (
    SEED_HELIX_HEIGHT,
    SEED_HELIX_RANGE,
    SEED_LINE_P1,
    SEED_LINE_P2,
    seed_parabola,
)
from spraybench.models.paths.teach import TaughtTrajectory, TeachInfo, teach_info
from spraybench.models.paths.trajectory_info import PathInfo, path_info, trajectory_info
from spraybench.models.robot.model import Robot
from spraybench.models.robot.spot import spot_kinematics
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.io import save_figure

#: Samples of normalised time at which taught and analytic trajectories are compared.
COMPARE_SAMPLES = 4001
#: Samples of the dense curve used for the nearest-point distance.
CURVE_SAMPLES = 20001
#: Time step of the analytic reference in the teach-in comparison [s].
REFERENCE_DT = 0.002
#: Distances from the raster corners beyond which the plate's statistics are also given [m].
CORNER_ZONES_M = (0.0, 0.05, 0.10)
#: Sample steps of the continuity (halving) check [s]: much finer than the shortest knot
#: interval (10 mm at 0.5 m/s = 0.02 s), so that a jump shows against the regular change.
HALVING_DT = 1e-4


def decade_bound(x: float, floor: float = 1e-16) -> float:
    """The smallest power of ten >= ``x`` (and >= ``floor``): a platform-stable bound."""
    if not x > floor:
        return floor
    return float(10.0 ** math.ceil(math.log10(x) - 1e-12))


# ----------------------------------------------------------------------------- geometry

def rotation_angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Angle of ``Raᵀ Rb`` per sample [deg] (robust near 0: from the skew part)."""
    Rr = np.einsum("nji,njk->nik", Ra, Rb)
    skew = np.stack([Rr[:, 2, 1] - Rr[:, 1, 2], Rr[:, 0, 2] - Rr[:, 2, 0],
                     Rr[:, 1, 0] - Rr[:, 0, 1]], axis=1)
    c = 0.5 * (np.trace(Rr, axis1=1, axis2=2) - 1.0)
    return np.degrees(np.arctan2(0.5 * np.linalg.norm(skew, axis=1), c))


def nearest_on_polyline(points: np.ndarray, vertices: np.ndarray, s_vertices: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Distance of points to a dense polyline and the arc length of the nearest point.

    A k-d tree finds the nearest vertex; the point is projected on the two segments at it.

    Returns:
        ``(distance, s)``, each (N,) [m].
    """
    tree = cKDTree(vertices)
    _, idx = tree.query(points)
    best_d = np.full(len(points), np.inf)
    best_s = np.zeros(len(points))
    for off in (-1, 0):
        i0 = np.clip(idx + off, 0, len(vertices) - 2)
        a, b = vertices[i0], vertices[i0 + 1]
        ab = b - a
        f = np.clip(np.sum((points - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        d = np.linalg.norm(points - (a + f[:, None] * ab), axis=1)
        better = d < best_d
        best_d[better] = d[better]
        best_s[better] = (s_vertices[i0] + f * (s_vertices[i0 + 1] - s_vertices[i0]))[better]
    return best_d, best_s


# ----------------------------------------------------------------------------- teach-in checks

def teach_deviation(robot: Robot, taught: TaughtTrajectory, reference: SampledTrajectory,
                    interpolant: Any = None) -> dict[str, float]:
    """Deviation of a taught trajectory from the analytic one along the same curve.

    Two comparisons: at **equal normalised time** ``τ = t/T`` (both run from the first to the
    last knot; this includes the timing difference of chord-length against arc-length
    parametrisation), and at the **same path point** (the analytic configuration at the curve
    point nearest to the taught spot: the interpolation error alone).

    Args:
        robot: the robot.
        taught: the teach-in trajectory.
        reference: the analytic trajectory along the curve (its ``meta`` a ``PathInfo``).
        interpolant: evaluate this instead of ``taught.interpolant`` (same knots and times).

    Returns:
        ``joint_rad``, ``joint_same_point_rad``, ``position_mm``, ``path_deviation_mm``,
        ``speed_pct`` (of the spot speed against the reference speed ``S``),
        ``orientation_deg``, ``orientation_same_point_deg``, ``gun_axis_same_point_deg``.
    """
    interp = taught.interpolant if interpolant is None else interpolant
    tau = np.linspace(0.0, 1.0, COMPARE_SAMPLES)
    d = interp.derivatives(tau * taught.duration)
    q, qd = d[0], d[1]
    qr, qdr, _ = reference.sample(tau * reference.duration)
    lever = taught.lever
    p, v, R = spot_kinematics(robot, q, qd, lever)
    pr, _, Rr = spot_kinematics(robot, qr, qdr, lever)
    ref = path_info(reference)
    path = ref.path
    s_dense = np.linspace(0.0, path.length, CURVE_SAMPLES)
    dist, s_near = nearest_on_polyline(p, path.frame(s_dense).p, s_dense)
    S = ref.speed_m_s
    q_near = reference.sample(s_near / S)[0]
    _, _, R_near = spot_kinematics(robot, q_near, np.zeros_like(q_near), lever)
    gun = np.degrees(np.arccos(np.clip(np.sum(R[:, :, 2] * R_near[:, :, 2], axis=1), -1, 1)))
    return {
        "joint_rad": float(np.abs(q - qr).max()),
        "joint_same_point_rad": float(np.abs(q - q_near).max()),
        "position_mm": float(1000 * np.linalg.norm(p - pr, axis=1).max()),
        "path_deviation_mm": float(1000 * dist.max()),
        "speed_pct": float(100 * np.abs(np.linalg.norm(v, axis=1) / S - 1.0).max()),
        "orientation_deg": float(rotation_angle_deg(Rr, R).max()),
        "orientation_same_point_deg": float(rotation_angle_deg(R_near, R).max()),
        "gun_axis_same_point_deg": float(gun.max()),
    }


def step_changes(interp: Any, duration: float, dt: float) -> tuple[float, float]:
    """Largest per-sample change of velocity and of acceleration on a grid of step ``dt``."""
    d = interp.derivatives(time_grid(duration, dt))
    return (float(np.abs(np.diff(d[1], axis=0)).max()),
            float(np.abs(np.diff(d[2], axis=0)).max()))


def plate_statistics(robot: Robot, taught: TaughtTrajectory, path: PolylinePath,
                     interpolant: Any = None) -> dict[str, Any]:
    """Deviation of a taught plate trajectory from the raster, speed and frame errors.

    Args:
        robot: the robot.
        taught: the teach-in trajectory on the raster's knots.
        path: the raster.
        interpolant: evaluate this instead of ``taught.interpolant``.

    Returns:
        ``zones``: for each distance from the nearest raster corner in :data:`CORNER_ZONES_M`,
        ``(max distance from the raster [mm], max spot speed error [%])`` over the samples
        farther than that from every corner; and ``min_speed_m_s``, ``orientation_error_deg``
        (from the constant tool frame), ``max_abs_qd_rad_s``, ``max_abs_qdd_rad_s2``.
    """
    interp = taught.interpolant if interpolant is None else interpolant
    t = np.linspace(0.0, taught.duration, COMPARE_SAMPLES)
    d = interp.derivatives(t)
    p, v, R = spot_kinematics(robot, d[0], d[1], taught.lever)
    sv = path.vertex_arc_lengths
    s_dense = np.concatenate([np.linspace(a, b, 200, endpoint=False)
                              for a, b in itertools.pairwise(sv)] + [sv[-1:]])
    dist, s_near = nearest_on_polyline(p, path.frame(s_dense).p, s_dense)
    corner = np.min(np.abs(s_near[:, None] - sv[None, :]), axis=1)
    speed = np.linalg.norm(v, axis=1)
    S = taught.path_length / taught.duration
    err = np.abs(speed / S - 1.0)
    zones = {}
    for z in CORNER_ZONES_M:
        m = corner >= z
        zones[z] = (float(1000 * dist[m].max()), float(100 * err[m].max()))
    fixed = path.frame(np.array([0.0]))
    R0 = np.stack([fixed.t[0], np.cross(fixed.n[0], fixed.t[0]), fixed.n[0]], axis=1)
    ang = rotation_angle_deg(np.broadcast_to(R0, R.shape).copy(), R)
    return {
        "zones": zones,
        "min_speed_m_s": float(speed.min()),
        "orientation_error_deg": float(ang.max()),
        "max_abs_qd_rad_s": float(np.abs(d[1]).max()),
        "max_abs_qdd_rad_s2": float(np.abs(d[2]).max()),
    }


# ----------------------------------------------------------------------------- figures

def _joint_figure(traj: SampledTrajectory, title: str, path: Path, dpi: int,
                  overlay: SampledTrajectory | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    panels = [(traj.q, (0, 1, 2), "first three joints [rad]"),
              (traj.q, (3, 4, 5), "wrist joints [rad]"),
              (traj.qd, (0, 1, 2), "first three joint velocities [rad/s]"),
              (traj.qd, (3, 4, 5), "wrist joint velocities [rad/s]")]
    ref = None
    if overlay is not None:
        tt = traj.t / traj.duration * overlay.duration
        ref = overlay.sample(tt)
    for ax, (data, joints, label) in zip(axes.ravel(), panels, strict=True):
        for j in joints:
            (line,) = ax.plot(traj.t, data[:, j], label=f"joint {j + 1}")
            if ref is not None:
                rdata = ref[0] if data is traj.q else ref[1]
                ax.plot(traj.t, rdata[:, j], "--", color=line.get_color(), linewidth=0.8)
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    if isinstance(traj.meta, TeachInfo):
        for ax in axes.ravel():
            ax.vlines(traj.meta.knot_times_s, 0, 1, transform=ax.get_xaxis_transform(),
                      colors="0.8", linewidth=0.5, zorder=0)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


def _frames_figure(robot: Robot, trajs: dict[str, SampledTrajectory], path: Path, dpi: int
                   ) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(trajs)
    fig = plt.figure(figsize=(11, 9))
    for k, name in enumerate(names):
        tr = trajs[name]
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        m = trajectory_info(tr)
        p = m.points
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "k-", linewidth=1.2, label="spray spot")
        ax.plot(*m.wrist_points.T if isinstance(m, PathInfo) else
                (p - 0.3 * m.normals).T, color="0.6", linewidth=0.8, label="wrist point")
        idx = np.linspace(0, len(p) - 1, 9).round().astype(int)
        for vec, col, lab in ((m.tangents, "tab:red", "t"), (m.binormals, "tab:green", "b"),
                              (m.normals, "tab:blue", "n")):
            ax.quiver(p[idx, 0], p[idx, 1], p[idx, 2], vec[idx, 0], vec[idx, 1], vec[idx, 2],
                      length=0.12, color=col, linewidth=0.8, label=lab)
        arm = robot.origins(tr.q[0])
        ax.plot(arm[0], arm[1], arm[2], "o-", color="tab:orange", markersize=3,
                linewidth=1.5, label="arm at t = 0")
        if name == "teach-plate":
            c = teach_plate().corners()
            c = np.vstack([c, c[:1]])
            ax.plot(c[:, 0], c[:, 1], c[:, 2], color="tab:purple", linewidth=1.0, label="plate")
            kp = teach_info(tr).knots.points
            ax.scatter(kp[:, 0], kp[:, 1], kp[:, 2], s=6, color="tab:purple")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_box_aspect((1, 1, 1))
        lo = np.minimum(p.min(axis=0), arm.min(axis=1))
        hi = np.maximum(p.max(axis=0), arm.max(axis=1))
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() + 0.05
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        if k == 0:
            ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


def _error_figure(robot: Robot, taught: TaughtTrajectory, reference: SampledTrajectory,
                  schemes: dict[str, Any], path: Path, dpi: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tau = np.linspace(0.0, 1.0, 1201)
    qr = reference.sample(tau * reference.duration)[0]
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, interp in schemes.items():
        e = np.abs(interp(tau * taught.duration) - qr).max(axis=1)
        ax.semilogy(tau * taught.duration, np.maximum(e, 1e-12), label=label)
    ax.vlines(taught.knot_times, 0, 1, transform=ax.get_xaxis_transform(), colors="0.8",
              linewidth=0.5, zorder=0)
    ax.set_xlabel("time [s] (knots: grey lines)")
    ax.set_ylabel("max joint error [rad]")
    ax.set_title("teach-helix against the analytic IK trajectory (equal normalised time)",
                 fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)


# ----------------------------------------------------------------------------- the study

def _arc_length_table() -> tuple[Table, dict[str, float]]:
    a = SEED_HELIX_HEIGHT
    u0, u1 = SEED_HELIX_RANGE
    helix_exact = math.sqrt(2 + a * a) * (math.exp(u1) - math.exp(u0))
    helix_seed_rounding = math.sqrt(2.33) * (math.exp(round(u1, 3)) - math.exp(round(u0, 3)))
    w = 2.4
    parabola_exact = 2 * (w * math.sqrt(1 + w * w) + math.asinh(w)) / 8
    line_exact = math.dist(SEED_LINE_P1, SEED_LINE_P2)
    rows, key = [], {}
    for name, exact, seed, note in (
        ("helix", helix_exact, "1.363 (7.18)",
         f"√(2 + 0.577²)(e^(π/4) − e^(π/12)); the seed writes √2.33 for √2.332929 and the "
         f"limits as 0.262 and 0.785 rad: √2.33·(e^0.785 − e^0.262) = "
         f"{helix_seed_rounding:.4f}"),
        ("parabola", parabola_exact, "not stated",
         "[w√(1+w²) + asinh w]/8 over w = 4(u − 0.7) ∈ [−2.4, 2.4]"),
        ("line", line_exact, "P1, P2 only (7.1)", "|P2 − P1|; direction cosines "
         "(−0.72076, 0.52855, 0.44847), erratum 2"),
    ):
        p = paint_path(name)
        curve = p.curve  # type: ignore[attr-defined]
        rows.append([f"{name} arc length [m]", p.length, curve.length_error, exact,
                     p.length - exact, seed, note])
        key[f"{name}_arc_length_m"] = p.length
    key["helix_arc_length_seed_rounding_m"] = helix_seed_rounding
    h = paint_path("helix").curve  # type: ignore[attr-defined]
    uu = np.linspace(u0, u1, 101)
    fr = h.frenet(uu)
    kap = math.sqrt(2) / ((2 + a * a) * np.exp(uu))
    tor = a / ((2 + a * a) * np.exp(uu))
    par = seed_parabola().curve
    up = np.linspace(0.1, 1.3, 101)
    frp = par.frenet(up)
    g = up * up - 1.4 * up + 0.5525
    kap_seed = np.sqrt((0.25 * up - 0.175) ** 2 + 0.0625 ** 2) / (4 * g * g)  # (7.26)
    rows.append(["helix curvature κ [1/m]", "AD", "", "√2/((2+0.577²)eᵘ)",
                 float(np.abs(fr.kappa - kap).max()), "√2/(2.33 eᵗ) (7.13)",
                 "largest |κ_AD − κ_closed| over the range; the seed's 2.33 is "
                 "2 + 0.577² = 2.332929 rounded"])
    rows.append(["helix torsion τ [1/m]", "AD", "", "0.577/((2+0.577²)eᵘ)",
                 float(np.abs(fr.torsion - tor).max()), "not stated",
                 "largest |τ_AD − τ_closed|"])
    rows.append(["parabola curvature κ [1/m]", "AD", "", "(7.26)",
                 float(np.abs(frp.kappa - kap_seed).max()), "(7.26)",
                 "largest |κ_AD − κ_seed|; the torsion is 0 (a plane curve)"])
    tab = Table("arc_lengths", "Arc lengths and curvature: quadrature and AD against closed forms",
                ["quantity", "ours", "quadrature error estimate [m]", "closed form",
                 "ours − closed", "seed", "note"], rows, digits=10,
                note="Composite Gauss–Legendre, 64 panels × 8 nodes; the error estimate is "
                     "the difference from 32 panels. κ and τ come from CasADi AD of r(u).")
    return tab, key


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the paths study (see the module docstring)."""
    out = Path(out_dir)
    dpi = 70 if quick else 110
    robot = load_robot()
    tables: list[Table] = []
    figures: list[Figure] = []
    tab, key = _arc_length_table()
    tables.append(tab)

    # ---- scenarios and margins
    trajs = {name: reference_trajectory(name, robot) for name in scenario_names()}
    rows = []
    for name, tr in trajs.items():
        m = trajectory_info(tr)
        rows.append([name, m.branch, m.length_m, tr.duration, m.min_abs_sin_q5,
                     m.min_abs_sin_q3, m.max_cond_jacobian, float(np.abs(tr.qd).max()),
                     float(np.abs(tr.qdd).max()), get_scenario(name).description])
        key[f"{name.replace('-', '_')}_duration_s"] = tr.duration
        key[f"{name.replace('-', '_')}_min_abs_sin_q5"] = m.min_abs_sin_q5
        key[f"{name.replace('-', '_')}_max_cond_jacobian"] = m.max_cond_jacobian
    seed_par_error = ""
    try:
        from spraybench.models.paths.path_trajectory import (
            SEED_BRANCH,
            PathTrajectoryOptions,
            path_trajectory,
        )

        path_trajectory(robot, seed_parabola(0.0), PathTrajectoryOptions(branch=SEED_BRANCH))
    except SprayBenchError as e:  # the seed's horizontal gun axis is singular
        seed_par_error = str(e)
    tables.append(Table(
        "scenarios", "Scenarios at 0.5 m/s: duration and singularity margins",
        ["scenario", "branch", "length [m]", "duration [s]", "min |sin q5|", "min |sin q3|",
         "max cond(J)", "max |qd| [rad/s]", "max |qdd| [rad/s²]", "description"], rows,
        note="Path scenarios: IK at every sample (dt = 0.01 s), θ̇ = J⁻¹V, θ̈ = J⁻¹(A − J̇θ̇). "
             "Teach-in: chord length (the length column) and overlapped cubics. cond(J) is the "
             "2-norm condition number of the wrist-point Jacobian with rows in m/s and rad/s. "
             "The seed's parabola with its horizontal gun axis (n = +N, no tilt) fails: "
             f"`{seed_par_error}`; the scenario turns the gun 20° about the tangent."))

    # ---- teach-in on the helix
    taught = teach_info(trajs["teach-helix"]).teach
    reference = reference_trajectory("helix", robot, dt=REFERENCE_DT)
    t_k, q_k = taught.knot_times, taught.knot_q
    schemes = {
        "overlapped cubics (default)": taught.interpolant,
        "overlapped, forward variant": OverlappedCubics(t_k, q_k, "forward"),
        "C2 spline, not-a-knot": CubicSplineC2(t_k, q_k),
        "C2 spline, natural": CubicSplineC2(t_k, q_k, "natural"),
    }
    rows = []
    devs = {}
    for label, interp in schemes.items():
        dv = teach_deviation(robot, taught, reference, interp)
        devs[label] = dv
        rows.append([label, dv["joint_rad"], dv["joint_same_point_rad"], dv["position_mm"],
                     dv["path_deviation_mm"], dv["speed_pct"], dv["orientation_deg"],
                     dv["orientation_same_point_deg"]])
    d0 = devs["overlapped cubics (default)"]
    key.update({
        "teach_helix_max_joint_error_rad": d0["joint_rad"],
        "teach_helix_max_joint_error_same_point_rad": d0["joint_same_point_rad"],
        "teach_helix_max_position_error_mm": d0["position_mm"],
        "teach_helix_max_path_deviation_mm": d0["path_deviation_mm"],
        "teach_helix_max_speed_error_pct": d0["speed_pct"],
        "teach_helix_max_orientation_error_deg": d0["orientation_deg"],
        "teach_helix_max_orientation_error_same_point_deg": d0["orientation_same_point_deg"],
        "teach_helix_spline_max_path_deviation_mm":
            devs["C2 spline, not-a-knot"]["path_deviation_mm"],
        "teach_helix_chord_length_m": taught.path_length,
    })
    gaps = np.diff(taught.chord)
    tables.append(Table(
        "teach_helix", "Teach-in on the conic helix against the analytic IK trajectory",
        ["scheme", "max joint error [rad]", "max joint error, same point [rad]",
         "max spot position error [mm]", "max distance from the helix [mm]",
         "max spot speed error [%]", "max orientation error [deg]",
         "max orientation error, same point [deg]"], rows,
        note=f"{len(taught.knots)} knots (chords {gaps.min() * 1000:.0f}–{gaps.max() * 1000:.0f} "
             f"mm), 0.5 m/s over the chord length {taught.path_length:.6f} m "
             f"(arc {path_info(reference).arc_length_m:.6f} m), so the taught task takes "
             f"{taught.duration:.5f} s against {reference.duration:.5f} s. 'Joint error', "
             "'spot position error' and 'orientation error' compare at equal normalised time "
             "t/T, which includes the chord-versus-arc timing; 'same point' compares with the "
             "analytic configuration at the helix point nearest to the taught spot (the "
             "interpolation error alone). The speed error is of the spot speed |v| against "
             "S = 0.5 m/s. The largest errors are on the first interval, the longest chord, "
             "where a single cubic covers it in every scheme. The seed calls these "
             "deviations 'infinitesimal': they are below a millimetre and a hundredth of a "
             "degree."))

    # ---- junction jumps and the halving test
    plate_taught = teach_info(trajs["teach-plate"]).teach
    rows = []
    jumps: dict[str, np.ndarray] = {}
    dt = HALVING_DT
    for set_name, tt in (("teach-helix", taught), ("teach-plate", plate_taught)):
        for label, interp in (("overlapped cubics (default)", tt.interpolant),
                              ("C2 spline, not-a-knot", CubicSplineC2(tt.knot_times, tt.knot_q)),
                              ("seed's cubics without a joining rule",
                               SwitchedCubics(tt.knot_times, tt.knot_q))):
            j = interp.junction_jumps()
            jumps[f"{set_name}|{label}"] = j
            v1, a1 = step_changes(interp, tt.duration, dt)
            v2, a2 = step_changes(interp, tt.duration, dt / 2)
            rows.append([set_name, label, j[0], j[1], j[2], j[3], v1 / v2, a1 / a2])
    tables.append(Table(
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
             "cubics as printed, switched at the knots without a rule, jump in velocity."))

    def worst(label: str, k: int) -> float:
        return max(float(v[k]) for name, v in jumps.items() if name.endswith(label))

    for k, what in enumerate(("position", "velocity", "acceleration")):
        key[f"max_junction_jump_{what}_bound"] = decade_bound(worst(
            "overlapped cubics (default)", k))
        key[f"spline_max_junction_jump_{what}_bound"] = decade_bound(worst(
            "C2 spline, not-a-knot", k))
    key["spline_max_junction_jump_jerk"] = float(jumps["teach-helix|C2 spline, not-a-knot"][3])
    key["unjoined_cubics_max_junction_jump_velocity"] = worst(
        "seed's cubics without a joining rule", 1)

    # ---- the plate
    plate = teach_plate()
    raster = paint_path("teach-plate")
    if not isinstance(raster, PolylinePath):  # pragma: no cover - by construction
        raise TypeError("the teach-plate path must be a polyline")
    st = plate_statistics(robot, plate_taught, raster)
    st_spline = plate_statistics(robot, plate_taught, raster,
                                 CubicSplineC2(plate_taught.knot_times, plate_taught.knot_q))
    pm = teach_info(trajs["teach-plate"])
    rows = []
    for k, c in enumerate(plate.corners()):
        rows.append([f"corner {k + 1}", c[0], c[1], c[2], float(np.linalg.norm(c))])
    cc = plate.center
    rows.append(["centre", cc[0], cc[1], cc[2], float(np.linalg.norm(cc))])
    nn = plate.normal
    rows.append(["outward normal", nn[0], nn[1], nn[2], ""])
    tables.append(Table(
        "plate_placement", "The inclined plate: placement (base frame)",
        ["point", "x [m]", "y [m]", "z [m]", "distance from base [m]"], rows,
        note=f"50 × 30 cm, inclined {math.degrees(math.acos(abs(nn[2]))):.0f}° from the "
             "horizontal, facing the robot; stroke tangent T = −î, gun axis "
             "N_H = (0, 0.866, −0.5) (erratum 3), both constant. Placed on a 10 cm grid of "
             "centres for the smallest largest cond(J) on the default branch."))
    spacing = pass_spacing(plate, PLATE_PASSES)
    overlap = pattern_overlap(plate, PLATE_PASSES, PLATE_PATTERN_WIDTH)
    chords = np.diff(plate_taught.chord)
    rows = [
        ["passes", PLATE_PASSES], ["pass spacing [m]", spacing],
        ["spray pattern width [m]", PLATE_PATTERN_WIDTH], ["pattern overlap [%]", 100 * overlap],
        ["raster length [m]", raster.length], ["knots", len(plate_taught.knots)],
        ["smallest / largest knot spacing [mm]",
         f"{chords.min() * 1000:.1f} / {chords.max() * 1000:.1f}"],
        ["task time at 0.5 m/s [s]", plate_taught.duration],
        ["branch", pm.branch],
        ["min |sin q5| along the trajectory", pm.min_abs_sin_q5],
        ["min |sin q3|", pm.min_abs_sin_q3],
        ["max cond(J)", pm.max_cond_jacobian],
        ["slowest spot speed [m/s]", st["min_speed_m_s"]],
        ["max tool-frame error [deg]", st["orientation_error_deg"]],
        ["max |qd| [rad/s]", st["max_abs_qd_rad_s"]],
        ["max |qdd| [rad/s²]", st["max_abs_qdd_rad_s2"]],
    ]
    tables.append(Table("plate_teach", "Teach-in on the plate: raster and margins",
                        ["quantity", "value"], rows))
    rows = []
    for label, stats in (("overlapped cubics (default)", st),
                         ("C2 spline, not-a-knot", st_spline)):
        for z, (dmm, spct) in stats["zones"].items():
            rows.append([label, "everywhere" if z == 0 else f">= {z * 100:.0f} cm", dmm, spct])
    tables.append(Table(
        "plate_deviation", "Teach-in on the plate: deviation from the raster, by distance from "
                           "the nearest corner",
        ["scheme", "distance from a corner", "max distance of the spot from the raster [mm]",
         "max spot speed error [%]"], rows,
        note="The raster turns by 90° at its corners; the cubics through the knots there round "
             "the corners off, so the spot leaves the raster and changes speed near them, and "
             "the joint accelerations peak there. The overlapped cubics are local: 10 cm from a "
             "corner the spot is back on the raster at constant speed. The global spline rings "
             "on along the passes."))
    key.update({
        "teach_plate_knots": float(len(plate_taught.knots)),
        "teach_plate_pass_spacing_m": spacing,
        "teach_plate_overlap_pct": 100 * overlap,
        "teach_plate_center_distance_m": float(np.linalg.norm(cc)),
        "teach_plate_min_abs_sin_q5": pm.min_abs_sin_q5,
        "teach_plate_max_path_deviation_mm": st["zones"][0.0][0],
        "teach_plate_max_speed_error_pct": st["zones"][0.0][1],
        "teach_plate_max_path_deviation_10cm_from_corners_mm": st["zones"][0.10][0],
        "teach_plate_spline_max_path_deviation_10cm_from_corners_mm":
            st_spline["zones"][0.10][0],
    })

    # ---- figures
    fig_dir = out / "figures"
    captions = {
        "helix": "Conic helix at 0.5 m/s: joint displacements and velocities (seed Figs 7.6–7.9)",
        "line": "Spatial line: joint displacements and velocities (seed Figs 7.24–7.25 show "
                "parts of these)",
        "parabola": "Spatial parabola, gun turned 20° about the tangent: joint displacements "
                    "and velocities (seed Fig. 7.26 shows parts of these)",
        "teach-helix": "Teach-in on the conic helix, overlapped cubics (solid) against the "
                       "analytic IK trajectory (dashed); grey lines are knot times (seed "
                       "Figs 7.16–7.19)",
        "teach-plate": "Teach-in on the inclined plate: joint displacements and velocities; "
                       "grey lines are knot times (seed Figs 7.20–7.21)",
    }
    for name, tr in trajs.items():
        file = f"paths_joints_{name.replace('-', '_')}.png"
        title = f"{name}: joint displacements and velocities"
        if name == "teach-helix":
            title += " (dashed: analytic IK along the helix)"
        _joint_figure(tr, title, fig_dir / file, dpi,
                      overlay=reference if name == "teach-helix" else None)
        figures.append(Figure(file, captions[name]))
    _frames_figure(robot, {k: trajs[k] for k in ("line", "helix", "parabola", "teach-plate")},
                   fig_dir / "paths_frames_3d.png", dpi)
    figures.append(Figure("paths_frames_3d.png", "The paths with hand frames t (red), b (green), "
                                                 "n (blue, the gun axis), the wrist-point path "
                                                 "and the arm at t = 0; the plate with its "
                                                 "44 knots"))
    _error_figure(robot, taught, reference, schemes, fig_dir / "paths_teach_helix_error.png",
                  dpi)
    figures.append(Figure("paths_teach_helix_error.png",
                          "Teach-in on the helix: largest joint error against the analytic "
                          "trajectory, per scheme"))

    helix = path_info(trajs["helix"])
    intro = (
        "Paths are CasADi expressions r(u); tangent, normal, binormal, curvature and torsion "
        "come from AD, the arc length from Gauss–Legendre quadrature and u(s) from Newton's "
        "method, so the spray spot moves at a constant speed S with s = S·t. The hand frame is "
        "[t b n] with b = n × t; the wrist point is the spot minus (standoff + tool length)·n "
        f"= {helix.standoff_m + helix.tool_length_m:.2f} m "
        "along the gun axis. Joint velocities are θ̇ = J⁻¹V (3.36, erratum 7) with V the "
        "wrist point's twist; accelerations θ̈ = J⁻¹(A − J̇θ̇). Each trajectory stays on one IK "
        "branch. Teach-in: IK at the knots, chord-length timing (5.11–5.16) and overlapped "
        "cubics (5.17–5.18) joined by the quintic blend w = 10σ³ − 15σ⁴ + 6σ⁵ of erratum 8.")
    return StudyResult(name="paths", title="Painting paths and teach-in", intro=intro,
                       tables=tables, figures=figures, key_numbers=key)


__all__ = ["decade_bound", "nearest_on_polyline", "run", "teach_deviation"]
