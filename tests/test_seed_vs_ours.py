"""The verdicts of the seed-vs-ours table come from rules, and the rules can flip."""

from __future__ import annotations

import csv
import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

from spraybench.studies.base import StudyResult, Table
from spraybench.studies.report import verdicts as vr
from spraybench.studies.report.seed_vs_ours import (
    seed_vs_ours_lines,
    seed_vs_ours_markdown,
    seed_vs_ours_table,
)

REPORTS = Path(__file__).resolve().parent.parent / "reports"
#: The study tables the table reads, by study.
TABLES = {"scenarios_study": ("closed_loop",), "strata_study": ("strata_absolute",)}


def _committed_table(study: str, name: str) -> Table:
    """A table of the committed report: its header from the Markdown, its rows from the CSV."""
    md = (REPORTS / f"{study}.md").read_text().splitlines()
    at = md.index(f"CSV: [{study}__{name}.csv]({study}__{name}.csv)")
    head = md[next(i for i in range(at, 0, -1) if md[i].startswith("|---")) - 1]
    columns = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", head)[1:-1]]
    with (REPORTS / f"{study}__{name}.csv").open(newline="") as f:
        rows = list(csv.reader(f))[1:]
    assert all(len(r) == len(columns) for r in rows), (study, name)
    return Table(name, "", columns, [list(r) for r in rows])


@pytest.fixture(scope="module")
def committed() -> list[StudyResult]:
    """The study results of the committed report, rebuilt from its files (no study runs)."""
    keys = json.loads((REPORTS / "key_numbers.json").read_text())
    return [StudyResult(name, name, key_numbers={k: float(v) for k, v in kn.items()},
                        tables=[_committed_table(name, t) for t in TABLES.get(name, ())])
            for name, kn in keys.items()]


def _with_key(results: list[StudyResult], study: str, **changes: float) -> list[StudyResult]:
    return [replace(r, key_numbers={**r.key_numbers, **changes}) if r.name == study else r
            for r in results]


def _verdict_of(results: list[StudyResult], quantity: str) -> vr.Verdict:
    return next(v for q, _, _, v, _ in seed_vs_ours_lines(results) if q == quantity)


# --- each rule flips at its threshold ---------------------------------------------------------

def test_printed_agrees_within_one_unit_of_the_last_digit() -> None:
    assert str(vr.printed(0.81650, 0.82, 2)) == "agrees"  # erratum 5: the seed rounds
    assert vr.printed(0.52855845, 0.52855, 5).word == "agrees"  # the seed truncates
    assert vr.printed(0.8350, 0.82, 2).word == "differs"
    assert vr.printed([44, 0.5], [44, 0.6], [0, 1]).word == "agrees"
    assert vr.printed([44, 0.5], [44, 0.62], [0, 1]).word == "differs"
    assert vr.printed([45, 0.5], [44, 0.5], [0, 1]).word == "differs"


def test_matches_flips_at_its_tolerance() -> None:
    assert vr.matches(3e-16).word == "agrees"
    assert vr.matches(-0.5 * vr.RELATIVE_TOL).word == "agrees"
    assert vr.matches(2 * vr.RELATIVE_TOL).word == "differs"
    assert vr.matches(-2 * vr.RELATIVE_TOL).word == "differs"


def test_corrected_needs_a_miss_and_a_correction_that_holds() -> None:
    tol = vr.unit(3)
    assert vr.corrected(0.5 * tol, 0.0, tol, "erratum 9").word == "agrees"
    v = vr.corrected(2.5 * tol, 0.1 * tol, tol, "erratum 9")
    assert (v.word, str(v)) == ("corrected", "corrected (erratum 9)")
    assert vr.corrected(2.5 * tol, 1.5 * tol, tol, "erratum 9").word == "differs"


def test_measured_needs_a_second_method_that_agrees() -> None:
    assert vr.measured(1.96236, 1.96236 * (1 + 0.5 * vr.RELATIVE_TOL)).word == "measured"
    assert vr.measured(1.96236, 1.96236 * (1 + 2 * vr.RELATIVE_TOL)).word == "inconsistent"


def test_share_counts_the_cases() -> None:
    assert str(vr.share({"a": True, "b": True}, "s")) == "confirmed (s)"
    part = vr.share({"a": True, "b": False, "c": True})
    assert (str(part), part.severity) == ("confirmed (2 of 3; not b)", 1)
    assert vr.share({"a": False}).word == "refuted"


def test_at_most_and_over_flip_at_the_limit() -> None:
    lim = vr.POSITION_NEGLIGIBLE_MM
    assert vr.at_most({"x": 0.99 * lim}, lim, "mm").word == "confirmed"
    assert vr.at_most({"x": 1.01 * lim}, lim, "mm").word == "refuted"
    assert vr.at_most({"x": 0.5 * lim, "y": 2 * lim}, lim, "mm").severity == 1
    assert vr.over({"L": 2001}, 2000).word == "confirmed"
    assert vr.over({"L": 1999}, 2000).word == "refuted"


def test_near_flips_at_its_tolerance() -> None:
    assert str(vr.near({"β = 1.5": 0.5 + 0.9 * vr.ABOUT_TOL}, 0.5)) == "confirmed (β = 1.5)"
    assert str(vr.near({"β = 1.5": 0.5 - 1.1 * vr.ABOUT_TOL}, 0.5)) == "refuted (β = 1.5)"


def test_decreasing_needs_every_step_down() -> None:
    assert vr.decreasing([0.3, 0.2, 0.1]).word == "confirmed"
    assert vr.decreasing([0.3, 0.2, 0.2]).word == "refuted"
    assert vr.decreasing([0.3, 0.1, 0.2]).word == "refuted"


