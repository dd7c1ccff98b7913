"""Built-in scenarios by name: ``line``, ``helix``, ``parabola``, ``teach-helix``, ``teach-plate``.

Every module of the workbench uses these names::

    from spraybench.models.paths.scenarios import paint_path, reference_trajectory, scenario_names
    traj = reference_trajectory("helix", robot)          # a SampledTrajectory
    path = paint_path("teach-plate")                     # the raster the knots came from

- ``line``, ``helix``: the seed's curves (:mod:`models.paths.geometry.seed_curves`), spot speed
  0.5 m/s, branch front/elbow-/wrist+ (:data:`models.paths.path_trajectory.SEED_BRANCH`).
- ``parabola``: the seed's curve, but the gun axis is turned by
  :data:`models.paths.geometry.seed_curves.PARABOLA_TILT_DEG` = 20° about the tangent (towards
  +z): with the seed's horizontal gun axis (``n = +N``) the path crosses the wrist singularity
  ``sin q5 = 0`` at ``s = 1.194 m`` on every branch, and no fixed branch reaches both ends. Tilted,
  it runs on front/elbow-/wrist- (elbow up; the elbow-down branch, which suits the opposite tilt,
  puts the elbow below the floor) with ``|sin q5| >= sin 20°``. ``seed_parabola(0)`` is the seed's
  rule.
- ``teach-helix``: 16 knots drawn at random along the helix (seed :data:`HELIX_KNOT_SEED`,
  both ends included, redrawn until no two are closer than :data:`HELIX_KNOT_MIN_GAP_M`),
  taught at 0.5 m/s over the chord length.
- ``teach-plate``: the 44 knots on the inclined 50 × 30 cm plate (:mod:`models.parts.plate`),
  0.5 m/s.

The teach-in knots ship as CSV files in ``models/data/`` (``teach-helix.csv``,
``teach-plate.csv``), written by :func:`write_builtin_knot_files` from the generators here; a
test checks that the shipped files equal the generators' output. Regenerate with::

    python -c "from spraybench.models.paths.scenarios import write_builtin_knot_files as w; w()"
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.parts.plate import RectangularPlate, seed_plate
from spraybench.models.paths.geometry.paint_path import CurvePath, PaintPath
from spraybench.models.paths.geometry.plate_raster import PLATE_SPEED, raster_knots, raster_path
from spraybench.models.paths.geometry.polyline import PolylinePath
from spraybench.models.paths.geometry.seed_curves import (
    PARABOLA_TILT_DEG,
    seed_helix,
    seed_line,
    seed_parabola,
)
from spraybench.models.paths.knots import KnotSet, knots_csv_text, read_knots, write_knots
from spraybench.models.paths.path_trajectory import (
    SEED_BRANCH,
    PathTrajectoryOptions,
    path_trajectory,
)
from spraybench.models.paths.teach import TeachOptions, teach_trajectory
from spraybench.models.robot.ik import Branch
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import data_file
from spraybench.models.trajectory import SampledTrajectory

#: Seed of the teach-in helix knots, their number and their smallest spacing [m].
HELIX_KNOT_SEED = 1995
HELIX_KNOTS = 16
HELIX_KNOT_MIN_GAP_M = 0.02
#: Default spot speed of every scenario [m/s] (the seed's plate speed, 7.6).
SCENARIO_SPEED = PLATE_SPEED


@dataclass(frozen=True)
class Scenario:
    """A built-in scenario.

    Attributes:
        name: the name every module uses.
        kind: ``"path"`` (IK along a smooth curve) or ``"teach"`` (teach-in knots).
        description: one line for reports and ``--help``.
        branch: the default IK branch.
    """

    name: str
    kind: str
    description: str
    branch: Branch = SEED_BRANCH


SCENARIOS: tuple[Scenario, ...] = (
    Scenario("line", "path", "spatial line P1 (1, 1.54, 0) -> P2 (0.1, 2.2, 0.56), constant "
                             "hand frame at 40 deg (7.1-7.2)"),
    Scenario("helix", "path", "conic helix e^u (cos u, sin u, 0.577), u in [15, 45] deg, gun "
                              "along -N (7.3-7.18)"),
    Scenario("parabola", "path", f"spatial parabola (u, 2(u-0.7)^2+1, 0.5), u in [0.1, 1.3], "
                                 f"gun along +N turned {PARABOLA_TILT_DEG:g} deg about T "
                                 f"(7.19-7.29)", Branch(0, -1, -1)),
    Scenario("teach-helix", "teach", f"teach-in: {HELIX_KNOTS} random knots on the conic helix "
                                     "(7.5)"),
    Scenario("teach-plate", "teach", "teach-in: 44 knots on the inclined 50 x 30 cm plate, 3 "
                                     "passes (7.6)"),
)


def scenario_names() -> tuple[str, ...]:
    """The scenario names, in order."""
    return tuple(s.name for s in SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``.

    Raises:
        InputError: an unknown name (lists the valid ones).
    """
    for s in SCENARIOS:
        if s.name == name:
            return s
    raise InputError("scenario", f"unknown scenario {name!r}; valid names: "
                                 f"{', '.join(scenario_names())}")


def teach_plate() -> RectangularPlate:
    """The plate of ``teach-plate`` (:func:`models.parts.plate.seed_plate`)."""
    return seed_plate()


def paint_path(name: str) -> PaintPath:
    """The paint path of a scenario; for the teach-in ones the path the knots were taken from.

    ``teach-helix`` gives the analytic helix (named ``teach-helix``), ``teach-plate`` the raster
    polyline on the plate.

    Raises:
        InputError: an unknown name.
    """
    get_scenario(name)
    if name == "line":
        return seed_line()
    if name == "helix":
        return seed_helix()
    if name == "parabola":
        return seed_parabola(PARABOLA_TILT_DEG)
    if name == "teach-helix":
        h = seed_helix()
        return CurvePath(h.curve, h.hand, name="teach-helix")
    return raster_path(teach_plate())


