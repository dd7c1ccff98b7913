"""``spraybench bench``: the benchmark table (reports/performance.md)."""

from __future__ import annotations

import argparse

from spraybench.studies.cli.common import add_common, print_json


def cmd_bench(args: argparse.Namespace) -> int:
    """Run the benchmarks and write the performance report."""
    from spraybench.studies.bench.run import render, run_benchmarks

    rows = run_benchmarks(args.out, quick=args.quick, groups=args.group or None)
    if args.json:
        print_json([r.__dict__ for r in rows])
    else:
        print(render(rows)[0])
        print(f"\nwritten: {args.out}/performance.md, {args.out}/performance.csv")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register ``bench``."""
    from spraybench.studies.bench.run import GROUPS

    p = sub.add_parser(
        "bench", help="run the benchmarks, write reports/performance.md",
        description="Measure dynamics evaluation, simulation and OCP solves side by side in one "
                    "run and write reports/performance.md and .csv (machine-dependent).")
    p.add_argument("--out", default="reports", metavar="DIR", help="output directory")
    p.add_argument("--quick", action="store_true", help="fewer rounds (noisier)")
    p.add_argument("--group", action="append", choices=sorted(GROUPS),
                   help="run only this group (repeatable); sweep-10k (10,000 runs of 10 s, "
                        "minutes) runs only when named")
    add_common(p, robot=False)
    p.set_defaults(func=cmd_bench)
