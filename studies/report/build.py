"""The main job: run every study and write the report under ``reports/``.

``spraybench report [--out DIR] [--quick]`` runs the studies in the order of
:data:`studies.registry.STUDIES`, writes one Markdown file per study with a CSV next to every table,
PNG figures under ``figures/``, the index ``README.md`` with the seed-vs-ours table, and
``key_numbers.json``.

The report is built in a staging folder beside ``--out`` and swapped in only when complete
(:mod:`studies.report.target`): an interrupt or an error leaves the folder as it was, files
the new report does not write (``performance.*`` when the benchmark is skipped, a user's own
files) are carried over, and a lock lets one report at a time write a folder. A partial run
(``--only``) writes an index that says it is partial, and is refused into a folder that holds
a full report, whose index it would otherwise replace.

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
from typing import Any

from spraybench.models.exceptions import InputError
from spraybench.studies.base import StudyResult, write_study
from spraybench.studies.io import atomic_write_text
from spraybench.studies.registry import STUDIES
from spraybench.studies.report.target import staged_folder

#: The line of a partial index (``--only``) that marks it as partial.
PARTIAL_MARK = "**This is a partial report**"


def _fmt_key(v: float) -> float | int:
    if float(v).is_integer():
        return int(v)
    return float(f"{v:.10g}")


def key_numbers_text(results: list[StudyResult]) -> str:
    """``key_numbers.json``: every study's key numbers, sorted, 10 significant digits."""
    data = {r.name: {k: _fmt_key(v) for k, v in sorted(r.key_numbers.items())}
            for r in results}
    return json.dumps(data, indent=2, sort_keys=True) + "\n"


def index_text(results: list[StudyResult], quick: bool, partial: bool = False) -> str:
    """The report index ``README.md`` (of a partial run when ``partial``: it says so)."""
    from spraybench.studies.report.seed_vs_ours import seed_vs_ours_markdown

    lines = ["# spraybench report", "",
             "Regenerate with `make report` (or `spraybench report`). Every number here is "
             "computed by the code in this repository; the seed-vs-ours table below sets each "
             "number the seed thesis states against ours.", ""]
    if quick:
        lines += ["**This is a `--quick` report** (coarser sweeps, fewer samples); the "
                  "committed report is the full run.", ""]
    if partial:
        lines += [f"{PARTIAL_MARK} (`spraybench report --only`): it lists only the studies "
                  "that ran; the full report is `spraybench report` without `--only`.", ""]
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


Mods = list[tuple[str, str]]


class _Progress:
    """Progress of the report on stderr: a tqdm bar on a terminal, else one line per study."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.t_start = time.perf_counter()
        self.bar: Any = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="report", unit="study", leave=True)

    def started(self, k: int, mod_name: str, desc: str) -> None:
        """Study ``k`` starts (serial runs)."""
        short = mod_name.rsplit(".", 1)[1]
        if self.bar is not None:
            self.bar.set_description(f"report: {short}")
        else:
            print(f"[{k}/{self.total}] {short}: {desc} ...", file=sys.stderr, flush=True)

    def finished(self, mod_name: str, t0: float) -> None:
        """A study started at ``t0`` is done (serial runs)."""
        if self.bar is not None:
            self.bar.update(1)
        else:
            print(f"      {mod_name.rsplit('.', 1)[1]} done in {time.perf_counter() - t0:.1f} s",
                  file=sys.stderr, flush=True)

    def parallel(self, jobs: int) -> None:
        """The studies run in ``jobs`` processes."""
        if self.bar is None:
            print(f"running {self.total} studies in {jobs} processes ...", file=sys.stderr,
                  flush=True)

    def done(self, k: int, mod_name: str, desc: str) -> None:
        """The ``k``-th study to finish (parallel runs)."""
        short = mod_name.rsplit(".", 1)[1]
        if self.bar is not None:
            self.bar.set_description(f"report: {short} done")
            self.bar.update(1)
        else:
            print(f"[{k}/{self.total}] {short}: {desc}: done at "
                  f"{time.perf_counter() - self.t_start:.1f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        """Close the bar."""
        if self.bar is not None:
            self.bar.close()


def _run_serial(mods: Mods, out: Path, quick: bool, prog: _Progress
                ) -> dict[str, StudyResult]:
    by_name: dict[str, StudyResult] = {}
    for k, (mod_name, desc) in enumerate(mods, start=1):
        t0 = time.perf_counter()
        prog.started(k, mod_name, desc)
        by_name[mod_name] = _run_study(mod_name, str(out), quick, False)
        prog.finished(mod_name, t0)
    return by_name


def _study_task(args: tuple[str, str, bool]) -> StudyResult:
    """One study as a task of the report's cluster (quiet: the parent shows the progress)."""
    mod_name, out_dir, quick = args
    return _run_study(mod_name, out_dir, quick, True)


