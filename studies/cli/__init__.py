"""The ``spraybench`` command line.

Every subcommand lives in its own module under :mod:`studies.cli` and exposes
``register(subparsers)``. Errors a user can cause (:class:`models.exceptions.SprayBenchError`)
print as one line and exit non-zero; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from spraybench.models.exceptions import EXIT_INPUT
from spraybench.studies.cli.common import OneLineArgumentParser, run_guarded

#: Subcommand modules, in the order ``--help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "spraybench.studies.cli.model.robot_cmd",
    "spraybench.studies.cli.model.path_cmd",
    "spraybench.studies.cli.motion.law_cmd",
    "spraybench.studies.cli.motion.simulate_cmd",
    "spraybench.studies.cli.coat.coat_cmd",
    "spraybench.studies.cli.motion.ocp_cmd",
    "spraybench.studies.cli.run_cmd",
    "spraybench.studies.cli.motion.export_cmd",
    "spraybench.studies.cli.bench_cmd",
    "spraybench.studies.cli.report_cmd",
    "spraybench.studies.cli.sweep_cmd",
)


def build_parser() -> OneLineArgumentParser:
    """Build the top-level parser with every registered subcommand."""
    parser = OneLineArgumentParser(
        prog="spraybench",
        description=(
            "CasADi optimal-control workbench for a 6R spray-painting robot with a "
            "pitch-yaw-roll wrist. SI units and radians unless an option says otherwise."
        ),
        epilog="Run 'spraybench COMMAND --help' for the options of one command.",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show full tracebacks instead of one-line errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def _missing_subcommand(parser: argparse.ArgumentParser, command: str) -> int:
    """A command group given without its subcommand: one usage line, exit status 2."""
    group = next(a for a in parser._subparsers._group_actions  # type: ignore[union-attr]
                 if isinstance(a, argparse._SubParsersAction)).choices[command]
    sub = next(a for a in group._subparsers._group_actions  # type: ignore[union-attr]
               if isinstance(a, argparse._SubParsersAction))
    print(f"{group.prog}: error: missing {sub.metavar or 'subcommand'}: choose one of "
          f"{', '.join(sub.choices)} (see '{group.prog} --help')", file=sys.stderr)
    return EXIT_INPUT


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``spraybench`` console script."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args_list
    parser = build_parser()
    args = parser.parse_args(args_list)
    if not getattr(args, "func", None):
        if args.command is None:  # 'spraybench' alone: the help, not an error
            parser.print_help()
            return 0
        return _missing_subcommand(parser, args.command)
    return run_guarded(args.func, args, debug=debug or bool(getattr(args, "debug", False)))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
