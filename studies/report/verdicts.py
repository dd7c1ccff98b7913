"""The rules that turn numbers into the verdicts of the seed-vs-ours table.

A verdict is never typed: every row of :mod:`studies.report.seed_vs_ours` passes its numbers to
one of the rules below (or to several, combined by :func:`worst`), so the verdict changes when
the numbers do. :func:`rules_note` states the rules, with their thresholds, under the table.

Words, from the mildest: **agrees**, **measured**, **confirmed** (the seed holds);
**corrected** and a partly confirmed claim (the seed needs a correction or holds only in some
cases); **differs**, **inconsistent**, **refuted** (the seed does not hold, or ours is in doubt).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

#: The repeatability of a painting robot the seed calls common, ± this many inches (ch. II).
SEED_REPEATABILITY_IN = 0.125
#: A "negligible" or "infinitesimal" nozzle position error [mm]: the seed's repeatability.
POSITION_NEGLIGIBLE_MM = SEED_REPEATABILITY_IN * 25.4
#: A "negligible" joint speed error [rad/s]: at most 1 mm/s of nozzle speed per metre of
#: lever arm.
SPEED_NEGLIGIBLE_RAD_S = 1e-3
#: A junction jump (position, velocity or acceleration) below this counts as none.
CONTINUITY_TOL = 1e-9
#: Relative agreement of ours with the seed's formula (:func:`matches`) and of two independent
#: computations of one number (:func:`measured`).
RELATIVE_TOL = 1e-9
#: "About X": within this many units of X (fractions: 0.05 is 5 percentage points).
ABOUT_TOL = 0.05

_SEVERITY = {"agrees": 0, "measured": 0, "confirmed": 0, "corrected": 1,
             "differs": 2, "inconsistent": 2, "refuted": 2}


@dataclass(frozen=True)
class Verdict:
    """The outcome of a rule.

    Attributes:
        word: one of ``agrees``, ``measured``, ``confirmed``, ``corrected``, ``differs``,
            ``inconsistent``, ``refuted``.
        detail: the qualifier shown in brackets (a reason, a scope, a count); may be empty.
        rule: the name of the rule that produced it.
        severity: 0 (the seed holds), 1 (corrected, or holds in some cases), 2 (it does not).
    """

    word: str
    detail: str
    rule: str
    severity: int

    def __str__(self) -> str:
        return f"{self.word} ({self.detail})" if self.detail else self.word


def _verdict(word: str, rule: str, detail: str = "", severity: int | None = None) -> Verdict:
    return Verdict(word, detail, rule, _SEVERITY[word] if severity is None else severity)


def unit(decimals: int) -> float:
    """One unit in the last printed digit of a number printed with ``decimals`` decimals."""
    return 10.0 ** -decimals


def _miss(ours: npt.ArrayLike, seed: npt.ArrayLike, decimals: npt.ArrayLike) -> float:
    """Largest |ours − seed| in units of the seed's last printed digit."""
    o, s = np.atleast_1d(np.asarray(ours, float)), np.atleast_1d(np.asarray(seed, float))
    d = np.broadcast_to(np.asarray(decimals, float), s.shape)
    return float((np.abs(o - s) / 10.0 ** -d).max())


def printed(ours: npt.ArrayLike, seed: npt.ArrayLike, decimals: npt.ArrayLike) -> Verdict:
    """A number the seed prints: **agrees** if ours is within one unit of its last digit.

    One unit, not half of one: the seed both rounds and truncates (−0.720762 is printed
    −0.72076, 0.528558 is printed 0.52855).

    Args:
        ours: our value(s).
        seed: the seed's printed value(s), same length.
        decimals: the decimals the seed prints, one for all or one per value.

    Returns:
        ``agrees``, or ``differs`` (by how many units).
    """
    miss = _miss(ours, seed, decimals)
    if miss < 1.0:
        return _verdict("agrees", "printed")
    return _verdict("differs", "printed", f"by {miss:.3g} units of the last digit")


def matches(deviation: float, tol: float = RELATIVE_TOL) -> Verdict:
    """A formula the seed gives: **agrees** if ours deviates from it by at most ``tol``.

    Args:
        deviation: the largest relative deviation of ours from the seed's formula.
        tol: the tolerance.
    """
    if abs(deviation) <= tol:
        return _verdict("agrees", "matches")
    return _verdict("differs", "matches", f"by {deviation:.1e}")


def corrected(seed_miss: float, correction_miss: float, tol: float, reason: str) -> Verdict:
    """A statement of the seed that an erratum (or a reason) corrects.

    Args:
        seed_miss: how far the seed's printed statement is from holding.
        correction_miss: how far the correction is from holding (the erratum's value against
            ours, or the seed's own arithmetic against the seed's printed number).
        tol: the precision (one unit of the last printed digit, or :data:`CONTINUITY_TOL`).
        reason: the erratum or the reason, shown in brackets.

    Returns:
        ``agrees`` (the printed statement holds), ``corrected (reason)`` (it misses by more
        than ``tol`` and the correction holds) or ``differs`` (it misses and the correction
        does not explain it).
    """
    if seed_miss < tol:
        return _verdict("agrees", "corrected")
    if correction_miss < tol:
        return _verdict("corrected", "corrected", reason)
    return _verdict("differs", "corrected", f"{reason} does not hold")


