"""The rows of a transcribed NLP, named: constraint blocks, their violations and active bounds.

Every row of a transcription is recorded in a :class:`ConstraintBlock` (family, labels, stage,
time, bounds, scale), so the largest violation at any point — a solution, a failed iterate,
the law's trajectory — can be named (:func:`violations`) and a failure message can say which
limits are active (:func:`binding_rows`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from spraybench.ocp.nlp.solution import NO_VIOLATION, Violation


@dataclass(frozen=True)
class ConstraintBlock:
    """Rows lower ≤ g ≤ upper of one constraint at one stage.

    Attributes:
        name: family (``"dynamics"``, ``"initial state"``, ``"torque limit"``…).
        stage: node or interval index k.
        time: t_k [s].
        labels: one per row.
        units: one per row.
        lower: lower bounds (rows,).
        upper: upper bounds (rows,).
        scale: row scales (rows,).
        start: first row in :attr:`TranscribedOCP.g`.
    """

    name: str
    stage: int
    time: float
    labels: tuple[str, ...]
    units: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    scale: np.ndarray
    start: int

    @property
    def stop(self) -> int:
        """One past the last row."""
        return self.start + len(self.labels)


def violations(blocks: Sequence[ConstraintBlock], g: np.ndarray
               ) -> tuple[Violation, dict[str, Violation]]:
    """The largest violation of rows ``g`` overall (relative to row scales) and per family."""
    worst: dict[str, Violation] = {}
    best_overall = NO_VIOLATION
    for b in blocks:
        vals = g[b.start:b.stop]
        amount = np.maximum(np.maximum(b.lower - vals, vals - b.upper), 0.0)
        amount = np.where(np.isnan(vals), np.inf, amount)
        rel = amount / b.scale
        i = int(np.argmax(rel))
        v = Violation(b.name, b.labels[i], b.stage, b.time, float(amount[i]), b.units[i],
                      float(rel[i]))
        cur = worst.get(b.name)
        if cur is None or v.relative > cur.relative:
            worst[b.name] = v
        if v.relative > best_overall.relative:
            best_overall = v
    return best_overall, worst


def binding_rows(blocks: Sequence[ConstraintBlock], g: np.ndarray, rtol: float = 1e-6,
                 top: int = 3) -> str:
    """The inequality rows most often at a bound, for failure messages.

    Returns up to ``top`` entries like ``torque limit (joint 1) at 20/21 stages``.
    """
    count: dict[tuple[str, str], int] = {}
    total: dict[tuple[str, str], int] = {}
    for b in blocks:
        if np.array_equal(b.lower, b.upper):
            continue
        vals = g[b.start:b.stop]
        near = (np.abs(vals - b.upper) <= rtol * b.scale) | (
            np.abs(vals - b.lower) <= rtol * b.scale)
        for lab, hit in zip(b.labels, near, strict=True):
            key = (b.name, lab)
            total[key] = total.get(key, 0) + 1
            count[key] = count.get(key, 0) + int(hit)
    ranked = sorted((c, key) for key, c in count.items() if c > 0)[::-1][:top]
    return ", ".join(f"{name} ({lab}) at {c}/{total[(name, lab)]} stages"
                     for c, (name, lab) in ranked)


__all__ = ["ConstraintBlock", "binding_rows", "violations"]
