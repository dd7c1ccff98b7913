"""Read the serial chain ``base_link`` → ``tip_link`` of a URDF into six :class:`Joint` records.

Parsed with the standard library (:mod:`xml.etree.ElementTree`). The rules
(``docs/urdf-robots.md``):

- the chain holds exactly six ``revolute`` or ``continuous`` joints; ``fixed`` joints on it are
  folded into the next joint's ``P`` (or, after joint 6, into ``S_6``, so frame 6 is the tip
  link); any other type on the chain (``prismatic``, ``floating``, ``planar``) is an error;
- links hung on a chain link (or below the tip) by ``fixed`` joints are rigid parts of that
  body: their inertials are merged in; a movable joint off the chain is an error (a branch);
- every revolute/continuous joint needs an ``<axis>`` (URDF's silent default (1, 0, 0) is
  refused: a forgotten axis is the commoner mistake); it is normalised;
- each of the six bodies needs an ``<inertial>`` with mass > 0 somewhere (a link with only mesh
  geometry gets a message saying so), and every inertia tensor must be positive definite and
  obey the triangle inequality (:func:`models.robot.fields.check_inertia`);
- limits: ``lower``/``upper`` [rad] (a ``continuous`` joint gets ±2π), ``velocity`` [rad/s] and
  ``effort`` [N m] (absent, 0 or the export's placeholder: not given);
  ``<dynamics damping friction>`` are the viscous [N m s/rad] and Coulomb [N m] friction of the
  joint's drive.

Each problem is one :class:`models.exceptions.RobotFileError` naming the file, the element
and the reason. Links above ``base_link`` (a ``world`` link) carry no dynamics.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spraybench.models.exceptions import RobotFileError
from spraybench.models.robot.fields import N_JOINTS, check_inertia
from spraybench.models.robot.joints import (
    Drive,
    Joint,
    as_matrix4,
    clean,
    inertia_entries,
    inertia_tensor,
    merge_bodies,
    transform,
)
from spraybench.models.tolerances import URDF_AXIS_NORM_TOL

#: ``velocity`` the export writes for a joint without a rate limit [rad/s] (no limit meant);
#: read back as "not given".
URDF_NO_VELOCITY_LIMIT = "1e3"
#: ``effort`` the export writes for a joint without a torque limit [N m] (no limit meant).
URDF_NO_EFFORT_LIMIT = "1e6"
MOVABLE = ("revolute", "continuous")
_TYPES = ("revolute", "continuous", "fixed", "prismatic", "floating", "planar")


@dataclass(frozen=True)
class UrdfChain:
    """What a URDF gives: six joints and their drives (from ``<dynamics>``)."""

    joints: tuple[Joint, ...]
    drives: tuple[Drive, ...]


@dataclass(frozen=True)
class _JointEl:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    el: ET.Element


def _floats(path: Path, where: str, text: str | None, n: int, default: str) -> np.ndarray:
    raw = (default if text is None else text).split()
    try:
        vals = [float(x) for x in raw]
    except ValueError:
        raise RobotFileError(path, where, f"must be {n} numbers, got {text!r}") from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise RobotFileError(path, where, f"must be {n} finite numbers, got {text!r}")
    return np.array(vals)


def _attr(path: Path, where: str, el: ET.Element | None, key: str,
          default: float | None = None) -> float | None:
    text = None if el is None else el.get(key)
    if text is None:
        return default
    try:
        x = float(text)
    except ValueError:
        raise RobotFileError(path, f"{where} {key}", f"must be a number, got {text!r}") from None
    if not math.isfinite(x):
        raise RobotFileError(path, f"{where} {key}", f"must be finite, got {text!r}")
    return x


def _origin(path: Path, where: str, el: ET.Element | None) -> np.ndarray:
    o = None if el is None else el.find("origin")
    xyz = _floats(path, f"{where}/origin xyz", None if o is None else o.get("xyz"), 3, "0 0 0")
    rpy = _floats(path, f"{where}/origin rpy", None if o is None else o.get("rpy"), 3, "0 0 0")
    return transform(xyz, rpy)


def _parse(path: Path) -> tuple[dict[str, ET.Element], dict[str, _JointEl]]:
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError:
        raise RobotFileError(path, "file", "does not exist; give an existing URDF file") from None
    except ET.ParseError as e:
        raise RobotFileError(path, "file", f"is not valid XML ({e})") from None
    except OSError as e:
        raise RobotFileError(path, "file", f"cannot be read ({e.strerror})") from e
    if root.tag != "robot":
        raise RobotFileError(path, f"<{root.tag}>", "the root element must be <robot>")
    links = {el.get("name", ""): el for el in root.findall("link")}
    by_child: dict[str, _JointEl] = {}
    for el in root.findall("joint"):
        name = el.get("name", "")
        where = f'<joint name="{name}">'
        jtype = el.get("type", "")
        if jtype not in _TYPES:
            raise RobotFileError(path, where, f"unknown type {jtype!r}")
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None:
            raise RobotFileError(path, where, "needs a <parent link=...> and a <child link=...>")
        pj, cj = parent.get("link", ""), child.get("link", "")
        for ln in (pj, cj):
            if ln not in links:
                raise RobotFileError(path, where, f"names link {ln!r}, which has no <link>")
        if cj in by_child:
            raise RobotFileError(path, where, f"link {cj!r} already has a parent joint")
        by_child[cj] = _JointEl(name, jtype, pj, cj, _origin(path, where, el), el)
    return links, by_child


def _chain(path: Path, links: dict[str, ET.Element], by_child: dict[str, _JointEl],
           base: str, tip: str) -> list[_JointEl]:
    for role, ln in (("base_link", base), ("tip_link", tip)):
        if ln not in links:
            raise RobotFileError(path, f'<link name="{ln}">',
                                 f"the {role} is missing; choose one of {sorted(links)}")
    chain: list[_JointEl] = []
    ln = tip
    while ln != base:
        j = by_child.get(ln)
        if j is None:
            raise RobotFileError(path, f'<link name="{tip}">',
                                 f"the tip_link is not below the base_link {base!r}")
        chain.append(j)
        ln = j.parent
    chain.reverse()
    for j in chain:
        if j.type not in MOVABLE and j.type != "fixed":
            raise RobotFileError(path, f'<joint name="{j.name}">',
                                 f"is {j.type}; the chain needs revolute or continuous joints "
                                 "(fixed ones are folded in)")
    n = sum(j.type in MOVABLE for j in chain)
    if n != N_JOINTS:
        raise RobotFileError(path, f'<link name="{tip}">',
                             f"the chain {base} -> {tip} has {n} revolute/continuous joints; "
                             f"it needs exactly {N_JOINTS}")
    return chain


def _axis(path: Path, j: _JointEl) -> tuple[float, float, float]:
    where = f'<joint name="{j.name}">'
    ax = j.el.find("axis")
    if ax is None or ax.get("xyz") is None:
        raise RobotFileError(path, where, "has no <axis xyz=...>; give the rotation axis "
                             "(URDF's silent default (1, 0, 0) is not assumed)")
    v = _floats(path, f"{where}/axis xyz", ax.get("xyz"), 3, "")
    norm = float(np.linalg.norm(v))
    if norm < URDF_AXIS_NORM_TOL:
        raise RobotFileError(path, f"{where}/axis xyz",
                             f"must be a non-zero vector, got {v.tolist()}")
    return tuple(clean(float(x)) for x in v / norm)  # type: ignore[return-value]


def _inertial(path: Path, name: str, el: ET.Element) -> tuple[float, np.ndarray, np.ndarray
                                                              ] | None:
    """(mass, com, tensor about the com) of a link in its own frame, or ``None``."""
    inert = el.find("inertial")
    if inert is None:
        return None
    where = f'<link name="{name}">/inertial'
    m_el, i_el = inert.find("mass"), inert.find("inertia")
    if m_el is None or i_el is None:
        raise RobotFileError(path, where, "needs a <mass value=...> and an <inertia .../>")
    mass = _attr(path, f"{where}/mass", m_el, "value")
    if mass is None or mass < 0.0:
        raise RobotFileError(path, f"{where}/mass", f"value must be a number >= 0, got {mass}")
    vals = [_attr(path, f"{where}/inertia", i_el, k, 0.0)
            for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
    tensor = inertia_tensor(tuple(float(v) for v in vals))  # type: ignore[arg-type]
    if mass > 0.0:
        check_inertia(path, f"{where}/inertia", tensor)
    T = _origin(path, where, inert)
    R = T[:3, :3]
    if not np.array_equal(R, np.eye(3)):
        tensor = R @ tensor @ R.T
    return mass, T[:3, 3], tensor


def _has_mesh(el: ET.Element) -> bool:
    return any(g.find("mesh") is not None
               for tag in ("visual", "collision") for g in el.findall(f"{tag}/geometry"))


def _limits(path: Path, j: _JointEl) -> tuple[tuple[float, float], float | None, float | None]:
    where = f'<joint name="{j.name}">/limit'
    lim = j.el.find("limit")
    if j.type == "revolute" and lim is None:
        raise RobotFileError(path, where, "a revolute joint needs <limit lower upper effort "
                             "velocity> (or make it continuous)")
    if j.type == "continuous":
        lo, hi = -2.0 * math.pi, 2.0 * math.pi
    else:
        lo = _attr(path, where, lim, "lower", 0.0)  # type: ignore[assignment]
        hi = _attr(path, where, lim, "upper", 0.0)  # type: ignore[assignment]
        if not lo < hi:  # type: ignore[operator]
            raise RobotFileError(path, where, f"lower must be < upper, got {lo} and {hi}")
    out = []
    for key in ("velocity", "effort"):
        x = _attr(path, where, lim, key)
        if x is not None and x < 0.0:
            raise RobotFileError(path, f"{where} {key}", f"must be >= 0, got {x:g}")
        placeholder = float(URDF_NO_VELOCITY_LIMIT if key == "velocity" else URDF_NO_EFFORT_LIMIT)
        out.append(None if x is None or x == 0.0 or x == placeholder else x)
    return (float(lo), float(hi)), out[0], out[1]  # type: ignore[arg-type]


def _drive(path: Path, j: _JointEl) -> Drive:
    dyn = j.el.find("dynamics")
    where = f'<joint name="{j.name}">/dynamics'
    damping = _attr(path, where, dyn, "damping", 0.0)
    friction = _attr(path, where, dyn, "friction", 0.0)
    for key, x in (("damping", damping), ("friction", friction)):
        if x < 0.0:  # type: ignore[operator]
            raise RobotFileError(path, f"{where} {key}", f"must be >= 0, got {x:g}")
    return Drive(viscous=float(damping), coulomb=float(friction))  # type: ignore[arg-type]


def _body_parts(path: Path, links: dict[str, ET.Element], children: dict[str, list[_JointEl]],
                start: str, T0: np.ndarray, on_chain: set[str]
                ) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Inertials of ``start`` and of its fixed off-chain descendants.

    They are expressed in the frame in which ``T0`` is the pose of ``start``.
    """
    parts = []
    stack = [(start, T0)]
    while stack:
        ln, T = stack.pop()
        got = _inertial(path, ln, links[ln])
        if got is not None and got[0] > 0.0:
            m, c, I = got
            R = T[:3, :3]
            if np.array_equal(T, np.eye(4)):
                parts.append((m, c, I))
            else:
                parts.append((m, R @ c + T[:3, 3], R @ I @ R.T))
        for j in children.get(ln, []):
            if j.child in on_chain:
                continue
            if j.type != "fixed":
                raise RobotFileError(path, f'<joint name="{j.name}">',
                                     f"is a {j.type} joint on a branch that leaves the chain; "
                                     "the arm must be serial (make it fixed or remove it)")
            stack.append((j.child, T @ j.origin))
    return parts


