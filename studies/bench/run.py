"""Benchmarks: measured side by side in one run, reported as ratios.

``spraybench bench`` (``make bench``) runs every benchmark group and writes
``reports/performance.md`` and ``reports/performance.csv``. These two files are the only
machine-dependent outputs of the project: they vary from run to run.

Timing method: :mod:`studies.bench.timing` (interleaved rounds, medians).
"""

from __future__ import annotations

import os
import platform
from collections.abc import Callable
from pathlib import Path

from spraybench.studies.bench.coat import bench_coat
from spraybench.studies.bench.film import bench_film
from spraybench.studies.bench.ocp.groups import bench_ocp
from spraybench.studies.bench.robot.dynamics import bench_dynamics, bench_simulation
from spraybench.studies.bench.robot.ik import bench_ik
from spraybench.studies.bench.robot.realtime import bench_realtime
from spraybench.studies.bench.robot.urdf import bench_urdf_robots
from spraybench.studies.bench.sweep import bench_sweep, bench_sweep_10k
from spraybench.studies.bench.timing import BenchRow
from spraybench.studies.io import atomic_write_text, csv_text, format_number

#: Benchmark groups, run in this order.
GROUPS: dict[str, Callable[..., list[BenchRow]]] = {
    "dynamics": bench_dynamics,
    "simulation": bench_simulation,
    "urdf": bench_urdf_robots,
    "ocp": bench_ocp,
    "film": bench_film,
    "ik": bench_ik,
    "realtime": bench_realtime,
    "coat": bench_coat,
    "sweep": bench_sweep,
    "sweep-10k": bench_sweep_10k,
}
#: Groups that run only when named (``--group``): too long for every report.
ON_REQUEST = ("sweep-10k",)


def machine_line() -> str:
    """CPU model, core count, Python and CasADi versions."""
    import casadi

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"CasADi {casadi.__version__}")


def render(rows: list[BenchRow]) -> tuple[str, str]:
    """The Markdown and CSV texts of the benchmark table."""
    header = ["group", "case", "implementation", "value", "unit", "ratio", "note"]
    csv_rows = [[r.group, r.case, r.implementation, r.value, r.unit,
                 "" if r.ratio is None else r.ratio, r.note] for r in rows]
    md = ["# Performance", "",
          "**These numbers vary from run to run**: they are wall-clock timings on a shared, "
          "noisy machine. Every comparison was measured side by side in one run (interleaved "
          "rounds, median), so read the *ratios*, not the absolute values. "
          "`ratio` is value / reference row of the same case (Pinocchio for dynamics); "
          "below 1 means faster than the reference.", "",
          f"Machine: {machine_line()}.", "",
          "| group | case | implementation | value | unit | ratio | note |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r.group} | {r.case} | {r.implementation} | {format_number(r.value, 4)} | "
                  f"{r.unit} | {'' if r.ratio is None else format_number(r.ratio, 3)} | "
                  f"{r.note} |")
    md += ["", "CSV: [performance.csv](performance.csv)", ""]
    return "\n".join(md), csv_text(header, csv_rows)


def run_benchmarks(out_dir: str | Path = "reports", *, quick: bool = False,
                   groups: list[str] | None = None) -> list[BenchRow]:
    """Run the benchmark groups and write ``performance.md`` and ``performance.csv``."""
    from spraybench.studies.progress import progress

    names = groups or [g for g in GROUPS if g not in ON_REQUEST]
    rows: list[BenchRow] = []
    for name in progress(names, desc="bench"):
        rows += GROUPS[name](quick=quick)
    md, csv = render(rows)
    out = Path(out_dir)
    atomic_write_text(out / "performance.md", md)
    atomic_write_text(out / "performance.csv", csv)
    return rows
