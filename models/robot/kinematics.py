"""Symbolic forward kinematics and the geometric Jacobian (seed 3.1–3.3, 3.30–3.35).

All builders take :class:`models.robot.robot_file.RobotParams` and return CasADi ``SX`` expressions
or ``Function`` objects with named inputs and outputs. They work on the robot's joints
(:mod:`models.robot.joints`): frame i in frame i-1 is ``A_i = P_i · Rot(axis_i, q_i) · S_i``.
Standard DH is the case ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` and ``T = A_1 … A_6 =
[t b n P]``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from spraybench.models.robot.joints import IDENTITY4, Joint, link_constants
from spraybench.models.robot.robot_file import RobotParams

__all__ = ["axis_rotation", "build_kinematics", "frame_transforms", "geometric_jacobian",
           "joint_transform", "link_constants", "tool_offset"]


def _unit_index(axis: tuple[float, float, float]) -> tuple[int, float] | None:
    """``(k, sign)`` when the axis is ``±e_k`` exactly, else ``None``."""
    for k in range(3):
        if abs(axis[k]) == 1.0 and all(axis[j] == 0.0 for j in range(3) if j != k):
            return k, axis[k]
    return None


def axis_rotation(axis: tuple[float, float, float], theta: ca.SX) -> ca.SX:
    """Rotation by ``theta`` about a unit ``axis`` (3x3).

    Explicit for ``±x, ±y, ±z``, else Rodrigues' formula ``c I + s [k]× + (1 − c) k kᵀ``.
    """
    c, s = ca.cos(theta), ca.sin(theta)
    unit = _unit_index(axis)
    if unit is not None:
        k, sign = unit
        s = s if sign > 0 else -s
        if k == 2:
            return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
        if k == 1:
            return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    x, y, z = axis
    K = ca.DM([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    kk = ca.DM(np.outer(axis, axis))
    return c * ca.DM.eye(3) + s * K + (1 - c) * kk


def _homogeneous(R: ca.SX) -> ca.SX:
    return ca.vertcat(ca.horzcat(R, ca.SX.zeros(3, 1)), ca.horzcat(0, 0, 0, 1))


def joint_transform(theta: ca.SX, joint: Joint) -> ca.SX:
    """``A_i = P_i · Rot(axis_i, theta) · S_i``: frame i in frame i-1 (4x4).

    A DH joint (``P = I``, axis z) gives exactly the entries of (3.1), ``Rz(theta) Tz(d) Tx(a)
    Rx(alpha)``.
    """
    A = _homogeneous(axis_rotation(joint.axis, theta))
    if joint.pre != IDENTITY4:
        A = ca.DM(joint.pre_matrix) @ A
    if joint.post != IDENTITY4:
        A = A @ ca.DM(joint.post_matrix)
    return A


def frame_transforms(params: RobotParams, q: ca.SX) -> list[ca.SX]:
    """Transforms ``T_0^i`` of frames 0…6 in the base frame (index 0 is the identity)."""
    frames = [ca.SX.eye(4)]
    for i, joint in enumerate(params.joints):
        frames.append(frames[-1] @ joint_transform(q[i], joint))
    return frames


def tool_offset(params: RobotParams) -> ca.DM:
    """Frame-6 to nozzle transform: a translation of ``tool.length`` along z6."""
    T = ca.DM.eye(4)
    T[2, 3] = params.tool.length
    return T


def joint_axes(params: RobotParams, frames: list[ca.SX]) -> list[tuple[ca.SX, ca.SX]]:
    """Each joint's axis direction and a point on it, in the base frame."""
    out = []
    for i, joint in enumerate(params.joints):
        R, o = frames[i][:3, :3], frames[i][:3, 3]
        unit = _unit_index(tuple(joint.axis_in_parent))  # type: ignore[arg-type]
        if unit is not None and unit == (2, 1.0):
            z = R[:, 2]
        else:
            z = R @ ca.DM(joint.axis_in_parent)
        offset = joint.pre_offset
        point = o if not np.any(offset) else o + R @ ca.DM(offset)
        out.append((z, point))
    return out


def geometric_jacobian(axes: list[tuple[ca.SX, ca.SX]], point: ca.SX) -> ca.SX:
    """Geometric Jacobian of ``point`` (base frame) for revolute joints, rows ``[v; ω]``.

    Implements (3.30)–(3.35): column i is ``[z_i × (p − o_i); z_i]`` with ``z_i`` the axis of
    joint i and ``o_i`` a point on it (the origin of DH frame i-1).
    """
    cols = []
    for z, o in axes:
        cols.append(ca.vertcat(ca.cross(z, point - o), z))
    return ca.horzcat(*cols)


def build_kinematics(params: RobotParams) -> dict[str, ca.Function]:
    """Build the kinematic CasADi functions of a robot.

    Returns:
        A dict of ``Function`` objects:

        - ``fk``: ``q -> T`` (4x4), frame 6 in the base frame, ``T = [t b n P]``.
        - ``fk_nozzle``: ``q -> T`` (4x4), the nozzle frame (frame 6 shifted along z6).
        - ``jacobian``: ``q -> J`` (6x6), geometric Jacobian of the frame-6 origin.
        - ``jacobian_nozzle``: ``q -> J`` (6x6), geometric Jacobian of the nozzle point.
        - ``origins``: ``q -> P`` (3x8), origins of frames 0…6 and the nozzle, for drawing.
    """
    q = ca.SX.sym("q", 6)
    frames = frame_transforms(params, q)
    axes = joint_axes(params, frames)
    T6 = frames[6]
    Tn = T6 @ tool_offset(params)
    J6 = geometric_jacobian(axes, T6[:3, 3])
    Jn = geometric_jacobian(axes, Tn[:3, 3])
    origins = ca.horzcat(*[F[:3, 3] for F in frames], Tn[:3, 3])
    return {
        "fk": ca.Function("fk", [q], [T6], ["q"], ["T"]),
        "fk_nozzle": ca.Function("fk_nozzle", [q], [Tn], ["q"], ["T"]),
        "jacobian": ca.Function("jacobian", [q], [J6], ["q"], ["J"]),
        "jacobian_nozzle": ca.Function("jacobian_nozzle", [q], [Jn], ["q"], ["J"]),
        "origins": ca.Function("origins", [q], [origins], ["q"], ["P"]),
    }
