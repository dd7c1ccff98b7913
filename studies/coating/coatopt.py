"""Coat-optimal motion against the painting rules, on the seed's plate and a curved panel.

Five ways to paint a part, side by side (:mod:`ocp.coat`):

1. the seed's 50 % rule (3 passes, 0.5 m/s);
2. the optimum overlap at constant speed: the best centred constant-speed raster on the
   finite part (:func:`ocp.coat.start.best_raster`);
3. a kinematic gun-speed optimisation without the robot, Chen & Xi style
   (:mod:`ocp.coat.kinematic`: twice the passes, the speed along each pass free);
4. that speed profile executed by the robot: its IK motion tracked by the computed-torque
   closed loop with the full dynamics (:mod:`ocp.control.simulate`);
5. the coat-optimal OCP (:func:`ocp.coat.solve.solve_coat`), replayed through the same loop.

Every film is the ordinary coat path's (:mod:`models.paint.coating`) of the motion's gun
poses; robot motions go through the robot's FK. Peak torques are against the OCP's torque
limits (the robot file has none: 1.25 × the start's peak per joint), energy is the positive
mechanical work. A Pareto front of CV against overspray as the OCP's overspray weight grows.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models import load_robot
from spraybench.models.paint.coating import CoatingResult
from spraybench.models.paint.gun import SprayGun
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.coat.kinematic import optimise_speeds, profile_history, timings
from spraybench.ocp.coat.measure import motion_film, torque_ratio
from spraybench.ocp.coat.part import CoatPart, coat_part
from spraybench.ocp.coat.problem import CoatConfig
from spraybench.ocp.coat.solve import CoatSolution, solve_coat
from spraybench.ocp.coat.start import (
    RAMP_S,
    TURN_S,
    RasterPlan,
    constant_timings,
    joint_pieces,
    pieces_motion,
)
from spraybench.ocp.control.simulate import SimConfig, Simulator
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.plots import pyplot
from spraybench.studies.io import save_figure

NAME = "coating_coatopt"
#: Grid of the ordinary coat path [m], full and quick (1 cm: the study's films are about
#: 70 % of its time; ``coat optimize`` measures on 5 mm).
RESOLUTION_M, QUICK_RESOLUTION_M = 0.01, 0.02
#: The OCP's options in the study, full and quick alike (the CLI's: the key numbers come from
#: its table and are quick-invariant; a coarser film grid or time step would let the model
#: alias the ripple between the passes).
FULL = CoatConfig()
#: Overspray weights of the Pareto front (the first is the table's OCP), full and quick.
PARETO_WEIGHTS, QUICK_PARETO_WEIGHTS = (0.0, 0.01, 0.03), (0.0, 0.01)
#: Iterations of the Pareto front's extra solves (each warm-started from the previous
#: point), full and quick.
PARETO_ITER, QUICK_PARETO_ITER = 30, 15
#: Film sample grid (along, across the passes) of the kinematic speed optimum.
KINEMATIC_GRID = (30, 36)
COLUMNS = ["strategy", "CV", "min [µm]", "max [µm]", "transfer efficiency", "cycle [s]",
           "peak |τ|/limit", "energy [J]"]


def _energy(motion: JointMotion) -> float:
    """Positive mechanical work ∫ Σ max(τ q̇, 0) dt of a motion with torques [J]."""
    assert motion.tau is not None
    p = np.sum(np.maximum(motion.tau * motion.qd, 0.0), axis=1)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(motion.t)))


def _row(label: str, film: CoatingResult, cycle: float, ratio: float, energy: float
         ) -> list[Any]:
    s = film.metrics.part
    return [label, s.cv, s.min * 1e6, s.max * 1e6, film.metrics.transfer_efficiency, cycle,
            ratio, energy]


def _loop(robot: Robot, limits: Any) -> Simulator:
    """The computed-torque closed loop, saturating at the torque limits (built once a part)."""
    return Simulator(robot, SimConfig(torque_limits=tuple(float(x) for x in limits.torque)))


def _closed_loop(loop: Simulator, robot: Robot, motion: JointMotion, on: np.ndarray
                 ) -> tuple[JointMotion, np.ndarray]:
    """The closed loop along a motion: the executed motion and the gun state."""
    executed = loop.run(motion).applied_motion(robot)
    gun_on = np.interp(executed.t, motion.t, on.astype(float)) > 0.5
    return executed, gun_on


def _planned(robot: Robot, part: CoatPart, gun: SprayGun, plan: RasterPlan, limits: Any,
             res: float, label: str) -> list[Any]:
    """A constant-speed raster: its ideal film, and the robot's IK motion along it."""
    film = part.coat(plan.history(part), gun, res)
    motion, _ = pieces_motion(robot, joint_pieces(robot, part, plan.centres(part),
                                                  constant_timings(part, plan)))
    return _row(label, film, motion.duration, torque_ratio(motion, limits), _energy(motion))


