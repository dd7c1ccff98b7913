"""The main job: the quick report runs, is deterministic, and matches the committed report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from spraybench.studies.registry import STUDIES

REPORTS = Path(__file__).resolve().parent.parent / "reports"


def test_every_study_writes_markdown_csv_and_figures(quick_report) -> None:
    out, by_name = quick_report
    results = list(by_name.values())
    assert len(results) == len(STUDIES)
    # one page per study, the same pages as the committed report
    committed = {p.stem for p in REPORTS.glob("*.md")} - {"README", "performance"}
    assert sorted(r.name for r in results) == sorted(committed)
    index = (out / "README.md").read_text()
    for r in results:
        assert (out / f"{r.name}.md").is_file()
        assert f"({r.name}.md)" in index
        for tab in r.tables:
            csv = out / f"{r.name}__{tab.name}.csv"
            assert csv.is_file() and csv.read_text().count("\n") >= 2
        for fig in r.figures:
            assert (out / "figures" / fig.file).stat().st_size > 1000, fig.file
        assert all(math.isfinite(v) for v in r.key_numbers.values()), r.name
    assert "Seed vs ours" in index


def test_quick_report_is_deterministic(quick_report, quick_report_again) -> None:
    a, b = quick_report[0], quick_report_again
    files = sorted(p.name for p in a.iterdir() if p.suffix in (".md", ".csv", ".json"))
    assert "key_numbers.json" in files
    for name in files:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert not (a / "performance.md").exists()  # the only machine-dependent file


def test_no_partial_files_left(quick_report) -> None:
    a = quick_report[0]
    assert not [p for p in a.rglob("*") if p.name.endswith(".tmp")]


def test_key_numbers_match_the_committed_report(quick_report) -> None:
    """A change that shifts a result must regenerate reports/ (make report) in the same
    commit. Key numbers are quick-invariant by contract (studies/report/build.py)."""
    committed_file = REPORTS / "key_numbers.json"
    if not committed_file.exists():
        pytest.fail("reports/key_numbers.json is missing: run 'make report' and commit it")
    committed = json.loads(committed_file.read_text())
    quick = json.loads((quick_report[0] / "key_numbers.json").read_text())
    assert sorted(quick) == sorted(committed), "studies differ: regenerate the report"
    for study, keys in committed.items():
        assert sorted(quick[study]) == sorted(keys), f"{study}: key set differs"
        for k, v in keys.items():
            q = quick[study][k]
            assert q == pytest.approx(v, rel=1e-9, abs=1e-12), f"{study}.{k}: {q} != {v}"
