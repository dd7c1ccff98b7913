"""The README's examples run verbatim: every ```python block and every ``spraybench`` line.

The Python blocks run in a fresh interpreter, the command lines through the installed
``spraybench`` entry point, each with a fresh temporary directory as the current directory.
The README runs its command lines from the repository root, so that directory links the
repository's ``models/`` (for the shipped data the examples name); everything an example
writes must land in the folder its ``--out`` names, inside the temporary directory.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path

import pytest

from spraybench.studies.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")

PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, flags=re.S)
SH_LINES = [ln.strip() for block in re.findall(r"```sh\n(.*?)```", README, flags=re.S)
            for ln in block.splitlines() if ln.startswith("spraybench ")]

#: Lines the README says take longer (the README text that says so), and the options this
#: test adds to keep the suite fast. Nothing else is changed.
SLOW = {
    "spraybench report --quick --out report/": (
        "`report --quick`, which runs every study (a few minutes",
        ["--only", "overlap", "--no-bench"]),
}


def _console_main():
    """The function the installed ``spraybench`` command runs."""
    (ep,) = entry_points(group="console_scripts", name="spraybench")
    return ep.load()


def _out_dirs(argv: list[str]) -> list[str]:
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--out"]


def test_the_readme_has_examples() -> None:
    assert len(PYTHON_BLOCKS) >= 2
    assert len(SH_LINES) >= 10
    assert set(SLOW) <= set(SH_LINES), "a SLOW entry is no longer in the README"


@pytest.mark.parametrize("code", PYTHON_BLOCKS, ids=lambda c: c.strip().splitlines()[-1][:40])
def test_python_block_runs(code: str, tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, env=os.environ.copy(), check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert list(tmp_path.iterdir()) == [], "a Python example wrote into the current directory"


@pytest.mark.slow
@pytest.mark.parametrize("line", SH_LINES)
def test_command_line_runs(line: str, tmp_path: Path, monkeypatch, capsys) -> None:
    argv = shlex.split(line)[1:]
    if line in SLOW:
        said, extra = SLOW[line]
        assert said in " ".join(README.split()), f"the README no longer says '{line}' is slow"
        argv += extra
    (tmp_path / "models").symlink_to(ROOT / "models", target_is_directory=True)
    outs = _out_dirs(argv)
    for out in outs:
        assert not Path(out).is_absolute(), f"'{line}' writes outside the current directory"
    monkeypatch.chdir(tmp_path)
    rc = _console_main()(argv)
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    allowed = {"models"} | {Path(out).parts[0] for out in outs}
    assert {p.name for p in tmp_path.iterdir()} <= allowed, line
    for out in outs:
        assert any((tmp_path / out).iterdir()), f"'{line}' wrote nothing into --out {out}"


def _commands(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, bool]:
    """Every leaf command (``coat plate``) and whether it takes ``--json``."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found: dict[str, bool] = {}
            for name, sub in action.choices.items():
                found |= _commands(sub, f"{prefix} {name}".strip())
            return found
    return {prefix: "--json" in parser._option_string_actions}


def test_the_readme_says_which_commands_take_json() -> None:
    m = re.search(r"every command except ((?:`[\w ]+`(?:, | and )?)+) takes `--json`", README)
    assert m is not None, "the README no longer says which commands take --json"
    said = set(re.findall(r"`([\w ]+)`", m.group(1)))
    without = {name for name, has in _commands(build_parser()).items() if not has}
    assert said == without