def part_table(robot: Robot, name: str, gun: SprayGun
               ) -> tuple[Table, dict[str, float], CoatSolution]:
    """The five strategies on one part (the same in quick mode: it trims the Pareto front only)."""
    part = coat_part(name)
    res = RESOLUTION_M
    sol = solve_coat(part, robot, gun, FULL)
    lim = sol.limits
    loop = _loop(robot, lim)
    rows = [_planned(robot, part, gun, RasterPlan(3, 0.5 * gun.width, 0.5, gun.radius,
                                                  gun.standoff), lim, res, "50 % rule"),
            _planned(robot, part, gun, sol.baseline, lim, res,
                     f"optimum overlap {sol.baseline.overlap(gun):.0%}, "
                     f"{sol.baseline.n_passes} passes")]
    film_pts = part.film_samples(*KINEMATIC_GRID)
    prof = optimise_speeds(part, gun, replace(sol.plan, speed=0.5), film_pts, sol.target)
    kin_film = part.coat(profile_history(part, prof), gun, res)
    pieces = joint_pieces(robot, part, sol.plan.centres(part), timings(part, prof))
    motion, on = pieces_motion(robot, pieces)
    rows.append(_row(f"kinematic speed optimum, {sol.plan.n_passes} passes", kin_film,
                     motion.duration, torque_ratio(motion, lim), _energy(motion)))
    executed, gun_on = _closed_loop(loop, robot, motion, on)
    rows.append(_row("  tracked by computed torque", motion_film(robot, part, gun, executed,
                                                                  gun_on, res),
                     motion.duration, torque_ratio(executed, lim), _energy(executed)))
    ocp_motion, ocp_on = sol.motion(robot)
    executed, gun_on = _closed_loop(loop, robot, ocp_motion, ocp_on)
    rows.append(_row(f"coat-optimal OCP, {sol.plan.n_passes} passes", motion_film(
        robot, part, gun, executed, gun_on, res), sol.cycle_time_s,
        torque_ratio(executed, lim), _energy(executed)))
    key = {f"{name}_cv_{tag}": float(r[1]) for tag, r in zip(
        ("rule50", "best_constant", "kinematic", "tracked", "ocp"), rows, strict=True)}
    key[f"{name}_ocp_peak_torque_ratio"] = float(rows[-1][6])
    table = Table(f"{name}_strategies", f"Five ways to paint the {name}", COLUMNS, rows,
                  digits=4, note=(
                      f"Ordinary coat path on a {res * 1000:g} mm grid; CV, min and max over "
                      f"the part. Target film {sol.target * 1e6:.1f} µm (the best constant-"
                      f"speed raster's mean). The OCP: {sol.status} after {sol.iterations} "
                      "iterations (its time is in reports/performance.md, group coat). The "
                      "tracked and OCP rows: the film "
                      "and torques of the closed loop's executed motion, its actuators "
                      "saturating at the limits (so their ratio is at most 1; the kinematic "
                      "row's ratio is what its speed profile demands). Robot-free rows "
                      "(50 %, optimum overlap, kinematic) take torque and energy from the IK "
                      "motion along their gun path (ramp-up and turnarounds: joint quintics of "
                      f"{RAMP_S:g} and {TURN_S:g} s)."))
    return table, key, sol


