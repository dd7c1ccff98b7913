"""Export a robot as URDF.

URDF puts the variable joint rotation last (``T_parent_child = T_origin · R(axis, q)``) while
standard DH puts it first (``A_i = Rz(q_i) · Tz(d_i) Tx(a_i) Rx(alpha_i)``). So each DH joint
becomes a revolute joint ``joint{i}`` about z, from ``link{i-1}`` (DH frame i-1) to a massless
``link{i}_rotor``, followed by a fixed joint ``link{i}_dh`` carrying ``Tz(d) Tx(a) Rx(alpha)`` to
``link{i}``, which *is* DH frame i and carries link i's inertia. ``link0`` is the base frame;
``tool`` is the nozzle frame, ``tool.length`` along z6.

Each revolute joint's ``<limit>`` carries the file's joint limits (``lower``, ``upper`` [rad])
and its actuator limits: ``velocity`` [rad/s] from ``max_speed_deg_s`` and ``effort`` [N m]
from ``max_torque_Nm``. URDF requires both attributes on a revolute joint, so a limit the file
does not give is written as the placeholder :data:`URDF_NO_VELOCITY_LIMIT` or
:data:`URDF_NO_EFFORT_LIMIT` (``docs/robot-file.md``).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import escape

import numpy as np

from spraybench.models.robot.robot_file import LinkParams, RobotParams
from spraybench.models.tolerances import GIMBAL_LOCK_TOL

#: ``velocity`` written for a joint without ``max_speed_deg_s`` [rad/s] (no limit meant).
URDF_NO_VELOCITY_LIMIT = "1e3"
#: ``effort`` written for a joint without ``max_torque_Nm`` [N m] (no limit meant).
URDF_NO_EFFORT_LIMIT = "1e6"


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


def _limit_element(lk: LinkParams) -> str:
    """The ``<limit>`` element of a joint: position, effort and velocity limits."""
    lo, hi = lk.limits
    effort = URDF_NO_EFFORT_LIMIT if lk.max_torque is None else _f(lk.max_torque)
    velocity = URDF_NO_VELOCITY_LIMIT if lk.max_speed is None else _f(lk.max_speed)
    return (f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{effort}" '
            f'velocity="{velocity}"/>')


def robot_to_urdf(params: RobotParams) -> str:
    """Render the URDF text of a robot (see the module docstring for the frame layout)."""
    lines = ['<?xml version="1.0"?>', f'<robot name="{escape(params.name)}">',
             '  <link name="link0"/>']
    for i, lk in enumerate(params.links, start=1):
        ca_, sa = math.cos(lk.alpha), math.sin(lk.alpha)
        R = np.array([[1.0, 0.0, 0.0], [0.0, ca_, -sa], [0.0, sa, ca_]])
        r, p, y = _rpy(R)
        ixx, iyy, izz, ixy, ixz, iyz = lk.inertia
        lines += [
            f'  <joint name="joint{i}" type="revolute">',
            f'    <parent link="link{i - 1}"/>',
            f'    <child link="link{i}_rotor"/>',
            '    <origin xyz="0 0 0" rpy="0 0 0"/>',
            '    <axis xyz="0 0 1"/>',
            _limit_element(lk),
            '  </joint>',
            f'  <link name="link{i}_rotor"/>',
            f'  <joint name="link{i}_dh" type="fixed">',
            f'    <parent link="link{i}_rotor"/>',
            f'    <child link="link{i}"/>',
            f'    <origin xyz="{_f(lk.a)} 0 {_f(lk.d)}" rpy="{_f(r)} {_f(p)} {_f(y)}"/>',
            '  </joint>',
            f'  <link name="link{i}">',
            '    <inertial>',
            f'      <origin xyz="{" ".join(_f(c) for c in lk.com)}" rpy="0 0 0"/>',
            f'      <mass value="{_f(lk.mass)}"/>',
            f'      <inertia ixx="{_f(ixx)}" ixy="{_f(ixy)}" ixz="{_f(ixz)}" iyy="{_f(iyy)}" '
            f'iyz="{_f(iyz)}" izz="{_f(izz)}"/>',
            '    </inertial>',
            '  </link>',
        ]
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
