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
from spraybench.studies.coating.notes import grid_note, plate_size
from spraybench.studies.coating.plots import plot_curves, plot_thickness_map
from spraybench.studies.io import roundoff

NAME = "coating_arcing"
ANGLES_DEG: tuple[float, ...] = (0.0, 15.0, 30.0, 45.0, 60.0)
#: The seed's arc end angle [deg] and the paint it says that arc wastes [-].
SEED_ARC_DEG = 45.0
SEED_CLAIMED_WASTE = 0.65
#: Cell of the plate grid [m]: the same in quick and full mode.
RESOLUTION_M = 0.004
#: Panel lengths of the panel-size table [m] (quick: the longest only).
PANEL_LENGTHS_M: tuple[float, ...] = (0.5, 1.0, 2.0, 4.0)
#: Passes of the main comparison (the seed's).
PASSES = 3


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
          arc_deg: float) -> CoatingResult:
    spec = RasterSpec(n_passes=passes, run_out=run_out, arc_angle=math.radians(arc_deg))
    return coat_plate(raster_history(plate, gun, spec), plate, gun)


Key = tuple[str, int, float]


def _arc_label(ang: float) -> str:
    return "parallel" if ang == 0.0 else f"arc ±{ang:g}°"


def sweep(plate: RectangularPlate, gun: SprayGun, strokes: tuple[tuple[str, float], ...],
          passes_list: tuple[int, ...], angles: tuple[float, ...]
          ) -> tuple[list[list[Any]], dict[Key, CoatingResult]]:
    """Coat the plate for every stroke, pass count and arc end angle.

    Returns:
        The rows of the sweep table and the coatings by ``(stroke, passes, angle)``.
    """
    rows: list[list[Any]] = []
    results: dict[Key, CoatingResult] = {}
    for stroke, run_out in strokes:
        length = plate.size_u + 2.0 * run_out
        for passes in passes_list:
            te_par = float("nan")
            for ang in angles:
                r = _coat(plate, gun, passes=passes, run_out=run_out, arc_deg=ang)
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
    return rows, results


def sweep_table(rows: list[list[Any]], plate: RectangularPlate, gun: SprayGun) -> Table:
    """Arcing against parallel strokes on the seed's plate (the rows of :func:`sweep`)."""
    return Table(
        "arc_sweep", f"Arcing against parallel strokes on the seed's {plate_size(plate)} plate",
        ["stroke", "passes", "arc end angle [deg]", "pivot radius [m]",
         "transfer efficiency [-]", "overspray [-]", "paint lost vs parallel [-]",
         "part CV [-]", "interior CV [-]", "along-stroke CV [-]", "end/centre film [-]",
         "part mean [µm]", "interior min [µm]"],
        [[*r[:9], roundoff(r[9]), *r[10:]] for r in rows], digits=4,
        note=(f"Gun β = {gun.beta:g}, W = {gun.width:.2f} m at {gun.standoff:.2f} m standoff, "
              f"{RasterSpec().speed:g} m/s, {grid_note(plate)}. *Paint lost "
              "vs parallel* is 1 − TE/TE(parallel) for the same stroke and passes; the "
              "along-stroke columns use the film averaged across the interior rows."))


def panel_table(plate: RectangularPlate, gun: SprayGun, lengths: tuple[float, ...]
                ) -> tuple[Table, list[list[float]]]:
    """The seed's stroke (3 passes) on longer panels: the arc's extra loss shrinks.

    Returns:
        The table and its rows ``[length, TE parallel, TE arc, lost]``.
    """
    rows = []
    for size_u in lengths:
        big = RectangularPlate(size_u=size_u, resolution=plate.resolution)
        te = {}
        for ang in (0.0, SEED_ARC_DEG):
            r = _coat(big, gun, passes=PASSES, run_out=(plate.size_u - size_u) / 2.0,
                      arc_deg=ang)
            te[ang] = r.metrics.transfer_efficiency
        rows.append([size_u, te[0.0], te[SEED_ARC_DEG], 1.0 - te[SEED_ARC_DEG] / te[0.0]])
    table = Table(
        "panel_length", f"The same {plate.size_u:g} m stroke ({PASSES} passes) on longer panels",
        ["panel length [m]", "TE parallel [-]", f"TE arc {SEED_ARC_DEG:g}° [-]",
         "paint lost vs parallel [-]"],
        rows, digits=4,
        note=(f"The stroke stays {plate.size_u:g} m long and centred; the panel grows along it. "
              "The parallel stroke's loss is then only across the passes (its outer passes "
              "straddle the plate's long edges), and the arc's extra loss shrinks."))
    return table, rows


