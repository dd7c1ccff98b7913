"""Coating subcommands: ``coat overlap`` and ``coat plate`` (a subcommand group).

``spraybench coat overlap --beta B`` finds the overlap (5–50 %) that minimises the film CV
of an infinite raster of identical straight passes; ``spraybench coat plate --source ideal``
coats the seed's plate and, only with ``--out DIR``, writes a heat map there. Sources other
than ``ideal`` (the robot's reference, closed-loop and OCP trajectories) are wired by the
trajectory studies.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import CoatingResult
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec, pass_spacing
from spraybench.models.validate import degrees_not_radians
from spraybench.studies.cli.coat import optimize_cmd
from spraybench.studies.cli.common import (
    add_common,
    keyword_default,
    no_effect,
    options_for,
    positive_float,
    positive_int,
    print_json,
)

#: Sources of gun-pose histories for ``coat plate``; only ``ideal`` is wired here.
PLATE_SOURCES: tuple[str, ...] = ("ideal", "reference", "closed-loop", "ocp")
ML_MIN = 1e-6 / 60.0  # 1 mL/min in m^3/s


#: Which CLI option sets which :class:`SprayGun` field (for one-line errors).
GUN_OPTIONS = {"spray gun beta": "--beta", "spray gun half_angle": "--half-angle-deg",
               "spray gun standoff": "--standoff", "spray gun flow_rate": "--flow-ml-min"}


def _gun(args: argparse.Namespace) -> SprayGun:
    """The gun from the shared options (validated by :class:`SprayGun`)."""
    degrees_not_radians(args.half_angle_deg, f"coat {args.coat_command} --half-angle-deg",
                        radian_range=(0.0, math.pi / 2))
    with options_for({field: f"coat {args.coat_command} {option}"
                      for field, option in GUN_OPTIONS.items()}):
        return SprayGun(beta=args.beta, half_angle=math.radians(args.half_angle_deg),
                        standoff=args.standoff, flow_rate=args.flow_ml_min * ML_MIN)


#: The default gun and ideal raster of the options (:class:`SprayGun`, :class:`RasterSpec`).
GUN = SprayGun()
RASTER = RasterSpec()
#: The gun's default solids flow in mL/min (rounded: the exact 120, not 119.99999999999999).
FLOW_ML_MIN = round(GUN.flow_rate / ML_MIN, 9)


def _add_gun_options(p: argparse.ArgumentParser, *, flow_default: float | None = FLOW_ML_MIN
                     ) -> None:
    p.add_argument("--beta", type=positive_float("--beta"), default=GUN.beta,
                   help="beta-pattern exponent β > 0 (1 = uniform disc, 1.5 = parabolic "
                        f"cross profile; default {GUN.beta:g})")
    p.add_argument("--standoff", type=positive_float("--standoff"), default=GUN.standoff,
                   help=f"nominal standoff [m] (default {GUN.standoff:.2f})")
    p.add_argument("--half-angle-deg", type=float, default=math.degrees(GUN.half_angle),
                   help=f"cone half-angle in (0, 90) [deg] (default "
                        f"{math.degrees(GUN.half_angle):.2f}: a "
                        f"{GUN.width * 100:.0f} cm pattern at {GUN.standoff:.2f} m, the seed's "
                        "spray width)")
    p.add_argument("--flow-ml-min", type=positive_float("--flow-ml-min"), default=flow_default,
                   help=f"solids volume flow [mL/min] (default {FLOW_ML_MIN:g} = "
                        f"{GUN.flow_rate:g} m^3/s)".replace("e-0", "e-"))


def cmd_overlap(args: argparse.Namespace) -> int:
    """Optimal overlap of an infinite raster for one β."""
    from spraybench.studies.coating.overlap import overlap_summary

    if args.flow_ml_min is not None:
        raise no_effect("coat overlap --flow-ml-min", "on the overlap (the film CV does not "
                        "depend on the flow)", "drop --flow-ml-min or use coat plate")
    args.flow_ml_min = FLOW_ML_MIN

    gun = _gun(args)
    with options_for({"overlap samples": "coat overlap --samples"}):
        out = overlap_summary(gun.beta, samples=args.samples)
    out["pattern_width_m"] = gun.width
    out["pass_spacing_at_optimum_m"] = (1.0 - out["optimal_overlap"]) * gun.width
    if args.json:
        print_json(out)
        return 0
    print(f"infinite raster, β = {gun.beta:g}, W = {gun.width:.3f} m "
          "(overlap: spacing d = (1 − overlap)·W)")
    bound = " (on the 50 % bound)" if out["optimum_on_bound"] else ""
    print(f"  optimal overlap in 5–50 %: {out['optimal_overlap']:.4f}{bound}, "
          f"CV {out['cv_at_optimum']:.5f}")
    print(f"  50 % rule of thumb:        CV {out['cv_at_50pct']:.5f}")
    print(f"  pass spacing at optimum:   {out['pass_spacing_at_optimum_m']:.4f} m")
    return 0


def _plate_result(args: argparse.Namespace, gun: SprayGun) -> CoatingResult:
    if args.source != "ideal":
        from spraybench.models.robot.model import load_robot
        from spraybench.studies.coating.executed import coat_source

        with options_for({"source": "coat plate --source", "trigger": "coat plate --trigger"}):
            return coat_source(args.source, load_robot(args.robot), gun,
                               resolution=args.resolution_mm / 1000.0, trigger=args.trigger)
    from spraybench.studies.coating.plate import coat_ideal, seed_plate

    plate = seed_plate(args.resolution_mm / 1000.0)
    with options_for({"n_passes": "coat plate --passes"}):
        return coat_ideal(plate, gun, n_passes=args.passes, overlap=args.overlap,
                          speed=args.speed)


#: The ``coat plate`` options of the ideal raster only, and their defaults.
IDEAL_ONLY = {"passes": RASTER.n_passes, "overlap": RASTER.overlap, "speed": RASTER.speed}


def _check_combination(args: argparse.Namespace) -> None:
    """Options without effect for the chosen source are errors; then resolve the defaults."""
    for dest, default in IDEAL_ONLY.items():
        option = "--" + dest
        if getattr(args, dest) is not None and args.source != "ideal":
            raise no_effect(f"coat plate {option}", f"with --source {args.source} (the "
                            "trajectory sets it)", f"drop {option} or use --source ideal")
        setattr(args, dest, default if getattr(args, dest) is None else getattr(args, dest))
    for dest in ("trigger", "robot"):
        if getattr(args, dest) is not None and args.source == "ideal":
            raise no_effect(f"coat plate --{dest}", "with --source ideal (no robot)",
                            f"choose a robot --source or drop --{dest}")
    args.trigger = "passes" if args.trigger is None else args.trigger


def cmd_plate(args: argparse.Namespace) -> int:
    """Coat the seed's plate; write a heat map into ``--out DIR`` if given."""
    _check_combination(args)
    if not (0.0 <= args.overlap < 1.0):
        raise InputError("coat plate --overlap", f"must lie in [0, 1), got {args.overlap}")
    if not (0.5 <= args.resolution_mm <= 50.0):
        raise InputError("coat plate --resolution-mm",
                         f"must lie in [0.5, 50] mm, got {args.resolution_mm}")
    gun = _gun(args)
    t0 = time.perf_counter()
    result = _plate_result(args, gun)
    wall = time.perf_counter() - t0
    png = None
    if args.out is not None:
        from spraybench.studies.coating.plots import plot_thickness_map

        png = Path(args.out) / f"coat_plate_{args.source}.png"
        plot_thickness_map(result, png, title=f"Seed plate, source '{args.source}'")
    m = result.metrics
    out = {"source": args.source, **m.as_dict(), "wall_s": wall,
           "heatmap_png": None if png is None else str(png),
           "beta": gun.beta, "standoff_m": gun.standoff, "pattern_width_m": gun.width,
           "passes": args.passes, "overlap": args.overlap,
           "pass_spacing_m": pass_spacing(gun, RasterSpec(overlap=args.overlap)),
           "speed_m_s": args.speed, "resolution_mm": args.resolution_mm,
           "n_samples": result.surface.n_samples, "n_gun_samples": result.history.n_samples}
    if args.json:
        print_json(out)
        return 0
    print(f"seed plate 30 x 50 cm, source '{args.source}': {args.passes} passes, "
          f"{args.overlap:.0%} overlap, {args.speed:g} m/s, {args.resolution_mm:g} mm grid")
    print(f"  film over the part:  mean {out['thickness_mean_um']:.2f} µm, "
          f"CV {out['thickness_cv']:.4f}, min {out['thickness_min_um']:.2f}, "
          f"max {out['thickness_max_um']:.2f} µm")
    print(f"  interior:            mean {out['interior_thickness_mean_um']:.2f} µm, "
          f"CV {out['interior_thickness_cv']:.4f}")
    print(f"  overspray {out['overspray_fraction']:.1%}, transfer efficiency "
          f"{out['transfer_efficiency']:.1%}, mass-balance residual "
          f"{out['mass_balance_residual']:.1e}")
    where = "not written (give --out DIR)" if png is None else str(png)
    print(f"  heat map: {where}  ({wall:.2f} s)")
    return 0


