"""The arcing claim: "arcing the gun 45° wastes about 65 % of the paint" (seed, chapter II).

No source for the figure is known, so it is tested with the deposition model. An *arcing*
stroke pivots the gun about a point behind the nozzle (a painter's arm) so that it reaches
±θ_arc at the stroke ends; the *parallel* stroke keeps the gun perpendicular. Both have the
same nozzle path length and speed, hence the same spraying time and emitted paint
(:mod:`models.paint.raster`: pivot radius ``r = L/(2·θ_arc)``). They are compared on the seed's
30 × 50 cm plate, one pass or the seed's 3 passes at 50 % overlap, for two stroke lengths:

* *edge to edge*: the nozzle travels exactly over the plate (L = 0.5 m), as a hand stroke
  that triggers at the edges;
* *run-out R*: the nozzle starts and ends one pattern radius beyond the plate (L = 0.8 m),
  the robot's ideal raster.

Reported: transfer efficiency (paint on the part / emitted), overspray, the paint an arc
loses compared with the parallel stroke (``1 − TE_arc/TE_parallel``), the thickness
variation (CV over part and interior, and along the stroke: the CV and end-to-centre ratio
of the film averaged across the stroke), and how the loss depends on the panel size.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from spraybench.models.paint.coating import CoatingResult, coat_plate
from spraybench.models.paint.deposition import plane_capture_fractions
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec, raster_history
from spraybench.models.parts.plate import RectangularPlate
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.plots import plot_curves, plot_thickness_map

NAME = "coating_arcing"
ANGLES_DEG: tuple[float, ...] = (0.0, 15.0, 30.0, 45.0, 60.0)


def along_stroke(result: CoatingResult) -> tuple[float, float]:
    """Along-stroke uniformity of a raster along u.

    Args:
        result: a plate coating.

    Returns:
        ``(cv, end_over_centre)`` of the film averaged across the interior rows, over the
        interior columns: its CV and the ratio of its first column to its centre column.
    """
    _, prof = result.profile_along_u(interior=True)
    return float(prof.std() / prof.mean()), float(prof[0] / prof[len(prof) // 2])


def _coat(plate: RectangularPlate, gun: SprayGun, *, passes: int, run_out: float,
          arc_deg: float, max_step: float | None = None) -> CoatingResult:
    spec = RasterSpec(n_passes=passes, run_out=run_out, arc_angle=math.radians(arc_deg))
    return coat_plate(raster_history(plate, gun, spec), plate, gun, max_step=max_step)


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the arcing study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: 3 passes edge to edge at 0° and 45° only, and only the 4 m panel. The grid
            and time step are the full run's, so the key numbers are the same in both modes.

    Returns:
        The study result.
    """
    fig_dir = Path(out_dir) / "figures"
    gun = SprayGun()
    res = 0.004
    step = None
    plate = RectangularPlate(resolution=res)
    strokes = (("edge to edge", 0.0),) if quick else (("edge to edge", 0.0),
                                                      ("run-out R", gun.radius))
    passes_list = (3,) if quick else (1, 3)
    angles = (0.0, 45.0) if quick else ANGLES_DEG
    rows: list[list[Any]] = []
    results: dict[tuple[str, int, float], CoatingResult] = {}
    for stroke, run_out in strokes:
        length = plate.size_u + 2.0 * run_out
        for passes in passes_list:
            te_par = float("nan")
            for ang in angles:
                r = _coat(plate, gun, passes=passes, run_out=run_out, arc_deg=ang,
                          max_step=step)
                results[(stroke, passes, ang)] = r
                m = r.metrics
                if ang == 0.0:
                    te_par = m.transfer_efficiency
                cv_along, end_ratio = along_stroke(r)
                pivot = "parallel" if ang == 0.0 else length / (2.0 * math.radians(ang))
                rows.append([stroke, passes, ang, pivot, m.transfer_efficiency,
                             m.overspray_fraction, 1.0 - m.transfer_efficiency / te_par,
                             m.part.cv, m.interior.cv, cv_along, end_ratio,
                             m.part.mean * 1e6, m.interior.min * 1e6])
    t_sweep = Table(
        "arc_sweep", "Arcing against parallel strokes on the seed's 30 × 50 cm plate",
        ["stroke", "passes", "arc end angle [deg]", "pivot radius [m]",
         "transfer efficiency [-]", "overspray [-]", "paint lost vs parallel [-]",
         "part CV [-]", "interior CV [-]", "along-stroke CV [-]", "end/centre film [-]",
         "part mean [µm]", "interior min [µm]"],
        rows, digits=4,
        note=(f"Gun β = {gun.beta:g}, W = {gun.width:.2f} m at {gun.standoff:.2f} m standoff, "
              f"0.5 m/s, {res * 1000:g} mm grid, 10 cm margin, 5 cm edge band. *Paint lost "
              "vs parallel* is 1 − TE/TE(parallel) for the same stroke and passes; the "
              "along-stroke columns use the film averaged across the interior rows."))

    panel_rows = []
    lengths = (4.0,) if quick else (0.5, 1.0, 2.0, 4.0)
    for size_u in lengths:
        big = RectangularPlate(size_u=size_u, resolution=0.004)
        te = {}
        for ang in (0.0, 45.0):
            r = _coat(big, gun, passes=3, run_out=(0.5 - size_u) / 2.0, arc_deg=ang,
                      max_step=step)
            te[ang] = r.metrics.transfer_efficiency
        panel_rows.append([size_u, te[0.0], te[45.0], 1.0 - te[45.0] / te[0.0]])
    t_panel = Table(
        "panel_length", "The same 0.5 m stroke (3 passes) on longer panels",
        ["panel length [m]", "TE parallel [-]", "TE arc 45° [-]", "paint lost vs parallel [-]"],
        panel_rows, digits=4,
        note=("The stroke stays 0.5 m long and centred; the panel grows along it. The "
              "parallel stroke's loss is then only across the passes (its outer passes "
              "straddle the plate's long edges), and the arc's extra loss shrinks."))

    figures = []
    stroke0 = strokes[0][0]
    curves = []
    for ang in angles:
        u, prof = results[(stroke0, 3, ang)].profile_along_u()
        curves.append((f"arc ±{ang:g}°" if ang else "parallel", u, prof * 1e6))
    plot_curves(fig_dir / f"{NAME}_profile.png", curves, xlabel="u along the stroke [m]",
                ylabel="film averaged across the plate [µm]",
                title=f"Seed plate, 3 passes, {stroke0}: film along the stroke")
    figures.append(Figure(f"{NAME}_profile.png", "Film along the stroke (averaged across the "
                          "plate) for parallel and arcing strokes of the same length and "
                          "speed; the seed's Figure 2.4 sketched the arcing gun."))
    for ang in (0.0, 45.0):
        name = f"{NAME}_map_{int(ang)}.png"
        plot_thickness_map(results[(stroke0, 3, ang)], fig_dir / name,
                           title=f"3 passes, {stroke0}, "
                                 + ("parallel" if ang == 0 else f"arc ±{ang:g}°"))
        what = "parallel stroke" if ang == 0 else "arcing ±45°"
        figures.append(Figure(name, f"Thickness map, {what} ({stroke0}); dashed: interior "
                                    "region."))
    cap_curves = []
    for ang in (0.0, 45.0):
        hist = results[(stroke0, 1 if not quick else 3, ang)].history
        on_part, _ = plane_capture_fractions(hist, plate, gun)
        on = hist.flow_fraction() > 0
        cap_curves.append((("parallel" if ang == 0 else "arc ±45°"),
                           hist.nozzle_positions[on, 0], on_part[on]))
    plot_curves(fig_dir / f"{NAME}_capture.png", cap_curves,
                xlabel="nozzle u [m]", ylabel="fraction of the spray landing on the part [-]",
                title="Instantaneous capture along the stroke")
    figures.append(Figure(f"{NAME}_capture.png", "Fraction of the instantaneous spray that "
                          "lands on the part as the nozzle moves along the stroke."))

    def row(stroke: str, passes: int, ang: float) -> list[Any]:
        for rr in rows:
            if rr[0] == stroke and rr[1] == passes and rr[2] == ang:
                return rr
        raise KeyError((stroke, passes, ang))

    par, arc = row(stroke0, 3, 0.0), row(stroke0, 3, 45.0)
    key = {"te_parallel_3pass_edge": par[4], "te_arc45_3pass_edge": arc[4],
           "overspray_arc45_3pass_edge": arc[5], "lost_vs_parallel_arc45_3pass_edge": arc[6],
           "lost_vs_parallel_arc45_long_panel": panel_rows[-1][3]}
    lost_range = [float(r[6]) for r in rows if r[2] == 45.0]
    verdict = (
        "## What the model says about \"65 %\"\n\n"
        f"On the seed's plate, three passes edge to edge, the 45° arc leaves "
        f"{arc[5]:.0%} of the paint off the part, against {par[5]:.0%} for the parallel "
        "stroke of the same length and speed. A total waste of that order is possible for "
        f"an arcing stroke on a part this small, but {par[5] / arc[5]:.0%} of it is wasted by "
        f"the parallel stroke too (the {gun.width * 100:.0f} cm pattern against the plate's "
        f"{plate.size_v * 100:.0f} cm height, outer passes on the plate edges). The arc "
        f"itself loses {arc[6]:.0%} of what the parallel stroke would "
        f"deposit (between {min(lost_range):.0%} and {max(lost_range):.0%} over the strokes "
        "and pass counts above), and on panels much longer than the stroke the extra loss "
        f"falls to {panel_rows[-1][3]:.0%}. On an unbounded surface the model loses nothing: "
        "every ray lands somewhere and arcing only redistributes the film, thinning the "
        "stroke ends. The 65 % is therefore not a property of the 45° angle; it depends on "
        "the part size relative to the pattern and on the stroke. The model is geometric "
        "(no bounce-back, no air-flow deflection); bounce-back grows at oblique incidence, "
        "so a real gun probably loses somewhat more on the arc than shown here.")
    ends = []
    for stroke, _ in strokes:
        p0, p45 = row(stroke, 3, 0.0), row(stroke, 3, 45.0)
        ends.append(f"{stroke}: end/centre film {p0[10]:.2f} parallel, {p45[10]:.2f} arcing, "
                    f"along-stroke CV {p0[9]:.3f} → {p45[9]:.3f}")
    intro = (
        "The seed warns that arcing the gun gives uneven film and excessive overspray at the "
        "stroke ends, and quotes that arcing 45° wastes about 65 % of the paint. Both strokes "
        "below spray for the same time along the same nozzle path length at the same speed, "
        "so they emit the same paint. Along the stroke (3 passes, 45°): "
        + "; ".join(ends) + ". An edge-to-edge parallel stroke leaves its own ends "
        "half-coated, so the arc can even look more even there while it loses paint; with "
        "run-out the parallel film is uniform along the stroke and the arc thins the ends.")
    return StudyResult(name=NAME, title="Coating: the arcing claim", intro=intro,
                       tables=[t_sweep, t_panel], figures=figures, key_numbers=key,
                       sections=verdict)

