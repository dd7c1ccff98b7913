"""``spraybench sweep``: Monte Carlo and parameter sweeps of the closed loop on Dask."""

from __future__ import annotations

import argparse

from spraybench.studies.cli.common import add_common, no_effect, positive_int, print_json


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run a sweep file into a folder, computing only what the folder does not hold yet."""
    from spraybench.studies.sweep.run import run_sweep
    from spraybench.studies.sweep.spec import load_spec

    if args.scheduler is not None and args.workers is not None:
        raise no_effect("sweep --workers", "with --scheduler (the cluster has its workers)",
                        "drop --workers or --scheduler")
    spec = load_spec(args.spec)
    outcome = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers)
    if args.json:
        print_json(outcome.summary())
        return 0
    print(f"{outcome.runs} runs in {outcome.tasks} tasks: {outcome.completed} completed, "
          f"{outcome.failed} failed, {outcome.computed} computed now on {outcome.workers} "
          f"workers in {outcome.wall_s:.1f} s ({outcome.runs_per_s:.1f} runs/s)")
    print(f"  written to {args.out}: " + ", ".join(outcome.files))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register ``sweep``."""
    p = sub.add_parser(
        "sweep", help="Monte Carlo and parameter sweeps of the closed loop on Dask",
        description="Run every sample of a sweep file (base scenario, samples, seed, [params] "
                    "with { uniform = [a, b] }, { values = [...] } or { grid = [...] }) as "
                    "batches on a Dask cluster: a local one (one worker process per core) or "
                    "the one at --scheduler. Each finished batch is stored in DIR/tasks at "
                    "once; running the same sweep again computes only what is missing. "
                    "Writes DIR/runs.parquet (one row per run), DIR/summary.csv (quantiles) "
                    "and figures. See docs/sweep.md.")
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep file")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="submit to this running Dask scheduler (tcp://host:8786) and start "
                        "nothing (default: start a local cluster)")
    p.add_argument("--workers", type=positive_int("--workers"), default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (the store, the table, the summary, the figures)")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_sweep)