def _raise(_: int, err: BaseException) -> None:
    raise err


def _run_parallel(mods: Mods, out: Path, quick: bool, jobs: int, prog: _Progress
                  ) -> dict[str, StudyResult]:
    """The studies as tasks on a Dask local cluster of ``jobs`` worker processes.

    The sweep engine's cluster (:mod:`studies.sweep.engine`): a study that sweeps submits its
    batches to the same workers. An interrupt or a failed study cancels the others and stops
    the cluster at once.
    """
    from spraybench.studies.sweep.engine import cluster, run_tasks

    weight = {s.import_name: s.weight for s in STUDIES}
    # the longest studies first, so that two workers finish together
    order = sorted(mods, key=lambda md: -weight[md[0]])
    descs = dict(mods)
    prog.parallel(jobs)
    by_name: dict[str, StudyResult] = {}

    def done(i: int, result: StudyResult) -> None:
        mod_name = order[i][0]
        by_name[mod_name] = result
        prog.done(len(by_name), mod_name, descs[mod_name])

    with cluster(workers=jobs, memory_limit=0) as conn:
        run_tasks(conn, _study_task, [(m, str(out), quick) for m, _ in order],
                  [f"study-{m}" for m, _ in order], done, _raise, retries=0)
    return by_name


def holds_full_report(folder: Path) -> bool:
    """Whether ``folder`` holds a report index that is not marked partial.

    A folder with ``key_numbers.json`` but no ``README.md`` counts as full (the safe side).
    """
    index = folder / "README.md"
    if index.is_file():
        return PARTIAL_MARK not in index.read_text(encoding="utf-8", errors="replace")
    return (folder / "key_numbers.json").exists()


def run_report(out_dir: str | Path = "reports", *, quick: bool = False,
               only: list[str] | None = None, bench: bool | None = None,
               jobs: int = 1) -> list[StudyResult]:
    """Run the studies and write the report.

    Everything is written into a staging folder beside ``out_dir`` and swapped in when
    complete (:func:`studies.report.target.staged_folder`); files of ``out_dir`` that this
    run does not write are kept.

    Args:
        out_dir: the report directory.
        quick: coarse, fast variants (for the test suite).
        only: run only these studies (keys of :data:`studies.registry.STUDIES`); the index
            lists only them and says that the report is partial. Refused into a folder that
            holds a full report.
        bench: also run the benchmark (default: in full mode only).
        jobs: studies run at once, each in its own process (1: in this process). The
            results do not depend on it: every study is deterministic and writes its own
            files; the benchmark always runs alone, after them.

    Returns:
        The study results, in order.

    Raises:
        InputError: before any study runs: ``out_dir`` is a file, read-only, cannot be
            created, or another report is writing it; (``only``) a partial run into a folder
            that holds a full report.
    """
    mods = [(s.import_name, s.description) for s in STUDIES if only is None or s.key in only]
    partial = len(mods) < len(STUDIES)
    target = Path(out_dir).expanduser().resolve()
    with staged_folder(target) as out:
        if partial and holds_full_report(target):
            raise InputError("only", f"{target} holds a full report, whose index (README.md, "
                             "key_numbers.json) a partial run would replace; give another "
                             "folder (--out DIR): a new one or one that holds a partial report")
        (out / "figures").mkdir()
        prog = _Progress(len(mods))
        by_name = (_run_serial(mods, out, quick, prog) if jobs <= 1 or len(mods) <= 1 else
                   _run_parallel(mods, out, quick, jobs, prog))
        results = [by_name[m] for m, _ in mods]
        prog.close()
        atomic_write_text(out / "key_numbers.json", key_numbers_text(results))
        atomic_write_text(out / "README.md", index_text(results, quick, partial))
        if bench if bench is not None else not quick:
            from spraybench.studies.bench.run import run_benchmarks

            print("[bench] performance (machine-dependent) ...", file=sys.stderr, flush=True)
            run_benchmarks(out, quick=quick)
    return results
