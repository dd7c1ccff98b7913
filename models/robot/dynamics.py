"""Recursive Newton–Euler dynamics in link frames, its decomposition, and forward dynamics.

Implements the seed's (3.56)–(3.104) in the Luh–Walker–Paul form: every quantity of link i
is expressed in its own frame i, so the inertia tensors and the vectors
``p_i = (a_i, d_i sin alpha_i, d_i cos alpha_i)`` (origin i relative to origin i-1) are
constant. Gravity enters as an upward base acceleration ``a_0 = -g``.

The seed's equation of motion (3.37) is ``tau = J(q) qdd + f(q, qd) + g(q) + h(q)``. Here
``J`` is :func:`mass_matrix` (to avoid a clash with the Jacobian), ``f`` is the
Coriolis/centrifugal vector, ``g`` gravity and ``h`` the hand term of the paint thrust.
The drives (:class:`models.robot.joints.Drive`: armature, viscous and smooth Coulomb friction)
add ``armature · qdd + viscous · qd + coulomb · tanh(qd / eps)`` to ``tau``; a robot without
drives (the seed) has none.

Forward dynamics uses Featherstone's articulated-body algorithm (an O(n) recursion that does
not form or factor ``J``); the tests check it against ``J⁻¹(tau − f − g − h)``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.robot.joints import IDENTITY4, Drive, Joint
from spraybench.models.robot.kinematics import axis_rotation, joint_transform
from spraybench.models.robot.robot_file import RobotParams
from spraybench.models.tolerances import COULOMB_SMOOTHING_RAD_S


def _origin_in_child(joint: Joint) -> ca.DM:
    """``S_i``'s share of ``p_i``: origin i from the joint axis point, in frame i.

    Constant; for DH it is the whole ``p_i = (a, d sin alpha, d cos alpha)`` of (3.59).
    """
    S = joint.post_matrix
    return ca.DM(S[:3, :3].T @ S[:3, 3])


def _axis_point(joint: Joint) -> ca.DM | None:
    """Where the joint axis passes, from origin i-1 in frame i-1 (``None``: through it, DH)."""
    t_pre = joint.pre_offset
    return ca.DM(t_pre) if np.any(t_pre) else None


def _skew(v: ca.SX | ca.DM) -> ca.SX:
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def tool_force_default(params: RobotParams) -> ca.DM:
    """Force of the paint on the gun, in frame 6: ``(0, 0, -thrust)`` [N]."""
    return ca.DM([0.0, 0.0, -params.tool.thrust])


def rnea_expr(params: RobotParams, q: ca.SX, qd: ca.SX, qdd: ca.SX, f_tool: ca.SX | ca.DM,
              gravity: ca.SX | ca.DM | None = None) -> ca.SX:
    """Joint torques of the recursive Newton–Euler algorithm (3.56)–(3.104).

    Args:
        params: robot parameters.
        q: joint angles [rad] (6,).
        qd: joint rates [rad/s] (6,).
        qdd: joint accelerations [rad/s^2] (6,).
        f_tool: force applied *on the gun* at the nozzle, in frame 6 [N] (3,). The paint
            thrust is ``(0, 0, -thrust)``.
        gravity: gravitational acceleration in the base frame [m/s^2]; default from params.

    Returns:
        tau [N m] (6,).
    """
    g = ca.DM(params.gravity) if gravity is None else gravity
    w = ca.SX.zeros(3)
    wd = ca.SX.zeros(3)
    vd = -g  # base "acceleration" that produces gravity
    Rs, ps, ts, Fs, Ns = [], [], [], [], []
    Zs = []
    for i, link in enumerate(params.joints):
        A = joint_transform(q[i], link)
        R = A[:3, :3]  # frame i in frame i-1
        p = _origin_in_child(link)  # (3.59): origin i from the axis point, frame i
        t = _axis_point(link)
        if t is not None:  # the axis misses origin i-1: carry vd to the axis point first
            vd = vd + ca.cross(wd, t) + ca.cross(w, ca.cross(w, t))
        c = ca.DM(link.com)
        Ic = ca.DM(link.inertia_matrix())
        z = ca.DM(link.axis_in_parent)  # joint axis in frame i-1 (z_{i-1} for DH)
        Zs.append(z)
        zq = z * qd[i]
        w_new = R.T @ (w + zq)  # (3.56)
        wd_new = R.T @ (wd + z * qdd[i] + ca.cross(w, zq))  # (3.57)
        vd = R.T @ vd + ca.cross(wd_new, p) + ca.cross(w_new, ca.cross(w_new, p))  # (3.59)
        w, wd = w_new, wd_new
        vdc = vd + ca.cross(wd, c) + ca.cross(w, ca.cross(w, c))  # (3.70)
        Fs.append(link.mass * vdc)  # (3.74)
        Ns.append(Ic @ wd + ca.cross(w, Ic @ w))  # (3.75)
        Rs.append(R)
        ps.append(p if t is None else p + R.T @ t)  # origin i from origin i-1, frame i
        ts.append(None if t is None else R.T @ t)
    # backward recursion (3.86)-(3.89); "link 7" is the surroundings
    f_env = -ca.vertcat(f_tool[0], f_tool[1], f_tool[2])
    r_noz = ca.DM([0.0, 0.0, params.tool.length])
    f_next = f_env
    n_next = ca.cross(r_noz, f_env)
    R_next = ca.DM.eye(3)
    tau = []
    for i in reversed(range(6)):
        link = params.joints[i]
        c = ca.DM(link.com)
        f_rot = R_next @ f_next
        f = f_rot + Fs[i]
        n = R_next @ n_next + ca.cross(ps[i], f_rot) + ca.cross(ps[i] + c, Fs[i]) + Ns[i]
        n_axis = n if ts[i] is None else n - ca.cross(ts[i], f)  # moment about the axis point
        tau.append(ca.dot(n_axis, Rs[i].T @ Zs[i]))  # (3.104): project on joint axis z_{i-1}
        f_next, n_next, R_next = f, n, Rs[i]
    return ca.vertcat(*reversed(tau))


# --------------------------------------------------------------------- articulated body

def _spatial_inertia(link_mass: float, com: np.ndarray, Ic: np.ndarray) -> np.ndarray:
    """6x6 spatial inertia about a frame origin (angular first), com and Ic in that frame."""
    cx = np.array([[0, -com[2], com[1]], [com[2], 0, -com[0]], [-com[1], com[0], 0]])
    top = np.hstack([Ic + link_mass * cx @ cx.T, link_mass * cx])
    bot = np.hstack([link_mass * cx.T, link_mass * np.eye(3)])
    return np.vstack([top, bot])


def _xform(E: ca.SX, r: ca.SX | ca.DM) -> ca.SX:
    """Plücker motion transform parent -> child; E: parent->child rotation, r in parent."""
    return ca.vertcat(ca.horzcat(E, ca.SX.zeros(3, 3)), ca.horzcat(-E @ _skew(r), E))


def _crm(v: ca.SX) -> ca.SX:
    wx, vx = _skew(v[:3]), _skew(v[3:])
    return ca.vertcat(ca.horzcat(wx, ca.SX.zeros(3, 3)), ca.horzcat(vx, wx))


def _crf(v: ca.SX) -> ca.SX:
    return -_crm(v).T


def aba_expr(params: RobotParams, q: ca.SX, qd: ca.SX, tau: ca.SX, f_tool: ca.SX | ca.DM
             ) -> ca.SX:
    """Forward dynamics ``qdd`` by Featherstone's articulated-body algorithm.

    Body i's frame is the joint frame: link frame i-1 moved by ``P_i`` and rotated by
    ``Rot(axis_i, q_i)`` (for DH: DH frame i-1 rotated by ``Rz(q_i)``); link frame i is that
    frame times the constant ``S_i`` (for DH ``Tz(d_i) Tx(a_i) Rx(alpha_i)``). The drives
    enter as ``D_i = Sᵀ U_i + armature_i`` and ``u_i = tau_i − friction_i(qd_i) − Sᵀ p_i``.

    Args:
        params: robot parameters.
        q: joint angles [rad] (6,).
        qd: joint rates [rad/s] (6,).
        tau: joint torques [N m] (6,).
        f_tool: force on the gun at the nozzle, frame 6 [N] (3,).

    Returns:
        qdd [rad/s^2] (6,).
    """
    joints = params.joints
    drives = params.drive_list
    Ss = [ca.DM([*jt.axis, 0.0, 0.0, 0.0]) for jt in joints]
    Xs, vs, cs, IA, pA = [], [], [], [], []
    v_parent = ca.SX.zeros(6)
    for i, link in enumerate(joints):
        # pose of body frame i in body frame i-1: S of link i-1, then P_i, then the rotation
        before = np.eye(4) if i == 0 else joints[i - 1].post_matrix
        if link.pre != IDENTITY4:
            before = before @ link.pre_matrix
        Rp, rp = before[:3, :3], before[:3, 3]
        E = (ca.DM(Rp) @ axis_rotation(link.axis, q[i])).T  # parent -> child rotation
        X = _xform(E, ca.DM(rp))
        S = Ss[i]
        v = X @ v_parent + S * qd[i]
        c = _crm(v) @ (S * qd[i])
        # link inertia, moved from link frame i into body frame i
        St = link.post_matrix
        Rl, rl = St[:3, :3], St[:3, 3]
        com_b = Rl @ np.array(link.com) + rl
        Ic_b = Rl @ link.inertia_matrix() @ Rl.T
        I = ca.DM(_spatial_inertia(link.mass, com_b, Ic_b))
        Xs.append(X)
        vs.append(v)
        cs.append(c)
        IA.append(I)
        pA.append(_crf(v) @ I @ v)
        v_parent = v
    # external tool force on body 6 (spatial force about the body-6 origin)
    St6 = joints[5].post_matrix
    R6, r6 = St6[:3, :3], St6[:3, 3]
    r_noz = ca.DM(R6 @ np.array([0.0, 0.0, params.tool.length]) + r6)
    f_b = ca.DM(R6) @ ca.vertcat(f_tool[0], f_tool[1], f_tool[2])
    pA[5] = pA[5] - ca.vertcat(ca.cross(r_noz, f_b), f_b)
    U: list[Any] = [None] * 6
    Dinv: list[Any] = [None] * 6
    u: list[Any] = [None] * 6
    for i in reversed(range(6)):
        U[i] = IA[i] @ Ss[i]
        D = ca.dot(Ss[i], U[i])
        u[i] = tau[i] - ca.dot(Ss[i], pA[i])
        if drives is not None and not drives[i].is_zero:
            D = D + drives[i].armature
            u[i] = u[i] - _friction(drives[i], qd[i])
        Dinv[i] = 1.0 / D
        if i > 0:
            UD = U[i] * Dinv[i]
            Ia = IA[i] - UD @ U[i].T
            pa = pA[i] + Ia @ cs[i] + UD * u[i]
            IA[i - 1] = IA[i - 1] + Xs[i].T @ Ia @ Xs[i]
            pA[i - 1] = pA[i - 1] + Xs[i].T @ pa
    a = ca.vertcat(ca.DM.zeros(3), -ca.DM(params.gravity))
    qdd = []
    for i in range(6):
        a_ = Xs[i] @ a + cs[i]
        qdd_i = (u[i] - ca.dot(U[i], a_)) * Dinv[i]
        a = a_ + Ss[i] * qdd_i
        qdd.append(qdd_i)
    return ca.vertcat(*qdd)


# -------------------------------------------------------------------------------- drives

def _friction(drive: Drive, qd_i: ca.SX) -> ca.SX:
    """Viscous plus smooth Coulomb friction of one joint [N m]."""
    out: Any = 0
    if drive.viscous != 0.0:
        out = out + drive.viscous * qd_i
    if drive.coulomb != 0.0:
        out = out + drive.coulomb * ca.tanh(qd_i / COULOMB_SMOOTHING_RAD_S)
    return out


def drive_torque_expr(params: RobotParams, qd: ca.SX, qdd: ca.SX | ca.DM) -> ca.SX | None:
    """``armature · qdd + viscous · qd + coulomb · tanh(qd / eps)`` [N m], or ``None``."""
    drives = params.drive_list
    if drives is None:
        return None
    out = ca.SX.zeros(6)
    for i, d in enumerate(drives):
        out[i] = _friction(d, qd[i]) + d.armature * qdd[i]
    return out


# ------------------------------------------------------------------------------ energies

def energy_exprs(params: RobotParams, q: ca.SX, qd: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Kinetic and potential energy [J], from link-frame velocities (as in the N–E pass)."""
    w = ca.SX.zeros(3)
    v = ca.SX.zeros(3)
    R0 = ca.SX.eye(3)
    p0 = ca.SX.zeros(3)
    ke = 0
    pe = 0
    g = ca.DM(params.gravity)
    for i, link in enumerate(params.joints):
        A = joint_transform(q[i], link)
        R = A[:3, :3]
        p = _origin_in_child(link)
        t = _axis_point(link)
        if t is not None:
            v = v + ca.cross(w, t)
            p0 = p0 + R0 @ t
        w = R.T @ (w + ca.DM(link.axis_in_parent) * qd[i])
        v = R.T @ v + ca.cross(w, p)
        R0 = R0 @ R
        p0 = p0 + R0 @ p
        c = ca.DM(link.com)
        vc = v + ca.cross(w, c)
        Ic = ca.DM(link.inertia_matrix())
        ke = ke + 0.5 * link.mass * ca.dot(vc, vc) + 0.5 * ca.dot(w, Ic @ w)
        pe = pe - link.mass * ca.dot(g, p0 + R0 @ c)
    for i, d in enumerate(params.drive_list or ()):
        if d.armature != 0.0:
            ke = ke + 0.5 * d.armature * qd[i] ** 2
    return ke, pe


