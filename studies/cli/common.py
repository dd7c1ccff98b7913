"""Helpers shared by the CLI subcommands: one-line errors, option types, JSON output."""

from __future__ import annotations

import argparse
import json
import math
import sys
import traceback
import warnings
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, NoReturn, TextIO

import numpy as np

from spraybench.models.exceptions import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    InputError,
    SprayBenchError,
    SprayBenchWarning,
)
from spraybench.studies.defaults import field_default, keyword_default


class OneLineArgumentParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are a single line on stderr, exit code 2."""

    def error(self, message: str) -> NoReturn:
        """Print one line naming the command, the problem and where to get help."""
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def print_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: TextIO | None = None, line: str | None = None) -> None:
    """Show a warning as one line ``spraybench: warning: …`` on stderr.

    A :func:`warnings.showwarning` replacement; a warning from outside the family names its
    category.
    """
    text = " ".join(str(message).split())
    if not issubclass(category, SprayBenchWarning):
        text = f"{category.__name__}: {text}"
    print(f"spraybench: warning: {text}", file=sys.stderr if file is None else file)


def run_guarded(func: Callable[[argparse.Namespace], int | None], args: argparse.Namespace,
                *, debug: bool) -> int:
    """Run a subcommand: expected errors become one line and a non-zero exit code.

    Warnings become one line each (:func:`print_warning`).
    """
    try:
        with warnings.catch_warnings():
            warnings.showwarning = print_warning
            rc = func(args)
    except SprayBenchError as err:
        if debug:
            traceback.print_exc()
        print(f"spraybench: error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("spraybench: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as err:
        if debug:
            traceback.print_exc()
        print(
            f"spraybench: internal error: {type(err).__name__}: {err} "
            "(rerun with --debug for the traceback and report it)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    return int(rc or 0)


@contextmanager
def options_for(fields: Mapping[str, str]) -> Iterator[None]:
    """Name the CLI option in the library's input errors: ``field`` becomes ``--option``.

    The library names its fields (``InputError("solver", ...)``), never CLI flags; a command
    maps each field it passes on to its option, so the user reads the option they typed.

    Args:
        fields: library field name → what the user typed it as (``"ocp paint --solver"``).
    """
    try:
        yield
    except InputError as err:
        if err.where not in fields:
            raise
        raise InputError(fields[err.where], err.reason) from err


def add_common(parser: argparse.ArgumentParser, *, robot: bool = True, json_flag: bool = True
               ) -> None:
    """Add the options most subcommands share: ``--robot``, ``--json`` and ``--debug``."""
    if robot:
        parser.add_argument(
            "--robot", metavar="FILE", default=None,
            help="robot TOML file (default: the seed robot models/data/paint6r.toml)",
        )
    if json_flag:
        parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)


def finite_float(name: str) -> Callable[[str], float]:
    """An argparse type: any finite float, with a one-line error naming the option."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number, got {text}")
        return value

    return parse


def positive_float(name: str) -> Callable[[str], float]:
    """An argparse type: a finite float > 0, with a one-line error naming the option."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value) or value <= 0.0:
            raise argparse.ArgumentTypeError(f"{name} must be a finite number > 0, got {text}")
        return value

    return parse


def positive_int(name: str) -> Callable[[str], int]:
    """An argparse type: an integer >= 1, with a one-line error naming the option."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{name} must be >= 1, got {value}")
        return value

    return parse


def to_jsonable(obj: Any) -> Any:
    """Convert NumPy scalars/arrays (recursively) into plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_json(obj: Any) -> None:
    """Print one JSON object on stdout."""
    print(json.dumps(to_jsonable(obj), indent=2))


__all__ = ["OneLineArgumentParser", "add_common", "field_default", "finite_float",
           "keyword_default", "positive_float", "positive_int", "print_json", "run_guarded",
           "to_jsonable"]


def no_effect(option: str, reason: str, fix: str) -> InputError:
    """The error of an option that has no effect in the given combination (exit 2).

    Options that can be ignored default to ``None`` (a sentinel, resolved by the command), so
    an option typed with its default value is caught too.

    Args:
        option: the command and the option, ``"simulate --period"``.
        reason: the combination, naming the other option (``"without --policy period"``).
        fix: what to do.
    """
    return InputError(option, f"has no effect {reason}; {fix}")


__all__ += ["no_effect"]
