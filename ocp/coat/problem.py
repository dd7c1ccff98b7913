"""The coat-optimal OCP as data: its options and its phases.

The motion is a ramp-up from rest (gun off), then ``n`` painting passes joined by ``n − 1``
turnarounds (gun off), each phase a block of intervals of free duration. The formulation, row
by row, is in :mod:`ocp.coat.nlp`; ``docs/coat-optimal.md`` derives it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.smooth import DEFAULT_SOFTNESS
from spraybench.models.validate import open_interval, positive

#: The Hessians of :attr:`CoatConfig.hessian`: IPOPT's limited-memory quasi-Newton, or the
#: lifted film with an exact Hessian but for the film rows' own curvature.
LIMITED_MEMORY, GAUSS_NEWTON = "limited-memory", "gauss-newton"
#: Phase kinds, in the order they occur.
RAMP, PAINT, TURN = "ramp", "paint", "turn"


@dataclass(frozen=True)
class CoatConfig:
    """Options of the coat-optimal OCP (frozen; defaults are the CLI's).

    Attributes:
        target_um: target film thickness [µm], or ``None`` for the mean film of the start
            (the best constant-speed raster).
        overspray_weight: weight of the overspray fraction (paint not on the part over paint
            emitted) in the objective [-].
        effort_weight: weight of the actuator effort ∫(τᵀτ + q̈ᵀq̈) dt relative to the
            start's [-].
        softness: width ε of the soft spray-cone edge (:mod:`models.paint.smooth`) [-].
        film_step_u_m: spacing of the film's sample points along the passes [m].
        film_points_per_pass: film sample points across the passes per pass spacing [-].
        substeps: film samples per interval of a painting phase (time quadrature).
        pass_step_s: target interval length on the passes [s].
        ramp_intervals: intervals of the ramp-up.
        turn_intervals: intervals of a turnaround.
        standoff_tol_m: half-width of the standoff band while painting [m].
        axis_tol_deg: largest angle between the gun axis and the surface normal while
            painting [deg].
        line_tol_m: half-width of the band about its pass line the nozzle stays in [m].
        speed_min: least nozzle speed along a pass [m/s] (the pass runs one way).
        speed_max: largest nozzle speed along a pass [m/s].
        run_out_max_m: largest travel beyond a part edge while painting [m], or ``None``
            for the pattern radius plus 5 cm.
        cycle_factor: cycle-time bound as a multiple of the start's cycle time [-].
        torque_margin: where the robot file gives no torque limit, the limit is this
            multiple of the start's peak |τ| per joint [-].
        n_passes: number of passes, or ``None``: the best constant-speed raster's, or
            twice as many if its best constant-speed raster (spacing capped) lays a smaller
            CV (more passes at constant speed rarely help much; with a speed per pass the
            extra passes can even out the edges).
        max_iter: IPOPT iteration limit.
        tol: IPOPT tolerance.
        hessian: :data:`LIMITED_MEMORY` (the film in the objective, IPOPT's L-BFGS) or
            :data:`GAUSS_NEWTON` (the film lifted into P variables with P rows, their
            Jacobian by the chain rule, the Hessian exact but for the film rows' curvature;
            ``docs/coat-optimal.md`` compares them).
    """

    target_um: float | None = None
    overspray_weight: float = 0.0
    effort_weight: float = 1e-5
    softness: float = DEFAULT_SOFTNESS
    film_step_u_m: float = 0.025
    film_points_per_pass: int = 3
    substeps: int = 3
    pass_step_s: float = 0.075
    ramp_intervals: int = 6
    turn_intervals: int = 6
    standoff_tol_m: float = 0.005
    axis_tol_deg: float = 3.0
    line_tol_m: float = 0.003
    speed_min: float = 0.1
    speed_max: float = 1.5
    run_out_max_m: float | None = None
    cycle_factor: float = 1.25
    torque_margin: float = 1.25
    n_passes: int | None = None
    max_iter: int = 100
    tol: float = 1e-6
    hessian: str = LIMITED_MEMORY

    def __post_init__(self) -> None:
        w = "coat optimize"
        if self.hessian not in (LIMITED_MEMORY, GAUSS_NEWTON):
            raise InputError(f"{w}: hessian", f"must be {LIMITED_MEMORY!r} or "
                             f"{GAUSS_NEWTON!r}, got {self.hessian!r}")
        if self.target_um is not None:
            positive(self.target_um, f"{w}: target_um", unit="µm")
        positive(self.overspray_weight, f"{w}: overspray_weight", allow_zero=True)
        positive(self.effort_weight, f"{w}: effort_weight", allow_zero=True)
        positive(self.softness, f"{w}: softness")
        positive(self.film_step_u_m, f"{w}: film_step_u_m", unit="m")
        for name in ("standoff_tol_m", "line_tol_m", "speed_min", "pass_step_s", "tol"):
            positive(getattr(self, name), f"{w}: {name}")
        open_interval(self.axis_tol_deg, f"{w}: axis_tol_deg", 0.0, 90.0, unit="deg")
        if not self.speed_max > self.speed_min:
            raise InputError(f"{w}: speed_max", f"must exceed speed_min ({self.speed_min} m/s)")
        for name in ("substeps", "ramp_intervals", "turn_intervals", "max_iter",
                     "film_points_per_pass"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(f"{w}: {name}", f"must be an integer >= 1, got {v!r}")
        if self.n_passes is not None and not (isinstance(self.n_passes, int)
                                              and 1 <= self.n_passes <= 12):
            raise InputError(f"{w}: n_passes", f"must be an integer in 1..12, got "
                             f"{self.n_passes!r}")
        for name in ("cycle_factor", "torque_margin"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 1.0):
                raise InputError(f"{w}: {name}", f"must be >= 1, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class CoatPhase:
    """One phase of the motion.

    Attributes:
        kind: ``"ramp"``, ``"paint"`` or ``"turn"``.
        intervals: its intervals.
        guess_s: the start's duration [s].
        bounds_s: (min, max) of its free duration [s].
        pass_index: the pass it paints (-1 if none).
    """

    kind: str
    intervals: int
    guess_s: float
    bounds_s: tuple[float, float]
    pass_index: int = -1


def coat_phases(config: CoatConfig, ramp_s: float, pass_s: np.ndarray, turn_s: np.ndarray
                ) -> tuple[CoatPhase, ...]:
    """The phases: ramp-up, then passes joined by turnarounds, durations from the start.

    Args:
        config: the options (interval counts).
        ramp_s: the start's ramp-up [s].
        pass_s: the start's pass durations (n,) [s].
        turn_s: the start's turnarounds (n − 1,) [s].
    """
    phases = [CoatPhase(RAMP, config.ramp_intervals, ramp_s, (0.3 * ramp_s, 3.0 * ramp_s))]
    for k, T in enumerate(pass_s):
        if k:
            g = float(turn_s[k - 1])
            phases.append(CoatPhase(TURN, config.turn_intervals, g, (0.3 * g, 3.0 * g)))
        n = max(4, math.ceil(float(T) / config.pass_step_s))
        phases.append(CoatPhase(PAINT, n, float(T), (0.25 * float(T), 4.0 * float(T)), k))
    return tuple(phases)


def interval_phase(phases: tuple[CoatPhase, ...]) -> np.ndarray:
    """The phase index of every interval (N,)."""
    return np.concatenate([np.full(p.intervals, i) for i, p in enumerate(phases)]).astype(int)


def interval_lengths(phases: tuple[CoatPhase, ...], D: np.ndarray) -> np.ndarray:
    """Every interval's length (N,) [s]: each phase's duration ``D`` split evenly."""
    return np.concatenate([np.full(p.intervals, d / p.intervals)
                           for p, d in zip(phases, D, strict=True)])


__all__ = ["GAUSS_NEWTON", "LIMITED_MEMORY", "PAINT", "RAMP", "TURN", "CoatConfig", "CoatPhase",
           "coat_phases", "interval_lengths", "interval_phase"]
