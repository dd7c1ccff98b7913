"""The README and docs stay in step with the code."""

from __future__ import annotations

import re
from pathlib import Path

from spraybench.studies.cli import COMMAND_MODULES, build_parser

ROOT = Path(__file__).resolve().parent.parent


def test_readme_starts_with_the_two_commands() -> None:
    text = (ROOT / "README.md").read_text()
    head = text[:400]
    assert "make report" in head and "make test" in head


def test_readme_shows_the_current_top_level_help(monkeypatch) -> None:
    monkeypatch.setenv("COLUMNS", "100")
    help_text = build_parser().format_help().strip()
    readme = (ROOT / "README.md").read_text()
    assert help_text in readme, "update the 'Command line' block of README.md"


def test_every_command_module_is_registered() -> None:
    parser = build_parser()
    names = set(re.findall(r"^    (\w+)  ", parser.format_help(), flags=re.M))
    assert len(names) >= len(COMMAND_MODULES)


def test_docs_exist() -> None:
    for name in ("robot-file.md", "seed-errata.md"):
        assert (ROOT / "docs" / name).stat().st_size > 500
