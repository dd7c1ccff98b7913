"""Coating a part: thickness map, film statistics and the paint budget of a gun history.

Paint budget (all volumes of dry film [m³]):

* ``emitted`` = flow rate × ∫ trigger dt;
* ``on_part`` = Σ T_i·w_i over the part samples (surface quadrature);
* ``on_margin`` = the same over the margin samples;
* ``overspray`` = ``emitted − on_part``: everything that does not end up on the part,
  whether it lands on the surrounding surface (the margin), further away or nowhere;
* ``transfer_efficiency`` = ``on_part / emitted``, a geometric capture proxy (every ray that
  meets the part sticks: no bounce, no electrostatic wrap, no air-flow losses).

For a plate the budget is *closed independently*: the rays of the pattern quadrature are
followed to the plate's plane (:func:`models.paint.deposition.plane_capture_fractions`), which
gives the paint that misses the sampled region (``beyond``) without the surface quadrature.
``mass_balance_residual = (on_part + on_margin + beyond − emitted)/emitted`` then compares
two discretisations of the same integral; it converges to zero as the grid and the ray
quadrature are refined.

Film statistics are reported over the whole part and over the *interior* (the part minus
the edge band of :class:`models.parts.plate.RectangularPlate`), because the edges are where a
raster's defects concentrate: strokes that stop at the part ends half-coat them, and outer
passes that are not centred on the part's edges leave them thin (at 50 % overlap with
passes centred on the edges, as in the seed's plate, a β = 1.5 pattern happens to coat the
edge line exactly like a pass centre). All statistics are area-weighted.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.paint.deposition import (
    CHUNK_POSES,
    Progress,
    Visibility,
    default_max_step,
    emitted_volume,
    film_thickness,
    plane_capture_fractions,
)
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.parts.surface import SurfaceSamples

#: Gauss nodes of the plate's ray budget (see :func:`models.paint.rays.pattern_fraction`).
RAY_NODES = 24


@dataclass(frozen=True)
class FilmStats:
    """Area-weighted statistics of the film over a region.

    Attributes:
        mean: mean thickness [m].
        std: standard deviation [m].
        cv: coefficient of variation std/mean [-] (``nan`` for an unpainted region).
        min: minimum thickness [m].
        max: maximum thickness [m].
        area: region area [m²].
    """

    mean: float
    std: float
    cv: float
    min: float
    max: float
    area: float


def film_stats(thickness: np.ndarray, weights: np.ndarray, mask: np.ndarray) -> FilmStats:
    """Area-weighted film statistics over the masked samples.

    Args:
        thickness: thickness per sample (N,) [m].
        weights: area per sample (N,) [m²].
        mask: which samples form the region (N,).

    Returns:
        The statistics.

    Raises:
        InputError: the region is empty.
    """
    t = np.asarray(thickness, float)[mask]
    w = np.asarray(weights, float)[mask]
    area = float(w.sum())
    if len(t) == 0 or area <= 0.0:
        raise InputError("film statistics", "the region has no samples; reduce the edge band")
    mean = float(t @ w / area)
    std = float(math.sqrt(max(float(((t - mean) ** 2) @ w) / area, 0.0)))
    cv = std / mean if mean > 0.0 else float("nan")
    return FilmStats(mean=mean, std=std, cv=cv, min=float(t.min()), max=float(t.max()),
                     area=area)


def covered_fraction(thickness: np.ndarray, weights: np.ndarray, mask: np.ndarray, *,
                     threshold: float = 0.0) -> float:
    """Fraction of the masked area whose film is thicker than ``threshold`` [-].

    Args:
        thickness: thickness per sample (N,) [m].
        weights: area per sample (N,) [m²].
        mask: which samples form the region (N,).
        threshold: the least film that counts [m] (0: any film).

    Returns:
        Covered area over the region's area.
    """
    t = np.asarray(thickness, float)[mask]
    w = np.asarray(weights, float)[mask]
    area = float(w.sum())
    if area <= 0.0:
        raise InputError("film coverage", "the region has no area")
    return float(w[t > threshold].sum() / area)


@dataclass(frozen=True)
class PaintBudget:
    """Where the emitted paint went [m³] (see the module docstring).

    Attributes:
        emitted: volume the gun emitted.
        on_part: volume deposited on the part.
        on_margin: volume deposited on the sampled margin.
        beyond: volume whose rays miss the sampled region (from the ray budget), or
            ``None`` when no independent account exists (non-planar surfaces).
    """

    emitted: float
    on_part: float
    on_margin: float
    beyond: float | None = None

    @property
    def overspray(self) -> float:
        """Paint not on the part, ``emitted − on_part`` [m³]."""
        return self.emitted - self.on_part

    @property
    def overspray_fraction(self) -> float:
        """Overspray over emitted [-]."""
        return self.overspray / self.emitted if self.emitted > 0 else float("nan")

    @property
    def transfer_efficiency(self) -> float:
        """Fraction of the emitted paint deposited on the part [-]."""
        return self.on_part / self.emitted if self.emitted > 0 else float("nan")

    @property
    def mass_balance_residual(self) -> float | None:
        """``(on_part + on_margin + beyond − emitted)/emitted`` [-], or ``None``."""
        if self.beyond is None or self.emitted <= 0:
            return None
        return (self.on_part + self.on_margin + self.beyond - self.emitted) / self.emitted


@dataclass(frozen=True)
class CoatingMetrics:
    """Film statistics and paint budget of one coating run.

    Attributes:
        part: statistics over the whole part.
        interior: statistics over the part minus its edge band.
        budget: the paint budget.
    """

    part: FilmStats
    interior: FilmStats
    budget: PaintBudget

    @property
    def overspray_fraction(self) -> float:
        """Paint not on the part over emitted [-]."""
        return self.budget.overspray_fraction

    @property
    def transfer_efficiency(self) -> float:
        """Paint on the part over emitted [-]."""
        return self.budget.transfer_efficiency

    def as_dict(self) -> dict[str, Any]:
        """Flat report dictionary: thicknesses in µm, volumes in mL, fractions as is."""
        um = 1e6
        out: dict[str, Any] = {}
        for name, s in (("", self.part), ("interior_", self.interior)):
            out[f"{name}thickness_mean_um"] = s.mean * um
            out[f"{name}thickness_std_um"] = s.std * um
            out[f"{name}thickness_cv"] = s.cv
            out[f"{name}thickness_min_um"] = s.min * um
            out[f"{name}thickness_max_um"] = s.max * um
        b = self.budget
        out.update({
            "part_area_m2": self.part.area,
            "interior_area_m2": self.interior.area,
            "emitted_ml": b.emitted * 1e6,
            "deposited_on_part_ml": b.on_part * 1e6,
            "deposited_on_margin_ml": b.on_margin * 1e6,
            "beyond_margin_ml": None if b.beyond is None else b.beyond * 1e6,
            "overspray_fraction": b.overspray_fraction,
            "transfer_efficiency": b.transfer_efficiency,
            "mass_balance_residual": b.mass_balance_residual,
        })
        return out


@dataclass(frozen=True, eq=False)
class CoatingResult:
    """A thickness map with its metrics.

    Attributes:
        surface: the sampled surface.
        thickness: film thickness per sample (N,) [m].
        metrics: statistics and paint budget.
        history: the (resampled) gun history that was integrated.
        wall_s: wall-clock time of the integration [s] (not deterministic).
    """

    surface: SurfaceSamples
    thickness: np.ndarray
    metrics: CoatingMetrics
    history: GunHistory
    wall_s: float

    def grid(self) -> np.ndarray:
        """Thickness as a ``(n_v, n_u)`` grid [m] (plates and parametric surfaces)."""
        if self.surface.grid_shape is None:
            raise InputError("coating result", "the surface is not a grid (use the samples)")
        return self.thickness.reshape(self.surface.grid_shape)

    def profile_along_u(self, *, interior: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Film averaged across ``v`` over the part, as a function of ``u`` (grids only).

        For a raster along ``u`` this separates along-stroke variation (speed, standoff and
        arcing errors) from the cross-stroke ripple of the pass overlap.

        Args:
            interior: average over the interior rows and columns only.

        Returns:
            ``(u, T)``: column coordinates [m] and mean thickness per column [m].
        """
        grid = self.grid()
        coords = self.surface.coords
        if coords is None:
            raise InputError("coating result", "the surface has no in-surface coordinates")
        mask = (self.surface.interior if interior else self.surface.on_part).reshape(grid.shape)
        cols = mask.any(axis=0)
        u = coords[:, 0].reshape(grid.shape)[0, cols]
        m = mask[:, cols]
        t = (grid[:, cols] * m).sum(axis=0) / m.sum(axis=0)
        return u, t