def measured(ours: float, independent: float, rtol: float = RELATIVE_TOL) -> Verdict:
    """A number the seed does not state: **measured** if a second method gives it too.

    Args:
        ours: our value.
        independent: the same number by an independent computation (a closed form).
        rtol: relative tolerance.
    """
    if math.isclose(ours, independent, rel_tol=rtol, abs_tol=0.0):
        return _verdict("measured", "measured")
    return _verdict("inconsistent", "measured", f"second method: {independent:.6g}")


def share(holds: Mapping[str, bool], scope: str = "") -> Verdict:
    """A claim checked case by case: **confirmed** in every case, **refuted** in none.

    Args:
        holds: for each case (a scenario, a profile), whether the claim holds.
        scope: what the check was, shown in brackets.

    Returns:
        ``confirmed (scope)``, ``confirmed (k of n, scope; not <cases>)`` or
        ``refuted (scope)``.
    """
    n, k = len(holds), sum(holds.values())
    fails = [c for c, ok in holds.items() if not ok]
    if k == n:
        return _verdict("confirmed", "share", scope)
    if k == 0:
        return _verdict("refuted", "share", scope)
    detail = f"{k} of {n}" + (f", {scope}" if scope else "") + f"; not {', '.join(fails)}"
    return _verdict("confirmed", "share", detail, severity=1)


def _limit(value: float) -> str:
    return f"{value:g}"


def at_most(values: Mapping[str, float], limit: float, unit_label: str, scope: str = ""
            ) -> Verdict:
    """A claim that something is small: it holds in a case where the value is ≤ ``limit``."""
    text = f"≤ {_limit(limit)} {unit_label}" + (f" {scope}" if scope else "")
    return _with_rule(share({c: v <= limit for c, v in values.items()}, text), "at_most")


def over(values: Mapping[str, float], limit: float, unit_label: str = "") -> Verdict:
    """A claim that something is more than ``limit``: it holds where the value is > it."""
    text = f"> {_limit(limit)}" + (f" {unit_label}" if unit_label else "")
    return _with_rule(share({c: v > limit for c, v in values.items()}, text), "over")


def near(values: Mapping[str, float], claimed: float, tol: float = ABOUT_TOL) -> Verdict:
    """A claim "about ``claimed``": it holds in a case where |value − claimed| ≤ ``tol``.

    The cases are named in the verdict (``refuted (β = 1.5)``).
    """
    holds = {c: abs(v - claimed) <= tol for c, v in values.items()}
    v = share(holds, ", ".join(holds))
    return _with_rule(v, "near")


def decreasing(values: Sequence[float], scope: str = "") -> Verdict:
    """A claim that a sequence gets smaller: each value below the one before it."""
    ok = bool(np.all(np.diff(np.asarray(values, float)) < 0.0)) and len(values) > 1
    return _verdict("confirmed" if ok else "refuted", "decreasing", scope)


def worst(*verdicts: Verdict) -> Verdict:
    """A row with several checks shows the most severe one (the first of equal severity)."""
    return max(verdicts, key=lambda v: v.severity)


def _with_rule(v: Verdict, rule: str) -> Verdict:
    return Verdict(v.word, v.detail, rule, v.severity)


#: The rules, by the name a :class:`Verdict` records.
RULES = ("printed", "matches", "corrected", "measured", "share", "at_most", "over", "near",
         "decreasing")


def rules_note() -> str:
    """The paragraph under the table that states the rules, with their thresholds."""
    return (
        "Verdicts are computed from the numbers by the rules of `studies/report/verdicts.py`, "
        "never typed in. **agrees**: ours is within one unit of the seed's last printed digit "
        "(the seed rounds some numbers and truncates others), or within a relative "
        f"{RELATIVE_TOL:.0e} of the seed's formula. **corrected (reason)**: the seed's printed "
        "statement misses by more than that, and the erratum or the reason named makes it "
        "hold; **differs**: it misses and nothing named explains it. **measured**: the seed "
        "states no number, and ours agrees with a second, independent computation to a "
        f"relative {RELATIVE_TOL:.0e} (**inconsistent** if not). **confirmed** / "
        "**refuted**: a claim checked case by case against a threshold; \"(k of n)\" counts "
        "the cases where it holds. \"Negligible\" or \"infinitesimal\" means a nozzle "
        f"position error ≤ {POSITION_NEGLIGIBLE_MM:g} mm (±{SEED_REPEATABILITY_IN:g} in, the "
        "repeatability the seed calls common, ch. II) or a joint speed error ≤ "
        f"{SPEED_NEGLIGIBLE_RAD_S:g} rad/s ({1e3 * SPEED_NEGLIGIBLE_RAD_S:g} mm/s of nozzle "
        "speed per metre of lever arm); \"continuous\" a junction jump below "
        f"{CONTINUITY_TOL:.0e}; \"about X\" within ±{ABOUT_TOL:g} (as a fraction) of X; "
        "\"over X\" more than X; \"thinner outward\" every stratum thinner than the one inside "
        "it. A row with several checks shows the most severe.")


__all__ = [
    "ABOUT_TOL",
    "CONTINUITY_TOL",
    "POSITION_NEGLIGIBLE_MM",
    "RELATIVE_TOL",
    "RULES",
    "SEED_REPEATABILITY_IN",
    "SPEED_NEGLIGIBLE_RAD_S",
    "Verdict",
    "at_most",
    "corrected",
    "decreasing",
    "matches",
    "measured",
    "near",
    "over",
    "printed",
    "rules_note",
    "share",
    "unit",
    "worst",
]
