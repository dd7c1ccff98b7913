"""The main job: run every study and write the report under ``reports/``.

``spraybench report [--out DIR] [--quick]`` runs the studies in the order of
:data:`studies.registry.STUDIES`, writes one Markdown file per study with a CSV next to every table,
PNG figures under ``figures/``, the index ``README.md`` with the seed-vs-ours table, and
``key_numbers.json``.

Determinism: fixed seeds, fixed formatting, no timestamps; two runs write byte-identical
``.md``/``.csv``/``.json`` files. Machine-dependent timings live only in ``performance.md`` and
``performance.csv`` (the benchmark, skipped by ``--quick``).

Key numbers are quick-invariant by contract: a study computes them with the same settings in
quick and full mode, so the test suite can compare a quick run with the committed report.
"""

from __future__ import annotations

import importlib
import json
import sys
import time
from pathlib import Path

from spraybench.studies.base import StudyResult, write_study
from spraybench.studies.io import atomic_write_text
from spraybench.studies.registry import STUDIES


def _fmt_key(v: float) -> float | int:
    if float(v).is_integer():
        return int(v)
    return float(f"{v:.10g}")


def key_numbers_text(results: list[StudyResult]) -> str:
    """``key_numbers.json``: every study's key numbers, sorted, 10 significant digits."""
    data = {r.name: {k: _fmt_key(v) for k, v in sorted(r.key_numbers.items())}
            for r in results}
    return json.dumps(data, indent=2, sort_keys=True) + "\n"


def index_text(results: list[StudyResult], quick: bool) -> str:
    """The report index ``README.md``."""
    from spraybench.studies.report.seed_vs_ours import seed_vs_ours_markdown

    lines = ["# spraybench report", "",
             "Regenerate with `make report` (or `spraybench report`). Every number here is "
             "computed by the code in this repository; the seed-vs-ours table below sets each "
             "number the seed thesis states against ours.", ""]
    if quick:
        lines += ["**This is a `--quick` report** (coarser sweeps, fewer samples); the "
                  "committed report is the full run.", ""]
    lines += ["## Studies", ""]
    for r in results:
        lines.append(f"- [{r.title}]({r.name}.md)")
    if not quick:
        lines.append("- [Performance](performance.md) (machine-dependent, varies run to run)")
    lines += ["", seed_vs_ours_markdown(results), ""]
    return "\n".join(lines)


def _run_study(mod_name: str, out_dir: str, quick: bool, quiet: bool) -> StudyResult:
    """Run one study and write its files (in a worker process when ``quiet``)."""
    if quiet:
        import spraybench.studies.progress

        spraybench.studies.progress.QUIET = True
    mod = importlib.import_module(mod_name)
    result: StudyResult = mod.run(Path(out_dir), quick=quick)
    write_study(result, Path(out_dir))
    return result


def run_report(out_dir: str | Path = "reports", *, quick: bool = False,
               only: list[str] | None = None, bench: bool | None = None,
               jobs: int = 1) -> list[StudyResult]:
    """Run the studies and write the report.

    Args:
        out_dir: the report directory.
        quick: coarse, fast variants (for the test suite).
        only: run only these studies (keys of :data:`studies.registry.STUDIES`); the index
            lists only them.
        bench: also run the benchmark (default: in full mode only).
        jobs: studies run at once, each in its own process (1: in this process). The
            results do not depend on it: every study is deterministic and writes its own
            files; the benchmark always runs alone, after them.

    Returns:
        The study results, in order.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    mods = [(s.import_name, s.description) for s in STUDIES if only is None or s.key in only]
    weight = {s.import_name: s.weight for s in STUDIES}
    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=len(mods), desc="report", unit="study", leave=True)
    t_start = time.perf_counter()

    def started(k: int, mod_name: str, desc: str) -> None:
        short = mod_name.rsplit(".", 1)[1]
        if bar is not None:
            bar.set_description(f"report: {short}")
        else:
            print(f"[{k}/{len(mods)}] {short}: {desc} ...", file=sys.stderr, flush=True)

    def finished(mod_name: str, t0: float) -> None:
        if bar is not None:
            bar.update(1)
        else:
            print(f"      {mod_name.rsplit('.', 1)[1]} done in {time.perf_counter() - t0:.1f} s",
                  file=sys.stderr, flush=True)

    by_name: dict[str, StudyResult] = {}
    if jobs <= 1 or len(mods) <= 1:
        for k, (mod_name, desc) in enumerate(mods, start=1):
            t0 = time.perf_counter()
            started(k, mod_name, desc)
            by_name[mod_name] = _run_study(mod_name, str(out), quick, False)
            finished(mod_name, t0)
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # the longest studies first, so that two workers finish together
        order = sorted(mods, key=lambda md: -weight[md[0]])
        ctx = multiprocessing.get_context("spawn")
        descs = dict(mods)
        if bar is None:
            print(f"running {len(mods)} studies in {jobs} processes ...", file=sys.stderr,
                  flush=True)
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {pool.submit(_run_study, mod_name, str(out), quick, True): mod_name
                       for mod_name, _ in order}
            for k, fut in enumerate(as_completed(futures), start=1):
                mod_name = futures[fut]
                by_name[mod_name] = fut.result()
                short = mod_name.rsplit(".", 1)[1]
                if bar is not None:
                    bar.set_description(f"report: {short} done")
                    bar.update(1)
                else:
                    print(f"[{k}/{len(mods)}] {short}: {descs[mod_name]}: done at "
                          f"{time.perf_counter() - t_start:.1f} s", file=sys.stderr, flush=True)
    results = [by_name[m] for m, _ in mods]
    if bar is not None:
        bar.close()
    atomic_write_text(out / "key_numbers.json", key_numbers_text(results))
    atomic_write_text(out / "README.md", index_text(results, quick))
    if bench if bench is not None else not quick:
        from spraybench.studies.bench.run import run_benchmarks

        print("[bench] performance (machine-dependent) ...", file=sys.stderr, flush=True)
        run_benchmarks(out, quick=quick)
    return results
