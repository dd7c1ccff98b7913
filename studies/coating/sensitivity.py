"""Sensitivity of the film to standoff and speed errors: coating quality against tracking.

The control study will report how far the executed gun motion departs from the reference
(standoff and speed errors along the stroke). :func:`coating_sensitivity` turns such an
error into coating metrics on the seed's plate with its 3-pass raster; the study maps:

* a **constant standoff error**: the pattern widens (``R ∝ h``) while the planned pass spacing
  stays, so the effective overlap changes; the mean barely moves where the paint still lands
  on the part;
* a **standoff ripple** and a **speed ripple** ``sin(2π s/λ)`` along each pass: the film
  varies along the stroke, filtered by the pattern (ripples much shorter than the pattern
  width average out);
* a **constant speed error**: the film scales exactly as 1/speed (the same paint per unit
  length of stroke), the CV does not change.

For the speed ripple the centreline film (the middle pass's centre row, painted by that
pass alone at 50 % overlap) is ``∝ (q ⋆ 1/v)``, so to first order its relative ripple is
``ε·G(2πR/λ)``, with ``G(k) = Γ(β+½)·(2/k)^(β−½)·J_(β−½)(k)`` the normalised Fourier transform
of the pattern's centre slice ``(1 − x²/R²)^(β−1)``; its CV is that over √2. The table
compares the 2-D integral with this estimate.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import special

from spraybench.models.exceptions import InputError
from spraybench.models.paint.coating import CoatingResult, coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.overlap import optimal_overlap, raster_cv
from spraybench.models.paint.raster import RasterSpec, pass_spacing, raster_history
from spraybench.models.parts.plate import RectangularPlate
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.plots import plot_curves

NAME = "coating_sensitivity"
MODES = ("constant", "ripple")


def coating_sensitivity(standoff_error: float = 0.0, speed_error: float = 0.0, *,
                        mode: str = "constant", wavelength: float = 0.10,
                        gun: SprayGun | None = None, plate: RectangularPlate | None = None,
                        raster: RasterSpec | None = None,
                        max_step: float | None = None) -> CoatingResult:
    """Coat the plate with a raster whose execution has a standoff and a speed error.

    Args:
        standoff_error: constant standoff offset (``mode="constant"``) or ripple amplitude
            (``mode="ripple"``) [m]; positive = farther from the plate.
        speed_error: constant relative speed offset or relative ripple amplitude [-].
        mode: ``"constant"`` or ``"ripple"`` (sinusoidal along each pass).
        wavelength: ripple wavelength along the nozzle path [m].
        gun: the gun (default :class:`SprayGun`, the seed-like gun).
        plate: the plate (default the seed's 30 × 50 cm plate on a 4 mm grid).
        raster: the planned raster (default the seed's: 3 passes, 50 %, 0.5 m/s, run-out R);
            its own error fields are replaced.
        max_step: footprint motion per time sample [m] (default R/100).

    Returns:
        The coating (``.metrics`` holds mean, CV, overspray…).

    Raises:
        InputError: an unknown mode or an error the raster rejects.
    """
    if mode not in MODES:
        raise InputError("coating sensitivity mode", f"must be one of {MODES}, got {mode!r}")
    gun = SprayGun() if gun is None else gun
    plate = RectangularPlate(resolution=0.004) if plate is None else plate
    base = RasterSpec() if raster is None else raster
    errors = ({"standoff_offset": standoff_error, "speed_offset": speed_error}
              if mode == "constant" else
              {"standoff_ripple": standoff_error, "speed_ripple": speed_error})
    spec = RasterSpec(n_passes=base.n_passes, overlap=base.overlap, speed=base.speed,
                      standoff=base.standoff, run_out=base.run_out, step=base.step,
                      serpentine=base.serpentine, arc_angle=base.arc_angle,
                      ripple_wavelength=wavelength, **errors)
    return coat_plate(raster_history(plate, gun, spec), plate, gun, max_step=max_step)


def centreline_cv(result: CoatingResult) -> float:
    """CV of the film along the plate's centre row (v = size_v/2) over the interior columns.

    Args:
        result: a plate coating.

    Returns:
        The CV [-].
    """
    grid = result.grid()
    coords = result.surface.coords
    if coords is None or result.surface.part_extent is None:
        raise InputError("centreline CV", "needs a plate coating")
    v = coords[:, 1].reshape(grid.shape)[:, 0]
    v_mid = 0.5 * (result.surface.part_extent[2] + result.surface.part_extent[3])
    i = int(np.argmin(np.abs(v - v_mid)))
    cols = result.surface.interior.reshape(grid.shape).any(axis=0)
    row = grid[i, cols]
    return float(row.std() / row.mean())


def slice_transfer(beta: float, k: float) -> float:
    """Normalised Fourier transform of ``(1 − x²)^(β−1)`` on [−1, 1] at wavenumber k [1/R].

    Args:
        beta: pattern exponent β [-].
        k: wavenumber in units of 1/R [-].

    Returns:
        ``G(k)`` with ``G(0) = 1``.
    """
    nu = beta - 0.5
    if k == 0.0:
        return 1.0
    return float(special.gamma(nu + 1.0) * (2.0 / k) ** nu * special.jv(nu, k))


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the sensitivity study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: fewer cases (the grid and time step stay the full run's, so the key numbers,
            computed on cases present in both modes, agree).

    Returns:
        The study result.
    """
    fig_dir = Path(out_dir) / "figures"
    gun = SprayGun()
    plate = RectangularPlate(resolution=0.004)
    step = None
    nominal = coating_sensitivity(plate=plate, gun=gun, max_step=step)
    m0 = nominal.metrics
    d = pass_spacing(gun, RasterSpec())

    def pick(full: tuple[float, ...], fast: tuple[float, ...]) -> tuple[float, ...]:
        return fast if quick else full

    opt = optimal_overlap(gun.beta)
    best = RasterSpec(overlap=round(opt.overlap, 3))
    d_best = pass_spacing(gun, best)
    rows_h = []
    for dh_mm in pick((-50.0, -25.0, -10.0, 0.0, 10.0, 25.0, 50.0), (25.0,)):
        m = coating_sensitivity(dh_mm / 1000, plate=plate, gun=gun, max_step=step).metrics
        mb = coating_sensitivity(dh_mm / 1000, plate=plate, gun=gun, raster=best,
                                 max_step=step).metrics
        w_eff = 2.0 * (gun.standoff + dh_mm / 1000) * math.tan(gun.half_angle)
        o_eff, ob_eff = 1.0 - d / w_eff, 1.0 - d_best / w_eff
        rows_h.append([dh_mm, m.part.mean * 1e6, o_eff, m.part.cv,
                       raster_cv(gun.beta, o_eff) if o_eff >= 0.0 else float("nan"),
                       m.transfer_efficiency, ob_eff, mb.part.cv,
                       raster_cv(gun.beta, ob_eff) if ob_eff >= 0.0 else float("nan")])
    t_h = Table(
        "standoff_offset", "Constant standoff error",
        ["standoff error [mm]", "part mean, 50 % [µm]", "effective overlap, 50 % plan [-]",
         "part CV, 50 % plan [-]", "infinite-raster CV, 50 % plan [-]",
         "transfer efficiency, 50 % plan [-]", f"effective overlap, {best.overlap:.1%} plan [-]",
         f"part CV, {best.overlap:.1%} plan [-]", f"infinite-raster CV, {best.overlap:.1%} "
         "plan [-]"], rows_h, digits=4,
        note=(f"Planned rasters: 3 passes at 0.5 m/s with 50 % overlap (the seed's, spacing "
              f"{d * 100:.1f} cm) or the optimal {best.overlap:.1%} (spacing "
              f"{d_best * 100:.1f} cm), both planned at the nominal {gun.standoff:.2f} m. "
              "Effective overlap = 1 − d/W(h + Δh). The 50 % plan sits on the flank between "
              "two minima of the CV against overlap (see the overlap study), so a farther gun "
              "(more effective overlap) can *lower* its CV; around the optimal plan both "
              "signs raise the CV."))

    rows_r = []
    for amp_mm in pick((0.0, 5.0, 10.0, 20.0, 30.0), (20.0,)):
        m = coating_sensitivity(amp_mm / 1000, mode="ripple", plate=plate, gun=gun,
                                max_step=step).metrics
        mb = coating_sensitivity(amp_mm / 1000, mode="ripple", plate=plate, gun=gun,
                                 raster=best, max_step=step).metrics
        rows_r.append([amp_mm, m.part.mean * 1e6, m.part.cv, m.interior.cv, mb.part.cv,
                       mb.interior.cv])
    t_r = Table(
        "standoff_ripple", "Standoff ripple along the passes (λ = 0.10 m)",
        ["ripple amplitude [mm]", "part mean, 50 % [µm]", "part CV, 50 % [-]",
         "interior CV, 50 % [-]", f"part CV, {best.overlap:.1%} [-]",
         f"interior CV, {best.overlap:.1%} [-]"], rows_r, digits=4,
        note=("A ripple shorter than the pattern is filtered along the stroke; what remains "
              "is the pattern rim moving in and out, which blurs the edges of each pass's "
              "cross profile. In this model that blur lowers the CV slightly for both plans; "
              "the mean is nearly unchanged."))

    rows_v = []
    for dv in pick((-0.2, -0.1, 0.0, 0.1, 0.2), (0.2,)):
        r = coating_sensitivity(speed_error=dv, plate=plate, gun=gun, max_step=step)
        m = r.metrics
        rows_v.append([dv, m.part.mean * 1e6, m.part.mean * (1.0 + dv) / m0.part.mean,
                       m.part.cv, m.interior.cv])
    t_v = Table(
        "speed_offset", "Constant speed error",
        ["relative speed error [-]", "part mean [µm]", "mean × (1 + error) / nominal [-]",
         "part CV [-]", "interior CV [-]"], rows_v, digits=6,
        note="The film scales as 1/speed: the third column is 1 and the CV does not move.")

    rows_s = []
    lam_list = pick((0.05, 0.10, 0.20, 0.40), (0.40,))
    for lam in lam_list:
        for eps in pick((0.05, 0.10, 0.20), (0.10,)):
            r = coating_sensitivity(speed_error=eps, mode="ripple", wavelength=lam,
                                    plate=plate, gun=gun, max_step=step)
            m = r.metrics
            g = slice_transfer(gun.beta, 2.0 * math.pi * gun.radius / lam)
            rows_s.append([lam, eps, m.part.cv, m.interior.cv, centreline_cv(r),
                           eps * abs(g) / math.sqrt(2.0)])
    t_s = Table(
        "speed_ripple", "Speed ripple along the passes",
        ["wavelength [m]", "relative ripple amplitude [-]", "part CV [-]", "interior CV [-]",
         "centreline CV [-]", "first-order estimate ε·G/√2 [-]"], rows_s, digits=4,
        note=(f"Nominal: part CV {m0.part.cv:.4f}, interior CV {m0.interior.cv:.4f}, "
              f"centreline CV {centreline_cv(nominal):.2e}. The estimate uses the pattern "
              "filter G of the module docstring; the interior columns span a whole number "
              "of wavelengths for every λ listed."))

    figures = []
    curves = []
    for lam in lam_list:
        sel = [rr for rr in rows_s if rr[0] == lam]
        curves.append((f"λ = {lam:.2f} m", np.array([0.0] + [rr[1] for rr in sel]),
                       np.array([centreline_cv(nominal)] + [rr[4] for rr in sel])))
    plot_curves(fig_dir / f"{NAME}_speed_ripple.png", curves,
                xlabel="relative speed ripple amplitude [-]",
                ylabel="centreline film CV [-]",
                title="Speed ripple: the pattern filters short wavelengths")
    figures.append(Figure(f"{NAME}_speed_ripple.png", "Centreline film CV against the "
                          "amplitude of a sinusoidal speed ripple, for several wavelengths."))
    dh = np.array([rr[0] for rr in rows_h])
    plot_curves(fig_dir / f"{NAME}_standoff.png",
                [("part CV, 50 % plan", dh, np.array([rr[3] for rr in rows_h])),
                 ("infinite raster, 50 % plan", dh, np.array([rr[4] for rr in rows_h])),
                 (f"part CV, {best.overlap:.1%} plan", dh, np.array([rr[7] for rr in rows_h])),
                 (f"infinite raster, {best.overlap:.1%} plan", dh,
                  np.array([rr[8] for rr in rows_h]))],
                xlabel="constant standoff error [mm]", ylabel="film CV [-]",
                title="Constant standoff error on the seed raster")
    figures.append(Figure(f"{NAME}_standoff.png", "Film CV against a constant standoff error "
                          "(the pass spacing stays as planned)."))

    plus25 = next(rr for rr in rows_h if rr[0] == 25.0)
    key = {"part_cv_nominal": m0.part.cv, "part_mean_um_nominal": m0.part.mean * 1e6,
           "part_cv_standoff_plus25mm": plus25[3],
           "part_cv_standoff_plus25mm_optimal_overlap": plus25[7]}
    intro = (
        "Standoff and speed errors of the executed motion, on the seed's plate painted with "
        f"its 3-pass, 50 % raster (nominal part mean {m0.part.mean * 1e6:.2f} µm, part CV "
        f"{m0.part.cv:.4f}). Use `coating_sensitivity(standoff_error, speed_error, "
        "mode=...)` to evaluate the tracking errors of a controller on the same metrics.")
    return StudyResult(name=NAME, title="Coating: sensitivity to standoff and speed errors",
                       intro=intro, tables=[t_h, t_r, t_v, t_s], figures=figures,
                       key_numbers=key)
