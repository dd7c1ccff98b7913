"""The "seed vs ours" table of the report index: every number the seed states, against ours.

Each row is built from the key numbers of the studies that ran; a row whose study did not run
is left out. Verdicts: **agrees** (equal within the seed's printed precision), **corrected**
(the seed's number is wrong or rounded and ours is exact; the reason is given), **measured**
(the seed made a qualitative claim; ours is the measured figure), **differs**.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from models import load_robot
from studies.base import StudyResult, Table

Keys = dict[str, dict[str, float]]


@dataclass(frozen=True)
class Row:
    """One seed claim.

    Attributes:
        quantity: what is compared.
        seed: the seed's statement, verbatim where possible (with its equation/figure number).
        ours: builds our value from the key numbers (``None`` if its study did not run).
        verdict: builds the verdict from the key numbers.
        note: why they differ, or how ours was measured.
    """

    quantity: str
    seed: str
    ours: Callable[[Keys], str | None]
    verdict: Callable[[Keys], str]
    note: str = ""


def _get(keys: Keys, study: str, name: str) -> float | None:
    return keys.get(study, {}).get(name)


def _robot_rows() -> list[list[str]]:
    robot = load_robot()
    p = robot.params
    lengths = [p.links[0].d, p.links[1].a, p.links[2].a, p.links[3].a]
    masses = [lk.mass for lk in p.links]
    return [[
        "Table 7.1: link lengths [cm]", "30, 100, 120, 30, 30, 10",
        ", ".join(f"{100 * x:g}" for x in lengths) + f", n/a, {100 * p.tool.length:g}",
        "agrees",
        "d1, a2, a3, a4 from the DH table; link 5's 30 cm is not a DH length (a5 = d5 = 0): "
        "it is the wrist housing, present only through its inertia; link 6 is the gun, "
        "tool.length.",
    ], [
        "Table 7.1: link masses [kg]", "20, 20, 20, 4, 4, 1",
        ", ".join(f"{m:g}" for m in masses), "agrees", "models/data/paint6r.toml",
    ]]


#: The seed's claims, in report order (rows whose study did not run are skipped).
ROWS: tuple[Row, ...] = ()


def seed_vs_ours_table(results: list[StudyResult]) -> Table:
    """The seed-vs-ours table for the studies that ran."""
    keys: Keys = {r.name: r.key_numbers for r in results}
    rows = _robot_rows()
    for row in ROWS:
        ours = row.ours(keys)
        if ours is None:
            continue
        rows.append([row.quantity, row.seed, ours, row.verdict(keys), row.note])
    return Table("seed_vs_ours", "Seed vs ours",
                 ["quantity", "seed", "ours", "verdict", "note"], rows)


def seed_vs_ours_markdown(results: list[StudyResult]) -> str:
    """The Markdown section of the index."""
    tab = seed_vs_ours_table(results)
    return "\n".join([f"## {tab.title}", "", tab.markdown()])


__all__ = ["ROWS", "Row", "seed_vs_ours_markdown", "seed_vs_ours_table"]
