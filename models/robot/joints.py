"""The kinematic chain in the form the dynamics are built from: six joint transforms and drives.

Every robot, DH or URDF, becomes six :class:`Joint` records. Frame i (the link frame, where the
link's inertia is given) seen from frame i-1 is

    ``A_i(q_i) = P_i · Rot(axis_i, q_i) · S_i``

with constant transforms ``P_i`` (before the joint) and ``S_i`` (after it). Standard DH is the
special case ``P_i = I``, ``axis_i = z`` and ``S_i = Tz(d) Tx(a) Rx(alpha)`` (:func:`dh_joints`);
a URDF joint has ``P_i`` = its ``<origin>`` (with the fixed joints before it folded in),
``axis_i`` = its ``<axis>`` and ``S_i = I`` (the last one carries the fixed joints down to the
tip link). :mod:`models.robot.kinematics` and :mod:`models.robot.dynamics` build FK, the
Jacobian, RNEA, ABA and the mass matrix from these records, so there is one dynamics.

:class:`Drive` holds a joint's drive: the reflected rotor inertia (armature) and viscous and
Coulomb friction. The Coulomb torque is smooth, ``coulomb · tanh(q̇ / eps)`` with ``eps`` =
:data:`models.tolerances.COULOMB_SMOOTHING_RAD_S` (``docs/urdf-robots.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from spraybench.models.tolerances import TRIG_SNAP_TOL


class DHLink(Protocol):
    """What a DH link (:class:`models.robot.robot_file.LinkParams`) gives a joint."""

    @property
    def a(self) -> float:
        """DH link length [m]."""
    @property
    def d(self) -> float:
        """DH link offset [m]."""
    @property
    def alpha(self) -> float:
        """DH twist [rad]."""
    @property
    def mass(self) -> float:
        """Link mass [kg]."""
    @property
    def com(self) -> tuple[float, float, float]:
        """Centre of mass in frame i [m]."""
    @property
    def inertia(self) -> tuple[float, float, float, float, float, float]:
        """Tensor entries about the com [kg m^2]."""
    @property
    def limits(self) -> tuple[float, float]:
        """Joint limits [rad]."""
    @property
    def max_speed(self) -> float | None:
        """Joint-rate limit [rad/s] or None."""
    @property
    def max_torque(self) -> float | None:
        """Torque limit [N m] or None."""


Matrix4 = tuple[tuple[float, float, float, float], ...]
IDENTITY4: Matrix4 = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0),
                      (0.0, 0.0, 0.0, 1.0))
Z_AXIS = (0.0, 0.0, 1.0)


def clean(x: float, tol: float = TRIG_SNAP_TOL) -> float:
    """Snap values like ``cos(pi/2) = 6e-17`` to exact zeros/ones so SX stays sparse."""
    for exact in (0.0, 1.0, -1.0):
        if abs(x - exact) < tol:
            return exact
    return x


def link_constants(link: DHLink) -> tuple[float, float]:
    """``(cos alpha, sin alpha)`` of a DH link with round-off snapped to exact values."""
    return clean(math.cos(link.alpha)), clean(math.sin(link.alpha))


def inertia_tensor(inertia: tuple[float, ...]) -> np.ndarray:
    """The symmetric 3x3 tensor of ``(ixx, iyy, izz, ixy, ixz, iyz)`` [kg m^2]."""
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def inertia_entries(I: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """``(ixx, iyy, izz, ixy, ixz, iyz)`` of a 3x3 tensor: the inverse of :func:`inertia_tensor`."""
    return (float(I[0, 0]), float(I[1, 1]), float(I[2, 2]), float(I[0, 1]), float(I[0, 2]),
            float(I[1, 2]))


#: A rigid body: mass [kg], centre of mass (3,) [m], inertia tensor about the com (3, 3).
Body = tuple[float, np.ndarray, np.ndarray]


def merge_bodies(parts: list[Body]) -> Body:
    """One rigid body from parts, all in one frame (a point mass has a zero tensor).

    The combined centre of mass is the mass-weighted mean; each part's tensor is moved to it
    by the parallel-axis theorem, ``I + m (|r|² 1 − r rᵀ)``.
    """
    if len(parts) == 1:
        return parts[0]
    m = float(sum(p[0] for p in parts))
    c = np.sum([p[0] * p[1] for p in parts], axis=0) / m
    total = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        r = ci - c
        total += Ii + mi * (r @ r * np.eye(3) - np.outer(r, r))
    return m, c, total


def as_matrix4(T: np.ndarray) -> Matrix4:
    """A 4x4 array as the nested tuple a frozen :class:`Joint` stores."""
    rows = [tuple(float(x) for x in row) for row in np.asarray(T)]
    return tuple(rows)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Drive:
    """The drive of one joint (all optional, zero when not given).

    Attributes:
        armature: reflected rotor inertia ``G² J_m`` on the joint side [kg m^2].
        viscous: viscous friction coefficient [N m s/rad].
        coulomb: Coulomb friction torque [N m], smoothed as ``coulomb · tanh(q̇ / eps)``.
    """

    armature: float = 0.0
    viscous: float = 0.0
    coulomb: float = 0.0

    @property
    def is_zero(self) -> bool:
        """True when the drive adds nothing to the rigid-body dynamics."""
        return self.armature == 0.0 and self.viscous == 0.0 and self.coulomb == 0.0


@dataclass(frozen=True)
class Joint:
    """One revolute joint and the rigid body it moves.

    Attributes:
        name: the joint's name (``joint1`` … for DH robots, the URDF's names otherwise).
        pre: ``P_i``, the constant transform before the joint rotation (4x4).
        axis: unit joint axis in the frame after ``P_i`` (3,).
        post: ``S_i``, the constant transform from the rotated frame to link frame i (4x4).
        mass: body mass [kg].
        com: centre of mass in link frame i [m].
        inertia: (ixx, iyy, izz, ixy, ixz, iyz) about the com, link-frame-i axes [kg m^2].
        limits: joint limits (lower, upper) [rad].
        max_speed: joint-rate limit [rad/s], or ``None``.
        max_torque: actuator torque limit [N m], or ``None``.
    """

    name: str
    pre: Matrix4
    axis: tuple[float, float, float]
    post: Matrix4
    limits: tuple[float, float]
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    max_speed: float | None = None
    max_torque: float | None = None

    def inertia_matrix(self) -> np.ndarray:
        """The 3x3 inertia tensor about the com in link-frame-i axes [kg m^2]."""
        return inertia_tensor(self.inertia)

    @property
    def pre_matrix(self) -> np.ndarray:
        """``P_i`` as an array (4, 4)."""
        return np.array(self.pre)

    @property
    def post_matrix(self) -> np.ndarray:
        """``S_i`` as an array (4, 4)."""
        return np.array(self.post)

    @property
    def axis_in_parent(self) -> np.ndarray:
        """The joint axis in link frame i-1 (constant: the rotation leaves its axis fixed)."""
        R = self.pre_matrix[:3, :3]
        if self.pre == IDENTITY4:
            return np.array(self.axis)
        return R @ np.array(self.axis)

    @property
    def pre_offset(self) -> np.ndarray:
        """Translation of ``P_i``: where the joint axis passes, in link frame i-1 [m] (3,)."""
        return self.pre_matrix[:3, 3]


def dh_joint(index: int, link: DHLink) -> Joint:
    """The :class:`Joint` of a DH link (``P = I``, axis z, ``S = Tz(d) Tx(a) Rx(alpha)``)."""
    ca_, sa = link_constants(link)
    post = ((1.0, 0.0, 0.0, link.a), (0.0, ca_, -sa, 0.0), (0.0, sa, ca_, link.d),
            (0.0, 0.0, 0.0, 1.0))
    return Joint(name=f"joint{index}", pre=IDENTITY4, axis=Z_AXIS, post=post, mass=link.mass,
                 com=link.com, inertia=link.inertia, limits=link.limits,
                 max_speed=link.max_speed, max_torque=link.max_torque)


def dh_joints(links: tuple[DHLink, ...]) -> tuple[Joint, ...]:
    """The joints of six DH links, base to gun."""
    return tuple(dh_joint(i, lk) for i, lk in enumerate(links, start=1))


def rpy_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """URDF's roll-pitch-yaw (fixed axes X, Y, Z): ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = (clean(f(v)) for v, f in ((r, math.cos), (r, math.sin),
                                                       (p, math.cos), (p, math.sin),
                                                       (y, math.cos), (y, math.sin)))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def transform(xyz: tuple[float, ...] | np.ndarray, rpy: tuple[float, ...] | np.ndarray
              ) -> np.ndarray:
    """The 4x4 transform of a URDF ``<origin xyz rpy>``."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy)  # type: ignore[arg-type]
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T
