"""Study: model checks — N–E against Lagrange, against Pinocchio, and operation counts."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from spraybench.models import load_robot
from spraybench.models.exceptions import LimitWarning
from spraybench.models.robot.checks.opcount import count_ops
from spraybench.models.robot.model import Robot
from spraybench.models.robot.robot_file import data_file
from spraybench.studies.base import StudyResult, Table
from spraybench.studies.io import roundoff_text

SEED_LE_MULTIPLICATIONS = 2000  # ch. 4, after Lee (1982): "over 2000" for closed-form L–E


def _states(n: int, seed: int = 11) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (n, 6)), rng.uniform(-2, 2, (n, 6)),
            rng.uniform(-5, 5, (n, 6)))


def lagrange_residuals(robot: Robot, n: int) -> dict[str, float]:
    """Max |N–E − Lagrange| over n random states, for tau, M, c and g."""
    q, qd, qdd = _states(n)
    L = robot.lagrange
    f_tool = np.array([0.0, 0.0, -robot.params.tool.thrust])
    tau_l = np.array(L["lagrange_tau"].map(n)(q.T, qd.T, qdd.T, f_tool)).T
    M_l = np.array(L["lagrange_mass_matrix"].map(n)(q.T)).reshape(6, n, 6).transpose(1, 0, 2)
    c_l = np.array(L["lagrange_coriolis"].map(n)(q.T, qd.T)).T
    g_l = np.array(L["lagrange_gravity"].map(n)(q.T)).T
    return {
        "tau": float(np.abs(tau_l - robot.rnea(q, qd, qdd)).max()),
        "M": float(np.abs(M_l - robot.mass_matrix(q)).max()),
        "c": float(np.abs(c_l - robot.coriolis(q, qd)).max()),
        "g": float(np.abs(g_l - robot.gravity(q)).max()),
        "tau_scale": float(np.abs(tau_l).max()),
    }


def pinocchio_residuals(robot: Robot, n: int) -> dict[str, float] | None:
    """Max residuals against an independent Pinocchio model, or None without Pinocchio."""
    try:
        import pinocchio as pin

        from spraybench.studies.robot.pin_reference import build_pinocchio, tool_fext
    except ImportError:
        return None
    model, data, fid = build_pinocchio(robot.params)
    q, qd, qdd = _states(n, seed=12)
    f_tool = np.array([0.0, 0.0, -robot.params.tool.thrust])
    with warnings.catch_warnings():  # random states span ±180°, beyond some files' limits
        warnings.simplefilter("ignore", LimitWarning)
        T = robot.fk(q)
    J = robot.jacobian(q)
    M, tau, g = robot.mass_matrix(q), robot.rnea(q, qd, qdd), robot.gravity(q)
    acc = robot.forward_dynamics(q, qd, tau)
    res = {k: 0.0 for k in ("fk", "jacobian", "M", "rnea", "g", "aba")}
    for k in range(n):
        fext = tool_fext(model, data, robot.params, q[k], f_tool)
        pin.framesForwardKinematics(model, data, q[k])
        Mp = pin.crba(model, data, q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        Jp = pin.computeFrameJacobian(model, data, q[k], fid, pin.LOCAL_WORLD_ALIGNED)
        upd = {
            "fk": np.abs(T[k] - data.oMf[fid].homogeneous).max(),
            "jacobian": np.abs(J[k] - Jp).max(),
            "M": np.abs(M[k] - Mp).max(),
            "rnea": np.abs(tau[k] - pin.rnea(model, data, q[k], qd[k], qdd[k], fext)).max(),
            "g": np.abs(g[k] - pin.computeGeneralizedGravity(model, data, q[k])).max(),
            "aba": np.abs(acc[k] - pin.aba(model, data, q[k], qd[k], tau[k], fext)).max(),
        }
        for key, v in upd.items():
            res[key] = max(res[key], float(v))
    return res


def _sci(x: float) -> str:
    return roundoff_text(x, ".1e")


def run(out_dir: Path, *, quick: bool = False) -> StudyResult:
    """Run the model checks on the seed robot and the heavy-wrist robot."""
    robots = [load_robot(), load_robot(data_file("heavy_wrist.toml"))]
    n = 50 if quick else 200
    lag_rows, pin_rows = [], []
    key: dict[str, float] = {}
    for robot in robots:
        lr = lagrange_residuals(robot, n)
        lag_rows.append([robot.name, n, _sci(lr["tau"]), _sci(lr["M"]), _sci(lr["c"]),
                         _sci(lr["g"]), f"{lr['tau_scale']:.0f}"])
        key[f"ne_vs_lagrange_tau_ok_{robot.name}"] = float(lr["tau"] < 1e-10)
        pr = pinocchio_residuals(robot, n)
        if pr is not None:
            pin_rows.append([robot.name, n, *(_sci(pr[k]) for k in
                                              ("fk", "jacobian", "M", "rnea", "g", "aba"))])
            key[f"pinocchio_ok_{robot.name}"] = float(max(pr.values()) < 1e-9)
    seed = robots[0]
    names = [("rnea", "N–E inverse dynamics τ(q, q̇, q̈)"), ("mass_matrix", "N–E mass matrix J(q)"),
             ("coriolis", "N–E Coriolis f(q, q̇)"), ("gravity", "N–E gravity g(q)"),
             ("forward_dynamics", "articulated-body forward dynamics"),
             ("lagrange_tau", "Lagrange (AD) inverse dynamics"),
             ("lagrange_mass_matrix", "Lagrange (AD) mass matrix")]
    op_rows = []
    for name, label in names:
        f = seed.functions.get(name)
        if f is None:
            f = seed.lagrange[name]
        c = count_ops(f)
        op_rows.append([label, c.mul, c.add, c.div, c.trig, c.total])
        key[f"ops_mul_{name}"] = float(c.mul)
    op_rows.append(["seed's quote for closed-form L–E (Lee 1982)", f"> {SEED_LE_MULTIPLICATIONS}",
                    "", "", "", ""])
    tables = [
        Table("lagrange", "Newton–Euler against the independent Lagrangian derivation",
              ["robot", "states", "max |Δτ| [N m]", "max |ΔJ| [kg m²]", "max |Δf| [N m]",
               "max |Δg| [N m]", "max |τ| [N m]"], lag_rows,
              note="Random states q ∈ [−π, π], q̇ ∈ [−2, 2] rad/s, q̈ ∈ [−5, 5] rad/s². The "
                   "issue asks for agreement to 1e-10."),
        Table("pinocchio", "Cross-check against Pinocchio built from the same parameters",
              ["robot", "states", "FK", "Jacobian", "J(q)", "RNEA", "g(q)", "ABA"], pin_rows,
              note="Max absolute residuals. The Pinocchio model is built directly from the DH "
                   "table (studies/robot/pin_reference.py), not from our URDF; heavy_wrist has "
                   "full inertia tensors, off-axis centres of mass and a 12 N paint thrust."),
        Table("opcount", "Operation counts of one evaluation (seed robot, parameters folded in)",
              ["function", "mul", "add/sub", "div", "trig", "total"], op_rows,
              note="Counted from the CasADi SX instruction list "
                   "(models/robot/checks/opcount.py). The Lagrangian derivation by AD is the "
                   "symbolic check, not a fast path."),
    ]
    return StudyResult(
        name="model_checks", title="Model checks",
        intro=("The kinematics and dynamics of `models/` checked three ways: an independent "
               "Lagrangian derivation by automatic differentiation, an independent library "
               "(Pinocchio), and operation counts against the seed's claim about the "
               "Lagrange–Euler equations."),
        tables=tables, key_numbers=key,
    )
