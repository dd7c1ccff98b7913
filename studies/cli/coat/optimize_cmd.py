"""``spraybench coat optimize``: the coat-optimal motion of a part (:mod:`ocp.coat`).

Solves the OCP from the best constant-speed raster, writes ``DIR/trajectory.csv``
(:func:`studies.motion_csv.write_motion_csv`), reads it back and coats the part with it by the
ordinary coat path (the reported film), and replays it through the computed-torque closed
loop with the robot's full dynamics (the reported torque ratio).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.paint.gun import SprayGun
from spraybench.models.tolerances import FEASIBLE_RTOL
from spraybench.studies.cli.common import (
    add_common,
    field_default,
    finite_float,
    options_for,
    positive_float,
    positive_int,
    print_json,
)

#: Largest row violation of an accepted motion, in the rows' SI units (rad, rad/s, rad/s², m,
#: N m): a millimetre beyond a band, a milliradian of continuity defect. The motion is judged
#: afterwards by what it does (the film from trajectory.csv, the closed loop's torques), which
#: includes the effect of such defects.
ACCEPT_VIOLATION = 1e-3


def _inputs(name: str, robot_file: str | None) -> tuple[Any, Any, SprayGun, str]:
    """``(part, robot, gun, label)`` of a scenario name or a job file (``.toml``).

    A job gives its robot, its gun at its process standoff, and its part if that is the
    seed plate (placed where the job puts it); a mesh part gets one line: the coat-optimal
    OCP paints a plate or a cylinder panel by its part coordinates.
    """
    from spraybench.models.robot.model import load_robot
    from spraybench.ocp.coat.part import PARTS, CoatPart, coat_part

    if Path(name).suffix.lower() != ".toml":
        if name not in PARTS:
            raise InputError("coat optimize SCENARIO_OR_JOB",
                             f"unknown part {name!r}; give one of {', '.join(PARTS)} or a "
                             "job file (.toml)")
        return coat_part(name), load_robot(robot_file), SprayGun(), name
    from spraybench.studies.jobs.geometry import job_plate
    from spraybench.studies.jobs.load import load_job
    from spraybench.studies.jobs.run import robot_for
    from spraybench.studies.jobs.spec import SEED_PLATE

    if robot_file is not None:
        raise InputError("--robot", "a job file names its robot; drop --robot or edit the "
                                    "job's robot")
    job = load_job(Path(name))
    if job.part.mesh != SEED_PLATE:
        raise InputError(f"{name}: [part] mesh", (
            f"the coat-optimal OCP paints the seed plate or a cylinder panel by their part "
            f"coordinates, not the mesh {job.part.mesh!r}; use mesh = \"{SEED_PLATE}\" or "
            f"the scenario cylinder"))
    gun = job.gun.gun(job.process.standoff_m)
    return CoatPart(job_plate(job)), robot_for(job), gun, job.name


def optimize(scenario: str, out: Path, *, robot_file: str | None, target_um: float | None,
             overspray_weight: float, max_iter: int, hessian: str | None = None
             ) -> dict[str, Any]:
    """Solve, write ``out/trajectory.csv`` and measure (the JSON of the command)."""
    from spraybench.ocp.coat.measure import FILM_RESOLUTION_M, film_agreement, motion_film, replay
    from spraybench.ocp.coat.problem import CoatConfig
    from spraybench.ocp.coat.solve import solve_coat
    from spraybench.studies.motion_csv import read_motion_csv, write_motion_csv

    part, robot, gun, label = _inputs(scenario, robot_file)
    with options_for({"coat optimize: overspray_weight": "coat optimize --overspray-weight"}):
        cfg = CoatConfig(target_um=target_um, overspray_weight=overspray_weight,
                         max_iter=max_iter)
        if hessian is not None:
            cfg = replace(cfg, hessian=hessian)
    with options_for({"coat optimize: target_um": "coat optimize --target-um"}):
        sol = solve_coat(part, robot, gun, cfg)
    if sol.max_violation > ACCEPT_VIOLATION:
        raise SolveFailed(f"coat optimize {label}: no feasible motion ({sol.status}); the "
                          f"binding limit is '{sol.binding}' (violated by "
                          f"{sol.max_violation:.3g}); relax it or the target")
    motion, on = sol.motion(robot)
    path = write_motion_csv(Path(out) / "trajectory.csv", motion, on)
    back, gun_on = read_motion_csv(path)
    assert gun_on is not None
    film = motion_film(robot, part, gun, back, gun_on)
    start = part.coat(sol.plan.history(part), gun, FILM_RESOLUTION_M)
    best = part.coat(sol.baseline.history(part), gun, FILM_RESOLUTION_M)
    loop = replay(robot, back, sol.limits)
    stats = film.metrics.part
    summary = sol.summary()
    return {
        **summary,
        "scenario": label,
        "cv_start": start.metrics.part.cv,
        "cv_best_constant_speed": best.metrics.part.cv,
        "best_constant_speed_passes": sol.baseline.n_passes,
        "best_constant_speed_overlap": sol.baseline.overlap(gun),
        "cv_optimized": stats.cv,
        "interior_cv_optimized": film.metrics.interior.cv,
        "cv_improved_over_start": bool(stats.cv <= start.metrics.part.cv),
        "thickness_mean_um": stats.mean * 1e6,
        "thickness_min_um": stats.min * 1e6,
        "thickness_max_um": stats.max * 1e6,
        "transfer_efficiency": film.metrics.transfer_efficiency,
        "transfer_efficiency_start": start.metrics.transfer_efficiency,
        "cv_ocp_model": float(sol.film.std() / sol.film.mean()),
        "film_agreement_rel": film_agreement(robot, gun, back, gun_on, sol.film_samples,
                                             sol.film, sol.target),
        "max_torque_ratio": loop["max_torque_ratio"],
        "max_tracking_error_rad": loop["max_tracking_error_rad"],
        "peak_torque_Nm": loop["peak_torque_Nm"],
        "torque_limit_Nm": None if sol.limits.torque is None else sol.limits.torque.tolist(),
        "energy_J": loop["energy_J"],
        "trajectory_csv": str(path),
        "film_resolution_mm": FILM_RESOLUTION_M * 1e3,
        "feasibility_tol": FEASIBLE_RTOL,
    }


def cmd_optimize(args: argparse.Namespace) -> int:
    """Run ``coat optimize``."""
    out = optimize(args.scenario, Path(args.out), robot_file=args.robot,
                   target_um=args.target_um, overspray_weight=args.overspray_weight,
                   max_iter=args.max_iter, hessian=args.hessian)
    if args.json:
        print_json(out)
        return 0
    print(f"coat-optimal motion on '{out['scenario']}': {out['status']} after "
          f"{out['iterations']} iterations ({out['wall_s']:.1f} s)")
    print(f"  film CV {out['cv_best_constant_speed']:.4f} (best constant-speed raster), "
          f"{out['cv_start']:.4f} (the start) -> {out['cv_optimized']:.4f}; "
          f"{out['thickness_min_um']:.1f}–"
          f"{out['thickness_max_um']:.1f} µm, target {out['target_um']:.1f} µm")
    print(f"  transfer efficiency {out['transfer_efficiency']:.1%}, cycle "
          f"{out['cycle_time_s']:.2f} s, max |τ|/limit {out['max_torque_ratio']:.3f} "
          "(closed loop)")
    print(f"  wrote {out['trajectory_csv']}")
    return 0


def register(coat_sub: argparse._SubParsersAction) -> None:
    """Register ``coat optimize`` in the ``coat`` group."""
    from spraybench.ocp.coat.problem import CoatConfig

    p = coat_sub.add_parser(
        "optimize", help="coat-optimal robot motion: the film in the OCP's objective",
        description="Optimise the robot's painting motion for a uniform film: gun speed "
                    "along each pass, pass offsets, run-out and gun-on times are free; the "
                    "robot's dynamics, joint/rate/torque limits, the standoff and gun-axis "
                    "bands and a cycle-time bound are constraints. Starts from the best "
                    "constant-speed raster. SCENARIO_OR_JOB: plate, cylinder or a job file "
                    "(.toml: its robot, gun, process standoff and seed plate).")
    p.add_argument("scenario", metavar="SCENARIO_OR_JOB",
                   help="plate, cylinder or a job file (.toml)")
    p.add_argument("--target-um", type=positive_float("--target-um"), default=None,
                   help="target film thickness [µm] (default: the start raster's mean film)")
    w = field_default(CoatConfig, "overspray_weight")
    p.add_argument("--overspray-weight", type=finite_float("--overspray-weight"),
                   default=w, help=f"weight of the overspray fraction (default {w:g})")
    it = field_default(CoatConfig, "max_iter")
    p.add_argument("--max-iter", type=positive_int("--max-iter"), default=it,
                   help=f"IPOPT iteration limit (default {it})")
    from spraybench.ocp.coat.problem import GAUSS_NEWTON, LIMITED_MEMORY

    hs = field_default(CoatConfig, "hessian")
    p.add_argument("--hessian", choices=(LIMITED_MEMORY, GAUSS_NEWTON), default=hs,
                   help=f"IPOPT's Hessian: quasi-Newton or the lifted film's (default {hs})")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="directory for trajectory.csv")
    add_common(p)
    p.set_defaults(func=cmd_optimize)