def cmd_job(args: argparse.Namespace) -> int:
    """Coat a job's part with its teach-in, or with a trajectory file's motion."""
    from spraybench.models.paint.mesh_film import metrics_text, write_thickness_ply
    from spraybench.studies.coating.mesh_plots import plot_mesh_thickness_map
    from spraybench.studies.jobs import load_job
    from spraybench.studies.jobs.coat import coat_motion, film_metrics, occlusion_for
    from spraybench.studies.jobs.geometry import job_part, job_path
    from spraybench.studies.jobs.inputs import knot_job
    from spraybench.studies.jobs.run import robot_for
    from spraybench.studies.jobs.stages import StageMotion, teach_stage
    from spraybench.studies.motion_csv import read_motion_csv

    job = knot_job(args.job) if Path(args.job).suffix.lower() == ".csv" else load_job(args.job)
    robot = robot_for(job)
    part = job_part(job)
    gun = job.gun.gun(job.process.standoff_m)
    if args.trajectory is None:
        sm, _ = teach_stage(robot, job, job_path(job, part, gun))
    else:
        motion, on = read_motion_csv(args.trajectory)
        sm = StageMotion("trajectory", motion,
                         on if on is not None else np.ones(motion.t.size, bool), {})
    film = coat_motion(robot, part, gun, sm, occlusion=occlusion_for(job),
                       show_progress=not args.json)
    out = {"job": job.name, "motion": "teach" if args.trajectory is None else
           str(args.trajectory), **film_metrics(film), "files": []}
    if args.out is not None:
        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        write_thickness_ply(d / "thickness.ply", part, film)
        plot_mesh_thickness_map(part, film, d / "thickness.png",
                                title=f"{job.name}: film of {out['motion']}")
        out["files"] = ["thickness.ply", "thickness.png"]
    if args.json:
        print_json(out)
        return 0
    print(f"job '{job.name}', motion {out['motion']}: {metrics_text(out)}")
    if out["files"]:
        print(f"  written to {args.out}: " + ", ".join(out["files"]))
    return 0


