"""Exit codes, the error family, and library messages that name no CLI flags."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from spraybench.models.exceptions import (
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_SOLVE,
    InputError,
    SolveFailed,
    SprayBenchError,
    UnknownName,
)
from spraybench.studies.cli import main
from spraybench.studies.cli.common import options_for, run_guarded

ROOT = Path(__file__).resolve().parent.parent


def test_exit_codes_are_distinct() -> None:
    codes = [0, EXIT_INPUT, EXIT_SOLVE, EXIT_INTERNAL, EXIT_INTERRUPTED]
    assert len(set(codes)) == len(codes)


@pytest.mark.parametrize(("raised", "code", "line"), [
    (InputError("--speed", "must be > 0"), EXIT_INPUT, "spraybench: error: --speed: must be > 0"),
    (SolveFailed("IPOPT: Maximum_Iterations_Exceeded"), EXIT_SOLVE,
     "spraybench: error: IPOPT: Maximum_Iterations_Exceeded"),
    (RuntimeError("boom"), EXIT_INTERNAL, "spraybench: internal error: RuntimeError: boom"),
    (KeyboardInterrupt(), EXIT_INTERRUPTED, "spraybench: interrupted"),
])
def test_run_guarded_maps_each_kind_to_its_exit_code(capsys, raised, code, line) -> None:
    def command(_args: object) -> int:
        raise raised

    assert run_guarded(command, None, debug=False) == code  # type: ignore[arg-type]
    err = capsys.readouterr().err
    assert err.startswith(line) and err.count("\n") == 1 and "Traceback" not in err


def test_debug_shows_the_traceback(capsys) -> None:
    def command(_args: object) -> int:
        raise RuntimeError("boom")

    assert run_guarded(command, None, debug=True) == EXIT_INTERNAL  # type: ignore[arg-type]
    assert "Traceback" in capsys.readouterr().err


def test_input_errors_are_value_errors_and_unknown_names_key_errors() -> None:
    assert issubclass(InputError, ValueError) and issubclass(InputError, SprayBenchError)
    err = UnknownName("Robot.function('x')", "no such model function")
    assert isinstance(err, KeyError) and isinstance(err, ValueError)
    assert str(err) == "Robot.function('x'): no such model function"  # not quoted as a key


def test_unknown_model_function(seed_robot) -> None:
    with pytest.raises(UnknownName, match=r"Robot.function\('nope'\): no such model function"):
        seed_robot.function("nope")


def test_options_for_names_the_option_the_user_typed() -> None:
    with pytest.raises(InputError, match=r"^ocp paint --solver: fatrop stalls$"):
        with options_for({"solver": "ocp paint --solver"}):
            raise InputError("solver", "fatrop stalls")
    with pytest.raises(InputError, match=r"^trigger: bad$"):  # a field it does not map
        with options_for({"solver": "--solver"}):
            raise InputError("trigger", "bad")


@pytest.mark.parametrize(("argv", "message"), [
    (["ocp"], r"spraybench ocp: error: missing PROBLEM: choose one of transfer, paint, mpc"),
    (["coat"], r"spraybench coat: error: missing WHAT: choose one of optimize, overlap, plate"),
])
def test_a_group_without_its_subcommand_is_a_usage_error(capsys, argv, message) -> None:
    assert main(argv) == EXIT_INPUT
    err = capsys.readouterr().err
    assert re.match(message, err) and err.count("\n") == 1


def test_spraybench_alone_prints_help(capsys) -> None:
    assert main([]) == 0
    assert "usage: spraybench" in capsys.readouterr().out


def _string_literals(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                       ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr)
                  and isinstance(node.body[0].value, ast.Constant)}
    return [(n.lineno, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docstrings]


def test_library_messages_name_no_cli_flags() -> None:
    """models/ and ocp/ name their fields; the CLI maps a field to its option."""
    flag = re.compile(r"(^|[\s(])--[a-z]")
    found = [f"{p.relative_to(ROOT)}:{line}: {text[:60]!r}"
             for top in ("models", "ocp") for p in sorted((ROOT / top).rglob("*.py"))
             for line, text in _string_literals(p) if flag.search(text)]
    assert not found, "\n".join(found)
