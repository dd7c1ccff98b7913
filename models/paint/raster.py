"""Raster gun histories over a plate: the ideal raster and controlled imperfections of it.

The ideal raster is the seed's painting rule: straight passes along the plate's ``edge_u``,
the gun perpendicular to the plate at a constant standoff and speed, passes stacked along
``edge_v`` with a fixed overlap. Overlap is defined on the nominal pattern width
``W = 2R = 2·h·tan θ``: the pass spacing is ``d = (1 − overlap)·W`` (50 % overlap = passes
``R`` apart). The passes are centred on the plate, so the seed's 3 passes of a 30 cm
pattern at 50 % overlap put the outer passes on the edges of its 30 cm plate.

Each pass starts and ends ``run_out`` beyond the part (default ``R``, so the pattern just
touches the part when the trigger opens and closes). The trigger switches exactly at the
pass ends (repeated time stamps); between passes the gun moves to the next pass at the same
speed with the trigger closed.

Imperfections (all zero for the ideal raster), applied to the *executed* motion while the
pass spacing stays planned from the nominal standoff:

* ``standoff_offset`` and ``standoff_ripple`` [m]: ``h(s) = h + offset + ripple·sin(2π s/λ)``
  along each pass (``s`` = nozzle path length from the pass start);
* ``speed_offset`` and ``speed_ripple`` [-]: ``v(s) = v·(1 + offset)·(1 + ripple·sin(2π s/λ))``;
* ``arc_angle`` [rad]: an *arcing* stroke. The gun pivots about a point behind the nozzle
  (like a painter's arm) at the pass centre, reaching ±``arc_angle`` at the pass ends. The
  nozzle path keeps the parallel pass's length ``L`` and speed, so the pivot radius is
  ``r = L/(2·arc_angle)`` and the nozzle is at the standoff only at the pass centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory, concatenate
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.tolerances import MIN_TRANSIT_S
from spraybench.models.validate import GUN_SAMPLE_BYTES, sample_budget


@dataclass(frozen=True)
class RasterSpec:
    """A raster of straight (or arced) passes over a plate.

    Attributes:
        n_passes: number of passes, >= 1.
        overlap: pattern overlap between neighbouring passes, fraction of W in [0, 1).
        speed: nominal nozzle speed [m/s].
        standoff: planned standoff [m], or ``None`` for the gun's nominal standoff.
        run_out: nozzle travel beyond each part edge [m], or ``None`` for the pattern
            radius R at the planned standoff; negative values stop the stroke short of the
            edges (the pass must keep a positive length).
        step: sample spacing along the nozzle path [m] (the deposition resamples finer).
        serpentine: alternate the pass direction (else every pass runs along +edge_u).
        arc_angle: end angle of an arcing stroke [rad] in [0, π/2); 0 = parallel stroke.
        standoff_offset: constant standoff error [m].
        standoff_ripple: amplitude of a sinusoidal standoff error [m].
        speed_offset: constant relative speed error [-] (> −1).
        speed_ripple: amplitude of a sinusoidal relative speed error [-] in [0, 1).
        ripple_wavelength: wavelength of both ripples along the nozzle path [m].
    """

    n_passes: int = 3
    overlap: float = 0.5
    speed: float = 0.5
    standoff: float | None = None
    run_out: float | None = None
    step: float = 0.002
    serpentine: bool = True
    arc_angle: float = 0.0
    standoff_offset: float = 0.0
    standoff_ripple: float = 0.0
    speed_offset: float = 0.0
    speed_ripple: float = 0.0
    ripple_wavelength: float = 0.10

    def __post_init__(self) -> None:
        def bad(name: str, reason: str) -> InputError:
            return InputError(f"raster {name}", reason)

        if not isinstance(self.n_passes, int) or self.n_passes < 1:
            raise bad("n_passes", f"must be an integer >= 1, got {self.n_passes!r}")
        if not (math.isfinite(self.overlap) and 0.0 <= self.overlap < 1.0):
            raise bad("overlap", f"must lie in [0, 1) (fraction of the pattern width), got "
                      f"{self.overlap!r}")
        for name in ("speed", "step", "ripple_wavelength"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0.0):
                raise bad(name, f"must be a finite number > 0, got {val!r}")
        if self.standoff is not None and not (math.isfinite(self.standoff)
                                              and self.standoff > 0.0):
            raise bad("standoff", f"must be a finite number > 0 [m] (or None for the gun's), "
                      f"got {self.standoff!r}")
        if self.run_out is not None and not math.isfinite(self.run_out):
            raise bad("run_out", f"must be a finite number [m] (or None for R), got "
                      f"{self.run_out!r}")
        if not (math.isfinite(self.arc_angle) and 0.0 <= self.arc_angle < math.pi / 2):
            raise bad("arc_angle", f"must lie in [0°, 90°), got {math.degrees(self.arc_angle)}°")
        if not (math.isfinite(self.speed_offset) and self.speed_offset > -1.0):
            raise bad("speed_offset", f"must be > −1 (relative error), got {self.speed_offset}")
        if not (math.isfinite(self.speed_ripple) and 0.0 <= self.speed_ripple < 1.0):
            raise bad("speed_ripple", f"must lie in [0, 1), got {self.speed_ripple}")
        for name in ("standoff_offset", "standoff_ripple"):
            if not math.isfinite(getattr(self, name)):
                raise bad(name, "must be finite")
        if self.standoff_ripple < 0.0:
            raise bad("standoff_ripple", f"must be >= 0 (an amplitude), got "
                      f"{self.standoff_ripple}")


def pass_spacing(gun: SprayGun, spec: RasterSpec) -> float:
    """Planned pass spacing ``d = (1 − overlap)·W`` at the planned standoff [m]."""
    h = gun.standoff if spec.standoff is None else spec.standoff
    return (1.0 - spec.overlap) * 2.0 * h * math.tan(gun.half_angle)


def _pass(plate: RectangularPlate, gun: SprayGun, spec: RasterSpec, v: float,
          forward: bool, t0: float) -> GunHistory:
    h0 = gun.standoff if spec.standoff is None else spec.standoff
    run = h0 * math.tan(gun.half_angle) if spec.run_out is None else spec.run_out
    length = plate.size_u + 2.0 * run
    if length <= 0.0:
        raise InputError("raster run_out", f"{run} m leaves no pass on a {plate.size_u} m "
                         "plate; use run_out > −size_u/2")
    n = max(2, math.ceil(length / spec.step) + 1)
    s = np.linspace(0.0, length, n)
    phase = 2.0 * math.pi * s / spec.ripple_wavelength
    h = h0 + spec.standoff_offset + spec.standoff_ripple * np.sin(phase)
    if np.any(h <= 0.0):
        raise InputError("raster standoff", "the standoff error makes the nozzle touch the "
                         "plate; reduce the offset or ripple")
    speed = spec.speed * (1.0 + spec.speed_offset) * (1.0 + spec.speed_ripple * np.sin(phase))
    inv = 1.0 / speed
    t = t0 + np.concatenate(([0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s))))
    nrm = plate.normal
    e_dir = np.asarray(plate.edge_u, float) * (1.0 if forward else -1.0)
    u_start = -run if forward else plate.size_u + run
    if spec.arc_angle == 0.0:
        u = u_start + (s if forward else -s)
        base = plate.point(u, np.full(n, v))
        pos = base + h[:, None] * nrm
        axes = np.broadcast_to(-nrm, pos.shape)
    else:
        r = length / (2.0 * spec.arc_angle)
        phi = -spec.arc_angle + s / r
        pivot = plate.point(plate.size_u / 2.0, v) + (h0 + r) * nrm
        axes = np.sin(phi)[:, None] * e_dir - np.cos(phi)[:, None] * nrm
        pos = pivot + r * axes + (h - h0)[:, None] * nrm
    e1 = np.broadcast_to(np.asarray(plate.edge_v, float), pos.shape)
    return GunHistory(times=t, nozzle_positions=pos, axes=axes, pattern_axes=e1)


def _transit(a: GunHistory, b: GunHistory, speed: float, step: float) -> GunHistory:
    """Trigger-off move from the end of ``a`` to the start of ``b`` (b's times shifted)."""
    p0, p1 = a.nozzle_positions[-1], b.nozzle_positions[0]
    dist = float(np.linalg.norm(p1 - p0))
    n = max(2, math.ceil(dist / step) + 1)
    f = np.linspace(0.0, 1.0, n)
    t_end = float(a.times[-1])
    times = t_end + f * max(dist / speed, MIN_TRANSIT_S)
    pos = (1.0 - f)[:, None] * p0 + f[:, None] * p1
    a0, a1 = a.axes[-1], b.axes[0]
    axes = (1.0 - f)[:, None] * a0 + f[:, None] * a1
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    e1 = np.broadcast_to(np.asarray(a.pattern_axes)[-1], pos.shape)
    e1 = e1 - np.einsum("ij,ij->i", e1, axes)[:, None] * axes
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    return GunHistory(times=times, nozzle_positions=pos, axes=axes, pattern_axes=e1,
                      trigger=np.zeros(n))


def raster_history(plate: RectangularPlate, gun: SprayGun, spec: RasterSpec | None = None
                   ) -> GunHistory:
    """The gun history of a raster over a plate (see the module docstring).

    Args:
        plate: the plate; passes run along ``edge_u``, stacked along ``edge_v``.
        gun: the gun (its half-angle and standoff set the pattern width W).
        spec: the raster; default :class:`RasterSpec` (the seed's 3 passes, 50 %, 0.5 m/s).

    Returns:
        The history, trigger on along the passes and off between them.
    """
    spec = RasterSpec() if spec is None else spec
    # samples of the history: each pass and its turnaround, at most the plate's length plus
    # the run-outs and the pass spacing, at one sample per spec.step of travel
    pass_length = plate.size_u + 2.0 * abs(spec.run_out or 0.0) + 2.0 * gun.width
    sample_budget(spec.n_passes * (pass_length / spec.step + 2.0), "n_passes",
                  per_sample_bytes=GUN_SAMPLE_BYTES, what="gun-history samples",
                  hint="use fewer passes or a coarser step")
    d = pass_spacing(gun, spec)
    centres = plate.size_v / 2.0 + (np.arange(spec.n_passes) - (spec.n_passes - 1) / 2.0) * d
    pieces: list[GunHistory] = []
    t = 0.0
    for k, v in enumerate(centres):
        forward = (k % 2 == 0) or not spec.serpentine
        piece = _pass(plate, gun, spec, float(v), forward, t)
        if pieces:
            move = _transit(pieces[-1], piece, spec.speed, spec.step)
            pieces.append(move)
            shift = float(move.times[-1] - piece.times[0])
            piece = GunHistory(times=piece.times + shift, nozzle_positions=piece.nozzle_positions,
                               axes=piece.axes, pattern_axes=piece.pattern_axes)
        pieces.append(piece)
        t = float(piece.times[-1])
    return concatenate(pieces)


def ideal_raster(plate: RectangularPlate, gun: SprayGun, *, n_passes: int = 3,
                 overlap: float = 0.5, speed: float = 0.5, standoff: float | None = None,
                 run_out: float | None = None) -> GunHistory:
    """The ideal raster: straight passes, perpendicular gun, constant standoff and speed.

    Args:
        plate: the plate.
        gun: the gun.
        n_passes: number of passes.
        overlap: overlap fraction of the pattern width W (pass spacing ``(1 − overlap)·W``).
        speed: nozzle speed [m/s].
        standoff: standoff [m] (default the gun's).
        run_out: nozzle travel beyond each part edge [m] (default R).

    Returns:
        The gun history.
    """
    return raster_history(plate, gun, RasterSpec(n_passes=n_passes, overlap=overlap,
                                                 speed=speed, standoff=standoff,
                                                 run_out=run_out))
