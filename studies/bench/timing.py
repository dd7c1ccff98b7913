"""The measuring method of every benchmark: interleaved rounds, medians, one row type.

The implementations of one comparison are run in interleaved rounds (A, B, A, B, …) so that a
noisy neighbour slows both alike; each figure is the median over rounds.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from statistics import median


@dataclass
class BenchRow:
    """One measured line of the benchmark table.

    Attributes:
        group: the comparison this row belongs to (rows of a group are compared).
        case: what is measured.
        implementation: who does it.
        value: the measurement.
        unit: its unit (``us/state``, ``s``, ``x real time``, ``iterations``…).
        ratio: value relative to the group's reference row (``None`` for the reference).
        note: anything a reader needs to interpret the row.
    """

    group: str
    case: str
    implementation: str
    value: float
    unit: str
    ratio: float | None = None
    note: str = ""


def interleaved(funcs: dict[str, Callable[[], object]], *, rounds: int = 7,
                min_time: float = 0.05) -> dict[str, float]:
    """Median wall time [s] of one call of each function, measured in interleaved rounds.

    Each round calls every function repeatedly for at least ``min_time`` seconds (the repeat
    count is fixed after a warm-up), in the same order.
    """
    reps = {}
    for name, f in funcs.items():
        f()
        t0 = time.perf_counter()
        f()
        dt = max(time.perf_counter() - t0, 1e-7)
        reps[name] = max(1, int(min_time / dt))
    samples: dict[str, list[float]] = {name: [] for name in funcs}
    for _ in range(rounds):
        for name, f in funcs.items():
            n = reps[name]
            t0 = time.perf_counter()
            for _ in range(n):
                f()
            samples[name].append((time.perf_counter() - t0) / n)
    return {name: median(v) for name, v in samples.items()}


def bound(f: Callable[..., object], args: tuple[object, ...]) -> Callable[[], object]:
    """``f`` with its arguments bound: a zero-argument callable for :func:`interleaved`."""
    return lambda: f(*args)
