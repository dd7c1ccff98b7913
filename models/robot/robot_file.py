"""Robot description files (TOML): schema, validation and the parameter dataclasses.

The schema is exact (see ``docs/robot-file.md``)::

    name = "paint6r"
    gravity = [0.0, 0.0, -9.81]        # m/s^2, base frame
    [tool]
    length = 0.10                      # m, wrist point (frame-6 origin) to nozzle, along z6
    standoff = 0.20                    # m, nozzle to the painted surface along z6
    thrust = 0.0                       # N, paint reaction force on the gun, along -z6
    [[link]]                           # exactly six, base to gun; standard DH
    a = 0.0                            # m
    d = 0.30                           # m
    alpha_deg = 90.0
    mass = 20.0                        # kg
    com = [0.0, -0.15, 0.0]            # m, centre of mass in frame i
    inertia = [ixx, iyy, izz, ixy, ixz, iyz]   # kg m^2, tensor entries about the com
    limits_deg = [-180.0, 180.0]
    max_speed_deg_s = 180.0            # optional: |joint rate| limit, deg/s
    max_torque_Nm = 400.0              # optional: |actuator torque| limit, N m

Every problem is reported as :class:`models.exceptions.RobotFileError` naming the file, the
field and the reason, with a hint on how to fix it. A value plausible only in another unit
(``alpha_deg = 1.5708``, ``a = 1000``) loads, with a
:class:`models.exceptions.UnitWarning` (:func:`warn_units`; the rules are in
``docs/robot-file.md``).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import RobotFileError
from spraybench.models.fileio import decode_text
from spraybench.models.robot.fields import (
    N_JOINTS,
    check_fields,
    check_inertia,
    number,
    optional_positive,
    parse_drives,
    vector,
)
from spraybench.models.robot.joints import Drive, Joint, dh_joints, inertia_tensor
from spraybench.models.robot.urdf.read import read_urdf_chain
from spraybench.models.tolerances import (
    DH_TWIST_TOL_DEG,
    MAX_PLAUSIBLE_LENGTH_M,
    MAX_PLAUSIBLE_MASS_KG,
)
from spraybench.models.validate import degrees_not_radians, plausible_magnitude

__all__ = ["N_JOINTS", "LinkParams", "RobotParams", "ToolParams", "data_file", "parse_robot",
           "read_robot_file", "robot_to_toml", "seed_robot_path", "warn_units"]

_TOP_FIELDS = ("name", "gravity", "tool", "link")
#: Fields of the URDF form (``docs/urdf-robots.md``).
URDF_FORM_FIELDS = ("name", "urdf", "base_link", "tip_link", "gravity", "tool")
#: Optional top-level tables of either form.
OPTIONAL_TOP_FIELDS = ("drives",)
_TOOL_FIELDS = ("length", "standoff", "thrust")
_LINK_FIELDS = ("a", "d", "alpha_deg", "mass", "com", "inertia", "limits_deg")
#: Optional fields of a ``[[link]]``: the actuator limits.
OPTIONAL_LINK_FIELDS = ("max_speed_deg_s", "max_torque_Nm")


@dataclass(frozen=True)
class ToolParams:
    """The spray gun.

    Attributes:
        length: wrist point (frame-6 origin) to nozzle, along z6 [m].
        standoff: nozzle to the painted surface, along z6 [m].
        thrust: paint reaction force on the gun, acting along -z6 at the nozzle [N].
    """

    length: float
    standoff: float
    thrust: float


@dataclass(frozen=True)
class LinkParams:
    """One link: standard DH ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)`` plus inertia.

    Attributes:
        a: DH link length [m].
        d: DH link offset [m].
        alpha: DH twist [rad].
        mass: link mass [kg].
        com: centre of mass in frame i [m].
        inertia: tensor entries (ixx, iyy, izz, ixy, ixz, iyz) about the com, frame-i axes
            [kg m^2]. ``ixy`` is the tensor element ``-∫xy dm`` (URDF convention).
        limits: joint limits (lower, upper) [rad].
        max_speed: joint-rate limit |q̇| ≤ max_speed [rad/s], or ``None`` (not given).
        max_torque: actuator limit |τ| ≤ max_torque [N m], or ``None`` (not given).
    """

    a: float
    d: float
    alpha: float
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    limits: tuple[float, float]
    max_speed: float | None = None
    max_torque: float | None = None

    def inertia_matrix(self) -> np.ndarray:
        """The 3x3 inertia tensor about the com in frame-i axes [kg m^2]."""
        return inertia_tensor(self.inertia)


@dataclass(frozen=True)
class RobotParams:
    """All parameters of a 6R robot: six DH links, or a URDF chain.

    Attributes:
        name: robot name.
        gravity: gravitational acceleration in the base frame [m/s^2].
        tool: the spray gun.
        links: exactly six DH links, base to gun (empty for a URDF robot).
        source: the file the parameters came from (``None`` if built in code).
        chain: the six joints of a URDF robot (``None`` for a DH robot, whose joints follow
            from ``links``; see :attr:`joints`).
        drives: per-joint drives (armature, friction), or ``None`` (none, as in the seed).
        urdf: the URDF file of a URDF robot.
    """

    name: str
    gravity: tuple[float, float, float]
    tool: ToolParams
    links: tuple[LinkParams, ...]
    source: str | None = None
    chain: tuple[Joint, ...] | None = None
    drives: tuple[Drive, ...] | None = None
    urdf: str | None = None

    @cached_property
    def joints(self) -> tuple[Joint, ...]:
        """The six joints the kinematics and dynamics use (:mod:`models.robot.joints`).

        Built once per instance (a frozen dataclass without slots keeps it in ``__dict__``;
        :func:`dataclasses.replace` makes a new instance, so it never goes stale).
        """
        return self.chain if self.chain is not None else dh_joints(self.links)

    @property
    def drive_list(self) -> tuple[Drive, ...] | None:
        """The drives, or ``None`` when there are none or all are zero."""
        if self.drives is None or all(d.is_zero for d in self.drives):
            return None
        return self.drives

    @property
    def limits(self) -> np.ndarray:
        """Joint limits as a (6, 2) array [rad]."""
        return np.array([jt.limits for jt in self.joints])

    @property
    def rate_limits(self) -> np.ndarray | None:
        """The file's joint-rate limits (6,) [rad/s], or ``None`` if no link gives one.

        A joint without ``max_speed_deg_s`` has ``inf``.
        """
        return _actuator_limits([jt.max_speed for jt in self.joints])

    @property
    def torque_limits(self) -> np.ndarray | None:
        """The file's actuator torque limits (6,) [N m], or ``None`` if no link gives one.

        A joint without ``max_torque_Nm`` has ``inf``.
        """
        return _actuator_limits([jt.max_torque for jt in self.joints])

    def ik_unsupported_reason(self, tol: float = 1e-12) -> str | None:
        """Why the closed-form IK (seed 3.4-3.25) cannot handle this DH structure.

        The closed form needs the seed's structure: ``a1 = 0``, ``alpha = (90, 0, 0, -90, 90,
        0)`` degrees, ``d2 = … = d6 = 0``, ``a5 = a6 = 0`` and ``a2, a3 > 0``. ``d1`` and ``a4``
        are free.

        Returns:
            ``None`` if supported, else a sentence naming the first offending field.
        """
        if self.chain is not None:
            return "the robot is a URDF chain; the closed form needs the seed's DH structure"
        expected_alpha = (90.0, 0.0, 0.0, -90.0, 90.0, 0.0)
        for i, (lk, al) in enumerate(zip(self.links, expected_alpha, strict=True), start=1):
            if abs(math.degrees(lk.alpha) - al) > DH_TWIST_TOL_DEG:
                return (f"link[{i}].alpha_deg is {math.degrees(lk.alpha):g}, "
                        f"the closed form needs {al:g}")
        if abs(self.links[0].a) > tol:
            return f"link[1].a is {self.links[0].a:g}, the closed form needs 0"
        for i in (2, 3, 4, 5, 6):
            if abs(self.links[i - 1].d) > tol:
                return f"link[{i}].d is {self.links[i - 1].d:g}, the closed form needs 0"
        for i in (5, 6):
            if abs(self.links[i - 1].a) > tol:
                return f"link[{i}].a is {self.links[i - 1].a:g}, the closed form needs 0"
        for i in (2, 3):
            if self.links[i - 1].a <= tol:
                return f"link[{i}].a is {self.links[i - 1].a:g}, the closed form needs > 0"
        return None


def _actuator_limits(values: list[float | None]) -> np.ndarray | None:
    if all(v is None for v in values):
        return None
    return np.array([math.inf if v is None else v for v in values])


def seed_robot_path() -> Path:
    """Path of the shipped seed robot file ``models/data/paint6r.toml``."""
    return Path(str(resources.files("spraybench.models") / "data" / "paint6r.toml"))


def data_file(name: str) -> Path:
    """Path of a file shipped in ``models/data``."""
    return Path(str(resources.files("spraybench.models") / "data" / name))


# ----------------------------------------------------------------------------- parsing

def _radians(deg: float | None) -> float | None:
    return None if deg is None else math.radians(deg)


def parse_tool(path: Path | None, tool_raw: Any) -> ToolParams:
    """The ``[tool]`` table (both forms): ``length`` >= 0 m, ``standoff`` > 0 m, ``thrust`` N."""
    check_fields(path, "tool", tool_raw, _TOOL_FIELDS)
    tool = ToolParams(
        length=number(path, "tool.length", tool_raw["length"]),
        standoff=number(path, "tool.standoff", tool_raw["standoff"]),
        thrust=number(path, "tool.thrust", tool_raw["thrust"]),
    )
    if tool.length < 0.0:
        raise RobotFileError(path, "tool.length", f"must be >= 0 m, got {tool.length:g}")
    if tool.standoff <= 0.0:
        raise RobotFileError(
            path, "tool.standoff", f"must be > 0 m (typical 0.15-0.30), got {tool.standoff:g}"
        )
    return tool


def parse_robot(data: dict[str, Any], path: Path | None = None) -> RobotParams:
    """Validate a parsed TOML document and build :class:`RobotParams`.

    Args:
        data: the TOML document as a dict.
        path: the file name, for error messages.

    Raises:
        RobotFileError: on any missing/unknown field, wrong type, wrong link count,
            non-positive mass, an actuator limit that is not a finite number > 0, or an
            inertia that no rigid body can have; for the URDF form (a ``urdf`` field), see
            :func:`parse_urdf_form`.
    """
    if isinstance(data, dict) and "urdf" in data:
        return parse_urdf_form(data, path)
    check_fields(path, "", data, _TOP_FIELDS, OPTIONAL_TOP_FIELDS)
    name = data["name"]
    if not isinstance(name, str) or not name.strip():
        raise RobotFileError(path, "name", f"must be a non-empty string, got {name!r}")
    gravity = vector(path, "gravity", data["gravity"], 3)

    tool = parse_tool(path, data["tool"])

    links_raw = data["link"]
    if not isinstance(links_raw, list):
        raise RobotFileError(path, "link", "must be an array of tables written as [[link]]")
    if len(links_raw) != N_JOINTS:
        raise RobotFileError(
            path, "link",
            f"needs exactly {N_JOINTS} [[link]] tables (base to gun), got {len(links_raw)}",
        )
    links = []
    for i, raw in enumerate(links_raw, start=1):
        where = f"link[{i}]"
        check_fields(path, where, raw, _LINK_FIELDS, OPTIONAL_LINK_FIELDS)
        mass = number(path, f"{where}.mass", raw["mass"])
        if mass <= 0.0:
            raise RobotFileError(path, f"{where}.mass", f"must be > 0 kg, got {mass:g}")
        inertia = vector(path, f"{where}.inertia", raw["inertia"], 6)
        lims = vector(path, f"{where}.limits_deg", raw["limits_deg"], 2)
        if not lims[0] < lims[1]:
            raise RobotFileError(
                path, f"{where}.limits_deg", f"lower limit must be < upper, got {list(lims)}"
            )
        link = LinkParams(
            a=number(path, f"{where}.a", raw["a"]),
            d=number(path, f"{where}.d", raw["d"]),
            alpha=math.radians(number(path, f"{where}.alpha_deg", raw["alpha_deg"])),
            mass=mass,
            com=vector(path, f"{where}.com", raw["com"], 3),  # type: ignore[arg-type]
            inertia=inertia,  # type: ignore[arg-type]
            limits=(math.radians(lims[0]), math.radians(lims[1])),
            max_speed=_radians(optional_positive(path, where, raw, "max_speed_deg_s",
                                                  "deg/s")),
            max_torque=optional_positive(path, where, raw, "max_torque_Nm", "N m"),
        )
        check_inertia(path, f"{where}.inertia", link.inertia_matrix())
        links.append(link)
    params = RobotParams(
        name=name.strip(),
        gravity=gravity,  # type: ignore[arg-type]
        tool=tool,
        links=tuple(links),
        source=str(path) if path is not None else None,
        drives=parse_drives(path, data.get("drives")),
    )
    warn_units(params, path)
    return params


def _text(path: Path | None, data: dict[str, Any], key: str) -> str:
    value = data[key]
    if not isinstance(value, str) or not value.strip():
        raise RobotFileError(path, key, f"must be a non-empty string, got {value!r}")
    return value.strip()


def parse_urdf_form(data: dict[str, Any], path: Path | None = None) -> RobotParams:
    """The URDF form of a robot file (``docs/urdf-robots.md``).

    Fields: ``name``, ``urdf`` (relative to the TOML file), ``base_link``, ``tip_link``
    (frame 6), ``gravity``, ``[tool]`` and the optional ``[drives]`` (whose fields override
    the URDF's ``<dynamics>``); the chain is read by
    :func:`models.robot.urdf.read.read_urdf_chain`.

    Raises:
        RobotFileError: a field of the TOML or an element of the URDF is wrong (one line).
    """
    check_fields(path, "", data, URDF_FORM_FIELDS, OPTIONAL_TOP_FIELDS)
    urdf = Path(_text(path, data, "urdf"))
    if not urdf.is_absolute():
        urdf = (path.parent if path is not None else Path.cwd()) / urdf
    gravity = vector(path, "gravity", data["gravity"], 3)
    tool = parse_tool(path, data["tool"])
    chain = read_urdf_chain(urdf, _text(path, data, "base_link"), _text(path, data, "tip_link"))
    params = RobotParams(name=_text(path, data, "name"), gravity=gravity,  # type: ignore[arg-type]
                         tool=tool, links=(), source=str(path) if path is not None else None,
                         chain=chain.joints, urdf=str(urdf),
                         drives=parse_drives(path, data.get("drives"), chain.drives))
    warn_units(params, path)
    return params


def warn_units(params: RobotParams, path: Path | None = None) -> None:
    """Warn (:class:`models.exceptions.UnitWarning`) about values likely given in another unit.

    The rules (``docs/robot-file.md``): an angle in degrees (``alpha_deg``, ``limits_deg``)
    that is the radian value of ±45°, ±90°, ±135° or ±180°; a length (``a``, ``d``, ``com``,
    ``tool.length``, ``tool.standoff``) over :data:`models.tolerances.MAX_PLAUSIBLE_LENGTH_M`
    (millimetres); a mass over :data:`models.tolerances.MAX_PLAUSIBLE_MASS_KG` (grams).
    """
    pre = f"{path}: " if path is not None else ""

    def length(value: float, field: str) -> None:
        plausible_magnitude(value, pre + field, bound=MAX_PLAUSIBLE_LENGTH_M, unit="m",
                            mistake="millimetres given as metres", factor=1000.0,
                            small_unit="mm", stacklevel=3)

    length(params.tool.length, "tool.length")
    length(params.tool.standoff, "tool.standoff")
    for i, lk in enumerate(params.links, start=1):
        where = f"{pre}link[{i}]"
        degrees_not_radians(round(math.degrees(lk.alpha), 12), f"{where}.alpha_deg",
                            stacklevel=2)
        degrees_not_radians([round(math.degrees(x), 12) for x in lk.limits],
                            f"{where}.limits_deg", stacklevel=2)
        length(lk.a, f"link[{i}].a")
        length(lk.d, f"link[{i}].d")
        for k, c in enumerate(lk.com):
            length(c, f"link[{i}].com[{k}]")
        plausible_magnitude(lk.mass, f"{where}.mass", bound=MAX_PLAUSIBLE_MASS_KG, unit="kg",
                            mistake="grams given as kilograms", factor=1000.0,
                            small_unit="g", stacklevel=2)


def read_robot_file(path: str | Path | None = None) -> RobotParams:
    """Read and validate a robot TOML file.

    Args:
        path: the file; ``None`` reads the shipped seed robot.

    Raises:
        RobotFileError: if the file is missing, not TOML, or fails validation.
    """
    p = seed_robot_path() if path is None else Path(path)
    try:
        text = p.read_bytes()
    except FileNotFoundError:
        raise RobotFileError(p, "file", "does not exist; give an existing robot TOML file"
                             ) from None
    except OSError as e:
        raise RobotFileError(p, "file", f"cannot be read ({e.strerror})") from e
    try:
        data = tomllib.loads(decode_text(text))
    except UnicodeDecodeError as e:
        raise RobotFileError(p, "file", f"is not UTF-8 text ({e.reason})") from e
    except tomllib.TOMLDecodeError as e:
        raise RobotFileError(p, "file", f"is not valid TOML ({e})") from e
    return parse_robot(data, p)


def robot_to_toml(params: RobotParams) -> str:
    """Serialise parameters back to the TOML schema (round-trips through :func:`parse_robot`)."""

    def f(x: float) -> str:
        return repr(float(x))

    def vec(v: Any) -> str:
        return "[" + ", ".join(f(x) for x in v) + "]"

    out = [f'name = "{params.name}"', f"gravity = {vec(params.gravity)}", "", "[tool]",
           f"length = {f(params.tool.length)}", f"standoff = {f(params.tool.standoff)}",
           f"thrust = {f(params.tool.thrust)}"]
    for lk in params.links:
        out += ["", "[[link]]", f"a = {f(lk.a)}", f"d = {f(lk.d)}",
                f"alpha_deg = {f(round(math.degrees(lk.alpha), 12))}", f"mass = {f(lk.mass)}",
                f"com = {vec(lk.com)}", f"inertia = {vec(lk.inertia)}",
                f"limits_deg = {vec([round(math.degrees(x), 12) for x in lk.limits])}"]
        if lk.max_speed is not None:
            out.append(f"max_speed_deg_s = {f(round(math.degrees(lk.max_speed), 12))}")
        if lk.max_torque is not None:
            out.append(f"max_torque_Nm = {f(lk.max_torque)}")
    return "\n".join(out) + "\n"