def coating_metrics(thickness: np.ndarray, surface: SurfaceSamples, emitted: float,
                    beyond: float | None = None) -> CoatingMetrics:
    """Statistics and paint budget of a thickness map.

    Args:
        thickness: film thickness per sample (N,) [m].
        surface: the sampled surface.
        emitted: emitted paint volume [m³].
        beyond: paint volume that missed the sampled region [m³], if known independently.

    Returns:
        The metrics.
    """
    w = surface.weights
    vol = np.asarray(thickness, float) * w
    budget = PaintBudget(emitted=float(emitted), on_part=float(vol[surface.on_part].sum()),
                         on_margin=float(vol[~surface.on_part].sum()), beyond=beyond)
    return CoatingMetrics(part=film_stats(thickness, w, surface.on_part),
                          interior=film_stats(thickness, w, surface.interior), budget=budget)


def _prepare(history: GunHistory, gun: SprayGun, max_step: float | None) -> GunHistory:
    step = default_max_step(gun) if max_step is None else max_step
    return history.resampled(step, reach=gun.standoff)


def coat_surface(history: GunHistory, surface: SurfaceSamples, gun: SprayGun, *,
                 max_step: float | None = None, visible: Visibility | None = None,
                 occlusion_step: float | None = None, chunk_cone: bool = False,
                 progress: Progress | None = None) -> CoatingResult:
    """Coat any sampled surface with a gun history.

    Args:
        history: gun poses over time, in the surface's frame.
        surface: the sampled surface.
        gun: the gun.
        max_step: largest footprint motion per time sample [m] (history is resampled);
            default :func:`models.paint.deposition.default_max_step`.
        visible: occlusion test (:func:`models.paint.deposition.film_thickness`), or ``None``.
        occlusion_step: footprint motion between two occlusion tests [m] (sets the poses per
            chunk); default: the chunks of :data:`models.paint.deposition.CHUNK_POSES` poses.
        chunk_cone: cull per chunk with one bounding cone
            (:func:`models.paint.deposition.film_thickness`).
        progress: called with ``(poses done, poses)`` after every chunk.

    Returns:
        The thickness map and metrics (no independent ray budget: ``beyond`` is ``None``).
    """
    t0 = time.perf_counter()
    hist = _prepare(history, gun, max_step)
    chunk = CHUNK_POSES
    if occlusion_step is not None:
        step = hist.max_step(gun.standoff)
        chunk = max(1, min(CHUNK_POSES, math.floor(occlusion_step / step) if step > 0 else
                           CHUNK_POSES))
    thick = film_thickness(hist, surface, gun, visible=visible, chunk_poses=chunk,
                           chunk_cone=chunk_cone, progress=progress)
    metrics = coating_metrics(thick, surface, emitted_volume(hist, gun))
    return CoatingResult(surface=surface, thickness=thick, metrics=metrics, history=hist,
                         wall_s=time.perf_counter() - t0)


