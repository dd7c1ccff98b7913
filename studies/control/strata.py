"""Study: the seed's chapter 4 — trace(J) along the radius, the strata, the updating policies."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import itertools

import matplotlib.pyplot as plt
import numpy as np

from spraybench.models import load_robot
from spraybench.models.robot.model import Robot
from spraybench.ocp.control.simulate import SimConfig, Simulator
from spraybench.ocp.control.strata import (
    Strata,
    StrataRule,
    TraceProfile,
    derive_strata,
    trace_profile,
)
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.io import save_figure
from spraybench.studies.plots import label_axes

POLICY_SCENARIOS = ("helix", "line", "teach-plate")
HORIZON_S = 0.05
#: After this time the start-up transient is over [s] (as in the scenarios study).
TRANSIENT_S = 0.5


def _trace_figures(robot: Robot, out_dir: Path) -> tuple[list[Figure], Strata, Strata]:
    strata_abs, prof = derive_strata(robot, StrataRule())
    strata_rel, _ = derive_strata(robot, StrataRule(mode="relative", tol=0.10))
    fig, ax = plt.subplots(figsize=(7, 4))
    for el_deg in (-30.0, 0.0, 30.0):
        p = trace_profile(robot, StrataRule(elevation_rad=np.radians(el_deg)))
        ax.plot(p.radius_m, p.trace, lw=1.5, label=f"elevation {el_deg:+.0f}°")
    label_axes(ax, xlabel="shoulder-to-wrist distance r [m] (extended → contracted: right → "
               "left)", ylabel="trace J(q) [kg m²]",
               title="trace of the inertia matrix along a radial line (seed Fig. 4.1)",
               title_size=10, legend_size=8)
    fig.tight_layout()
    save_figure(fig, out_dir / "figures" / "strata_trace.png")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(prof.radius_m, prof.trace, color="k", lw=1.2, label="trace J(q)")
    for strata, color, label in ((strata_abs, "tab:blue", "absolute rule (default)"),
                                 (strata_rel, "tab:orange", "relative rule")):
        edges = np.concatenate([[prof.radius_m.min()], strata.boundaries_m,
                                [prof.radius_m.max()]])
        levels = []
        for lo, hi in itertools.pairwise(edges):
            inside = (prof.radius_m >= lo) & (prof.radius_m <= hi)
            levels.append(prof.trace[inside].max())
        ax.step(edges, [*levels, levels[-1]], where="post", color=color, lw=1.2, label=label)
    label_axes(ax, xlabel="shoulder-to-wrist distance r [m]", ylabel="trace J(q) [kg m²]",
               title="step approximation: concentric strata (seed Fig. 4.2/4.3)",
               title_size=10, legend_size=8)
    fig.tight_layout()
    save_figure(fig, out_dir / "figures" / "strata_steps.png")
    plt.close(fig)
    figs = [Figure("strata_trace.png", "trace J(q) from the most extended to the most "
                   "contracted position on a straight radial line, at three elevations "
                   "(seed Fig. 4.1)"),
            Figure("strata_steps.png", "strata as a step approximation of the trace "
                   "(seed Figs 4.2 and 4.3)")]
    return figs, strata_abs, strata_rel


def _profile_table(robot: Robot) -> Table:
    """The data of Fig. 4.1: trace J along the radial line at three elevations."""
    profiles = {el: trace_profile(robot, StrataRule(elevation_rad=np.radians(el), samples=25))
                for el in (-30.0, 0.0, 30.0)}
    base = profiles[0.0]
    rows = []
    for k, r in enumerate(base.radius_m):
        rows.append([f"{r:.4f}"] + [f"{profiles[el].trace[k]:.3f}" for el in (-30.0, 0.0, 30.0)]
                    + [", ".join(f"{x:+.3f}" for x in base.q[k, 1:4])])
    return Table("trace_profile", "trace J(q) along the radius (the data of seed Fig. 4.1)",
                 ["shoulder-to-wrist r [m]", "trace J, elevation −30° [kg m²]",
                  "trace J, 0° [kg m²]", "trace J, +30° [kg m²]", "q2, q3, q4 at 0° [rad]"],
                 rows, note="From the most extended (top) to the most contracted position, "
                            "the gun axis along the ray, branch front/elbow-/wrist+.")


def strata_edges(prof: TraceProfile, strata: Strata) -> np.ndarray:
    """The radii that bound each stratum over the swept range [m], innermost first.

    The end strata are open in the model (below the first boundary, above the last); here
    they are bounded by the sweep of :func:`ocp.control.strata.trace_profile`.
    """
    return np.concatenate([[prof.radius_m.min()], strata.boundaries_m, [prof.radius_m.max()]])


def _strata_table(prof: TraceProfile, strata: Strata, name: str, title: str) -> Table:
    edges = strata_edges(prof, strata)
    rows = []
    for k, (lo, hi) in enumerate(itertools.pairwise(edges)):
        inside = (prof.radius_m >= lo) & (prof.radius_m <= hi)
        tr = prof.trace[inside]
        rows.append([k, f"{lo:.3f}", f"{hi:.3f}", f"{hi - lo:.3f}", f"{tr.min():.1f}",
                     f"{tr.max():.1f}"])
    return Table(name, title, ["stratum", "r from [m]", "r to [m]", "thickness [m]",
                               "trace min [kg m²]", "trace max [kg m²]"], rows)


def policy_comparison(robot: Robot, scenarios: tuple[str, ...], strata: Strata,
                      quick: bool = False) -> tuple[Table, dict[str, float]]:
    """Every-step vs strata vs fixed-period updates on the painting scenarios."""
    from spraybench.models.paths.scenarios import reference_trajectory

    rows = []
    key: dict[str, float] = {}
    for name in scenarios:
        traj = reference_trajectory(name, robot)
        runs = {}
        for policy in ("every-step", "strata"):
            cfg = SimConfig(horizon_s=HORIZON_S, policy=policy, strata=strata)
            runs[policy] = Simulator(robot, cfg).run(traj)
        # a fixed period with the same number of updates as the strata policy
        n_upd = max(1, int(runs["strata"].updated.sum()))
        period = max(1e-3, traj.duration / n_upd)
        runs["period"] = Simulator(robot, SimConfig(horizon_s=HORIZON_S, policy="period",
                                                    period_s=period)).run(traj)
        for policy, res in runs.items():
            m = res.metrics()
            d = res.meta.get("disturbance")
            after = float(np.abs(res.position_error[res.t >= TRANSIENT_S]).max())
            rows.append([name, policy if policy != "period" else f"period {period * 1e3:.0f} ms",
                         m["model_updates"], m["steps"], f"{m['max_position_error_rad']:.3e}",
                         f"{after:.3e}", f"{m['final_position_error_rad']:.3e}",
                         f"{m['max_speed_error_rad_s']:.3e}",
                         "0" if d is None else f"{np.abs(d).max():.3e}"])
            key[f"{name}_{policy}_updates"] = float(m["model_updates"])
            key[f"{name}_{policy}_max_position_error_rad"] = float(m["max_position_error_rad"])
            key[f"{name}_{policy}_error_after_transient_rad"] = after
    tab = Table("policies", "Updating policies on the painting scenarios "
                f"({SimConfig().rate_hz / 1e3:g} kHz, RK4, T = {HORIZON_S * 1e3:.0f} ms, from "
                "rest)",
                ["scenario", "policy", "model updates", "steps", "max |e| [rad]",
                 f"max |e|, t ≥ {TRANSIENT_S} s [rad]", "final |e| [rad]", "max |ė| [rad/s]",
                 "max held-model error |d| [rad/s²]"],
                rows,
                note="A model update evaluates J(q) and k(q, q̇). The fixed period is chosen to "
                     "give the same number of updates as the strata policy. 'held-model error' "
                     "is d = J⁻¹[(J_held − J)(q̈_d + u) + k_held − k], the disturbance the "
                     "policy injects into the error dynamics. CPU times are machine-dependent "
                     "and are in performance.md.")
    return tab, key


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Chapter 4: trace profile, strata and the updating-policy comparison."""
    out_dir = Path(out_dir)
    robot = load_robot()
    figs, strata_abs, strata_rel = _trace_figures(robot, out_dir)
    prof = trace_profile(robot, StrataRule())  # the sweep the strata tables are read on
    tables = [
        _profile_table(robot),
        _strata_table(prof, strata_abs, "strata_absolute",
                      "Strata, absolute rule (trace change ≤ 25% of the smallest trace)"),
        _strata_table(prof, strata_rel, "strata_relative",
                      "Strata, relative rule (trace change ≤ 10% within a stratum)"),
    ]
    edges = strata_edges(prof, strata_abs)
    thick = np.diff(edges)
    key = {"n_strata_absolute": float(len(strata_abs.boundaries_m) + 1),
           "n_strata_relative": float(len(strata_rel.boundaries_m) + 1),
           "outermost_thickness_m": float(thick[-1]), "innermost_thickness_m": float(thick[0])}
    tab, pkey = policy_comparison(robot, POLICY_SCENARIOS, strata_abs, quick)
    tables.append(tab)
    key.update(pkey)
    intro = (
        "The seed recomputes J(q) and k = f + g + h only when the end effector moves into "
        "another concentric spherical stratum (section 4.1.1) and gives no boundaries. Here "
        "the radius is the shoulder-to-wrist distance and a new stratum starts where trace J "
        "has changed by a fixed amount (`ocp/control/strata.py`). trace J grows roughly as r² "
        "(joint 1 carries the whole arm), so with an absolute rule the strata get thinner "
        f"outward ({thick[0]:.3f} m innermost, r = {edges[0]:.3f}–{edges[1]:.3f} m; "
        f"{thick[-1]:.3f} m outermost, r = {edges[-2]:.3f}–{edges[-1]:.3f} m; the end strata "
        "are bounded by the swept radii), as the seed says; a relative rule (which bounds "
        "J⁻¹ΔJ) gives nearly uniform strata instead. The trace also depends on the elevation "
        "of the wrist, which a purely radial partition ignores (Fig. 4.1 at three "
        "elevations).")
    return StudyResult(name="strata_study", title="Chapter 4: inertia trace, strata and "
                       "updating policies", intro=intro, tables=tables, figures=figs,
                       key_numbers=key)
