"""No inline tolerance in the library: every small threshold is named in models/tolerances.py.

The scan reads models/ and ocp/ with ``ast`` and reports every float literal ``0 < |x| < 1e-5``
that takes part in a decision: anywhere inside a comparison (``abs(x) > 1e-9``,
``t <= t1 + 1e-12``), or in the arguments of ``min``/``max``/``ceil``/``floor`` (and NumPy's
``maximum``/``minimum``/``clip``/``searchsorted``), e.g. ``ceil(x - 1e-9)``, ``max(x, 1e-300)``.
Solver options, step sizes and the documented defaults of options dataclasses are keyword or
default values, not decisions, and the scan does not see them.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TOLERANCES = ROOT / "models" / "tolerances.py"
#: Literals at or above this are not reported (1e-3 and 1e-4 are mostly scales and fractions).
SMALL = 1e-5
#: Calls whose arguments decide (a floor, a clip, a rounding, a search).
DECIDING_CALLS = frozenset({"min", "max", "ceil", "floor", "maximum", "minimum", "clip",
                            "searchsorted"})

#: Files not scanned, each with the reason.
SKIPPED_FILES: dict[str, str] = {
    "models/tolerances.py": "the named tolerances themselves",
}
#: Single literals that are not tolerances, as ``(file, value) -> reason``. Empty today: every
#: small literal in a decision outside the skipped files is a tolerance.
NOT_TOLERANCES: dict[tuple[str, float], str] = {}


def _call_name(func: ast.expr) -> str:
    if isinstance(func, ast.Name):
        return func.id
    return func.attr if isinstance(func, ast.Attribute) else ""


def inline_tolerances(source: str) -> list[tuple[int, float]]:
    """``(line, value)`` of every small float literal in a decision of ``source``, sorted."""
    found: set[tuple[int, int, float]] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            roots: list[ast.AST] = [node]
        elif isinstance(node, ast.Call) and _call_name(node.func) in DECIDING_CALLS:
            roots = list(node.args)
        else:
            continue
        for root in roots:
            for sub in ast.walk(root):
                if (isinstance(sub, ast.Constant) and isinstance(sub.value, float)
                        and 0.0 < abs(sub.value) < SMALL):
                    found.add((sub.lineno, sub.col_offset, sub.value))
    return [(line, value) for line, _, value in sorted(found)]


def _library_files() -> list[Path]:
    return sorted(p for top in ("models", "ocp") for p in (ROOT / top).rglob("*.py"))


def test_the_scan_finds_inline_tolerances() -> None:
    source = (
        "import math\n"
        "ok = abs(x) > 1e-9\n"
        "inside = (t >= t0 - 1e-12) & (t <= t1)\n"
        "n = math.ceil(a / b - 1e-9)\n"
        "s = max(w, 1e-300)\n"
        "i = np.searchsorted(grid, t + 1e-12)\n"
        "c = np.where(np.abs(c) < 1e-12 * max(1.0, m), 0.0, c)\n"
    )
    assert inline_tolerances(source) == [(2, 1e-9), (3, 1e-12), (4, 1e-9), (5, 1e-300),
                                          (6, 1e-12), (7, 1e-12)]


def test_the_scan_ignores_parameters_and_large_literals() -> None:
    source = (
        "def f(x, tol=1e-9, step=1e-6):\n"
        "    r = minimize_scalar(g, options={'xatol': 1e-12})\n"
        "    h = x * 1e-6\n"
        "    return x > 1e-3 and max(x, 0.5) < TOL\n"
    )
    assert inline_tolerances(source) == []


def test_no_inline_tolerance_in_the_library() -> None:
    offenders = []
    for path in _library_files():
        rel = path.relative_to(ROOT).as_posix()
        if rel in SKIPPED_FILES:
            continue
        for line, value in inline_tolerances(path.read_text()):
            if (rel, value) not in NOT_TOLERANCES:
                offenders.append(f"{rel}:{line}: {value!r}")
    assert offenders == [], ("inline tolerances; name them in models/tolerances.py (or reuse a "
                             "name there): " + ", ".join(offenders))


@pytest.mark.parametrize("rel", sorted(SKIPPED_FILES))
def test_every_skipped_file_exists(rel: str) -> None:
    assert (ROOT / rel).is_file(), f"{rel} is gone: drop it from SKIPPED_FILES"


def test_every_allowed_literal_is_still_there() -> None:
    stale = [f"{rel}: {value!r}" for rel, value in NOT_TOLERANCES
             if value not in [v for _, v in inline_tolerances((ROOT / rel).read_text())]]
    assert stale == [], f"no longer there, drop them from NOT_TOLERANCES: {stale}"


def _named_constants() -> list[tuple[str, str]]:
    """``(name, its #: comment)`` of every upper-case constant of models/tolerances.py."""
    lines = TOLERANCES.read_text().splitlines()
    out = []
    for i, line in enumerate(lines):
        m = re.match(r"([A-Z][A-Z0-9_]*) = ", line)
        if m:
            j = i
            while j > 0 and lines[j - 1].startswith("#:"):
                j -= 1
            out.append((m.group(1), " ".join(lines[j:i])))
    return out


def test_every_named_tolerance_has_a_unit_and_a_reason() -> None:
    consts = _named_constants()
    assert len(consts) >= 30
    undocumented = [name for name, doc in consts if not re.search(r"\[[^\]]+\]", doc)]
    assert undocumented == [], f"give each a '#:' comment with its [unit]: {undocumented}"
    names = [name for name, _ in consts]
    assert len(names) == len(set(names)), "a tolerance is defined twice"
