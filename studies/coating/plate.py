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

from spraybench.models import load_robot
from spraybench.models.paint.coating import CoatingResult, coat_plate
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.gun_history import GunHistory
from spraybench.models.paint.raster import RasterSpec, ideal_raster
from spraybench.models.parts.plate import RectangularPlate
from spraybench.models.paths.scenarios import teach_plate
from spraybench.models.robot.model import Robot
from spraybench.studies.base import Figure, StudyResult, Table
from spraybench.studies.coating.executed import (
    HISTORY_DT_S,
    TRIGGER_BAND_M,
    available_sources,
    coat_source,
    joint_history,
    motion_errors,
)
from spraybench.studies.coating.notes import grid_note
from spraybench.studies.coating.plots import plot_thickness_map

NAME = "coating_plate"
#: Cell of the plate grid [m], in both modes: the headline case's numbers are key numbers.
RESOLUTION_M = 0.002
#: Plate cells of the refinement table [m], full and quick.
REFINEMENT_CELLS_M: tuple[float, ...] = (0.008, 0.004, 0.002, 0.001)
QUICK_REFINEMENT_CELLS_M: tuple[float, ...] = (0.02, 0.01)
#: The fan pattern: exponent and half-angle across the pattern axis [-], [deg].
FAN_BETA_MINOR = 3.0
FAN_HALF_ANGLE_MINOR_DEG = 15.0
#: The robot sources' row labels.
SOURCE_LABELS = {"reference": "taught: teach-plate reference through FK",
                 "closed-loop": "executed: computed-torque closed loop from rest",
                 "ocp": "optimised: painting OCP"}
History = tuple[np.ndarray, np.ndarray, np.ndarray]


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


def metrics_table(plate: RectangularPlate, gun: SprayGun, fig_dir: Path
                  ) -> tuple[Table, CoatingResult]:
    """The ideal raster with the circular gun and with a fan pattern, rolled or not.

    Returns:
        The table and the headline coating (the ideal raster, circular gun).
    """
    spec = RasterSpec()
    base = coat_ideal(plate, gun)
    plot_thickness_map(base, fig_dir / f"{NAME}_ideal.png",
                       title=f"Seed plate, ideal {spec.n_passes}-pass raster, "
                             f"{spec.overlap * 100:.0f} % overlap, {spec.speed:g} m/s")
    rows = [_metric_row(f"ideal raster, circular β = {gun.beta:g}", base)]
    fan = SprayGun(beta=gun.beta, half_angle=gun.half_angle, beta_minor=FAN_BETA_MINOR,
                   half_angle_minor=math.radians(FAN_HALF_ANGLE_MINOR_DEG))
    fan_across = coat_ideal(plate, fan)
    rows.append(_metric_row(f"fan (minor {FAN_HALF_ANGLE_MINOR_DEG:g}°, β {FAN_BETA_MINOR:g}), "
                            "major axis across the stroke", fan_across))
    h = fan_across.history
    rolled = GunHistory(times=h.times, nozzle_positions=h.nozzle_positions, axes=h.axes,
                        pattern_axes=np.broadcast_to(np.asarray(plate.edge_u, float),
                                                     h.axes.shape),
                        trigger=h.trigger)
    fan_along = coat_plate(rolled, plate, fan)
    rows.append(_metric_row("same fan rolled 90°: major axis along the stroke", fan_along))
    width = f"{gun.width * 100:.0f} cm"
    table = Table("metrics", "Film and paint budget", METRIC_COLUMNS, rows, digits=5,
                  note=(f"{grid_note(plate)}. The fan keeps "
                        f"the {width} width along its major axis; rolled along the stroke its "
                        "narrow axis sets the pass spacing's coverage, and the raster "
                        f"(planned for a {width} width) leaves stripes."))
    plot_thickness_map(fan_along, fig_dir / f"{NAME}_fan_rolled.png",
                       title="Fan pattern rolled 90° (major axis along the stroke)")
    return table, base


def refinement_table(base: CoatingResult, gun: SprayGun, *, quick: bool) -> Table:
    """Grid refinement of the ideal raster (``base`` is the case at :data:`RESOLUTION_M`)."""
    rows = []
    for cell in (QUICK_REFINEMENT_CELLS_M if quick else REFINEMENT_CELLS_M):
        r = base if cell == RESOLUTION_M else coat_ideal(seed_plate(cell), gun)
        m = r.metrics
        rows.append([cell * 1000, m.part.mean * 1e6, m.part.cv, m.interior.cv,
                     m.overspray_fraction, m.budget.mass_balance_residual])
    return Table("refinement", "Grid refinement of the ideal raster",
                 ["plate cell [mm]", "part mean [µm]", "part CV [-]", "interior CV [-]",
                  "overspray [-]", "mass-balance residual [-]"], rows, digits=7,
                 note=("The residual compares the surface quadrature (part + margin) with "
                       "the independent ray budget (paint beyond the margin)."))


def _film_key(tag: str, r: CoatingResult) -> dict[str, float]:
    m = r.metrics
    return {f"{tag}_part_mean_um": m.part.mean * 1e6, f"{tag}_part_cv": m.part.cv,
            f"{tag}_interior_cv": m.interior.cv, f"{tag}_overspray": m.overspray_fraction}


