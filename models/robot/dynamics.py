"""Recursive Newton–Euler dynamics in link frames, its decomposition, and forward dynamics.

Implements the seed's (3.56)–(3.104) in the Luh–Walker–Paul form: every quantity of link i
is expressed in its own frame i, so the inertia tensors and the vectors
``p_i = (a_i, d_i sin alpha_i, d_i cos alpha_i)`` (origin i relative to origin i-1) are
constant. Gravity enters as an upward base acceleration ``a_0 = -g``.

The seed's equation of motion (3.37) is ``tau = J(q) qdd + f(q, qd) + g(q) + h(q)``. Here
``J`` is :func:`mass_matrix` (to avoid a clash with the Jacobian), ``f`` is the
Coriolis/centrifugal vector, ``g`` gravity and ``h`` the hand term of the paint thrust.
Viscous friction is zero, as in the seed.

Forward dynamics uses Featherstone's articulated-body algorithm (an O(n) recursion that does
not form or factor ``J``); the tests check it against ``J⁻¹(tau − f − g − h)``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.robot.kinematics import dh_transform, link_constants, static_transform
from spraybench.models.robot.robot_file import RobotParams

Z = ca.DM([0.0, 0.0, 1.0])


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
    Rs, ps, Fs, Ns = [], [], [], []
    for i, link in enumerate(params.links):
        A = dh_transform(q[i], link)
        R = A[:3, :3]  # frame i in frame i-1
        ca_, sa = link_constants(link)
        p = ca.DM([link.a, link.d * sa, link.d * ca_])  # (3.59): origin i from i-1, frame i
        c = ca.DM(link.com)
        Ic = ca.DM(link.inertia_matrix())
        zq = Z * qd[i]
        w_new = R.T @ (w + zq)  # (3.56)
        wd_new = R.T @ (wd + Z * qdd[i] + ca.cross(w, zq))  # (3.57)
        vd = R.T @ vd + ca.cross(wd_new, p) + ca.cross(w_new, ca.cross(w_new, p))  # (3.59)
        w, wd = w_new, wd_new
        vdc = vd + ca.cross(wd, c) + ca.cross(w, ca.cross(w, c))  # (3.70)
        Fs.append(link.mass * vdc)  # (3.74)
        Ns.append(Ic @ wd + ca.cross(w, Ic @ w))  # (3.75)
        Rs.append(R)
        ps.append(p)
    # backward recursion (3.86)-(3.89); "link 7" is the surroundings
    f_env = -ca.vertcat(f_tool[0], f_tool[1], f_tool[2])
    r_noz = ca.DM([0.0, 0.0, params.tool.length])
    f_next = f_env
    n_next = ca.cross(r_noz, f_env)
    R_next = ca.DM.eye(3)
    tau = []
    for i in reversed(range(6)):
        link = params.links[i]
        c = ca.DM(link.com)
        f_rot = R_next @ f_next
        f = f_rot + Fs[i]
        n = R_next @ n_next + ca.cross(ps[i], f_rot) + ca.cross(ps[i] + c, Fs[i]) + Ns[i]
        tau.append(ca.dot(n, Rs[i].T @ Z))  # (3.104): project on joint axis z_{i-1}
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

    Body i's frame is the joint frame: DH frame i-1 rotated by ``Rz(q_i)``; DH frame i is that
    frame times the constant ``Tz(d_i) Tx(a_i) Rx(alpha_i)``.

    Args:
        params: robot parameters.
        q: joint angles [rad] (6,).
        qd: joint rates [rad/s] (6,).
        tau: joint torques [N m] (6,).
        f_tool: force on the gun at the nozzle, frame 6 [N] (3,).

    Returns:
        qdd [rad/s^2] (6,).
    """
    S = ca.DM([0, 0, 1, 0, 0, 0])
    Xs, vs, cs, IA, pA = [], [], [], [], []
    v_parent = ca.SX.zeros(6)
    for i, link in enumerate(params.links):
        # pose of body frame i in body frame i-1: static part of link i-1, then Rz(q_i)
        if i == 0:
            Rp, rp = np.eye(3), np.zeros(3)
        else:
            Sp = np.array(static_transform(params.links[i - 1]))
            Rp, rp = Sp[:3, :3], Sp[:3, 3]
        cq, sq = ca.cos(q[i]), ca.sin(q[i])
        Rz = ca.vertcat(ca.horzcat(cq, -sq, 0), ca.horzcat(sq, cq, 0), ca.horzcat(0, 0, 1))
        E = (ca.DM(Rp) @ Rz).T  # parent -> child rotation
        X = _xform(E, ca.DM(rp))
        v = X @ v_parent + S * qd[i]
        c = _crm(v) @ (S * qd[i])
        # link inertia, moved from DH frame i into body frame i
        St = np.array(static_transform(link))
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
    St6 = np.array(static_transform(params.links[5]))
    R6, r6 = St6[:3, :3], St6[:3, 3]
    r_noz = ca.DM(R6 @ np.array([0.0, 0.0, params.tool.length]) + r6)
    f_b = ca.DM(R6) @ ca.vertcat(f_tool[0], f_tool[1], f_tool[2])
    pA[5] = pA[5] - ca.vertcat(ca.cross(r_noz, f_b), f_b)
    U: list[Any] = [None] * 6
    Dinv: list[Any] = [None] * 6
    u: list[Any] = [None] * 6
    for i in reversed(range(6)):
        U[i] = IA[i] @ S
        Dinv[i] = 1.0 / U[i][2]
        u[i] = tau[i] - pA[i][2]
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
        a = a_ + S * qdd_i
        qdd.append(qdd_i)
    return ca.vertcat(*qdd)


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
    for i, link in enumerate(params.links):
        A = dh_transform(q[i], link)
        R = A[:3, :3]
        ca_, sa = link_constants(link)
        p = ca.DM([link.a, link.d * sa, link.d * ca_])
        w = R.T @ (w + Z * qd[i])
        v = R.T @ v + ca.cross(w, p)
        R0 = R0 @ R
        p0 = p0 + R0 @ p
        c = ca.DM(link.com)
        vc = v + ca.cross(w, c)
        Ic = ca.DM(link.inertia_matrix())
        ke = ke + 0.5 * link.mass * ca.dot(vc, vc) + 0.5 * ca.dot(w, Ic @ w)
        pe = pe - link.mass * ca.dot(g, p0 + R0 @ c)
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
        - ``energy``: ``(q, qd) -> (kinetic, potential)``.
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
    }
