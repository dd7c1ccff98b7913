"""``spraybench report``: the main job — run every study and write the report."""

from __future__ import annotations

import argparse
import os

from spraybench.studies.cli.common import add_common, options_for, positive_int


def cmd_report(args: argparse.Namespace) -> int:
    """Run the studies and write the report directory."""
    from spraybench.studies.report.build import run_report

    with options_for({"out_dir": "report --out", "only": "report --only"}):
        results = run_report(args.out, quick=args.quick, only=args.only or None,
                             bench=False if args.no_bench else None, jobs=args.jobs)
    print(f"report written to {args.out}/README.md ({len(results)} studies)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Register ``report``."""
    from spraybench.studies.registry import study_keys

    names = study_keys()
    p = sub.add_parser(
        "report", help="run every study and write the report (the main job)",
        description="Run the studies (seed chapters 4 and 7, the law, model checks, coating, "
                    "OCPs) and write Markdown, CSV and PNG files. Deterministic except "
                    "performance.md/.csv. The report is built in a staging folder beside DIR "
                    "and swapped in when complete: Ctrl-C or an error leaves DIR as it was. "
                    "Files of DIR the new report does not write (performance.* when the "
                    "benchmark is skipped, your own files) are kept. One report at a time "
                    "writes a folder (a lock file .DIR.lock beside it).")
    p.add_argument("--out", default="reports", metavar="DIR",
                   help="output directory (a folder, existing or new; checked before any "
                        "study runs)")
    p.add_argument("--quick", action="store_true",
                   help="coarse, fast variants (the test suite uses this)")
    p.add_argument("--only", action="append", choices=names, metavar="STUDY",
                   help=f"run only this study (repeatable): {', '.join(names)}. The index "
                        "then says that the report is partial; refused into a folder that "
                        "holds a full report (such as reports/): give --out DIR")
    p.add_argument("--no-bench", action="store_true", help="skip the benchmark")
    jobs = min(2, os.cpu_count() or 1)
    p.add_argument("--jobs", type=positive_int("--jobs"), default=jobs, metavar="N",
                   help=f"studies run at once, one process each (default {jobs}: this "
                        "machine's cores, at most 2); the output does not depend on it, and the "
                        "benchmark runs alone afterwards")
    add_common(p, robot=False, json_flag=False)
    p.set_defaults(func=cmd_report)