def build_dynamics(params: RobotParams) -> dict[str, ca.Function]:
    """Build the N–E dynamics functions of a robot.

    Returns:
        A dict of ``Function`` objects with named inputs/outputs:

        - ``rnea``: ``(q, qd, qdd, f_tool) -> tau``;
        - ``mass_matrix``: ``q -> M`` (the seed's J(q));
        - ``coriolis``: ``(q, qd) -> c`` (the seed's f);
        - ``gravity``: ``q -> g``;
        - ``hand``: ``q -> h`` (the robot file's thrust);
        - ``bias``: ``(q, qd) -> k = f + g + h`` (the seed's k);
        - ``forward_dynamics``: ``(q, qd, tau) -> qdd`` (ABA, the robot file's thrust);
        - ``energy``: ``(q, qd) -> (kinetic, potential)``;
        - ``friction``: ``qd -> tau_f`` (viscous plus smooth Coulomb; zero without drives).

        With drives, ``rnea`` adds :func:`drive_torque_expr`, ``mass_matrix`` the armature on
        its diagonal and ``bias`` the friction; ``coriolis``, ``gravity`` and ``hand`` stay
        rigid-body terms.
    """
    q = ca.SX.sym("q", 6)
    qd = ca.SX.sym("qd", 6)
    qdd = ca.SX.sym("qdd", 6)
    tau = ca.SX.sym("tau", 6)
    f_tool = ca.SX.sym("f_tool", 3)
    zero6 = ca.DM.zeros(6)
    zero3 = ca.DM.zeros(3)
    no_g = ca.DM.zeros(3)
    f_default = tool_force_default(params)
    tau_full = rnea_expr(params, q, qd, qdd, f_tool)
    M = ca.jacobian(rnea_expr(params, q, zero6, qdd, zero3, no_g), qdd)
    M = 0.5 * (M + M.T)  # exactly symmetric; the two halves agree symbolically
    c = rnea_expr(params, q, qd, zero6, zero3, no_g)
    g = rnea_expr(params, q, zero6, zero6, zero3)
    h = rnea_expr(params, q, zero6, zero6, f_default, no_g)
    k = rnea_expr(params, q, qd, zero6, f_default)
    fric = ca.SX.zeros(6)
    drive = drive_torque_expr(params, qd, qdd)
    if drive is not None:
        fric = drive_torque_expr(params, qd, zero6)
        tau_full = tau_full + drive
        M = M + ca.diag(ca.DM([d.armature for d in params.drive_list or ()]))
        k = k + fric
    qdd_fd = aba_expr(params, q, qd, tau, f_default)
    ke, pe = energy_exprs(params, q, qd)
    return {
        "rnea": ca.Function("rnea", [q, qd, qdd, f_tool], [tau_full],
                            ["q", "qd", "qdd", "f_tool"], ["tau"]),
        "mass_matrix": ca.Function("mass_matrix", [q], [M], ["q"], ["M"]),
        "coriolis": ca.Function("coriolis", [q, qd], [c], ["q", "qd"], ["c"]),
        "gravity": ca.Function("gravity", [q], [g], ["q"], ["g"]),
        "hand": ca.Function("hand", [q], [h], ["q"], ["h"]),
        "bias": ca.Function("bias", [q, qd], [k], ["q", "qd"], ["k"]),
        "forward_dynamics": ca.Function("forward_dynamics", [q, qd, tau], [qdd_fd],
                                        ["q", "qd", "tau"], ["qdd"]),
        "energy": ca.Function("energy", [q, qd], [ke, pe], ["q", "qd"],
                              ["kinetic", "potential"]),
        "friction": ca.Function("friction", [qd], [fric], ["qd"], ["tau_f"]),
    }
