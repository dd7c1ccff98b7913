"""The phases of a painting OCP (problem 2): ramp-up, painting segments, turnarounds.

A painting motion is a sequence of phases, each a block of consecutive intervals of one
transcription:

- ``ramp``: from rest to the start of the first painting segment, free motion (gun off), of
  free duration (a state of the OCP) or a chosen one;
- ``paint``: the spray spot on a smooth segment of the path at the constant speed S, so its
  duration is the segment's length over S;
- ``turn``: between two painting segments of a raster (the plate's connecting strokes at the
  short edges, gun off), free motion of free or chosen duration.

A smooth path (:class:`models.paths.geometry.paint_path.CurvePath`) is ``ramp`` + one ``paint``
phase over its whole length. A raster (:class:`models.paths.geometry.polyline.PolylinePath`) has
corners where a constant-speed spot would need an infinite acceleration: its even segments (the
passes) are ``paint`` phases, its odd segments (the connecting strokes) become free ``turn`` phases,
so constant speed is required exactly where the gun sprays (the coating's trigger is on the passes
only, :mod:`studies.coating.executed`) and the turnarounds are the optimiser's (they may overshoot
the plate's edge: a run-out with the gun off). A raster with curved passes
(:class:`models.paths.geometry.curved_raster.CurvedRaster`, a curved part's or a knot file's)
has the same segments and phases.

Every phase also says how the path progress u (the curve parameter; the arc length for a
polyline) moves: on a ``paint`` phase u̇ = S/(ds/du); on a free phase u moves linearly in the
phase's normalised time by the length of the skipped stroke (zero on the ramp-up).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.tolerances import COUNT_SLACK
from spraybench.models.validate import OCP_INTERVAL_BYTES, sample_budget

PhaseKind = Literal["ramp", "paint", "turn"]


@dataclass(frozen=True)
class Phase:
    """One phase of a painting motion.

    Attributes:
        kind: ``"ramp"``, ``"paint"`` or ``"turn"``.
        intervals: intervals of the phase.
        duration_s: its fixed duration [s], or ``None`` if the duration is free (then
            ``guess_s`` starts it and ``bounds_s`` bounds it).
        guess_s: initial guess of the duration [s] (equals ``duration_s`` when fixed).
        bounds_s: (min, max) of a free duration [s].
        u_start: path progress at the phase's start.
        u_end: path progress at its end.
        s_start: arc length at the start [m].
        s_end: arc length at the end [m].
        segment: for a polyline's painting phase, the index of its segment (else -1).
    """

    kind: PhaseKind
    intervals: int
    duration_s: float | None
    guess_s: float
    bounds_s: tuple[float, float]
    u_start: float
    u_end: float
    s_start: float
    s_end: float
    segment: int = -1

    @property
    def free(self) -> bool:
        """True if the duration is a decision variable."""
        return self.duration_s is None

    @property
    def painting(self) -> bool:
        """True on a constant-speed painting segment."""
        return self.kind == "paint"

    @property
    def length_m(self) -> float:
        """Arc length covered (0 on the ramp-up) [m]."""
        return self.s_end - self.s_start


@dataclass(frozen=True)
class PhaseOptions:
    """How a path is cut into phases.

    Attributes:
        step_s: target interval length on the painting phases [s].
        ramp_intervals: intervals of the ramp-up.
        turn_intervals: intervals of a turnaround.
        ramp_up_s: the ramp-up's duration [s], or ``None`` for a free one (default).
        ramp_guess_s: initial guess of a free ramp-up [s] (≈ 6 × the law's 50 ms time-to-go,
            the closed loop's settling).
        ramp_bounds_s: bounds of a free ramp-up [s].
        turn_s: the turnarounds' duration [s], or ``None`` for free ones (default); a free
            turnaround starts from the taught time, its stroke length over S.
        turn_bounds_s: bounds of a free turnaround [s].
        min_intervals: fewest intervals of a painting phase.
    """

    step_s: float = 0.05
    ramp_intervals: int = 8
    turn_intervals: int = 8
    ramp_up_s: float | None = None
    ramp_guess_s: float = 0.3
    ramp_bounds_s: tuple[float, float] = (0.05, 2.0)
    turn_s: float | None = None
    turn_bounds_s: tuple[float, float] = (0.05, 2.0)
    min_intervals: int = 4

    def __post_init__(self) -> None:
        if not (math.isfinite(self.step_s) and self.step_s > 0):
            raise InputError("PhaseOptions.step_s", f"must be > 0 [s], got {self.step_s!r}")
        for name in ("ramp_intervals", "turn_intervals", "min_intervals"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(f"PhaseOptions.{name}", f"must be an integer >= 1, got {v!r}")
        for name in ("ramp_bounds_s", "turn_bounds_s"):
            lo, hi = getattr(self, name)
            if not (0 < lo < hi < math.inf):
                raise InputError(f"PhaseOptions.{name}", f"need 0 < min < max [s], got "
                                 f"{(lo, hi)!r}")
        for name, _bounds in (("ramp_up_s", self.ramp_bounds_s), ("turn_s", self.turn_bounds_s)):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"PhaseOptions.{name}", f"must be None (free) or > 0 [s], got "
                                 f"{v!r}")
        lo, hi = self.ramp_bounds_s
        if not lo <= self.ramp_guess_s <= hi:
            raise InputError("PhaseOptions.ramp_guess_s", f"must lie in the bounds [{lo:g}, "
                             f"{hi:g}] s, got {self.ramp_guess_s!r}")


def _paint_intervals(duration: float, options: PhaseOptions) -> int:
    sample_budget(duration / options.step_s, "step_s", per_sample_bytes=OCP_INTERVAL_BYTES,
                  what="OCP intervals", hint="raise the step")
    return max(options.min_intervals, math.ceil(duration / options.step_s - COUNT_SLACK))


def _free_phase(kind: PhaseKind, intervals: int, fixed: float | None, guess: float,
                bounds: tuple[float, float], u0: float, u1: float, s0: float, s1: float
                ) -> Phase:
    if fixed is None:
        g = min(max(guess, bounds[0]), bounds[1])
        return Phase(kind, intervals, None, g, bounds, u0, u1, s0, s1)
    return Phase(kind, intervals, float(fixed), float(fixed), (float(fixed), float(fixed)),
                 u0, u1, s0, s1)


def path_phases(path: PaintPath, speed: float, options: PhaseOptions = PhaseOptions(), *,
                ramp_up: bool = True) -> tuple[Phase, ...]:
    """The phases of a painting motion along ``path`` at spot speed ``speed``.

    Args:
        path: a smooth curve path or a raster polyline.
        speed: spot speed S on the painting segments [m/s].
        options: interval counts and durations.
        ramp_up: start with a ramp-up from rest (else the motion starts on the path at speed).

    Returns:
        The phases, in order.

    Raises:
        InputError: a non-positive speed or an unsupported path.
    """
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise InputError("painting speed", f"must be a finite S > 0 [m/s], got {speed!r}")
    if isinstance(path, CurvePath):
        u0, u1 = path.curve.u_min, path.curve.u_max
        segments = [(0.0, path.length, u0, u1, -1)]
        gaps: list[tuple[float, float]] = []
    elif isinstance(path, PolylinePath):
        sv = path.vertex_arc_lengths
        n_seg = len(sv) - 1
        if n_seg % 2 == 0:
            raise InputError(f"path {path.name!r}", "a raster needs an odd number of segments "
                             "(passes joined by connecting strokes)")
        segments = [(sv[k], sv[k + 1], sv[k], sv[k + 1], k) for k in range(0, n_seg, 2)]
        gaps = [(sv[k], sv[k + 1]) for k in range(1, n_seg, 2)]
    else:
        raise InputError(f"path {path.name!r}", "painting OCPs support curve paths and raster "
                         "polylines")
    phases: list[Phase] = []
    if ramp_up:
        u_first, s_first = segments[0][2], segments[0][0]
        phases.append(_free_phase("ramp", options.ramp_intervals, options.ramp_up_s,
                                  options.ramp_guess_s, options.ramp_bounds_s, u_first,
                                  u_first, s_first, s_first))
    for i, (s0, s1, ua, ub, seg) in enumerate(segments):
        if i > 0:
            g0, g1 = gaps[i - 1]
            phases.append(_free_phase("turn", options.turn_intervals, options.turn_s,
                                      (g1 - g0) / speed, options.turn_bounds_s, g0, g1, g0, g1))
        T = (s1 - s0) / speed
        phases.append(Phase("paint", _paint_intervals(T, options), T, T, (T, T), ua, ub, s0,
                            s1, seg))
    return tuple(phases)


def phase_of_intervals(phases: Sequence[Phase]) -> np.ndarray:
    """The phase index of every interval, (N,)."""
    return np.concatenate([np.full(p.intervals, i) for i, p in enumerate(phases)])


def phase_starts(phases: Sequence[Phase]) -> np.ndarray:
    """The first node of every phase, and the last node N: (len(phases) + 1,)."""
    return np.concatenate([[0], np.cumsum([p.intervals for p in phases])]).astype(int)


def painting_nodes(phases: Sequence[Phase]) -> frozenset[int]:
    """The nodes on a painting segment (both ends of every painting phase included)."""
    starts = phase_starts(phases)
    nodes: set[int] = set()
    for i, p in enumerate(phases):
        if p.painting:
            nodes.update(range(int(starts[i]), int(starts[i + 1]) + 1))
    return frozenset(nodes)


def segment_entry_nodes(phases: Sequence[Phase]) -> frozenset[int]:
    """The first node of every painting phase."""
    starts = phase_starts(phases)
    return frozenset(int(starts[i]) for i, p in enumerate(phases) if p.painting)


def segment_exit_nodes(phases: Sequence[Phase]) -> frozenset[int]:
    """The last node of every painting phase."""
    starts = phase_starts(phases)
    return frozenset(int(starts[i + 1]) for i, p in enumerate(phases) if p.painting)


def free_phases(phases: Sequence[Phase]) -> tuple[int, ...]:
    """Indices of the phases whose duration is free."""
    return tuple(i for i, p in enumerate(phases) if p.free)


__all__ = ["Phase", "PhaseKind", "PhaseOptions", "free_phases", "painting_nodes",
           "path_phases", "phase_of_intervals", "phase_starts", "segment_entry_nodes",
           "segment_exit_nodes"]
