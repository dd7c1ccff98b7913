"""The README and docs stay in step with the code."""

from __future__ import annotations

import argparse
import importlib
import re
import shlex
import tomllib
from pathlib import Path

import pytest

from spraybench.models.robot.robot_file import OPTIONAL_LINK_FIELDS, seed_robot_path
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


def _readme_help_block() -> str:
    readme = (ROOT / "README.md").read_text()
    m = re.search(r"## Command line\n\n```text\n(.*?)\n```", readme, flags=re.S)
    assert m is not None, "README.md has no 'Command line' help block"
    return m.group(1)


@pytest.mark.parametrize("module", COMMAND_MODULES)
def test_every_command_module_is_registered_and_in_the_readme(module: str) -> None:
    """Each module's own commands are in the parser and in the README's help block."""
    sub = argparse.ArgumentParser().add_subparsers()
    importlib.import_module(module).register(sub)
    own = list(sub.choices)
    assert own, f"{module} registers no command"
    listed = set(re.findall(r"^    ([\w-]+)  ", build_parser().format_help(), flags=re.M))
    in_readme = set(re.findall(r"^    ([\w-]+)  ", _readme_help_block(), flags=re.M))
    for name in own:
        assert name in listed, f"{name} ({module}) is not in 'spraybench --help'"
        assert name in in_readme, f"{name} ({module}) is missing from the README's help block"


def _robot_file_fields() -> set[str]:
    """Every field of the shipped robot file, as ``name``, ``tool.length``, ``link.a``.

    The loader requires every field but the optional ones and allows no other
    (docs/robot-file.md), so the shipped file and the loader's optional fields name the whole
    schema; a required field added to the loader but not to the file fails to load.
    """
    data = tomllib.loads(seed_robot_path().read_text())
    fields: set[str] = set()
    for key, value in data.items():
        if isinstance(value, dict):
            fields |= {f"{key}.{sub}" for sub in value}
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            fields |= {f"{key}.{sub}" for row in value for sub in row}
        else:
            fields.add(key)
    # the optional fields (the actuator limits) are not in the shipped file
    return fields | {f"link.{sub}" for sub in OPTIONAL_LINK_FIELDS}


def test_robot_file_doc_lists_every_field_and_no_other() -> None:
    text = (ROOT / "docs" / "robot-file.md").read_text()
    table = text.split("## Fields", 1)[1].split("\n\n", 2)[1]
    documented = {f for line in table.splitlines() if line.startswith("| `")
                  for f in re.findall(r"`([\w.]+)`", line.split(" | ")[0])}
    fields = _robot_file_fields()
    assert fields >= {"name", "gravity", "tool.length", "link.mass", "link.inertia"}
    assert fields - documented == set(), "fields missing from docs/robot-file.md"
    assert documented - fields == set(), "docs/robot-file.md documents unknown fields"
    # and the sample block of the doc is a complete robot file's set of keys
    sample = text.split("```toml\n", 1)[1].split("```", 1)[0]
    for f in fields:
        assert re.search(rf"^{re.escape(f.split('.')[-1])} = ", sample, flags=re.M), f


def test_readme_examples_parse() -> None:
    """Every example command line of the README is accepted by the parser."""
    readme = (ROOT / "README.md").read_text()
    lines = [ln for block in re.findall(r"```sh\n(.*?)```", readme, flags=re.S)
             for ln in block.splitlines() if ln.startswith("spraybench ")]
    assert len(lines) >= len(COMMAND_MODULES)
    parser = build_parser()
    for line in lines:
        args = parser.parse_args(shlex.split(line)[1:])
        assert callable(getattr(args, "func", None)), line


def test_docs_exist() -> None:
    for name in ("robot-file.md", "seed-errata.md", "architecture.md", "ocp.md"):
        assert (ROOT / "docs" / name).stat().st_size > 500
