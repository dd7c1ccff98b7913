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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
from spraybench.studies.io import roundoff_text

NAME = "coating_sensitivity"
MODES = ("constant", "ripple")
#: Wavelength of the ripples along the passes [m] (the raster's default).
RIPPLE_WAVELENGTH_M: float = RasterSpec().ripple_wavelength
#: Cell of the plate grid [m], in both modes.
RESOLUTION_M = 0.004
#: The standoff error whose CVs are key numbers [mm] (present in both modes).
KEY_STANDOFF_ERROR_MM = 25.0


def coating_sensitivity(standoff_error: float = 0.0, speed_error: float = 0.0, *,
                        mode: str = "constant", wavelength: float = RIPPLE_WAVELENGTH_M,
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
    plate = RectangularPlate(resolution=RESOLUTION_M) if plate is None else plate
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


@dataclass(frozen=True)
class Setup:
    """The gun, the plate, the nominal coating and the two planned rasters of the study.

    Attributes:
        gun: the gun.
        plate: the plate.
        nominal: the coating without errors (the seed's raster).
        spacing: pass spacing of the seed's raster [m].
        best: the raster at the optimal overlap.
        best_spacing: its pass spacing [m].
        quick: the quick variant (fewer cases).
    """

    gun: SprayGun
    plate: RectangularPlate
    nominal: CoatingResult
    spacing: float
    best: RasterSpec
    best_spacing: float
    quick: bool

    def pick(self, full: tuple[float, ...], fast: tuple[float, ...]) -> tuple[float, ...]:
        """The cases of this mode."""
        return fast if self.quick else full

    @property
    def best_label(self) -> str:
        """The optimal overlap as a column label, e.g. ``"31.6%"``."""
        return f"{self.best.overlap:.1%}"


def setup(*, quick: bool) -> Setup:
    """The study's gun, plate, nominal coating and planned rasters."""
    gun = SprayGun()
    plate = RectangularPlate(resolution=RESOLUTION_M)
    best = RasterSpec(overlap=round(optimal_overlap(gun.beta).overlap, 3))
    return Setup(gun=gun, plate=plate, nominal=coating_sensitivity(plate=plate, gun=gun),
                 spacing=pass_spacing(gun, RasterSpec()), best=best,
                 best_spacing=pass_spacing(gun, best), quick=quick)


def _seed_plan() -> str:
    """``"50 %"``: the seed's planned overlap."""
    return f"{RasterSpec().overlap * 100:.0f} %"


def standoff_table(st: Setup) -> tuple[Table, list[list[Any]]]:
    """A constant standoff error, on the seed's and the optimal plan."""
    gun, d, d_best, plan = st.gun, st.spacing, st.best_spacing, _seed_plan()
    rows = []
    for dh_mm in st.pick((-50.0, -25.0, -10.0, 0.0, 10.0, 25.0, 50.0),
                         (KEY_STANDOFF_ERROR_MM,)):
        m = coating_sensitivity(dh_mm / 1000, plate=st.plate, gun=gun).metrics
        mb = coating_sensitivity(dh_mm / 1000, plate=st.plate, gun=gun, raster=st.best).metrics
        w_eff = 2.0 * (gun.standoff + dh_mm / 1000) * math.tan(gun.half_angle)
        o_eff, ob_eff = 1.0 - d / w_eff, 1.0 - d_best / w_eff
        rows.append([dh_mm, m.part.mean * 1e6, o_eff, m.part.cv,
                     raster_cv(gun.beta, o_eff) if o_eff >= 0.0 else float("nan"),
                     m.transfer_efficiency, ob_eff, mb.part.cv,
                     raster_cv(gun.beta, ob_eff) if ob_eff >= 0.0 else float("nan")])
    spec, best = RasterSpec(), st.best_label
    table = Table(
        "standoff_offset", "Constant standoff error",
        ["standoff error [mm]", f"part mean, {plan} [µm]", f"effective overlap, {plan} plan [-]",
         f"part CV, {plan} plan [-]", f"infinite-raster CV, {plan} plan [-]",
         f"transfer efficiency, {plan} plan [-]", f"effective overlap, {best} plan [-]",
         f"part CV, {best} plan [-]", f"infinite-raster CV, {best} "
         "plan [-]"], rows, digits=4,
        note=(f"Planned rasters: {spec.n_passes} passes at {spec.speed:g} m/s with {plan} "
              f"overlap (the seed's, spacing "
              f"{d * 100:.1f} cm) or the optimal {best} (spacing "
              f"{d_best * 100:.1f} cm), both planned at the nominal {gun.standoff:.2f} m. "
              f"Effective overlap = 1 − d/W(h + Δh). The {plan} plan sits on the flank between "
              "two minima of the CV against overlap (see the overlap study), so a farther gun "
              "(more effective overlap) can *lower* its CV; around the optimal plan both "
              "signs raise the CV."))
    return table, rows


def ripple_table(st: Setup) -> Table:
    """A standoff ripple along the passes, on both plans."""
    rows = []
    for amp_mm in st.pick((0.0, 5.0, 10.0, 20.0, 30.0), (20.0,)):
        m = coating_sensitivity(amp_mm / 1000, mode="ripple", plate=st.plate,
                                gun=st.gun).metrics
        mb = coating_sensitivity(amp_mm / 1000, mode="ripple", plate=st.plate, gun=st.gun,
                                 raster=st.best).metrics
        rows.append([amp_mm, m.part.mean * 1e6, m.part.cv, m.interior.cv, mb.part.cv,
                     mb.interior.cv])
    plan, best = _seed_plan(), st.best_label
    return Table(
        "standoff_ripple", f"Standoff ripple along the passes (λ = {RIPPLE_WAVELENGTH_M:.2f} m)",
        ["ripple amplitude [mm]", f"part mean, {plan} [µm]", f"part CV, {plan} [-]",
         f"interior CV, {plan} [-]", f"part CV, {best} [-]",
         f"interior CV, {best} [-]"], rows, digits=4,
        note=("A ripple shorter than the pattern is filtered along the stroke; what remains "
              "is the pattern rim moving in and out, which blurs the edges of each pass's "
              "cross profile. In this model that blur lowers the CV slightly for both plans; "
              "the mean is nearly unchanged."))


def speed_table(st: Setup) -> Table:
    """A constant speed error: the film scales as 1/speed."""
    m0 = st.nominal.metrics
    rows = []
    for dv in st.pick((-0.2, -0.1, 0.0, 0.1, 0.2), (0.2,)):
        m = coating_sensitivity(speed_error=dv, plate=st.plate, gun=st.gun).metrics
        rows.append([dv, m.part.mean * 1e6, m.part.mean * (1.0 + dv) / m0.part.mean,
                     m.part.cv, m.interior.cv])
    return Table(
        "speed_offset", "Constant speed error",
        ["relative speed error [-]", "part mean [µm]", "mean × (1 + error) / nominal [-]",
         "part CV [-]", "interior CV [-]"], rows, digits=6,
        note="The film scales as 1/speed: the third column is 1 and the CV does not move.")


def speed_ripple_table(st: Setup) -> tuple[Table, list[list[Any]], tuple[float, ...]]:
    """A speed ripple along the passes against the first-order pattern-filter estimate.

    Returns:
        The table, its rows and the wavelengths [m].
    """
    gun, m0 = st.gun, st.nominal.metrics
    rows = []
    lam_list = st.pick((0.05, 0.10, 0.20, 0.40), (0.40,))
    for lam in lam_list:
        for eps in st.pick((0.05, 0.10, 0.20), (0.10,)):
            r = coating_sensitivity(speed_error=eps, mode="ripple", wavelength=lam,
                                    plate=st.plate, gun=gun)
            m = r.metrics
            g = slice_transfer(gun.beta, 2.0 * math.pi * gun.radius / lam)
            rows.append([lam, eps, m.part.cv, m.interior.cv, centreline_cv(r),
                         eps * abs(g) / math.sqrt(2.0)])
    table = Table(
        "speed_ripple", "Speed ripple along the passes",
        ["wavelength [m]", "relative ripple amplitude [-]", "part CV [-]", "interior CV [-]",
         "centreline CV [-]", "first-order estimate ε·G/√2 [-]"], rows, digits=4,
        note=(f"Nominal: part CV {m0.part.cv:.4f}, interior CV {m0.interior.cv:.4f}, "
              f"centreline CV {roundoff_text(centreline_cv(st.nominal), '.2e')}. The estimate "
              "uses the pattern filter G of the module docstring; the interior columns span a "
              "whole number of wavelengths for every λ listed."))
    return table, rows, lam_list


def figures(fig_dir: Path, st: Setup, rows_h: list[list[Any]], rows_s: list[list[Any]],
            lam_list: tuple[float, ...]) -> list[Figure]:
    """The centreline CV against the speed ripple, and the CV against the standoff error."""
    out = []
    curves = []
    for lam in lam_list:
        sel = [rr for rr in rows_s if rr[0] == lam]
        curves.append((f"λ = {lam:.2f} m", np.array([0.0] + [rr[1] for rr in sel]),
                       np.array([centreline_cv(st.nominal)] + [rr[4] for rr in sel])))
    plot_curves(fig_dir / f"{NAME}_speed_ripple.png", curves,
                xlabel="relative speed ripple amplitude [-]",
                ylabel="centreline film CV [-]",
                title="Speed ripple: the pattern filters short wavelengths")
    out.append(Figure(f"{NAME}_speed_ripple.png", "Centreline film CV against the "
                      "amplitude of a sinusoidal speed ripple, for several wavelengths."))
    dh = np.array([rr[0] for rr in rows_h])
    plan, best = _seed_plan(), st.best_label
    plot_curves(fig_dir / f"{NAME}_standoff.png",
                [(f"part CV, {plan} plan", dh, np.array([rr[3] for rr in rows_h])),
                 (f"infinite raster, {plan} plan", dh, np.array([rr[4] for rr in rows_h])),
                 (f"part CV, {best} plan", dh, np.array([rr[7] for rr in rows_h])),
                 (f"infinite raster, {best} plan", dh, np.array([rr[8] for rr in rows_h]))],
                xlabel="constant standoff error [mm]", ylabel="film CV [-]",
                title="Constant standoff error on the seed raster")
    out.append(Figure(f"{NAME}_standoff.png", "Film CV against a constant standoff error "
                      "(the pass spacing stays as planned)."))
    return out


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the sensitivity study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: fewer cases (the grid and time step stay the full run's, so the key numbers,
            computed on cases present in both modes, agree).

    Returns:
        The study result.
    """
    st = setup(quick=quick)
    m0 = st.nominal.metrics
    t_h, rows_h = standoff_table(st)
    t_r, t_v = ripple_table(st), speed_table(st)
    t_s, rows_s, lam_list = speed_ripple_table(st)
    figs = figures(Path(out_dir) / "figures", st, rows_h, rows_s, lam_list)
    plus = next(rr for rr in rows_h if rr[0] == KEY_STANDOFF_ERROR_MM)
    key = {"part_cv_nominal": m0.part.cv, "part_mean_um_nominal": m0.part.mean * 1e6,
           "part_cv_standoff_plus25mm": plus[3],
           "part_cv_standoff_plus25mm_optimal_overlap": plus[7]}
    spec = RasterSpec()
    intro = (
        "Standoff and speed errors of the executed motion, on the seed's plate painted with "
        f"its {spec.n_passes}-pass, {_seed_plan()} raster (nominal part mean "
        f"{m0.part.mean * 1e6:.2f} µm, part CV "
        f"{m0.part.cv:.4f}). Use `coating_sensitivity(standoff_error, speed_error, "
        "mode=...)` to evaluate the tracking errors of a controller on the same metrics.")
    return StudyResult(name=NAME, title="Coating: sensitivity to standoff and speed errors",
                       intro=intro, tables=[t_h, t_r, t_v, t_s], figures=figs,
                       key_numbers=key)
