"""Export a robot as URDF.

URDF puts the variable joint rotation last (``T_parent_child = T_origin · R(axis, q)``); a
joint of :mod:`models.robot.joints` is ``A_i = P_i · Rot(axis_i, q_i) · S_i`` (standard DH:
``Rz(q_i) · Tz(d_i) Tx(a_i) Rx(alpha_i)``). So each joint becomes a revolute joint
``joint{i}`` with origin ``P_i`` and axis ``axis_i``, from ``link{i-1}`` (frame i-1) to a
massless ``link{i}_rotor``, followed by a fixed joint ``link{i}_dh`` carrying ``S_i`` to
``link{i}``, which *is* frame i and carries link i's inertia. ``link0`` is the base frame;
``tool`` is the nozzle frame, ``tool.length`` along z6. Reading the file back (base
``link0``, tip ``link6``) gives the same joints.

Geometry (``<visual>`` and ``<collision>``, the same shapes): each ``link{i}_rotor`` holds a
cylinder of radius :data:`LINK_RADIUS_M` along its segment, from the joint axis to the next
joint's axis (for DH, the segment of ``Tz(d) Tx(a)``), or a sphere where the segment has no
length; ``link6`` holds the gun, a cone from the wrist point to the nozzle drawn as
:data:`GUN_STEPS` stacked cylinders (URDF has no cone primitive).

The drives' viscous and Coulomb friction are written as ``<dynamics damping friction>``;
URDF has no armature element, so the armature stays in the robot file's ``[drives]``.

Each revolute joint's ``<limit>`` carries the file's joint limits (``lower``, ``upper`` [rad])
and its actuator limits: ``velocity`` [rad/s] from ``max_speed_deg_s`` and ``effort`` [N m]
from ``max_torque_Nm``. URDF requires both attributes on a revolute joint, so a limit the file
does not give is written as the placeholder :data:`URDF_NO_VELOCITY_LIMIT` or
:data:`URDF_NO_EFFORT_LIMIT` (``docs/robot-file.md``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING
from xml.sax.saxutils import escape

import numpy as np

from spraybench.models.robot.joints import Drive, Joint
from spraybench.models.robot.urdf.read import URDF_NO_EFFORT_LIMIT, URDF_NO_VELOCITY_LIMIT
from spraybench.models.tolerances import GIMBAL_LOCK_TOL, URDF_MIN_SEGMENT_M

if TYPE_CHECKING:  # robot_file imports urdf.read: only the type hints need RobotParams
    from spraybench.models.robot.robot_file import RobotParams

#: Radius of the exported link cylinders [m] (display and collision only).
LINK_RADIUS_M = 0.04
#: Radius of the gun cone at the wrist point [m]; it tapers to a fifth at the nozzle.
GUN_RADIUS_M = 0.03
#: Cylinders the gun cone is drawn with.
GUN_STEPS = 4


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Roll-pitch-yaw (URDF's fixed-axis XYZ) of a rotation matrix."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < GIMBAL_LOCK_TOL:
        roll = 0.0
        yaw = math.atan2(-R[0, 1], R[1, 1])
    else:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def _f(x: float) -> str:
    return repr(float(round(x, 15)) + 0.0)


def _limit_element(jt: Joint) -> str:
    """The ``<limit>`` element of a joint: position, effort and velocity limits."""
    lo, hi = jt.limits
    effort = URDF_NO_EFFORT_LIMIT if jt.max_torque is None else _f(jt.max_torque)
    velocity = URDF_NO_VELOCITY_LIMIT if jt.max_speed is None else _f(jt.max_speed)
    return (f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{effort}" '
            f'velocity="{velocity}"/>')


def _origin(T: np.ndarray, indent: str = "    ") -> str:
    r, p, y = _rpy(T[:3, :3])
    xyz = " ".join(_f(x) for x in T[:3, 3])
    return f'{indent}<origin xyz="{xyz}" rpy="{_f(r)} {_f(p)} {_f(y)}"/>'


def _cylinder(start: np.ndarray, end: np.ndarray, radius: float) -> str:
    """A cylinder (or a sphere, for a zero-length segment) from ``start`` to ``end``."""
    v = end - start
    length = float(np.linalg.norm(v))
    if length < URDF_MIN_SEGMENT_M:
        T = np.eye(4)
        T[:3, 3] = start
        shape = f'<sphere radius="{_f(radius)}"/>'
    else:
        z = v / length
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        T[:3, 3] = 0.5 * (start + end)
        shape = f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>'
    return "".join(f'    <{tag}>\n{_origin(T, "      ")}\n      <geometry>{shape}</geometry>\n'
                   f'    </{tag}>\n' for tag in ("visual", "collision"))


def _segment_end(joints: tuple[Joint, ...], i: int) -> np.ndarray:
    """End of body i's segment in its rotor frame: ``S_i`` then the next joint's ``P``."""
    S = joints[i].post_matrix
    nxt = joints[i + 1].pre_matrix if i + 1 < len(joints) else np.eye(4)
    return (S @ nxt)[:3, 3]


def _gun(length: float) -> str:
    step = length / GUN_STEPS
    out = []
    for k in range(GUN_STEPS):
        r = GUN_RADIUS_M * (1.0 - 0.8 * (k + 0.5) / GUN_STEPS)
        out.append(_cylinder(np.array([0.0, 0.0, k * step]),
                             np.array([0.0, 0.0, (k + 1) * step]), r))
    return "".join(out)


def _dynamics(d: Drive | None) -> list[str]:
    if d is None or (d.viscous == 0.0 and d.coulomb == 0.0):
        return []
    return [f'    <dynamics damping="{_f(d.viscous)}" friction="{_f(d.coulomb)}"/>']


def _joint_lines(params: RobotParams, i: int, jt: Joint) -> list[str]:
    drives = params.drives
    ixx, iyy, izz, ixy, ixz, iyz = jt.inertia
    geometry = _cylinder(np.zeros(3), _segment_end(params.joints, i - 1), LINK_RADIUS_M)
    gun = _gun(params.tool.length) if i == 6 and params.tool.length > 0 else ""
    return [
        f'  <joint name="joint{i}" type="revolute">',
        f'    <parent link="link{i - 1}"/>',
        f'    <child link="link{i}_rotor"/>',
        _origin(jt.pre_matrix),
        f'    <axis xyz="{" ".join(_f(a) for a in jt.axis)}"/>',
        _limit_element(jt),
        *_dynamics(None if drives is None else drives[i - 1]),
        '  </joint>',
        f'  <link name="link{i}_rotor">',
        geometry.rstrip("\n"),
        '  </link>',
        f'  <joint name="link{i}_dh" type="fixed">',
        f'    <parent link="link{i}_rotor"/>',
        f'    <child link="link{i}"/>',
        _origin(jt.post_matrix),
        '  </joint>',
        f'  <link name="link{i}">',
        '    <inertial>',
        f'      <origin xyz="{" ".join(_f(c) for c in jt.com)}" rpy="0 0 0"/>',
        f'      <mass value="{_f(jt.mass)}"/>',
        f'      <inertia ixx="{_f(ixx)}" ixy="{_f(ixy)}" ixz="{_f(ixz)}" iyy="{_f(iyy)}" '
        f'iyz="{_f(iyz)}" izz="{_f(izz)}"/>',
        '    </inertial>',
        *([gun.rstrip("\n")] if gun else []),
        '  </link>',
    ]


def robot_to_urdf(params: RobotParams) -> str:
    """Render the URDF text of a robot (see the module docstring for the frame layout)."""
    lines = ['<?xml version="1.0"?>', f'<robot name="{escape(params.name)}">',
             '  <link name="link0"/>']
    for i, jt in enumerate(params.joints, start=1):
        lines += _joint_lines(params, i, jt)
    lines += [
        '  <joint name="tool_mount" type="fixed">',
        '    <parent link="link6"/>',
        '    <child link="tool"/>',
        f'    <origin xyz="0 0 {_f(params.tool.length)}" rpy="0 0 0"/>',
        '  </joint>',
        '  <link name="tool"/>',
        '</robot>',
    ]
    return "\n".join(lines) + "\n"