def executed_table(robot: Robot, gun: SprayGun, base: CoatingResult,
                   histories: dict[str, History], fig_dir: Path, *, quick: bool
                   ) -> tuple[Table, dict[str, float], list[Figure]]:
    """The plate as taught and as executed by the robot, against the ideal raster.

    Returns:
        The table, its key numbers and the thickness maps of the robot's sources.
    """
    rows = [_metric_row("ideal raster (above)", base)]
    key: dict[str, float] = {}
    figures = []
    for source in available_sources():
        always = source == "reference" and not quick  # an extra row, not a key number
        for trigger in (("passes", "always") if always else ("passes",)):
            r = coat_source(source, robot, gun, resolution=RESOLUTION_M, trigger=trigger,
                            history=histories[source])
            label = SOURCE_LABELS[source]
            rows.append(_metric_row(f"{label} (gun on {trigger})", r))
            tag = source.replace("-", "_")
            if trigger == "passes":
                key.update(_film_key(tag, r))
                fname = f"{NAME}_{tag}.png"
                plot_thickness_map(r, fig_dir / fname, title=f"Seed plate: {label}")
                figures.append(Figure(fname, f"Film thickness of the seed's plate, {label}, "
                                             "gun triggered on the passes."))
    table = Table(
        "executed", "The plate as taught and as executed by the robot", METRIC_COLUMNS,
        rows, digits=5,
        note=("The robot's rows coat the nozzle poses of the joint history "
              f"({HISTORY_DT_S * 1000:g} ms samples) "
              "through the robot's forward kinematics, on the scenario's plate in the base "
              "frame (studies/coating/executed.py). 'gun on passes' sprays while the spray "
              f"spot is within {TRIGGER_BAND_M * 100:g} cm of a pass centre line; 'always' "
              "keeps it on along the "
              "connecting strokes too. The OCP sprays only on its painting phases (the gun is "
              "off on its ramp-up and turnarounds, in both modes). The taught raster stops at "
              "the plate's short edges (no run-out, unlike the ideal raster), so those edges "
              "get a half pattern."))
    return table, key, figures


def motion_errors_table(robot: Robot, gun: SprayGun, histories: dict[str, History]
                        ) -> tuple[Table, dict[str, float]]:
    """How the robot's gun motion breaks the painting rules (standoff, tilt, speed)."""
    rows = []
    key: dict[str, float] = {}
    for source in available_sources():
        tt, qq, planned = histories[source]
        me = motion_errors(robot, tt, qq, teach_plate(), planned=planned)
        rows.append([source, me["standoff_error_mm"], me["tilt_deg"],
                     100 * me["speed_error_rel"]])
        tag = source.replace("-", "_")
        key[f"{tag}_max_standoff_error_mm"] = me["standoff_error_mm"]
        key[f"{tag}_max_speed_error_pct"] = 100 * me["speed_error_rel"]
    table = Table(
        "motion_errors", "How the robot's gun motion breaks the painting rules (gun on)",
        ["source", "max standoff error [mm]", "max gun tilt [deg]", "max spot-speed error [%]"],
        rows, digits=4,
        note=("Measured on the nozzle poses while the gun sprays: standoff along the gun axis "
              f"to the plate plane against {gun.standoff:.2f} m, tilt of the gun axis from the "
              f"plate normal, spot speed on the plate against {RasterSpec().speed:g} m/s. The "
              "largest speed errors sit where "
              "the passes start and end at the raster corners; compare with the sensitivity "
              "study for what such errors do to the film."))
    return table, key


def _intro(base: CoatingResult, gun: SprayGun) -> str:
    m = base.metrics
    return (
        f"The ideal execution of the seed's plate task lays a mean {m.part.mean * 1e6:.2f} µm "
        f"(CV {m.part.cv:.3f} over the part, {m.interior.cv:.3f} over the interior) and "
        f"wastes {m.overspray_fraction:.0%} of the paint: the {gun.width * 100:.0f} cm pattern "
        "is as tall as "
        "the plate, so the outer passes, centred on the plate's long edges, put half their "
        "paint beside it, and the run-out sprays past the ends. This is the reference for "
        "the robot's trajectories.")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the plate study; figures go to ``out_dir/figures/``.

    Args:
        out_dir: output directory.
        quick: a shorter refinement table (the headline case keeps the full grid).

    Returns:
        The study result.
    """
    fig_dir = Path(out_dir) / "figures"
    gun = SprayGun()
    t_main, base = metrics_table(seed_plate(RESOLUTION_M), gun, fig_dir)
    t_ref = refinement_table(base, gun, quick=quick)
    figures = [Figure(f"{NAME}_ideal.png", "Film thickness of the seed's plate (Figure 7.5's "
                      "3-pass teach-in path, executed ideally); white: part, dashed: interior."),
               Figure(f"{NAME}_fan_rolled.png", "The same raster with a fan pattern rolled "
                      "90°: the gun's roll matters for an elliptical pattern.")]
    key = _film_key("ideal", base)
    # the robot's own gun motion: as taught (reference) and as executed (closed loop)
    robot = load_robot()
    histories = {source: joint_history(source, robot) for source in available_sources()}
    t_exec, exec_key, exec_figures = executed_table(robot, gun, base, histories, fig_dir,
                                                    quick=quick)
    t_err, err_key = motion_errors_table(robot, gun, histories)
    return StudyResult(name=NAME, title="Coating: the seed's plate, ideal, taught and "
                       "executed", intro=_intro(base, gun), tables=[t_main, t_exec, t_err, t_ref],
                       figures=figures + exec_figures, key_numbers=key | exec_key | err_key)
