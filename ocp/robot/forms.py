"""The two dynamics forms of the robot, compiled from an :class:`OCPProblem` to a stage model.

**Inverse-dynamics form** (``"inverse"``), in the seed's error coordinates (4.5), e = q_d − q:
the control is the decoupled input u of (4.3), the commanded acceleration is q̈ = q̈_d + u, so
the state obeys ë = −u (erratum 4) *exactly* on the full robot, and the torque is the
expression τ = RNEA(q_d − e, q̇_d − ė, q̈_d + u). The dynamics are linear and time-invariant
whatever the reference, so RK4 and collocation of degree ≥ 3 integrate them without error for a
piecewise-linear u, and ∫uᵀu is a convex quadratic: without active limits the OCP *is* the
minimum-energy problem (4.6)–(4.8) per joint, whose solution is the law (4.9) with the shrinking
horizon T − t. All the nonlinearity sits in the torque expression (limits, ∫τᵀτ). This is the
form of choice for the ∫uᵀu index, and (measured in :mod:`studies.ocp.transfer`) also for ∫τᵀτ.

**Forward form** (``"forward"``), in joint coordinates: the control is the torque τ and
q̈ = ABA(q, q̇, τ) (the articulated-body algorithm of :mod:`models.robot.dynamics`). Torque limits are
then bounds on the control, and ∫τᵀτ is exact for a held τ; the price is the nonlinear ODE.

**Hold** of the control: ``"zoh"`` keeps it constant over each interval (w = u or τ);
``"foh"`` makes it piecewise linear and continuous by moving it into the state and deciding its
rate (w = u̇ or τ̇). With FOH the shrinking-horizon law, whose u(t) is affine on [0, T], is
*exactly* a feasible point of the inverse-form transcription, so "the OCP's cost is never above
the law's" holds to solver tolerance instead of up to discretisation; with ZOH the law is not
representable and the ZOH optimum lies above it by O(h²) (see the coincidence table).

Signal r(t) = (q_d, q̇_d, q̈_d)(t) (18,), the reference the transcription samples.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.layout import HELD, POSITION, RATE, SIGNAL, robot_state_layout
from spraybench.ocp.nlp.problem import N_JOINTS, JointState, OCPProblem
from spraybench.ocp.nlp.stage_model import BoundaryCondition, StageModel
from spraybench.ocp.robot.limits import limit_rows

NR = SIGNAL.size

#: Smallest scales used when scaling from a guess, per block of six components:
#: inverse form (e [rad], ė [rad/s], u [rad/s²]; control u̇ [rad/s³] or u [rad/s²]) and
#: forward form (q [rad], q̇ [rad/s], τ [N m]; control τ̇ [N m/s] or τ [N m]).
INVERSE_FLOORS = (1e-3, 1e-2, 1e-1)
INVERSE_CONTROL_FLOOR = {"zoh": 1e-1, "foh": 1.0}
FORWARD_FLOORS = (1.0, 1e-1, 1.0)
FORWARD_CONTROL_FLOOR = {"zoh": 1.0, "foh": 10.0}


def _names(prefix: str) -> tuple[str, ...]:
    return tuple(f"{prefix}{i + 1}" for i in range(N_JOINTS))


def _boundary(problem: OCPProblem, name: str, t: float, state: JointState
              ) -> BoundaryCondition:
    """A fixed joint state at time t [s] as a condition on the form's position and rate."""
    lay = robot_state_layout(problem.dynamics, problem.hold)
    if problem.dynamics == "inverse":
        qr, qdr, _ = problem.reference_samples(np.array([t]))
        values = np.concatenate([qr[0] - state.q, qdr[0] - state.qd])
        labels = _names("e") + _names("edot")
    else:
        values = np.concatenate([state.q, state.qd])
        labels = _names("q") + _names("qd")
    return BoundaryCondition(name=name, indices=tuple(range(lay.span(POSITION, RATE).stop)),
                             values=values, labels=labels, unit=("rad",) * 6 + ("rad/s",) * 6)


