"""The common shape of a study: tables, figures and key numbers, written as Markdown + CSV.

Every study module exposes ``run(out_dir, *, quick=False) -> StudyResult``. ``run`` computes,
saves its PNG figures under ``out_dir/figures/`` and returns the result; :func:`write_study`
renders ``out_dir/<name>.md`` with one CSV next to every table (``<name>__<table>.csv``).
Output is deterministic: fixed seeds, fixed number formatting, no timestamps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from spraybench.studies.io import atomic_write_text, csv_text, format_number


@dataclass
class Table:
    """A table of a study.

    Attributes:
        name: file-safe identifier, used in the CSV name.
        title: heading shown in the Markdown.
        columns: column headers (put units in brackets: ``"energy [J]"``).
        rows: rows of values (numbers are formatted with ``digits`` significant digits).
        note: optional Markdown paragraph under the table.
        digits: significant digits in the Markdown rendering (CSV keeps 10).
    """

    name: str
    title: str
    columns: list[str]
    rows: list[list[Any]]
    note: str = ""
    digits: int = 6

    def markdown(self) -> str:
        """Render as a GitHub-flavoured Markdown table."""
        def cell(text: str) -> str:
            return text.replace("|", "\\|").replace("\n", " ")

        head = "| " + " | ".join(cell(c) for c in self.columns) + " |"
        sep = "|" + "|".join("---" for _ in self.columns) + "|"
        body = ["| " + " | ".join(cell(format_number(v, self.digits)) for v in row) + " |"
                for row in self.rows]
        return "\n".join([head, sep, *body])


@dataclass
class Figure:
    """A PNG figure saved by a study under ``out_dir/figures/``.

    Attributes:
        file: file name inside ``figures/``.
        caption: one-sentence caption (say what the seed figure was, if any).
    """

    file: str
    caption: str


@dataclass
class StudyResult:
    """What a study produced.

    Attributes:
        name: file-safe identifier (``<name>.md``).
        title: Markdown H1 title.
        intro: Markdown paragraphs before the tables.
        tables: the tables, in order.
        figures: the figures, in order.
        key_numbers: headline numbers, compared against the committed report by the tests.
        sections: optional extra Markdown appended at the end.
    """

    name: str
    title: str
    intro: str = ""
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    key_numbers: dict[str, float] = field(default_factory=dict)
    sections: str = ""


def write_study(result: StudyResult, out_dir: str | Path) -> Path:
    """Write ``<name>.md`` and one CSV per table into ``out_dir`` (atomically)."""
    out = Path(out_dir)
    parts = [f"# {result.title}", ""]
    if result.intro:
        parts += [result.intro.strip(), ""]
    for tab in result.tables:
        csv_name = f"{result.name}__{tab.name}.csv"
        atomic_write_text(out / csv_name, csv_text(tab.columns, tab.rows))
        parts += [f"## {tab.title}", "", tab.markdown(), "", f"CSV: [{csv_name}]({csv_name})", ""]
        if tab.note:
            parts += [tab.note.strip(), ""]
    for fig in result.figures:
        parts += [f"![{fig.caption}](figures/{fig.file})", "", f"*{fig.caption}*", ""]
    if result.sections:
        parts += [result.sections.strip(), ""]
    return atomic_write_text(out / f"{result.name}.md", "\n".join(parts).rstrip() + "\n")
