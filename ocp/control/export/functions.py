"""The CasADi functions that the exported C library is generated from.

Every function is built from the same expressions as the Python controller: the robot's
``mass_matrix``, ``bias``, ``fk`` and ``forward_dynamics`` of :mod:`models.robot.dynamics`,
the law τ = J(q̈_d + kp·e + kd·ė) + k and the stratum index of
:mod:`ocp.control.computed_torque`, and the gains kp = c_p/T², kd = c_d/T with the constants
c_p, c_d of the symbolic derivation (:class:`ocp.control.law.MinEnergyLaw`, exactly as the
closed-loop simulator computes them).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from spraybench.models.robot.model import Robot
from spraybench.ocp.control.computed_torque import stratum_expr, torque_expr
from spraybench.ocp.control.sim_config import gains
from spraybench.ocp.control.strata import Strata

#: Prefix of every generated CasADi function (the C symbols ``sb_cg_<name>``).
PREFIX = "sb_cg_"


@dataclass(frozen=True)
class LawGains:
    """The T-free gain constants of the law: kp = kp_T2/T², kd = kd_T/T.

    Attributes:
        kp_T2: kp·T² from the symbolic derivation (the seed's 6) [-].
        kd_T: kd·T (the seed's 4) [-].
    """

    kp_T2: float
    kd_T: float


def gain_constants() -> LawGains:
    """The constants the closed-loop simulator uses (its gains at T = 1 s)."""
    kp, kd = gains(1.0)
    return LawGains(kp_T2=float(kp), kd_T=float(kd))


def controller_functions(robot: Robot, strata: Strata) -> dict[str, ca.Function]:
    """The functions of the exported library, keyed by their C name without the prefix.

    Args:
        robot: the controller's nominal robot.
        strata: the strata of the updating variant.

    Returns:
        ``torque``: ``(q, qd, q_ref, qd_ref, qdd_ref, T) -> tau`` with J and k evaluated at
        (q, qd); ``model``: ``(q, qd) -> (M, k)``; ``held_torque``: ``(M, k, q, qd, q_ref,
        qd_ref, qdd_ref, T) -> tau``; ``stratum``: ``q -> index``; ``forward_dynamics``:
        ``(q, qd, tau) -> qdd``; ``rnea``: ``(q, qd, qdd) -> tau`` (with the file's thrust);
        ``mass_matrix``: ``q -> M``.
    """
    f = robot.functions
    q, qd, qdd = ca.SX.sym("q", 6), ca.SX.sym("qd", 6), ca.SX.sym("qdd", 6)
    q_ref, qd_ref, qdd_ref = ca.SX.sym("q_ref", 6), ca.SX.sym("qd_ref", 6), ca.SX.sym("qdd_ref", 6)
    T, tau = ca.SX.sym("T"), ca.SX.sym("tau", 6)
    M_in, k_in = ca.SX.sym("M", 6, 6), ca.SX.sym("k", 6)
    kp, kd = gains(T)  # the simulator's gains, symbolic in T
    M, k = f["mass_matrix"](q), f["bias"](q, qd)
    refs = [q_ref, qd_ref, qdd_ref]
    ref_names = ["q_ref", "qd_ref", "qdd_ref"]
    thrust = ca.DM([0.0, 0.0, -robot.params.tool.thrust])
    funcs = {
        "torque": ca.Function(
            PREFIX + "torque", [q, qd, *refs, T],
            [ca.densify(torque_expr(M, k, q, qd, q_ref, qd_ref, qdd_ref, kp, kd))],
            ["q", "qd", *ref_names, "T"], ["tau"]),
        "model": ca.Function(PREFIX + "model", [q, qd], [ca.densify(M), ca.densify(k)],
                             ["q", "qd"], ["M", "k"]),
        "held_torque": ca.Function(
            PREFIX + "held_torque", [M_in, k_in, q, qd, *refs, T],
            [ca.densify(torque_expr(M_in, k_in, q, qd, q_ref, qd_ref, qdd_ref, kp, kd))],
            ["M", "k", "q", "qd", *ref_names, "T"], ["tau"]),
        "stratum": ca.Function(PREFIX + "stratum", [q], [stratum_expr(robot, strata, q)], ["q"],
                               ["stratum"]),
        "forward_dynamics": ca.Function(PREFIX + "forward_dynamics", [q, qd, tau],
                                        [ca.densify(f["forward_dynamics"](q, qd, tau))],
                                        ["q", "qd", "tau"], ["qdd"]),
        "rnea": ca.Function(PREFIX + "rnea", [q, qd, qdd],
                            [ca.densify(f["rnea"](q, qd, qdd, thrust))], ["q", "qd", "qdd"],
                            ["tau"]),
        "mass_matrix": ca.Function(PREFIX + "mass_matrix", [q], [ca.densify(M)], ["q"], ["M"]),
    }
    return funcs