def figures(fig_dir: Path, results: dict[Key, CoatingResult], plate: RectangularPlate,
            gun: SprayGun, stroke0: str, angles: tuple[float, ...], *, quick: bool
            ) -> list[Figure]:
    """The film along the stroke, two thickness maps and the capture along the stroke."""
    out = []
    curves = []
    for ang in angles:
        u, prof = results[(stroke0, PASSES, ang)].profile_along_u()
        curves.append((_arc_label(ang), u, prof * 1e6))
    plot_curves(fig_dir / f"{NAME}_profile.png", curves, xlabel="u along the stroke [m]",
                ylabel="film averaged across the plate [µm]",
                title=f"Seed plate, {PASSES} passes, {stroke0}: film along the stroke")
    out.append(Figure(f"{NAME}_profile.png", "Film along the stroke (averaged across the "
                      "plate) for parallel and arcing strokes of the same length and "
                      "speed; the seed's Figure 2.4 sketched the arcing gun."))
    for ang in (0.0, SEED_ARC_DEG):
        name = f"{NAME}_map_{int(ang)}.png"
        plot_thickness_map(results[(stroke0, PASSES, ang)], fig_dir / name,
                           title=f"{PASSES} passes, {stroke0}, " + _arc_label(ang))
        what = "parallel stroke" if ang == 0 else f"arcing ±{ang:g}°"
        out.append(Figure(name, f"Thickness map, {what} ({stroke0}); dashed: interior "
                                "region."))
    cap_curves = []
    for ang in (0.0, SEED_ARC_DEG):
        hist = results[(stroke0, 1 if not quick else PASSES, ang)].history
        on_part, _ = plane_capture_fractions(hist, plate, gun)
        on = hist.flow_fraction() > 0
        cap_curves.append((_arc_label(ang), hist.nozzle_positions[on, 0], on_part[on]))
    plot_curves(fig_dir / f"{NAME}_capture.png", cap_curves,
                xlabel="nozzle u [m]", ylabel="fraction of the spray landing on the part [-]",
                title="Instantaneous capture along the stroke")
    out.append(Figure(f"{NAME}_capture.png", "Fraction of the instantaneous spray that "
                      "lands on the part as the nozzle moves along the stroke."))
    return out


def _row(rows: list[list[Any]], stroke: str, passes: int, ang: float) -> list[Any]:
    for rr in rows:
        if rr[0] == stroke and rr[1] == passes and rr[2] == ang:
            return rr
    raise KeyError((stroke, passes, ang))


def verdict(rows: list[list[Any]], panel_rows: list[list[float]], plate: RectangularPlate,
            gun: SprayGun, stroke0: str) -> str:
    """The section on the seed's claim, from the sweep and the panel rows."""
    par, arc = _row(rows, stroke0, PASSES, 0.0), _row(rows, stroke0, PASSES, SEED_ARC_DEG)
    lost_range = [float(r[6]) for r in rows if r[2] == SEED_ARC_DEG]
    claim = f"{SEED_CLAIMED_WASTE * 100:.0f} %"
    return (
        f"## What the model says about \"{claim}\"\n\n"
        f"On the seed's plate, three passes edge to edge, the {SEED_ARC_DEG:g}° arc leaves "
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
        f"stroke ends. The {claim} is therefore not a property of the {SEED_ARC_DEG:g}° angle; "
        "it depends on "
        "the part size relative to the pattern and on the stroke. The model is geometric "
        "(no bounce-back, no air-flow deflection); bounce-back grows at oblique incidence, "
        "so a real gun probably loses somewhat more on the arc than shown here.")


def intro(rows: list[list[Any]], strokes: tuple[tuple[str, float], ...]) -> str:
    """The study's introduction, with the along-stroke uniformity of each stroke."""
    ends = []
    for stroke, _ in strokes:
        p0, p45 = _row(rows, stroke, PASSES, 0.0), _row(rows, stroke, PASSES, SEED_ARC_DEG)
        ends.append(f"{stroke}: end/centre film {p0[10]:.2f} parallel, {p45[10]:.2f} arcing, "
                    f"along-stroke CV {p0[9]:.3f} → {p45[9]:.3f}")
    return (
        "The seed warns that arcing the gun gives uneven film and excessive overspray at the "
        f"stroke ends, and quotes that arcing {SEED_ARC_DEG:g}° wastes about "
        f"{SEED_CLAIMED_WASTE * 100:.0f} % of the paint. Both strokes "
        "below spray for the same time along the same nozzle path length at the same speed, "
        f"so they emit the same paint. Along the stroke ({PASSES} passes, {SEED_ARC_DEG:g}°): "
        + "; ".join(ends) + ". An edge-to-edge parallel stroke leaves its own ends "
        "half-coated, so the arc can even look more even there while it loses paint; with "
        "run-out the parallel film is uniform along the stroke and the arc thins the ends.")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the arcing study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: 3 passes edge to edge at 0° and 45° only, and only the 4 m panel. The grid
            and time step are the full run's, so the key numbers are the same in both modes.

    Returns:
        The study result.
    """
    gun = SprayGun()
    plate = RectangularPlate(resolution=RESOLUTION_M)
    strokes = (("edge to edge", 0.0),) if quick else (("edge to edge", 0.0),
                                                      ("run-out R", gun.radius))
    angles = (0.0, SEED_ARC_DEG) if quick else ANGLES_DEG
    rows, results = sweep(plate, gun, strokes, (PASSES,) if quick else (1, PASSES), angles)
    t_panel, panel_rows = panel_table(plate, gun, PANEL_LENGTHS_M[-1:] if quick
                                      else PANEL_LENGTHS_M)
    stroke0 = strokes[0][0]
    figs = figures(Path(out_dir) / "figures", results, plate, gun, stroke0, angles, quick=quick)
    par, arc = _row(rows, stroke0, PASSES, 0.0), _row(rows, stroke0, PASSES, SEED_ARC_DEG)
    key = {"te_parallel_3pass_edge": par[4], "te_arc45_3pass_edge": arc[4],
           "overspray_arc45_3pass_edge": arc[5], "lost_vs_parallel_arc45_3pass_edge": arc[6],
           "lost_vs_parallel_arc45_long_panel": panel_rows[-1][3]}
    return StudyResult(name=NAME, title="Coating: the arcing claim", intro=intro(rows, strokes),
                       tables=[sweep_table(rows, plate, gun), t_panel], figures=figs,
                       key_numbers=key,
                       sections=verdict(rows, panel_rows, plate, gun, stroke0))
