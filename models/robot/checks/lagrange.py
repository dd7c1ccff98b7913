"""An independent Lagrangian derivation of the equations of motion, with CasADi AD.

This is the symbolic derivation check of the N–E recursion in :mod:`models.robot.dynamics`. It
shares only the DH transforms of :mod:`models.robot.kinematics`: kinetic energy is built in the base
frame from the centre-of-mass Jacobians (obtained by AD of the FK) and the base-frame angular
velocities, potential energy from the centre-of-mass heights, and the hand term from the
virtual work of the thrust at the nozzle (AD Jacobian of the nozzle position). Then

    M = d²T/dqd²,   c = (d/dq dT/dqd) qd − dT/dq,   g = dV/dq,   h = −J_nozzleᵀ f_tool

and the Christoffel form of the Coriolis matrix ``C(q, qd)`` with ``C qd = c``.

The drives (armature, friction) enter as in the N–E dynamics: the armature as the rotor's kinetic
energy ``½ armature q̇²`` (so ``M`` gains it on its diagonal and ``c`` nothing), the friction as a
non-conservative joint torque added to ``tau`` (:func:`models.robot.dynamics.drive_torque_expr`
at ``qdd = 0``). A robot without drives (the seed) has neither. Every robot, DH or URDF, has a
Lagrangian: the derivation works on its joints (:mod:`models.robot.joints`).
"""

from __future__ import annotations

import casadi as ca

from spraybench.models.robot.dynamics import drive_torque_expr
from spraybench.models.robot.kinematics import frame_transforms, joint_axes, tool_offset
from spraybench.models.robot.robot_file import RobotParams


def lagrangian_terms(params: RobotParams, q: ca.SX, qd: ca.SX) -> dict[str, ca.SX]:
    """Kinetic energy, potential energy and nozzle position from base-frame kinematics."""
    frames = frame_transforms(params, q)
    ke = 0
    pe = 0
    g = ca.DM(params.gravity)
    w = ca.SX.zeros(3)
    axes = joint_axes(params, frames)
    for i, link in enumerate(params.joints):
        w = w + axes[i][0] * qd[i]  # base-frame angular velocity of link i+1
        T = frames[i + 1]
        R = T[:3, :3]
        pc = T[:3, 3] + R @ ca.DM(link.com)
        vc = ca.jtimes(pc, q, qd)  # J_c(q) qd, by forward-mode AD
        I_base = R @ ca.DM(link.inertia_matrix()) @ R.T
        ke = ke + 0.5 * link.mass * ca.dot(vc, vc) + 0.5 * ca.dot(w, I_base @ w)
        pe = pe - link.mass * ca.dot(g, pc)
    for i, d in enumerate(params.drive_list or ()):
        if d.armature != 0.0:
            ke = ke + 0.5 * d.armature * qd[i] ** 2  # the rotor, spinning with the joint
    p_noz = (frames[6] @ tool_offset(params))[:3, 3]
    return {"kinetic": ke, "potential": pe, "nozzle": p_noz, "R6": frames[6][:3, :3]}


def build_lagrange(params: RobotParams) -> dict[str, ca.Function]:
    """Build the Lagrangian functions of a robot.

    Returns:
        Dict of ``Function`` objects:

        - ``lagrange_tau``: ``(q, qd, qdd, f_tool) -> tau`` (with the drives);
        - ``lagrange_mass_matrix``: ``q -> M`` (with the armature);
        - ``lagrange_coriolis``: ``(q, qd) -> c`` (rigid-body, as ``coriolis``);
        - ``lagrange_gravity``: ``q -> g``;
        - ``coriolis_matrix``: ``(q, qd) -> C`` (Christoffel symbols, ``C qd = c`` and
          ``dM/dt - 2C`` skew-symmetric);
        - ``mass_matrix_dot``: ``(q, qd) -> dM/dt``.
    """
    q = ca.SX.sym("q", 6)
    qd = ca.SX.sym("qd", 6)
    qdd = ca.SX.sym("qdd", 6)
    f_tool = ca.SX.sym("f_tool", 3)
    terms = lagrangian_terms(params, q, qd)
    ke, pe = terms["kinetic"], terms["potential"]
    dT_dqd = ca.gradient(ke, qd)
    M = ca.jacobian(dT_dqd, qd)
    c = ca.jacobian(dT_dqd, q) @ qd - ca.gradient(ke, q)
    g = ca.gradient(pe, q)
    J_noz = ca.jacobian(terms["nozzle"], q)
    h = -J_noz.T @ (terms["R6"] @ f_tool)
    tau = M @ qdd + c + g + h
    friction = drive_torque_expr(params, qd, ca.DM.zeros(6))
    if friction is not None:
        tau = tau + friction
    # Christoffel symbols of the first kind: C_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j
    # - dM_ij/dq_k) qd_i
    dM = [ca.jacobian(M[:, j], q) for j in range(6)]  # dM[j][k, i] = dM_kj / dq_i
    C = ca.SX.zeros(6, 6)
    for k in range(6):
        for j in range(6):
            s = 0
            for i in range(6):
                s = s + 0.5 * (dM[j][k, i] + dM[i][k, j] - dM[j][i, k]) * qd[i]
            C[k, j] = s
    Mdot = ca.jtimes(M, q, qd)
    return {
        "lagrange_tau": ca.Function("lagrange_tau", [q, qd, qdd, f_tool], [tau],
                                    ["q", "qd", "qdd", "f_tool"], ["tau"]),
        "lagrange_mass_matrix": ca.Function("lagrange_mass_matrix", [q], [M], ["q"], ["M"]),
        "lagrange_coriolis": ca.Function("lagrange_coriolis", [q, qd], [c], ["q", "qd"], ["c"]),
        "lagrange_gravity": ca.Function("lagrange_gravity", [q], [g], ["q"], ["g"]),
        "coriolis_matrix": ca.Function("coriolis_matrix", [q, qd], [C], ["q", "qd"], ["C"]),
        "mass_matrix_dot": ca.Function("mass_matrix_dot", [q, qd], [Mdot], ["q", "qd"],
                                       ["Mdot"]),
    }
