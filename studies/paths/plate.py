"""Tables of the teach-in on the seed's inclined plate: placement, raster and deviation.

The plate's placement in the base frame, its raster and the margins along the taught
trajectory, and the spot's deviation from the raster by distance from the nearest corner
(the overlapped cubics against the C2 spline).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spraybench.models.parts.plate import PLATE_GUN_AXIS, PLATE_SIZE
from spraybench.models.paths.geometry.plate_raster import (
    PLATE_PASSES,
    PLATE_PATTERN_WIDTH,
    PLATE_SPEED,
    pass_spacing,
    pattern_overlap,
)
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.joint_splines import CubicSplineC2
from spraybench.models.paths.scenarios import paint_path, teach_plate
from spraybench.models.paths.teach import TaughtTrajectory, teach_info
from spraybench.models.robot.model import Robot
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import Table
from spraybench.studies.paths.measure import CORNER_ZONES_M, plate_statistics


def _signed(x: float, fmt: str) -> str:
    """A number with a typographic minus."""
    return format(x, fmt).replace("-", "−")


def placement_table() -> Table:
    """The plate's corners, centre and outward normal in the base frame."""
    plate = teach_plate()
    rows: list[list[Any]] = []
    for k, c in enumerate(plate.corners()):
        rows.append([f"corner {k + 1}", c[0], c[1], c[2], float(np.linalg.norm(c))])
    cc = plate.center
    rows.append(["centre", cc[0], cc[1], cc[2], float(np.linalg.norm(cc))])
    nn = plate.normal
    rows.append(["outward normal", nn[0], nn[1], nn[2], ""])
    gx, gy, gz = PLATE_GUN_AXIS
    size_u, size_v = PLATE_SIZE
    return Table(
        "plate_placement", "The inclined plate: placement (base frame)",
        ["point", "x [m]", "y [m]", "z [m]", "distance from base [m]"], rows,
        note=f"{size_u * 100:.0f} × {size_v * 100:.0f} cm, inclined "
             f"{math.degrees(math.acos(abs(nn[2]))):.0f}° from the "
             "horizontal, facing the robot; stroke tangent T = −î, gun axis "
             f"N_H = ({_signed(gx, 'g')}, {_signed(gy, '.3f')}, {_signed(gz, 'g')}) "
             "(erratum 3), both constant. Placed on a 10 cm grid of "
             "centres for the smallest largest cond(J) on the default branch.")


def plate_raster() -> PolylinePath:
    """The plate's raster path."""
    raster = paint_path("teach-plate")
    if not isinstance(raster, PolylinePath):  # pragma: no cover - by construction
        raise TypeError("the teach-plate path must be a polyline")
    return raster


def raster_table(taught: TaughtTrajectory, reference: SampledTrajectory,
                 stats: dict[str, Any]) -> Table:
    """The raster and the margins along the taught trajectory.

    Args:
        taught: the teach-in on the plate.
        reference: the teach-plate reference trajectory (its margins in its ``TeachInfo``).
        stats: :func:`studies.paths.measure.plate_statistics` of the overlapped cubics.
    """
    pm = teach_info(reference)
    chords = np.diff(taught.chord)
    rows: list[list[Any]] = [
        ["passes", PLATE_PASSES], ["pass spacing [m]", pass_spacing(teach_plate(), PLATE_PASSES)],
        ["spray pattern width [m]", PLATE_PATTERN_WIDTH],
        ["pattern overlap [%]",
         100 * pattern_overlap(teach_plate(), PLATE_PASSES, PLATE_PATTERN_WIDTH)],
        ["raster length [m]", plate_raster().length], ["knots", len(taught.knots)],
        ["smallest / largest knot spacing [mm]",
         f"{chords.min() * 1000:.1f} / {chords.max() * 1000:.1f}"],
        [f"task time at {PLATE_SPEED:g} m/s [s]", taught.duration],
        ["branch", pm.branch],
        ["min |sin q5| along the trajectory", pm.min_abs_sin_q5],
        ["min |sin q3|", pm.min_abs_sin_q3],
        ["max cond(J)", pm.max_cond_jacobian],
        ["slowest spot speed [m/s]", stats["min_speed_m_s"]],
        ["max tool-frame error [deg]", stats["orientation_error_deg"]],
        ["max |qd| [rad/s]", stats["max_abs_qd_rad_s"]],
        ["max |qdd| [rad/s²]", stats["max_abs_qdd_rad_s2"]],
    ]
    return Table("plate_teach", "Teach-in on the plate: raster and margins",
                 ["quantity", "value"], rows)


def deviation_table(stats: dict[str, Any], spline_stats: dict[str, Any]) -> Table:
    """The spot's deviation from the raster by distance from the nearest corner.

    Args:
        stats: :func:`studies.paths.measure.plate_statistics` of the overlapped cubics.
        spline_stats: the same of the C2 spline.
    """
    rows = []
    for label, st in (("overlapped cubics (default)", stats),
                      ("C2 spline, not-a-knot", spline_stats)):
        for z, (dmm, spct) in st["zones"].items():
            rows.append([label, "everywhere" if z == 0 else f">= {z * 100:.0f} cm", dmm, spct])
    return Table(
        "plate_deviation", "Teach-in on the plate: deviation from the raster, by distance from "
                           "the nearest corner",
        ["scheme", "distance from a corner", "max distance of the spot from the raster [mm]",
         "max spot speed error [%]"], rows,
        note="The raster turns by 90° at its corners; the cubics through the knots there round "
             "the corners off, so the spot leaves the raster and changes speed near them, and "
             "the joint accelerations peak there. The overlapped cubics are local: "
             f"{CORNER_ZONES_M[-1] * 100:.0f} cm from a "
             "corner the spot is back on the raster at constant speed. The global spline rings "
             "on along the passes.")


def plate_tables(robot: Robot, reference: SampledTrajectory
                 ) -> tuple[list[Table], dict[str, float]]:
    """The plate's three tables (placement, raster, deviation) and their key numbers.

    Args:
        robot: the robot.
        reference: the teach-plate reference trajectory (its ``TeachInfo`` holds the teach-in).

    Returns:
        The tables in report order and the key numbers.
    """
    taught = teach_info(reference).teach
    raster = plate_raster()
    st = plate_statistics(robot, taught, raster)
    st_spline = plate_statistics(robot, taught, raster,
                                 CubicSplineC2(taught.knot_times, taught.knot_q))
    plate = teach_plate()
    far = CORNER_ZONES_M[-1]
    key = {
        "teach_plate_knots": float(len(taught.knots)),
        "teach_plate_pass_spacing_m": pass_spacing(plate, PLATE_PASSES),
        "teach_plate_overlap_pct": 100 * pattern_overlap(plate, PLATE_PASSES,
                                                         PLATE_PATTERN_WIDTH),
        "teach_plate_center_distance_m": float(np.linalg.norm(plate.center)),
        "teach_plate_min_abs_sin_q5": teach_info(reference).min_abs_sin_q5,
        "teach_plate_max_path_deviation_mm": st["zones"][0.0][0],
        "teach_plate_max_speed_error_pct": st["zones"][0.0][1],
        "teach_plate_max_path_deviation_10cm_from_corners_mm": st["zones"][far][0],
        "teach_plate_spline_max_path_deviation_10cm_from_corners_mm": st_spline["zones"][far][0],
    }
    tables = [placement_table(), raster_table(taught, reference, st),
              deviation_table(st, st_spline)]
    return tables, key


__all__ = ["deviation_table", "placement_table", "plate_tables", "raster_table"]
