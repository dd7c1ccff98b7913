"""Study: painting paths and teach-in (seed ch. 5, 7.2–7.6).

Arc lengths against the closed forms and the seed; singularity margins of every scenario; the
teach-in on the conic helix measured against the analytic IK trajectory (the seed calls the
deviations "infinitesimal"); the junction jumps of the overlapped cubics against a C2 spline and
the seed's unjoined cubics; the plate's placement; joint plots in the manner of seed
Figs 7.6–7.9 and 7.16–7.21; a 3-D view of every path with its hand frames.

Key numbers are computed with the same settings in quick and full mode; ``quick`` only lowers
the figure resolution. Round-off residuals (junction jumps) enter the key numbers as decade
bounds (``…_bound``), so that they do not depend on the platform's last bits.

One module per part: :mod:`studies.paths.measure` (spot kinematics and deviations),
:mod:`studies.paths.curves` (arc lengths, scenarios), :mod:`studies.paths.teach_in` (the
helix teach-in and the junctions), :mod:`studies.paths.plate` (the plate) and
:mod:`studies.paths.figures`.
"""

from __future__ import annotations

from pathlib import Path

from spraybench.models import load_robot
from spraybench.models.paths.scenarios import reference_trajectory, scenario_names
from spraybench.models.paths.teach import teach_info
from spraybench.models.paths.trajectory_info import path_info
from spraybench.models.trajectory import SampledTrajectory
from spraybench.studies.base import StudyResult, Table
from spraybench.studies.io import decade_bound
from spraybench.studies.paths.curves import arc_length_table, scenarios_table
from spraybench.studies.paths.figures import paths_figures
from spraybench.studies.paths.measure import (
    nearest_on_polyline,
    rotation_angle_deg,
    teach_deviation,
)
from spraybench.studies.paths.plate import plate_tables
from spraybench.studies.paths.teach_in import helix_schemes, junctions_table, teach_helix_table

#: Time step of the analytic reference in the teach-in comparison [s].
REFERENCE_DT = 0.002


def _intro(helix: SampledTrajectory) -> str:
    """The study's introduction (the wrist-point offset from the helix's trajectory)."""
    info = path_info(helix)
    return (
        "Paths are CasADi expressions r(u); tangent, normal, binormal, curvature and torsion "
        "come from AD, the arc length from Gauss–Legendre quadrature and u(s) from Newton's "
        "method, so the spray spot moves at a constant speed S with s = S·t. The hand frame is "
        "[t b n] with b = n × t; the wrist point is the spot minus (standoff + tool length)·n "
        f"= {info.standoff_m + info.tool_length_m:.2f} m "
        "along the gun axis. Joint velocities are θ̇ = J⁻¹V (3.36, erratum 7) with V the "
        "wrist point's twist; accelerations θ̈ = J⁻¹(A − J̇θ̇). Each trajectory stays on one IK "
        "branch. Teach-in: IK at the knots, chord-length timing (5.11–5.16) and overlapped "
        "cubics (5.17–5.18) joined by the quintic blend w = 10σ³ − 15σ⁴ + 6σ⁵ of erratum 8.")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the paths study (see the module docstring)."""
    out = Path(out_dir)
    dpi = 70 if quick else 110
    robot = load_robot()
    trajs = {name: reference_trajectory(name, robot) for name in scenario_names()}
    taught = teach_info(trajs["teach-helix"]).teach
    reference = reference_trajectory("helix", robot, dt=REFERENCE_DT)
    schemes = helix_schemes(taught)
    tables: list[Table] = []
    key: dict[str, float] = {}
    for table, numbers in (arc_length_table(), scenarios_table(robot, trajs),
                           teach_helix_table(robot, taught, reference, schemes),
                           junctions_table(taught, teach_info(trajs["teach-plate"]).teach)):
        tables.append(table)
        key.update(numbers)
    plate, plate_key = plate_tables(robot, trajs["teach-plate"])
    tables += plate
    key.update(plate_key)
    figures = paths_figures(robot, trajs, taught, reference, schemes, out / "figures", dpi)
    return StudyResult(name="paths", title="Painting paths and teach-in", intro=_intro(
        trajs["helix"]), tables=tables, figures=figures, key_numbers=key)


__all__ = ["decade_bound", "nearest_on_polyline", "rotation_angle_deg", "run",
           "teach_deviation"]
