"""``spraybench run JOB.toml --out DIR``: run a job file's stages (teach, closed loop, OCP, coat).

The same as :func:`studies.jobs.run.run_job` from Python. Prints a summary, or with
``--json`` one object with, per stage that ran, its metrics (the coat stage: thickness mean,
CV, min and max in µm, coverage, overspray fraction, ...). Writes ``DIR/trajectory.csv``
(and one per motion stage), ``DIR/thickness.ply``, the figures and ``DIR/result.json``.
"""

from __future__ import annotations

import argparse

from spraybench.studies.cli.common import add_common, positive_float, print_json


def cmd_run(args: argparse.Namespace) -> int:
    """Run one job file."""
    from spraybench.models.paint.mesh_film import metrics_text
    from spraybench.studies.jobs import load_job, run_job

    job = load_job(args.job)
    res = run_job(job, args.out, dt=args.dt, quick=args.quick,
                  animation=True if args.animation else None, solver=args.solver,
                  show_progress=not args.json)
    rep = res.summary()
    if args.json:
        print_json(rep)
        return 0
    print(f"job '{job.name}': robot {job.robot}, part {job.part.mesh}, path {job.path.kind}; "
          f"stages {', '.join(res.stages)}")
    for stage, m in res.stages.items():
        if stage == "coat":
            print(f"  coat ({m['motion']}): {metrics_text(m)}")
            continue
        extra = ""
        if stage == "teach":
            sm = m["singularity_margins"]
            extra = (f", branch {m['branch']}, min |sin q5| {sm['min_abs_sin_q5']:.3f}, "
                     f"min |sin q3| {sm['min_abs_sin_q3']:.3f}")
        print(f"  {stage}: {m['duration_s']:.3f} s, peak |tau| "
              + " ".join(f"{v:.4g}" for v in m["peak_torque_Nm"]) + " N m" + extra)
    print(f"  written to {args.out}: " + ", ".join(res.files))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register ``run``."""
    p = sub.add_parser(
        "run", help="run a job file: robot, part, path, process and stages in one TOML",
        description="Run the stages of a job file (docs/job-file.md): teach-in through the "
                    "raster on the part or the user's knots (every sample checked on every IK "
                    "branch, the branch chosen automatically, unreachable stretches named), "
                    "the computed-torque closed loop, the painting OCP, and the film on the "
                    "part. Writes trajectory.csv, thickness.ply, figures and result.json into "
                    "DIR.")
    p.add_argument("job", metavar="JOB.toml", help="the job file")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    p.add_argument("--dt", type=positive_float("--dt"), default=None, metavar="DT",
                   help="sample interval of the trajectory files [s] (default: the job's "
                        "[process] dt_s)")
    p.add_argument("--quick", action="store_true",
                   help="coarse film grid and OCP intervals (fast)")
    p.add_argument("--animation", action="store_true",
                   help="also write painting.gif (default: the job's [outputs] animation)")
    p.add_argument("--solver", choices=("ipopt",), default="ipopt",
                   help="solver of the painting OCP (default ipopt)")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_run)
