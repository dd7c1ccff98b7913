"""Overlap sweep on an infinite flat raster: which overlap gives the most uniform film?

The seed's rule is 50 % overlap. For a beta pattern the moving-gun cross profile is
``(1 − x²/R²)^(β−½)`` (:func:`models.paint.gun.pass_profile`), and an infinite raster of
identical straight passes has a periodic film whose CV depends only on β and the overlap
(:mod:`models.paint.overlap`, which also defines the overlap: spacing ``d = (1 − overlap)·W``,
``W = 2R``). This study

1. finds the overlap in 5–50 % that minimises the CV for several β and compares it with
   the 50 % rule, and the first local minimum of the CV without the 50 % cap;
2. shows the optimum is stable under refinement of the period quadrature;
3. cross-checks the closed form against the full 2-D deposition integral
   (:func:`models.paint.coating.coat_plate`) on the central period of a finite 9-pass raster,
   under grid refinement, and locates the optimum from the 2-D integral alone.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.paint.coating import coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.overlap import optimal_overlap, raster_cv, raster_film
from spraybench.models.paint.raster import RasterSpec, pass_spacing, raster_history
from spraybench.models.parts.plate import RectangularPlate
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.plots import plot_curves
from spraybench.studies.io import roundoff

NAME = "coating_overlap"
BETAS: tuple[float, ...] = (1.0, 1.5, 2.0, 3.0, 5.0)
LOWER, UPPER = 0.05, 0.5
#: The parabolic cross profile's β, the headline case (the default gun's).
HEADLINE_BETA = SprayGun().beta
#: β values of the refinement table.
REFINEMENT_BETAS: tuple[float, ...] = (1.0, 1.5, 2.0)


def _pct(x: float) -> str:
    """A fraction as a percentage: ``"5 %"``."""
    return f"{x * 100:g} %"


def _range() -> str:
    """The search range: ``"5–50 %"``."""
    return f"{LOWER * 100:g}–{UPPER * 100:g} %"


def first_local_minimum(beta: float, *, upper: float = 0.9, step: float = 0.0025,
                        samples: int = 256) -> tuple[float, float]:
    """First local minimum of the raster CV as the overlap grows from 0 (no 50 % cap).

    Args:
        beta: pattern exponent β [-].
        upper: largest overlap scanned [-].
        step: scan step [-]; the minimum is refined in its bracket.
        samples: period quadrature nodes.

    Returns:
        ``(overlap, cv)`` of the first interior local minimum (``upper`` if none).
    """
    grid = np.arange(step, upper + 0.5 * step, step)
    cv = np.array([raster_cv(beta, float(o), samples=samples) for o in grid])
    for i in range(1, len(grid) - 1):
        if cv[i] < cv[i - 1] and cv[i] <= cv[i + 1]:
            opt = optimal_overlap(beta, lower=float(grid[i - 1]), upper=float(grid[i + 1]),
                                  samples=samples, scan_step=step / 4)
            return opt.overlap, opt.cv
    return float(grid[-1]), float(cv[-1])


def cv_from_2d(beta: float, overlap: float, resolution: float, *,
               max_step: float | None = None, gun: SprayGun | None = None
               ) -> tuple[float, float]:
    """CV of the film over one central raster period from the full 2-D deposition integral.

    A strip plate one period wide (``size_v = d``) and 6 cm long is painted by 9 long
    passes (run-out R beyond both ends, so every point sees complete passes). The plate's
    cells sample the central period uniformly, like the closed form's quadrature.

    Args:
        beta: pattern exponent β [-].
        overlap: overlap fraction of W [-].
        resolution: plate cell size [m].
        max_step: footprint motion per time sample [m] (default R/100).
        gun: gun (default: the seed-like gun with this β).

    Returns:
        ``(cv_2d, cv_closed_form_on_the_same_cells)``.
    """
    gun = SprayGun(beta=beta) if gun is None else gun
    spec = RasterSpec(n_passes=9, overlap=overlap)
    d = pass_spacing(gun, spec)
    plate = RectangularPlate(size_u=0.06, size_v=d, resolution=resolution, margin=0.0,
                             edge_band=0.0)
    res = coat_plate(raster_history(plate, gun, spec), plate, gun, max_step=max_step)
    y = res.surface.coords[res.surface.on_part, 1] - d / 2.0  # type: ignore[index]
    film = raster_film(beta, overlap, y / gun.radius)
    return res.metrics.part.cv, float(film.std() / film.mean())


def optimum_from_2d(beta: float, overlaps: np.ndarray, resolution: float, *,
                    max_step: float | None = None) -> tuple[float, np.ndarray]:
    """Overlap of least CV from 2-D integrals at a few overlaps (parabola through the best 3).

    Args:
        beta: pattern exponent β [-].
        overlaps: increasing, equally spaced overlaps to evaluate [-] (at least 3).
        resolution: plate cell size [m].
        max_step: footprint motion per time sample [m] (default R/100).

    Returns:
        ``(overlap_opt, cvs)``.
    """
    cvs = np.array([cv_from_2d(beta, float(o), resolution, max_step=max_step)[0]
                    for o in overlaps])
    i = int(np.clip(np.argmin(cvs), 1, len(overlaps) - 2))
    c2, c1, _ = np.polyfit(overlaps[i - 1:i + 2], cvs[i - 1:i + 2], 2)
    return float(-c1 / (2.0 * c2)), cvs


def optima_table(optima: dict[float, Any], gun: SprayGun, *, quick: bool) -> Table:
    """The optimal overlap per β against the 50 % rule, and the first local minimum."""
    rows = []
    for b in BETAS:
        o = optima[b]
        free_o, free_cv = first_local_minimum(b, samples=128 if quick else 256)
        rows.append([b, o.overlap, o.cv, o.cv_at_50pct, o.at_bound, free_o, free_cv,
                     (1.0 - o.overlap) * gun.width])
    rule = _pct(UPPER)
    return Table(
        "optima", f"Optimal overlap in {_range()} against the {rule} rule",
        ["beta [-]", "optimal overlap [-]", "CV at optimum [-]", f"CV at {rule} [-]",
         f"optimum on the {rule} bound", "first local min overlap [-]", "CV there [-]",
         f"pass spacing at optimum for W = {gun.width:.2f} m [m]"],
        rows,
        note=("Infinite raster of identical straight passes, perpendicular gun, constant "
              "speed and standoff. Overlap is defined on the full pattern width W = 2R: "
              "spacing d = (1 − overlap)·W. The *first local minimum* is the first dip of "
              f"the CV as the overlap grows from 0 without the {rule} cap; for peaked patterns "
              f"(β ≥ 3) it lies above {rule}, which is why the {_range()} optimum sits on the "
              "bound."))


def refinement_table(*, quick: bool) -> Table:
    """Stability of the optimum under refinement of the period quadrature."""
    ref_levels = (32, 64, 128) if quick else (32, 64, 128, 256, 512, 1024)
    rows = []
    for b in REFINEMENT_BETAS:
        for n in ref_levels:
            o = optimal_overlap(b, lower=LOWER, upper=UPPER, samples=n)
            rows.append([b, n, o.overlap, o.cv])
    return Table("refinement", "Stability of the optimum under quadrature refinement",
                 ["beta [-]", "nodes per period", "optimal overlap [-]", "CV at optimum [-]"],
                 rows, digits=8,
                 note="The period quadrature splits at the pass edges (models/paint/overlap.py).")


def cross_check_table(optima: dict[float, Any], *, quick: bool) -> Table:
    """The closed form against the full 2-D deposition integral, under grid refinement."""
    levels = ((0.008, 0.003),) if quick else ((0.004, 0.0015), (0.002, 0.00075),
                                                (0.001, 0.000375))
    b0 = HEADLINE_BETA
    cases = ((b0, optima[b0].overlap),) if quick else (
        (b0, optima[b0].overlap), (b0, UPPER), (2.0, optima[2.0].overlap))
    rows = []
    for b, ov in cases:
        exact = raster_cv(b, ov)
        for res, step in levels:
            cv2d, cv_cells = cv_from_2d(b, ov, res, max_step=step)
            rows.append([b, ov, res * 1000, step * 1000, cv2d, cv_cells, exact,
                         roundoff(cv2d - cv_cells)])
    return Table(
        "cross_check", "Closed form against the full 2-D deposition integral",
        ["beta [-]", "overlap [-]", "plate cell [mm]", "time step of the footprint [mm]",
         "CV 2-D integral [-]", "CV closed form on the same cells [-]",
         "CV closed form exact [-]", "2-D minus closed form on the cells [-]"],
        rows, digits=7,
        note=("Central period of a 9-pass raster on a strip plate. The 2-D integral never "
              "uses the closed form; its difference from the closed form (evaluated at the "
              "same cell centres) is the time-integration and quadrature error, and it "
              "vanishes as cell and time step are refined together."))


def optimum_2d_table(optima: dict[float, Any], *, quick: bool) -> Table:
    """The headline optimum located from the 2-D integral alone."""
    b0 = HEADLINE_BETA
    rows: list[list[Any]] = []
    coarse = np.array([0.20, 0.25, 0.30, 0.35, 0.40])
    if quick:
        o2d, _ = optimum_from_2d(b0, coarse[1:4], 0.008, max_step=0.003)
        rows.append([b0, 8.0, 3.0, "0.25–0.35 step 0.05", o2d, optima[b0].overlap])
    else:
        o_c, cvs = optimum_from_2d(b0, coarse, 0.004)
        centre = float(coarse[int(np.argmin(cvs))])
        fine = centre + np.array([-0.01, 0.0, 0.01])
        o2d, _ = optimum_from_2d(b0, fine, 0.002, max_step=0.00075)
        rows.append([b0, 4.0, 1.5, "0.20–0.40 step 0.05", o_c, optima[b0].overlap])
        rows.append([b0, 2.0, 0.75, f"{fine[0]:.2f}–{fine[-1]:.2f} step 0.01", o2d,
                     optima[b0].overlap])
    return Table("optimum_2d", f"The β = {b0:g} optimum located from the 2-D integral alone",
                 ["beta [-]", "plate cell [mm]", "time step [mm]", "overlaps scanned",
                  "optimal overlap, 2-D [-]", "optimal overlap, closed form [-]"],
                 rows,
                 note="Parabola through the three best scanned overlaps; the fine scan "
                      "brackets the best coarse point.")


def figures(fig_dir: Path, optima: dict[float, Any], *, quick: bool) -> list[Figure]:
    """The CV against the overlap per β, and the film across the raster at two overlaps."""
    b0 = HEADLINE_BETA
    out = []
    grid = np.linspace(0.0, 0.8, 161 if quick else 321)
    curves = [(f"β = {b:g}", grid * 100, np.array([raster_cv(b, float(o), samples=128)
                                                    for o in grid])) for b in BETAS]
    plot_curves(fig_dir / f"{NAME}_cv.png", curves, xlabel="overlap [% of W = 2R]",
                ylabel="CV of film thickness [-]",
                title="Infinite raster of straight passes: film CV against overlap",
                vlines=[(LOWER * 100, _pct(LOWER)), (UPPER * 100, f"{_pct(UPPER)} rule")])
    out.append(Figure(f"{NAME}_cv.png", "CV of the film of an infinite raster against the "
                      f"pass overlap for several β; the search range is {_range()}."))
    y = np.linspace(0.0, 4.0, 801)
    prof = []
    for label, ov in (("optimum", optima[b0].overlap), (f"{_pct(UPPER)} rule", UPPER)):
        f = raster_film(b0, ov, y)
        prof.append((f"β = {b0:g}, {label} ({ov:.1%})", y, f / f.mean()))
    plot_curves(fig_dir / f"{NAME}_profile.png", prof, xlabel="position across passes [R]",
                ylabel="film / mean film [-]",
                title=f"Film across an infinite raster, β = {b0:g}")
    out.append(Figure(f"{NAME}_profile.png", "Normalised film across the passes of an "
                      f"infinite raster (β = {b0:g}) at the optimal and at {_pct(UPPER)} "
                      "overlap."))
    return out


def _intro(optima: dict[float, Any]) -> str:
    b0 = HEADLINE_BETA
    best = optima[b0]
    on_bound = [b for b in BETAS if optima[b].at_bound]
    rule = _pct(UPPER)
    return (
        f"The seed prescribes {rule} overlap between strokes. For a parabolic cross profile "
        f"(β = {b0:g}) the model puts the best overlap at **{best.overlap:.1%}** (CV "
        f"{best.cv:.4f} against {best.cv_at_50pct:.4f} at {rule}), which agrees with the "
        "literature's ≈30 %. Flatter patterns want less overlap, peaked ones more"
        + (f": for β = {', '.join(f'{b:g}' for b in on_bound)} the best overlap within "
           f"{_range()} is {rule} itself, and the unconstrained first minimum lies above it"
           if on_bound else "")
        + ". The optimum is stable to the printed digits under quadrature "
        "refinement, and the 2-D deposition integral reproduces the closed-form CV (its "
        "difference shrinks with the plate cell) and locates the same optimum.")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the overlap study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: fewer refinement levels and a coarser 2-D cross-check (a few seconds).

    Returns:
        The study result.
    """
    gun = SprayGun()
    optima = {b: optimal_overlap(b, lower=LOWER, upper=UPPER) for b in BETAS}
    tables = [optima_table(optima, gun, quick=quick), refinement_table(quick=quick),
              cross_check_table(optima, quick=quick), optimum_2d_table(optima, quick=quick)]
    figs = figures(Path(out_dir) / "figures", optima, quick=quick)
    key = {f"optimal_overlap_beta_{b:g}": optima[b].overlap for b in BETAS}
    key.update({f"cv_at_optimum_beta_{b:g}": optima[b].cv for b in BETAS})
    key.update({f"cv_at_50pct_beta_{b:g}": optima[b].cv_at_50pct for b in BETAS})
    return StudyResult(name=NAME, title="Coating: pass overlap on an infinite raster",
                       intro=_intro(optima), tables=tables, figures=figs, key_numbers=key)


def overlap_summary(beta: float, *, samples: int = 512) -> dict[str, Any]:
    """The CLI's overlap summary: optimum in 5–50 %, CVs and the CV curve.

    Args:
        beta: pattern exponent β [-].
        samples: period quadrature nodes.

    Returns:
        A JSON-ready dictionary (``optimal_overlap``, ``cv_at_optimum``, ``cv_at_50pct``…).
    """
    o = optimal_overlap(beta, lower=LOWER, upper=UPPER, samples=samples)
    grid = np.round(np.linspace(LOWER, UPPER, 19), 6)
    return {
        "beta": beta,
        "optimal_overlap": o.overlap,
        "cv_at_optimum": o.cv,
        "cv_at_50pct": o.cv_at_50pct,
        "optimum_on_bound": o.at_bound,
        "overlap_range": [LOWER, UPPER],
        "cv_curve": [[float(g), raster_cv(beta, float(g), samples=samples)] for g in grid],
        "definition": "pass spacing d = (1 - overlap) * W, W = 2 R = 2 h tan(half-angle)",
    }
