"""Options and failure reports shared by the ``spraybench ocp`` subcommands."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

import numpy as np

from spraybench.models.exceptions import SolveFailed
from spraybench.ocp.nlp.solution import OCPSolution
from spraybench.ocp.nlp.solvers import SOLVERS, SolverOptions, iteration_limit_advice
from spraybench.studies.cli.common import field_default, positive_int, print_json

#: The solver iteration limit's default.
MAX_ITER: int = field_default(SolverOptions, "max_iter")


def _limits(text: str, option: str, unit: str) -> np.ndarray | str | None:
    """``none``, ``binding`` (torque only), one number for all joints, or six numbers."""
    low = text.strip().lower()
    if low in ("none", "off"):
        return None
    if low == "binding":
        return "binding"
    try:
        vals = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{option} must be 'none', six numbers [{unit}] or one "
                                         f"number, got {text!r}") from None
    if len(vals) == 1:
        vals *= 6
    if len(vals) != 6 or any(not (v > 0) or math.isnan(v) for v in vals):
        raise argparse.ArgumentTypeError(f"{option} needs one or six numbers > 0 [{unit}], got "
                                         f"{text!r}")
    return np.array(vals)


def torque_limits_arg(text: str) -> np.ndarray | str | None:
    """Argparse type of ``--torque-limits``."""
    return _limits(text, "--torque-limits", "N m")


def rate_limits_arg(text: str) -> np.ndarray | str | None:
    """Argparse type of ``--rate-limits``."""
    out = _limits(text, "--rate-limits", "rad/s")
    if isinstance(out, str):
        raise argparse.ArgumentTypeError("--rate-limits takes 'none' or numbers [rad/s]")
    return out



def _failure_json(err: SolveFailed) -> dict[str, Any]:
    sol = err.result
    out: dict[str, Any] = {"status": "failed", "message": str(err)}
    if isinstance(sol, OCPSolution):
        out.update({"status": sol.status, "solver": sol.solver, "iterations": sol.iterations,
                    "wall_s": sol.wall_s, "objective_value": sol.objective,
                    "max_violation": sol.max_violation.as_dict(),
                    "violations": {k: v.as_dict() for k, v in sol.violations.items()}})
    return out


def report_failure(err: SolveFailed, as_json: bool, max_iter: int) -> int:
    """Report a failed solve (the field ``max_iter`` named ``--max-iter``), or re-raise it.

    With ``--json`` the failure object goes to stdout and the one line to stderr, and the
    error's exit code is returned.
    """
    err = SolveFailed(str(err).replace(iteration_limit_advice(max_iter), iteration_limit_advice(
        max_iter, "--max-iter")), result=err.result)
    if not as_json:
        raise err
    print_json(_failure_json(err))
    print(f"spraybench: error: {err}", file=sys.stderr)
    return err.exit_code



def add_solver_options(p: argparse.ArgumentParser, solver: str) -> None:
    """Add ``--solver`` with the default ``solver``."""
    p.add_argument("--solver", choices=tuple(SOLVERS), default=solver,
                   help=f"default {solver}")


def add_max_iter(p: argparse.ArgumentParser) -> None:
    """Add ``--max-iter`` (the solver iteration limit)."""
    p.add_argument("--max-iter", type=positive_int("--max-iter"), default=MAX_ITER,
                   help=f"solver iteration limit (default {MAX_ITER})")


