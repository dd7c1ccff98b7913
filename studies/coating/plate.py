"""The seed's plate (30 × 50 cm, 3 passes, 30 cm spray width, 0.5 m/s), ideally executed.

This is the coating baseline the robot's reference, closed-loop and OCP trajectories will
be measured against (their gun-pose histories go through the same
:func:`models.paint.coating.coat_plate`). The ideal raster
(:func:`models.paint.raster.ideal_raster`) paints the plate with straight passes along its 50 cm
edge, the gun perpendicular at a constant 0.20 m standoff, 50 % overlap, run-out R beyond the plate
ends, trigger off between passes. The study reports the film and paint budget, their convergence
under grid refinement, and what an elliptical (fan) pattern and its roll do to the same raster.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.paint.coating import CoatingResult, coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.raster import ideal_raster
from spraybench.models.parts.plate import RectangularPlate
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.plots import plot_thickness_map

NAME = "coating_plate"


def seed_plate(resolution: float = 0.002) -> RectangularPlate:
    """The seed's 30 × 50 cm plate in its own frame (u along the 50 cm edge).

    Args:
        resolution: cell size [m].

    Returns:
        The plate, with a 10 cm margin and a 5 cm edge band.
    """
    return RectangularPlate(size_u=0.50, size_v=0.30, resolution=resolution, margin=0.10,
                            edge_band=0.05)


def coat_ideal(plate: RectangularPlate, gun: SprayGun, *, n_passes: int = 3,
               overlap: float = 0.5, speed: float = 0.5,
               max_step: float | None = None) -> CoatingResult:
    """Coat a plate with the ideal raster.

    Args:
        plate: the plate.
        gun: the gun.
        n_passes: number of passes.
        overlap: overlap fraction of W [-].
        speed: nozzle speed [m/s].
        max_step: footprint motion per time sample [m] (default R/100).

    Returns:
        The coating.
    """
    hist = ideal_raster(plate, gun, n_passes=n_passes, overlap=overlap, speed=speed)
    return coat_plate(hist, plate, gun, max_step=max_step)


def _metric_row(label: str, r: CoatingResult) -> list[Any]:
    m = r.metrics
    return [label, m.part.mean * 1e6, m.part.cv, m.part.min * 1e6, m.part.max * 1e6,
            m.interior.mean * 1e6, m.interior.cv, m.overspray_fraction,
            m.budget.on_margin / m.budget.emitted, m.budget.mass_balance_residual]


METRIC_COLUMNS = ["case", "part mean [µm]", "part CV [-]", "part min [µm]", "part max [µm]",
                  "interior mean [µm]", "interior CV [-]", "overspray [-]",
                  "on margin / emitted [-]", "mass-balance residual [-]"]


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the plate study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: a 10 mm grid instead of 2 mm, a coarse time step and a shorter refinement.

    Returns:
        The study result.
    """
    fig_dir = Path(out_dir) / "figures"
    gun = SprayGun()
    # the headline case uses the full grid in both modes (its numbers are key numbers);
    # quick mode only shortens the refinement table
    res = 0.002
    step = None
    plate = seed_plate(res)
    base = coat_ideal(plate, gun, max_step=step)
    plot_thickness_map(base, fig_dir / f"{NAME}_ideal.png",
                       title="Seed plate, ideal 3-pass raster, 50 % overlap, 0.5 m/s")
    rows = [_metric_row("ideal raster, circular β = 1.5", base)]

    fan = SprayGun(beta=1.5, half_angle=gun.half_angle, beta_minor=3.0,
                   half_angle_minor=math.radians(15.0))
    fan_across = coat_ideal(plate, fan, max_step=step)
    rows.append(_metric_row("fan (minor 15°, β 3), major axis across the stroke", fan_across))
    h = fan_across.history
    rolled = GunHistory(times=h.times, nozzle_positions=h.nozzle_positions, axes=h.axes,
                        pattern_axes=np.broadcast_to(np.asarray(plate.edge_u, float),
                                                     h.axes.shape),
                        trigger=h.trigger)
    fan_along = coat_plate(rolled, plate, fan, max_step=step)
    rows.append(_metric_row("same fan rolled 90°: major axis along the stroke", fan_along))
    t_main = Table("metrics", "Film and paint budget", METRIC_COLUMNS, rows, digits=5,
                   note=(f"{res * 1000:g} mm grid, 10 cm margin, 5 cm edge band. The fan keeps "
                         "the 30 cm width along its major axis; rolled along the stroke its "
                         "narrow axis sets the pass spacing's coverage, and the raster "
                         "(planned for a 30 cm width) leaves stripes."))
    plot_thickness_map(fan_along, fig_dir / f"{NAME}_fan_rolled.png",
                       title="Fan pattern rolled 90° (major axis along the stroke)")

    ref_rows = []
    for cell in ((0.02, 0.01) if quick else (0.008, 0.004, 0.002, 0.001)):
        r = base if cell == res else coat_ideal(seed_plate(cell), gun, max_step=step)
        m = r.metrics
        ref_rows.append([cell * 1000, m.part.mean * 1e6, m.part.cv, m.interior.cv,
                         m.overspray_fraction, m.budget.mass_balance_residual])
    t_ref = Table("refinement", "Grid refinement of the ideal raster",
                  ["plate cell [mm]", "part mean [µm]", "part CV [-]", "interior CV [-]",
                   "overspray [-]", "mass-balance residual [-]"], ref_rows, digits=7,
                  note=("The residual compares the surface quadrature (part + margin) with "
                        "the independent ray budget (paint beyond the margin)."))
    m = base.metrics
    figures = [Figure(f"{NAME}_ideal.png", "Film thickness of the seed's plate (Figure 7.5's "
                      "3-pass teach-in path, executed ideally); white: part, dashed: interior."),
               Figure(f"{NAME}_fan_rolled.png", "The same raster with a fan pattern rolled "
                      "90°: the gun's roll matters for an elliptical pattern.")]
    intro = (
        f"The ideal execution of the seed's plate task lays a mean {m.part.mean * 1e6:.2f} µm "
        f"(CV {m.part.cv:.3f} over the part, {m.interior.cv:.3f} over the interior) and "
        f"wastes {m.overspray_fraction:.0%} of the paint: the 30 cm pattern is as tall as "
        "the plate, so the outer passes, centred on the plate's long edges, put half their "
        "paint beside it, and the run-out sprays past the ends. This is the reference for "
        "the robot's trajectories.")
    key = {"ideal_part_mean_um": m.part.mean * 1e6, "ideal_part_cv": m.part.cv,
           "ideal_interior_cv": m.interior.cv, "ideal_overspray": m.overspray_fraction}

    # the robot's own gun motion: as taught (reference) and as executed (closed loop)
    from spraybench.models import load_robot
    from spraybench.studies.coating.executed import available_sources, coat_source, joint_history

    robot = load_robot()
    exec_rows = [_metric_row("ideal raster (above)", base)]
    histories = {source: joint_history(source, robot) for source in available_sources()}
    for source in available_sources():
        always = source == "reference" and not quick  # an extra row, not a key number
        for trigger in (("passes", "always") if always else ("passes",)):
            r = coat_source(source, robot, gun, resolution=res, max_step=step,
                            trigger=trigger, history=histories[source])
            label = {"reference": "taught: teach-plate reference through FK",
                     "closed-loop": "executed: computed-torque closed loop from rest",
                     "ocp": "optimised: painting OCP"}[source]
            exec_rows.append(_metric_row(f"{label} (gun on {trigger})", r))
            mm = r.metrics
            tag = source.replace("-", "_")
            if trigger == "passes":
                key[f"{tag}_part_mean_um"] = mm.part.mean * 1e6
                key[f"{tag}_part_cv"] = mm.part.cv
                key[f"{tag}_interior_cv"] = mm.interior.cv
                key[f"{tag}_overspray"] = mm.overspray_fraction
                fname = f"{NAME}_{tag}.png"
                plot_thickness_map(r, fig_dir / fname, title=f"Seed plate: {label}")
                figures.append(Figure(fname, f"Film thickness of the seed's plate, {label}, "
                                             "gun triggered on the passes."))
    from spraybench.models.paths.scenarios import teach_plate
    from spraybench.studies.coating.executed import motion_errors

    err_rows = []
    for source in available_sources():
        tt, qq, planned = histories[source]
        me = motion_errors(robot, tt, qq, teach_plate(), planned=planned)
        err_rows.append([source, me["standoff_error_mm"], me["tilt_deg"],
                         100 * me["speed_error_rel"]])
        tag = source.replace("-", "_")
        key[f"{tag}_max_standoff_error_mm"] = me["standoff_error_mm"]
        key[f"{tag}_max_speed_error_pct"] = 100 * me["speed_error_rel"]
    t_err = Table(
        "motion_errors", "How the robot's gun motion breaks the painting rules (gun on)",
        ["source", "max standoff error [mm]", "max gun tilt [deg]", "max spot-speed error [%]"],
        err_rows, digits=4,
        note=("Measured on the nozzle poses while the gun sprays: standoff along the gun axis "
              "to the plate plane against 0.20 m, tilt of the gun axis from the plate normal, "
              "spot speed on the plate against 0.5 m/s. The largest speed errors sit where "
              "the passes start and end at the raster corners; compare with the sensitivity "
              "study for what such errors do to the film."))
    t_exec = Table(
        "executed", "The plate as taught and as executed by the robot", METRIC_COLUMNS,
        exec_rows, digits=5,
        note=("The robot's rows coat the nozzle poses of the joint history (1 ms samples) "
              "through the robot's forward kinematics, on the scenario's plate in the base "
              "frame (studies/coating/executed.py). 'gun on passes' sprays while the spray "
              "spot is within 1 cm of a pass centre line; 'always' keeps it on along the "
              "connecting strokes too. The OCP sprays only on its painting phases (the gun is "
              "off on its ramp-up and turnarounds, in both modes). The taught raster stops at "
              "the plate's short edges (no run-out, unlike the ideal raster), so those edges "
              "get a half pattern."))
    return StudyResult(name=NAME, title="Coating: the seed's plate, ideal, taught and "
                       "executed", intro=intro, tables=[t_main, t_exec, t_err, t_ref],
                       figures=figures, key_numbers=key)
