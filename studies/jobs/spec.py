"""The job file's sections as frozen dataclasses: one field per TOML key, with unit and default.

A job (:class:`Job`) describes one study: the robot, the part and its placement, the path on
it, the process, the gun, the controller, the painting OCP's settings, the coating grid, the
outputs and the stages to run. Every default is taken from the dataclass that owns it in the
library (:class:`models.paint.gun.SprayGun`, :class:`ocp.control.simulate.SimConfig`,
:class:`ocp.paint.scenario.PaintConfig`, …), so the job file, the CLI and the API agree.

Each field's ``metadata`` holds its unit and one line of documentation; :mod:`studies.jobs.load`
parses and checks the TOML against these fields, and ``docs/job-file.md`` lists them (a test
checks that every field is documented).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.raster import RasterSpec
from spraybench.models.paths.path_trajectory import DEFAULT_DT
from spraybench.models.paths.scenarios import SCENARIO_SPEED
from spraybench.ocp.control.simulate import POLICIES, SimConfig
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.paint.scenario import PaintConfig

#: The stage names of ``[stages] run``, in the order they run.
STAGES: tuple[str, ...] = ("teach", "closed_loop", "ocp", "coat")
#: The stages that make a joint motion (each writes ``trajectory.csv``).
MOTION_STAGES: tuple[str, ...] = ("teach", "closed_loop", "ocp")
#: The ``[part] mesh`` value of the analytic seed plate.
SEED_PLATE = "seed-plate"
#: Mesh length units.
UNITS: dict[str, float] = {"m": 1.0, "mm": 1e-3}
#: The path kinds.
PATH_KINDS: tuple[str, ...] = ("raster", "knots")
#: 1 mL/min in m³/s.
ML_MIN = 1e-6 / 60.0

_GUN = SprayGun()
_SIM = SimConfig()
_PAINT = PaintConfig()
_RASTER = RasterSpec()

Vec3 = tuple[float, float, float]


def doc(unit: str, text: str, kind: str) -> dict[str, str]:
    """A field's metadata: its unit (``-`` for none), one line of documentation, its TOML kind.

    Kinds: ``str``, ``file``, ``float``, ``int``, ``bool``, ``vec3``, ``choice:A|B``,
    ``stages``.
    """
    return {"unit": unit, "doc": text, "kind": kind}


@dataclass(frozen=True)
class PartSpec:
    """``[part]``: the part to paint and where it stands in the robot base frame."""

    mesh: str = field(default=SEED_PLATE, metadata=doc(
        "-", "a mesh file (STL, OBJ, PLY), relative to the job file, or \"seed-plate\" for "
             "the seed's analytic 50 x 30 cm plate", "file"))
    units: str | None = field(default=None, metadata=doc(
        "-", "length unit of the mesh file, \"m\" or \"mm\"; required with a mesh file "
             "(never guessed); the seed plate is in m", "choice:m|mm"))
    position: Vec3 | None = field(default=None, metadata=doc(
        "m", "part frame origin in the robot base frame; required with a mesh file; the "
             "seed plate's default is the seed's placement (its centre at (0, 1.30, 0.80))",
        "vec3"))
    rpy_deg: Vec3 | None = field(default=None, metadata=doc(
        "deg", "part frame orientation: roll, pitch, yaw about the fixed base x, y, z; mesh "
               "default (0, 0, 0); the seed plate's default is the seed's inclination",
        "vec3"))


@dataclass(frozen=True)
class PathSpec:
    """``[path]``: a raster generated on the part, or a knot file."""

    kind: str = field(default="raster", metadata=doc(
        "-", "\"raster\" (generated on the part) or \"knots\" (a knot CSV)",
        "choice:raster|knots"))
    knots: str | None = field(default=None, metadata=doc(
        "-", "knot CSV (x,y,z,tx,ty,tz,nx,ny,nz, base frame, as teach takes it), relative to "
             "the job file; required with kind = \"knots\"", "file"))
    direction: Vec3 = field(default=(1.0, 0.0, 0.0), metadata=doc(
        "-", "pass direction in the part frame (normalised; projected onto the part)", "vec3"))
    overlap: float | None = field(default=None, metadata=doc(
        "-", f"overlap of neighbouring passes, fraction of the pattern width W in [0, 1); "
             f"default {_RASTER.overlap:g} unless spacing_m is given", "float"))
    spacing_m: float | None = field(default=None, metadata=doc(
        "m", "pass spacing, instead of overlap (d = (1 - overlap) W)", "float"))
    margin_m: float = field(default=0.05, metadata=doc(
        "m", "run-out of each pass past the part edges (gun on); the turnarounds between "
             "passes lie there, gun off", "float"))
    knot_spacing_m: float = field(default=0.05, metadata=doc(
        "m", "largest distance between the teach-in knots taken along a raster", "float"))


@dataclass(frozen=True)
class ProcessSpec:
    """``[process]``: the painting process."""

    speed_m_s: float = field(default=SCENARIO_SPEED, metadata=doc(
        "m/s", "spray spot speed along the passes (teach-in: the average over the chord "
               "length)", "float"))
    standoff_m: float = field(default=_GUN.standoff, metadata=doc(
        "m", "nozzle-to-surface distance along the gun axis", "float"))
    dt_s: float = field(default=DEFAULT_DT, metadata=doc(
        "s", "sample interval of the written trajectory.csv files", "float"))


@dataclass(frozen=True)
class GunSpec:
    """``[gun]``: the spray gun (:class:`models.paint.gun.SprayGun`)."""

    beta: float = field(default=_GUN.beta, metadata=doc(
        "-", "profile exponent β > 0 of the beta pattern (1 = uniform disc, 1.5 = parabolic "
             "cross profile)", "float"))
    half_angle_deg: float = field(default=math.degrees(_GUN.half_angle), metadata=doc(
        "deg", "spray cone half angle in (0, 90)", "float"))
    flow_ml_min: float = field(default=round(_GUN.flow_rate / ML_MIN, 9), metadata=doc(
        "mL/min", "solids volume flow while the gun sprays", "float"))

    def gun(self, standoff_m: float) -> SprayGun:
        """The :class:`SprayGun` at the process standoff [m]."""
        return SprayGun(beta=self.beta, half_angle=math.radians(self.half_angle_deg),
                        standoff=standoff_m, flow_rate=self.flow_ml_min * ML_MIN)


@dataclass(frozen=True)
class ControllerSpec:
    """``[controller]``: the closed loop (:class:`ocp.control.simulate.SimConfig`)."""

    horizon_s: float = field(default=_SIM.horizon_s, metadata=doc(
        "s", "time-to-go T of the minimum-energy law", "float"))
    horizon_mode: str = field(default=_SIM.horizon_mode, metadata=doc(
        "-", "\"receding\" (constant T) or \"shrinking\" (T to the next knot)",
        "choice:receding|shrinking"))
    rate_hz: float = field(default=_SIM.rate_hz, metadata=doc(
        "Hz", "controller rate", "float"))
    policy: str = field(default=_SIM.policy, metadata=doc(
        "-", "updating policy of J and k: " + ", ".join(POLICIES),
        "choice:" + "|".join(POLICIES)))
    period_s: float = field(default=_SIM.period_s, metadata=doc(
        "s", "update period of the \"period\" policy", "float"))

    def sim_config(self) -> SimConfig:
        """The :class:`SimConfig` of these settings (the rest at its defaults)."""
        return SimConfig(horizon_s=self.horizon_s, horizon_mode=self.horizon_mode,
                         rate_hz=self.rate_hz, policy=self.policy, period_s=self.period_s)


@dataclass(frozen=True)
class OcpSpec:
    """``[ocp]``: the painting OCP (:class:`ocp.paint.scenario.PaintConfig`)."""

    step_s: float = field(default=_PAINT.phases.step_s, metadata=doc(
        "s", "target interval length on the painting segments", "float"))
    axis_tol_deg: float = field(default=_PAINT.axis_tol_deg, metadata=doc(
        "deg", "gun-axis tolerance about the surface normal", "float"))
    max_iter: int = field(default=SolverOptions().max_iter, metadata=doc(
        "-", "solver iteration limit", "int"))


@dataclass(frozen=True)
class CoatSpec:
    """``[coat]``: the film computation."""

    resolution_m: float = field(default=0.005, metadata=doc(
        "m", "sample cell of the seed plate's film grid (a mesh part is sampled at its "
             "faces)", "float"))
    occlusion: bool = field(default=True, metadata=doc(
        "-", "self-occlusion by ray casting on a mesh part (the flat seed plate cannot shadow "
             "itself: never cast there)", "bool"))


@dataclass(frozen=True)
class OutputSpec:
    """``[outputs]``: the files a user opens."""

    figures: bool = field(default=True, metadata=doc(
        "-", "write the thickness PNG and the 3-D view of robot, part and path", "bool"))
    animation: bool = field(default=False, metadata=doc(
        "-", "write painting.gif: the robot painting with the film growing (slower)", "bool"))


@dataclass(frozen=True)
class StageSpec:
    """``[stages]``: which stages run."""

    run: tuple[str, ...] = field(default=("teach", "closed_loop", "coat"), metadata=doc(
        "-", "stages among " + ", ".join(f'"{s}"' for s in STAGES) + "; they run in that "
             "order (the motion stages first, coat last)", "stages"))


#: The TOML sections and their dataclasses, in the order of the docs.
SECTIONS: dict[str, type] = {"part": PartSpec, "path": PathSpec, "process": ProcessSpec,
                             "gun": GunSpec, "controller": ControllerSpec, "ocp": OcpSpec,
                             "coat": CoatSpec, "outputs": OutputSpec, "stages": StageSpec}
#: Top-level keys (not sections): unit, documentation and kind.
TOP_LEVEL: dict[str, dict[str, str]] = {
    "robot": doc("-", "a built-in robot name (\"paint6r\", \"heavy_wrist\") or a robot TOML "
                      "file relative to the job file; default \"paint6r\"", "str"),
    "name": doc("-", "the job's name in reports; default the file's stem", "str"),
}


@dataclass(frozen=True)
class Job:
    """A parsed job file (:func:`studies.jobs.load.load_job`).

    Attributes:
        name: the job's name.
        source: the job file, or ``None`` for a job built in Python.
        robot: a built-in robot name or a robot file path (resolved against the job file).
        part: the part and its placement.
        path: the path.
        process: the process.
        gun: the gun.
        controller: the closed loop.
        ocp: the painting OCP.
        coat: the film computation.
        outputs: the written figures.
        stages: the stages to run.
    """

    name: str = "job"
    source: Path | None = None
    robot: str = "paint6r"
    part: PartSpec = field(default_factory=PartSpec)
    path: PathSpec = field(default_factory=PathSpec)
    process: ProcessSpec = field(default_factory=ProcessSpec)
    gun: GunSpec = field(default_factory=GunSpec)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    ocp: OcpSpec = field(default_factory=OcpSpec)
    coat: CoatSpec = field(default_factory=CoatSpec)
    outputs: OutputSpec = field(default_factory=OutputSpec)
    stages: StageSpec = field(default_factory=StageSpec)

    def as_dict(self) -> dict[str, Any]:
        """JSON form: the top-level keys and every section's fields."""
        out: dict[str, Any] = {"name": self.name, "source": None if self.source is None
                               else str(self.source), "robot": self.robot}
        for sec in SECTIONS:
            spec = getattr(self, sec)
            out[sec] = {f.name: _jsonable(getattr(spec, f.name)) for f in fields(spec)}
        return out


def _jsonable(v: Any) -> Any:
    return list(v) if isinstance(v, tuple) else v


__all__ = [
    "MOTION_STAGES",
    "PATH_KINDS",
    "SECTIONS",
    "SEED_PLATE",
    "STAGES",
    "TOP_LEVEL",
    "UNITS",
    "CoatSpec",
    "ControllerSpec",
    "GunSpec",
    "Job",
    "OcpSpec",
    "OutputSpec",
    "PartSpec",
    "PathSpec",
    "ProcessSpec",
    "StageSpec",
]