def read_urdf_chain(path: Path, base: str, tip: str) -> UrdfChain:
    """The six joints (and drives) of the chain ``base`` → ``tip`` of a URDF file.

    Raises:
        RobotFileError: one line naming the file, the element and the reason (module docs).
    """
    links, by_child = _parse(path)
    chain = _chain(path, links, by_child, base, tip)
    children: dict[str, list[_JointEl]] = {}
    for j in by_child.values():
        children.setdefault(j.parent, []).append(j)
    on_chain = {base, *(j.child for j in chain)}
    _body_parts(path, links, children, base, np.eye(4), on_chain)  # branch checks only
    movable = [j for j in chain if j.type in MOVABLE]
    pre_acc = np.eye(4)  # frame of the current link in the last joint's child frame
    pres: list[np.ndarray] = []
    bodies: list[list[tuple[float, np.ndarray, np.ndarray]]] = []
    for j in chain:
        if j.type in MOVABLE:
            pres.append(pre_acc @ j.origin)
            pre_acc = np.eye(4)
            bodies.append([])
        else:
            pre_acc = pre_acc @ j.origin
        parts = _body_parts(path, links, children, j.child, pre_acc, on_chain)
        if bodies:  # links before joint 1 belong to the fixed base (branches still checked)
            bodies[-1].extend(parts)
    post6 = pre_acc
    joints, drives = [], []
    for k, (j, P, parts) in enumerate(zip(movable, pres, bodies, strict=True)):
        where = f'<link name="{j.child}">'
        if not parts:
            mesh = (" (it has only mesh geometry; spraybench derives no inertia from meshes)"
                    if _has_mesh(links[j.child]) else "")
            raise RobotFileError(path, where, f"the body moved by joint {j.name!r} has no "
                                 f"<inertial> with mass > 0{mesh}; give its mass, centre of "
                                 "mass and inertia")
        m, c, I = merge_bodies(parts)
        if k == N_JOINTS - 1 and not np.array_equal(post6, np.eye(4)):
            R, t = post6[:3, :3], post6[:3, 3]
            c, I = R.T @ (c - t), R.T @ I @ R
        check_inertia(path, f"{where}/inertial", I)
        limits, speed, torque = _limits(path, j)
        joints.append(Joint(
            name=j.name, pre=as_matrix4(P), axis=_axis(path, j),
            post=as_matrix4(post6 if k == N_JOINTS - 1 else np.eye(4)), mass=float(m),
            com=tuple(float(x) for x in c),  # type: ignore[arg-type]
            inertia=inertia_entries(I),
            limits=limits, max_speed=speed, max_torque=torque))
        drives.append(_drive(path, j))
    return UrdfChain(joints=tuple(joints), drives=tuple(drives))