def pareto(robot: Robot, sol: CoatSolution, gun: SprayGun, weights: tuple[float, ...],
           res: float, iters: int) -> list[tuple[float, float, float]]:
    """``(weight, overspray fraction, CV)`` of the OCP as the overspray weight grows.

    Each point starts from the previous one.
    """
    out = []
    prev = sol
    for w in weights:
        s = sol if w == sol.config.overspray_weight else solve_coat(
            sol.part, robot, gun, replace(sol.config, overspray_weight=w, max_iter=iters),
            baseline=sol.baseline, warm=prev)
        prev = s
        motion, on = s.motion(robot)
        film = motion_film(robot, s.part, gun, motion, on, res)
        out.append((w, film.metrics.overspray_fraction, film.metrics.part.cv))
    return out


def pareto_figure(front: list[tuple[float, float, float]], fixed: list[list[Any]],
                  path: Path) -> Path:
    """CV against overspray: the OCP's front and the fixed-speed strategies as markers."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot([p[1] for p in front], [p[2] for p in front], "o-", label="coat-optimal OCP")
    for (w, o, c) in front:
        ax.annotate(f"w={w:g}", (o, c), textcoords="offset points", xytext=(4, 4), fontsize=8)
    for r, m in zip(fixed, ("s", "D", "^"), strict=False):
        ax.plot(1.0 - r[4], r[1], m, label=r[0])
    ax.set_xlabel("overspray fraction [-]")
    ax.set_ylabel("film CV over the part [-]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("Seed plate: uniformity against overspray")
    return save_figure(fig, path)


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the comparison; figures go to ``out_dir/figures/``."""
    robot, gun = load_robot(), SprayGun()
    tables: list[Table] = []
    key: dict[str, float] = {}
    sols = {}
    for name in ("plate", "cylinder"):
        t, k, sols[name] = part_table(robot, name, gun)
        tables.append(t)
        key |= k
    res = QUICK_RESOLUTION_M if quick else RESOLUTION_M
    front = pareto(robot, sols["plate"], gun, QUICK_PARETO_WEIGHTS if quick else
                   PARETO_WEIGHTS, res, QUICK_PARETO_ITER if quick else PARETO_ITER)
    tables.append(Table("pareto", "Seed plate: the OCP's CV against overspray",
                        ["overspray weight", "overspray fraction", "CV"],
                        [list(p) for p in front], digits=4))
    fig = f"{NAME}_pareto.png"
    pareto_figure(front, tables[0].rows[:3], Path(out_dir) / "figures" / fig)
    plate, cyl = tables[0].rows, tables[1].rows
    ratio = plate[4][1] / plate[1][1]
    intro = (f"On the seed's plate the best constant-speed raster lays CV {plate[1][1]:.4f}; "
             f"the coat-optimal OCP's motion, replayed through the closed loop, "
             f"{plate[4][1]:.4f} ({ratio:.2f} of it), with the largest applied torque at "
             f"{plate[4][6]:.2f} of its limit. The 50 % rule lays {plate[0][1]:.3f}. The "
             "kinematic speed optimum lays a uniform film on paper but demands more torque "
             "than the actuators have; tracked by the computed-torque loop with its torques "
             "saturating at the limits, the robot cannot follow it. On the cylinder panel the "
             f"best constant-speed raster is already at CV {cyl[1][1]:.4f}; the OCP's film "
             "model (a soft cone edge, a coarse sample grid) agrees with the ordinary film "
             "only to 1–2 % of the target, so below that level it cannot see an improvement: "
             f"it ends at {cyl[4][1]:.4f}, better than its start on its own objective, not on "
             "the ordinary film.")
    key["plate_ocp_over_best_constant"] = float(ratio)
    return StudyResult(name=NAME, title="Coating: coat-optimal motion against the rules",
                       intro=intro, tables=tables,
                       figures=[Figure(fig, "CV against overspray fraction of the OCP as its "
                                       "overspray weight grows; fixed-speed strategies "
                                       "marked.")], key_numbers=key)


__all__ = ["NAME", "pareto", "part_table", "run"]