def build_stage_model(problem: OCPProblem) -> StageModel:
    """Compile the robot problem into a :class:`StageModel` (CasADi functions built once).

    Args:
        problem: the validated problem.

    Returns:
        The stage model. States and controls are laid out per form and hold:

        ========  =====  ==================  ========
        form      hold   state x             control w
        ========  =====  ==================  ========
        inverse   zoh    (e, ė)              u
        inverse   foh    (e, ė, u)           u̇
        forward   zoh    (q, q̇)              τ
        forward   foh    (q, q̇, τ)           τ̇
        ========  =====  ==================  ========
    """
    robot = problem.robot
    rnea = robot.functions["rnea"]
    aba = robot.functions["forward_dynamics"]
    foh = problem.hold == "foh"
    lay = robot_state_layout(problem.dynamics, problem.hold)
    x = ca.SX.sym("x", lay.size)
    w = ca.SX.sym("w", N_JOINTS)
    r = ca.SX.sym("r", NR)
    q_ref, qd_ref, qdd_ref = r[SIGNAL["q"]], r[SIGNAL["qd"]], r[SIGNAL["qdd"]]
    f_tool = ca.DM(problem.tool_force())
    if problem.dynamics == "inverse":
        e, edot = x[lay[POSITION]], x[lay[RATE]]
        u = x[lay[HELD]] if foh else w
        q, qd, qdd = q_ref - e, qd_ref - edot, qdd_ref + u
        tau = rnea(q, qd, qdd, f_tool)
        xdot = ca.vertcat(edot, -u, w) if foh else ca.vertcat(edot, -u)
        blocks = [("e", "rad"), ("edot", "rad/s")] + ([("u", "rad/s^2")] if foh else [])
        control = ("udot", "rad/s^3") if foh else ("u", "rad/s^2")
        floors = INVERSE_FLOORS[:3 if foh else 2]
        control_floor = INVERSE_CONTROL_FLOOR[problem.hold]
    else:
        q, qd = x[lay[POSITION]], x[lay[RATE]]
        tau = x[lay[HELD]] if foh else w
        qdd = aba(q, qd, tau)
        u = qdd - qdd_ref
        xdot = ca.vertcat(qd, qdd, w) if foh else ca.vertcat(qd, qdd)
        blocks = [("q", "rad"), ("qd", "rad/s")] + ([("tau", "N m")] if foh else [])
        control = ("taudot", "N m/s") if foh else ("tau", "N m")
        floors = FORWARD_FLOORS[:3 if foh else 2]
        control_floor = FORWARD_CONTROL_FLOOR[problem.hold]

    if problem.objective == "u":
        L = ca.sumsqr(u)
    elif problem.objective == "tau":
        L = ca.sumsqr(tau)
    else:
        assert problem.motor is not None  # validated by OCPProblem
        W = ca.DM(problem.motor.copper_weight)
        L = ca.dot(W * tau, tau) + ca.dot(tau, qd)
    ode = ca.Function("ode", [x, w, r], [xdot], ["x", "w", "r"], ["xdot"])
    lagrange = ca.Function("lagrange", [x, w, r], [L], ["x", "w", "r"], ["L"])
    outputs = ca.Function("outputs", [x, w, r], [q, qd, qdd, tau, u], ["x", "w", "r"],
                          ["q", "qd", "qdd", "tau", "u"])

    path = limit_rows(problem.limits, x, w, r, q=q, qd=qd, tau=tau)
    initial = _boundary(problem, "initial state", 0.0, problem.initial)
    terminal = (None if problem.terminal is None else
                _boundary(problem, "terminal state", problem.horizon, problem.terminal))

    def signal(t: np.ndarray) -> np.ndarray:
        return np.hstack(problem.reference_samples(t))

    state_names = tuple(n for prefix, _ in blocks for n in _names(prefix))
    state_unit = tuple(unit for _, unit in blocks for _ in range(N_JOINTS))
    return StageModel(
        name=problem.name, horizon=problem.horizon, intervals=problem.intervals, ode=ode,
        lagrange=lagrange, signal=signal, initial=initial, terminal=terminal, path=path,
        state_names=state_names, control_names=_names(control[0]), state_unit=state_unit,
        control_unit=(control[1],) * N_JOINTS, outputs=outputs,
        state_scale_floor=np.repeat(np.asarray(floors, dtype=float), N_JOINTS),
        control_scale_floor=np.full(N_JOINTS, control_floor))


Motion = Callable[[np.ndarray], dict[str, np.ndarray]]


def guess_from_motion(problem: OCPProblem, name: str, motion: Motion) -> Guess:
    """A :class:`ocp.nlp.guess.Guess` in the form's layout from a robot motion.

    Args:
        problem: the problem (its form, hold and reference).
        name: the guess's name.
        motion: ``t (n,) -> {"q", "qd", "qdd", "tau", "u"}`` (each (n, 6)), e.g. the law's
            closed loop. ``tau`` is only needed by the forward form, ``u`` and ``qdd`` by the
            inverse form.

    Returns:
        The guess, with a dense state function for collocation. A held control (ZOH) takes
        the motion's value at the interval midpoint; a first-order hold's rate is the
        difference quotient over the interval (exact for an affine control).
    """
    N, h = problem.intervals, problem.step
    foh = problem.hold == "foh"

    def states(t: np.ndarray) -> np.ndarray:
        mo = motion(np.atleast_1d(np.asarray(t, dtype=float)))
        if problem.dynamics == "inverse":
            qr, qdr, _ = problem.reference_samples(t)
            blocks = [qr - mo["q"], qdr - mo["qd"]] + ([mo["u"]] if foh else [])
        else:
            blocks = [mo["q"], mo["qd"]] + ([mo["tau"]] if foh else [])
        return np.hstack(blocks)

    nodes = problem.node_times()
    x = states(nodes)
    key = "u" if problem.dynamics == "inverse" else "tau"
    if foh:
        held = motion(nodes)[key]
        w = np.diff(held, axis=0) / h
    else:
        w = motion(nodes[:-1] + 0.5 * h)[key]
    return Guess(name, x, w.reshape(N, N_JOINTS), dense=states)