def coat_plate(history: GunHistory, plate: RectangularPlate, gun: SprayGun, *,
               max_step: float | None = None, ray_nodes: int = RAY_NODES) -> CoatingResult:
    """Coat a rectangular plate and close the paint budget with the ray account.

    Args:
        history: gun poses over time, in the plate's frame (the frame of ``plate.origin``).
        plate: the plate, its grid and margin.
        gun: the gun.
        max_step: largest footprint motion per time sample [m]; default
            :func:`models.paint.deposition.default_max_step`.
        ray_nodes: Gauss–Legendre nodes per smooth piece of the ray budget.

    Returns:
        The thickness map and metrics, with ``budget.beyond`` from the ray budget.
    """
    t0 = time.perf_counter()
    hist = _prepare(history, gun, max_step)
    surface = plate.samples()
    thick = film_thickness(hist, surface, gun)
    w = hist.time_weights()
    sprayed = np.flatnonzero(w > 0.0)
    if len(sprayed) >= 2:  # the ray budget only needs the poses that emit paint
        e1 = None if hist.pattern_axes is None else hist.pattern_axes[sprayed]
        emitting = GunHistory(times=hist.times[sprayed],
                              nozzle_positions=hist.nozzle_positions[sprayed],
                              axes=hist.axes[sprayed], pattern_axes=e1)
        _, on_sampled = plane_capture_fractions(emitting, plate, gun, nodes=ray_nodes)
        beyond = float(gun.flow_rate * (w[sprayed] @ (1.0 - on_sampled)))
    else:
        _, on_sampled = plane_capture_fractions(hist, plate, gun, nodes=ray_nodes)
        beyond = float(gun.flow_rate * (w @ (1.0 - on_sampled)))
    emitted = emitted_volume(hist, gun)
    metrics = coating_metrics(thick, surface, emitted, beyond=beyond)
    return CoatingResult(surface=surface, thickness=thick, metrics=metrics, history=hist,
                         wall_s=time.perf_counter() - t0)
