"""Symbolic forward kinematics and the geometric Jacobian (seed 3.1–3.3, 3.30–3.35).

All builders take :class:`models.robot.robot_file.RobotParams` and return CasADi ``SX`` expressions
or ``Function`` objects with named inputs and outputs. Frames follow standard DH:
``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` and ``T = A_1 … A_6 = [t b n P]``.
"""

from __future__ import annotations

import math

import casadi as ca

from spraybench.models.robot.robot_file import LinkParams, RobotParams
from spraybench.models.tolerances import TRIG_SNAP_TOL


def _clean(x: float, tol: float = TRIG_SNAP_TOL) -> float:
    """Snap values like ``cos(pi/2) = 6e-17`` to exact zeros/ones so SX stays sparse."""
    for exact in (0.0, 1.0, -1.0):
        if abs(x - exact) < tol:
            return exact
    return x


def link_constants(link: LinkParams) -> tuple[float, float]:
    """``(cos alpha, sin alpha)`` of a link with round-off snapped to exact values."""
    return _clean(math.cos(link.alpha)), _clean(math.sin(link.alpha))


def dh_transform(theta: ca.SX, link: LinkParams) -> ca.SX:
    """Homogeneous transform ``A_i`` of (3.1): frame i expressed in frame i-1."""
    ct, st = ca.cos(theta), ca.sin(theta)
    ca_, sa = link_constants(link)
    return ca.vertcat(
        ca.horzcat(ct, -ca_ * st, sa * st, link.a * ct),
        ca.horzcat(st, ca_ * ct, -sa * ct, link.a * st),
        ca.horzcat(0, sa, ca_, link.d),
        ca.horzcat(0, 0, 0, 1),
    )


def static_transform(link: LinkParams) -> ca.DM:
    """The constant part ``Tz(d) Tx(a) Rx(alpha)`` of a DH transform (``A_i`` at theta = 0)."""
    ca_, sa = link_constants(link)
    return ca.DM(
        [[1, 0, 0, link.a], [0, ca_, -sa, 0], [0, sa, ca_, link.d], [0, 0, 0, 1]]
    )


def frame_transforms(params: RobotParams, q: ca.SX) -> list[ca.SX]:
    """Transforms ``T_0^i`` of frames 0…6 in the base frame (index 0 is the identity)."""
    frames = [ca.SX.eye(4)]
    for i, link in enumerate(params.links):
        frames.append(frames[-1] @ dh_transform(q[i], link))
    return frames


def tool_offset(params: RobotParams) -> ca.DM:
    """Frame-6 to nozzle transform: a translation of ``tool.length`` along z6."""
    T = ca.DM.eye(4)
    T[2, 3] = params.tool.length
    return T


def geometric_jacobian(frames: list[ca.SX], point: ca.SX) -> ca.SX:
    """Geometric Jacobian of ``point`` (base frame) for revolute joints, rows ``[v; ω]``.

    Implements (3.30)–(3.35): column i is ``[z_{i-1} × (p − o_{i-1}); z_{i-1}]``.
    """
    cols = []
    for i in range(6):
        z = frames[i][:3, 2]
        o = frames[i][:3, 3]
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
    T6 = frames[6]
    Tn = T6 @ tool_offset(params)
    J6 = geometric_jacobian(frames, T6[:3, 3])
    Jn = geometric_jacobian(frames, Tn[:3, 3])
    origins = ca.horzcat(*[F[:3, 3] for F in frames], Tn[:3, 3])
    return {
        "fk": ca.Function("fk", [q], [T6], ["q"], ["T"]),
        "fk_nozzle": ca.Function("fk_nozzle", [q], [Tn], ["q"], ["T"]),
        "jacobian": ca.Function("jacobian", [q], [J6], ["q"], ["J"]),
        "jacobian_nozzle": ca.Function("jacobian_nozzle", [q], [Jn], ["q"], ["J"]),
        "origins": ca.Function("origins", [q], [origins], ["q"], ["P"]),
    }