def test_worst_shows_the_most_severe_check() -> None:
    ok, fix, bad = vr.printed(1, 1, 0), vr.corrected(1, 0, 0.5, "e"), vr.printed(2, 1, 0)
    assert vr.worst(ok, fix) is fix
    assert vr.worst(fix, bad, ok) is bad
    assert vr.worst(ok, vr.matches(0.0)) is ok


# --- the table ----------------------------------------------------------------------------------

def test_every_verdict_in_the_table_comes_from_a_rule(committed: list[StudyResult]) -> None:
    lines = seed_vs_ours_lines(committed)
    table = seed_vs_ours_table(committed)
    assert len(table.rows) == len(lines) == 22
    for (q, _, _, verdict, _), row in zip(lines, table.rows, strict=True):
        assert isinstance(verdict, vr.Verdict), q
        assert verdict.rule in vr.RULES, (q, verdict.rule)
        assert row[3] == str(verdict), q
    for word in {ln[3].word for ln in lines}:  # the note states the rule of every word used
        assert f"**{word}" in table.note, word
    assert table.note in seed_vs_ours_markdown(committed)


def test_the_verdicts_follow_the_numbers(committed: list[StudyResult]) -> None:
    assert str(_verdict_of(committed, "damping ratio ζ of the law")) == "agrees"
    off = _with_key(committed, "law", zeta=0.835)
    assert _verdict_of(off, "damping ratio ζ of the law").word == "differs"

    q = "helix arc length, t ∈ [15°, 45°]"
    assert str(_verdict_of(committed, q)) == "corrected (the seed's rounding)"
    exact = _with_key(committed, "paths", helix_arc_length_m=1.3633)
    assert _verdict_of(exact, q).word == "agrees"
    unexplained = _with_key(committed, "paths", helix_arc_length_seed_rounding_m=1.36551)
    assert _verdict_of(unexplained, q).word == "differs"

    q = "position and speed errors in closed loop"
    assert _verdict_of(committed, q).word == "confirmed"
    big = _with_key(committed, "scenarios_study", helix_nozzle_error_after_transient_mm=4.0)
    assert str(_verdict_of(big, q)).startswith("confirmed (4 of 5")
    assert "not helix" in str(_verdict_of(big, q))

    q = "closed-form Lagrange–Euler cost"
    cheap = _with_key(committed, "model_checks", ops_mul_lagrange_tau=1500.0)
    assert _verdict_of(cheap, q).word == "refuted"

    q = "50 % overlap between strokes"
    assert _verdict_of(committed, q).word == "refuted"
    half = _with_key(committed, "coating_overlap", **{"optimal_overlap_beta_1.5": 0.48})
    assert _verdict_of(half, q).word == "confirmed"


def test_the_seed_errata_rows_are_corrected(committed: list[StudyResult]) -> None:
    for q, erratum in (("line (7.2): direction cosines", 2), ("gains of the law", 4),
                       ("teach-in on the plate: knots, plate, passes, speed", 3),
                       ("overlapped cubics are continuous in position, velocity, acceleration",
                        8)):
        assert str(_verdict_of(committed, q)) == f"corrected (erratum {erratum})", q
    q = "overlapped cubics are continuous in position, velocity, acceleration"
    joined = _with_key(committed, "paths", unjoined_cubics_max_junction_jump_velocity=0.0)
    assert _verdict_of(joined, q).word == "agrees"
    q = "gains of the law"
    assert _verdict_of(_with_key(committed, "law", kp_times_T2=7.0), q).word == "differs"


def test_the_speed_row_reads_the_closed_loop_table(committed: list[StudyResult]) -> None:
    q = "speed errors in closed loop"
    line = next(ln for ln in seed_vs_ours_lines(committed) if ln[0] == q)
    tab = next(r for r in committed if r.name == "scenarios_study").tables[0]
    j = next(i for i, c in enumerate(tab.columns) if c.startswith("max |ė|, t ≥"))
    worst_row = max(tab.rows, key=lambda r: float(r[j]))
    assert f"({worst_row[0]})" in line[2]
    assert f"{float(worst_row[j]):.1e}" in line[2]
    n_ok = sum(float(r[j]) <= vr.SPEED_NEGLIGIBLE_RAD_S for r in tab.rows)
    v = line[3]
    assert v.word == ("confirmed" if n_ok else "refuted")
    if 0 < n_ok < len(tab.rows):
        assert f"{n_ok} of {len(tab.rows)}" in str(v)


def test_the_strata_row_names_the_innermost_and_outermost_strata(
        committed: list[StudyResult]) -> None:
    strata = next(r for r in committed if r.name == "strata_study")
    tab = strata.tables[0]
    q = "strata get thinner as the arm extends"
    ours = next(ln[2] for ln in seed_vs_ours_lines(committed) if ln[0] == q)
    assert ours.startswith(f"{float(tab.rows[0][3]):.3f} m innermost (r = {tab.rows[0][1]}–")
    assert f"→ {float(tab.rows[-1][3]):.3f} m outermost (r = {tab.rows[-1][1]}–" in ours
    swapped = replace(tab, rows=[tab.rows[-1], *tab.rows[1:-1], tab.rows[0]])
    flipped = [replace(r, tables=[swapped]) if r is strata else r for r in committed]
    assert _verdict_of(flipped, q).word == "refuted"


def test_rows_of_studies_that_did_not_run_are_left_out(committed: list[StudyResult]) -> None:
    only_law = [r for r in committed if r.name == "law"]
    quantities = [ln[0] for ln in seed_vs_ours_lines(only_law)]
    assert "damping ratio ζ of the law" in quantities
    assert "speed errors in closed loop" not in quantities