def _register_job(coat_sub: argparse._SubParsersAction) -> None:
    """The ``coat job`` parser."""
    p = coat_sub.add_parser(
        "job", help="the film on a job's part: its teach-in, or a trajectory.csv",
        description="Coat the part of a job file (a mesh or the seed plate, placed by the job) "
                    "with the gun of the job: along the job's teach-in motion, or along the "
                    "motion of a trajectory.csv (its gun_on column; on everywhere without it) "
                    "through the robot's FK. --out writes thickness.ply (per-vertex "
                    "thickness_um) and thickness.png.")
    p.add_argument("job", metavar="JOB.toml", help="the job file (docs/job-file.md), or a "
                   "knot CSV (the job with every default and these knots as its path: the "
                   "seed plate in its placement)")
    p.add_argument("--trajectory", metavar="FILE", default=None,
                   help="a trajectory.csv to coat instead of the job's teach-in")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write DIR/thickness.ply and DIR/thickness.png")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_job)


def register(sub: argparse._SubParsersAction) -> None:
    """Register the ``coat`` subcommand group."""
    from spraybench.studies.coating.overlap import overlap_summary
    from spraybench.studies.coating.plate import seed_plate

    coat = sub.add_parser("coat", help="paint deposition: overlap, plate and a job's part",
                          description="Paint deposition model: film thickness, uniformity "
                                      "and overspray of spray-gun motions.")
    coat_sub = coat.add_subparsers(dest="coat_command", metavar="WHAT")
    optimize_cmd.register(coat_sub)

    p = coat_sub.add_parser(
        "overlap", help="optimal pass overlap of an infinite raster",
        description="Overlap in 5–50 % minimising the film CV of an infinite raster of "
                    "identical straight passes (perpendicular gun, constant speed and "
                    "standoff). Overlap is defined on the full pattern width W = 2R: pass "
                    "spacing d = (1 - overlap) W.")
    _add_gun_options(p, flow_default=None)
    samples = keyword_default(overlap_summary, "samples")
    p.add_argument("--samples", type=positive_int("--samples"), default=samples,
                   help=f"quadrature nodes per raster period (default {samples})")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_overlap)

    p = coat_sub.add_parser(
        "plate", help="coat the seed's 30 x 50 cm plate (a heat map with --out)",
        description="Film thickness map, uniformity and paint budget of the seed's plate. "
                    "Sources: ideal (an ideal raster in the plate's frame), reference (the "
                    "teach-plate teach-in trajectory through the robot's FK), closed-loop (the "
                    "computed-torque closed loop along it, from rest), ocp (the painting "
                    "OCP). --passes/--overlap/--speed apply to 'ideal' only.")
    p.add_argument("--source", choices=PLATE_SOURCES, default="ideal",
                   help="gun-pose history to coat (default ideal)")
    _add_gun_options(p)
    p.add_argument("--passes", type=positive_int("--passes"), default=None,
                   help=f"passes of the ideal raster (default {RASTER.n_passes}, the seed's)")
    p.add_argument("--overlap", type=float, default=None,
                   help=f"overlap fraction of W of the ideal raster (default {RASTER.overlap:g})")
    p.add_argument("--speed", type=positive_float("--speed"), default=None,
                   help=f"gun speed [m/s] (default {RASTER.speed:g}, the seed's)")
    p.add_argument("--trigger", choices=("passes", "always"), default=None,
                   help="robot sources: spray on the passes only (default) or all the time")
    p.add_argument("--robot", metavar="FILE", default=None,
                   help="robot TOML file for the robot sources (default: the seed robot)")
    resolution_mm = keyword_default(seed_plate, "resolution") * 1000.0
    p.add_argument("--resolution-mm", type=float, default=resolution_mm,
                   help=f"plate grid cell [mm] (default {resolution_mm:g})")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the heat map DIR/coat_plate_<source>.png (default: no file; "
                        "the JSON's heatmap_png is then null)")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_plate)
    _register_job(coat_sub)