def helix_knot_arc_lengths(length: float, n: int = HELIX_KNOTS, seed: int = HELIX_KNOT_SEED,
                           min_gap: float = HELIX_KNOT_MIN_GAP_M) -> np.ndarray:
    """``n`` sorted arc lengths on ``[0, length]``: both ends and ``n − 2`` uniform draws.

    Draws repeat (from the same generator) until no two knots are closer than ``min_gap``.
    """
    rng = np.random.default_rng(seed)
    for _ in range(10_000):
        s = np.concatenate([[0.0], np.sort(rng.uniform(0.0, length, n - 2)), [length]])
        if np.diff(s).min() >= min_gap:
            return s
    raise InputError("helix knots", f"no draw with spacing >= {min_gap} m")  # pragma: no cover


def generate_knots(name: str) -> KnotSet:
    """Generate the knots of a teach-in scenario (what the shipped CSV files contain).

    Raises:
        InputError: not a teach-in scenario.
    """
    sc = get_scenario(name)
    if sc.kind != "teach":
        raise InputError("scenario", f"{name!r} has no knots; teach-in scenarios: "
                                     f"{', '.join(s.name for s in SCENARIOS if s.kind == 'teach')}")
    path = paint_path(name)
    if name == "teach-helix":
        s = helix_knot_arc_lengths(path.length)
        fr = path.frame(s)
        return KnotSet(name, fr.p, fr.t, fr.n,
                       f"built-in {name} (seed {HELIX_KNOT_SEED})")
    if not isinstance(path, PolylinePath):  # pragma: no cover - by construction
        raise InputError(name, "the plate raster must be a polyline")
    return raster_knots(path)


def builtin_knot_file(name: str) -> Path:
    """Path of a shipped knot file, ``models/data/<name>.csv``."""
    get_scenario(name)
    return data_file(f"{name}.csv")


def builtin_knot_csv(name: str) -> str:
    """The CSV text the generator gives for a teach-in scenario."""
    return knots_csv_text(generate_knots(name))


def write_builtin_knot_files(directory: str | Path | None = None) -> list[Path]:
    """Write the teach-in knot files (default: the package's ``models/data``)."""
    out = []
    for sc in SCENARIOS:
        if sc.kind == "teach":
            target = (builtin_knot_file(sc.name) if directory is None
                      else Path(directory) / f"{sc.name}.csv")
            out.append(write_knots(target, generate_knots(sc.name)))
    return out


def scenario_knots(name: str) -> KnotSet:
    """The shipped knots of a teach-in scenario (read from ``models/data/<name>.csv``)."""
    sc = get_scenario(name)
    if sc.kind != "teach":
        generate_knots(name)  # raises the InputError
    knots = read_knots(builtin_knot_file(name))
    return KnotSet(name, knots.points, knots.tangents, knots.normals, knots.source, knots.lines)


def _options(cls: type, given: dict[str, Any], scenario: Scenario) -> Any:
    valid = [f.name for f in fields(cls)]
    unknown = sorted(set(given) - set(valid))
    if unknown:
        raise InputError(f"scenario {scenario.name!r} options",
                         f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(valid)}")
    opts = dict(given)
    if isinstance(opts.get("branch"), str):
        opts["branch"] = Branch.parse(opts["branch"])  # InputError naming "branch"
    if opts.get("branch") is None:
        opts["branch"] = scenario.branch
    if scenario.kind == "teach" and opts.get("speed") is None and opts.get("total_time") is None:
        opts["speed"] = SCENARIO_SPEED
    if scenario.kind == "path" and opts.get("speed") is None:
        opts["speed"] = SCENARIO_SPEED
    return cls(**opts)


def reference_trajectory(name: str, robot: Robot | None = None, **options: Any
                         ) -> SampledTrajectory:
    """The joint reference of a scenario.

    Args:
        name: a scenario name (:func:`scenario_names`).
        robot: the robot (default: the seed robot).
        **options: fields of :class:`models.paths.path_trajectory.PathTrajectoryOptions` (path
            scenarios) or :class:`models.paths.teach.TeachOptions` (teach-in scenarios); ``branch``
            may be a label such as ``"front/elbow-/wrist+"``. Defaults: speed 0.5 m/s, the
            scenario's branch.

    Returns:
        The :class:`SampledTrajectory`; its ``meta`` is a
        :class:`models.paths.trajectory_info.PathInfo` (path scenarios) or a
        :class:`models.paths.teach.TeachInfo` (teach-in scenarios, with the exact
        :class:`models.paths.teach.TaughtTrajectory`): the margins, the per-sample surface
        points and tool frames, and the ``path`` (:func:`paint_path`).

    Raises:
        InputError: unknown name or option.
    """
    sc = get_scenario(name)
    rob = load_robot() if robot is None else robot
    if sc.kind == "path":
        opt = _options(PathTrajectoryOptions, options, sc)
        return path_trajectory(rob, paint_path(name), opt)
    topt = _options(TeachOptions, options, sc)
    taught = teach_trajectory(rob, scenario_knots(name), topt)
    return taught.sampled(rob, path=paint_path(name))


__all__ = [
    "HELIX_KNOTS",
    "HELIX_KNOT_SEED",
    "SCENARIOS",
    "Scenario",
    "builtin_knot_csv",
    "builtin_knot_file",
    "generate_knots",
    "get_scenario",
    "helix_knot_arc_lengths",
    "paint_path",
    "reference_trajectory",
    "scenario_knots",
    "scenario_names",
    "teach_plate",
    "write_builtin_knot_files",
]
