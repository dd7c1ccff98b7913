"""Computed-torque control with the seed's updating policy, as one CasADi step function.

Control law (4.1)–(4.4), with the error convention of erratum 4 (e = q_d − q, ë = −u):

    τ = J(q̃)(q̈_d + u) + k(q̃, q̃̇),   u = kp·e + kd·ė,   k = f + g + h,

where q̃, q̃̇ are the measured (possibly noisy) joint states and J, k come from the
controller's *nominal* model. Under the updating policy J and k are not recomputed every
step: they are held until an update (every step, on a stratum crossing, or every period).

One controller period is one call of :func:`build_step`: the sample-and-hold controller, then
the true plant integrated over the period with the torque held (``n_sub`` RK4 sub-steps, or
CVODES). The simulator (:mod:`ocp.control.simulate`) maps this step over the whole run with CasADi
``mapaccum``, so no Python code runs per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.robot.model import Robot
from spraybench.ocp.control.strata import Strata
from spraybench.ocp.nlp.layout import StateLayout

#: Layout of the accumulated state of one step: q, q̇ of the true plant, the held J
#: (column-major) and k, the held stratum index and the update counter.
ACCUMULATOR = (StateLayout.joints("q", "qd").then("J_held", 36).then("k_held", 6)
               .then("stratum").then("updates"))
N_X = ACCUMULATOR.span("q", "qd").stop
N_HELD = ACCUMULATOR.span("J_held", "k_held").stop - N_X
N_ACC = ACCUMULATOR.size
#: Layout of the per-step inputs: the reference (q_d, qd_d, qdd_d) at t_k, t_k + h/2 and
#: t_k + h (the last two are used only by the continuous controller), noise, gains, flag.
N_REF = 18
N_NOISE = 12  # measurement noise on q and qd
N_GAIN = 2  # kp, kd
N_P = 3 * N_REF + N_NOISE + N_GAIN + 1
#: The plant's parameters, an input of the step (not baked in): its mass scale F (every link
#: mass and inertia of the true robot is F times the file's; the controller keeps the file's).
N_THETA = 1


@dataclass(frozen=True)
class StepOptions:
    """What one controller period does.

    Attributes:
        period_s: controller sample time [s].
        n_sub: RK4 sub-steps per period (ignored with CVODES).
        sample_and_hold: hold the torque over the period (a digital controller). ``False``
            evaluates the law at every RK4 stage with the reference at the stage time (the
            ideal continuous computed torque; one RK4 step per period, J and k recomputed at
            every stage, so only the ``every-step`` policy applies).
        integrator: ``"rk4"`` or ``"cvodes"``.
        strata: the strata used by the ``strata`` policy (``None``: never a stratum update).
        torque_limits: symmetric actuator limits [N m] (6,), or ``None``.
        cvodes_tol: relative and absolute tolerance of CVODES.
    """

    period_s: float
    n_sub: int = 1
    sample_and_hold: bool = True
    integrator: str = "rk4"
    strata: Strata | None = None
    torque_limits: tuple[float, ...] | None = None
    cvodes_tol: float = 1e-10


def _rk4(f: ca.Function, x: ca.SX, tau: ca.SX, theta: ca.SX, h: float, n: int) -> ca.SX:
    for _ in range(n):
        k1 = f(x, tau, theta)
        k2 = f(x + 0.5 * h * k1, tau, theta)
        k3 = f(x + 0.5 * h * k2, tau, theta)
        k4 = f(x + h * k3, tau, theta)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def plant_ode(plant: Robot) -> ca.Function:
    """ẋ = (q̇, q̈) of the true robot under a torque: ``(x, tau, theta) -> xdot``.

    ``theta`` = (F,) scales every link mass and inertia of ``plant`` by F (centres of mass
    kept): then J, f and g scale by F and the thrust term h does not, so
    q̈ = J⁻¹((τ − h)/F − f − g), which is the file's forward dynamics under the torque
    h + (τ − h)/F. F = 1 passes τ through unchanged (bit for bit).

    The drives (armature A, friction τ_f) are not links and do not scale: with drives and
    F ≠ 1, q̈ solves (F·(J − A) + A)·q̈ = τ − F·(f + g) − τ_f − h, from the mass matrix and the
    bias of the file.
    """
    x = ca.SX.sym("x", N_X)
    tau = ca.SX.sym("tau", 6)
    theta = ca.SX.sym("theta", N_THETA)
    q, qd, scale = x[:6], x[6:], theta[0]
    fn = plant.functions
    h = fn["hand"](q)
    tau_eff = ca.if_else(scale == 1, tau, h + (tau - h) / scale)
    qdd = fn["forward_dynamics"](q, qd, tau_eff)
    if plant.params.drive_list:
        armature = ca.diag(ca.DM([d.armature for d in plant.params.drive_list]))
        fric = fn["friction"](qd)
        rigid_bias = fn["bias"](q, qd) - fric - h  # f + g of the links
        m_scaled = scale * (fn["mass_matrix"](q) - armature) + armature
        qdd_scaled = ca.solve(m_scaled, tau - scale * rigid_bias - fric - h)
        qdd = ca.if_else(scale == 1, qdd, qdd_scaled)
    return ca.Function("plant_ode", [x, tau, theta], [ca.vertcat(x[6:], qdd)],
                       ["x", "tau", "theta"], ["xdot"])


def stratum_expr(model: Robot, strata: Strata, q: ca.SX) -> ca.SX:
    """Index of the stratum the wrist point (frame-6 origin) is in, as an SX expression.

    Args:
        model: the controller's nominal robot.
        strata: the strata (see :mod:`ocp.control.strata`).
        q: measured joint positions [rad] (6,).

    Returns:
        The number of boundaries below the wrist point's distance from the strata centre.
    """
    wrist = model.functions["fk"](q)[:3, 3]
    r = ca.norm_2(wrist - ca.DM(strata.center_m))
    stratum = 0
    for b in strata.boundaries_m:
        stratum = stratum + ca.if_else(r > b, 1, 0)
    return stratum


def torque_expr(M: ca.SX, k: ca.SX, q: ca.SX, qd: ca.SX, q_ref: ca.SX, qd_ref: ca.SX,
                qdd_ref: ca.SX, kp: ca.SX, kd: ca.SX) -> ca.SX:
    """The computed-torque law τ = J(q̈_d + u) + k with u = kp·e + kd·ė, (4.1) and (4.9).

    Args:
        M: the (possibly held) mass matrix J [kg m²] (6×6).
        k: the (possibly held) bias k = f + g + h [N m] (6,).
        q: measured joint positions [rad].
        qd: measured joint rates [rad/s].
        q_ref: reference positions q_d [rad].
        qd_ref: reference rates [rad/s].
        qdd_ref: reference accelerations [rad/s²].
        kp: position gain [1/s²].
        kd: velocity gain [1/s].

    Returns:
        The joint torques τ [N m] (6,), with the error convention of erratum 4 (e = q_d − q).
    """
    u = kp * (q_ref - q) + kd * (qd_ref - qd)  # (4.9), erratum 4
    return M @ (qdd_ref + u) + k  # (4.1)


def build_step(model: Robot, plant: Robot, opts: StepOptions) -> ca.Function:
    """One controller period as a CasADi function.

    Args:
        model: the controller's nominal robot (J and k come from it).
        plant: the true robot that is integrated (equal to ``model`` without mismatch).
        opts: period, integration and limits.

    Returns:
        ``step(acc, p, theta) -> (acc_next, tau, updated, stratum)`` with ``acc`` = (q, qd,
        held J, held k, held stratum, update count), ``p`` = (reference at t_k, t_k + h/2,
        t_k + h; noise on q and qd; kp; kd; forced-update flag) and ``theta`` the plant's
        parameters (:data:`N_THETA`, see :func:`plant_ode`).

    J and k are evaluated lazily (a CasADi ``if_else`` *function*, compiled to an ``if`` in C),
    so a step without an update really skips the model evaluation: the CPU time of the
    updating policies can be compared honestly.
    """
    if not opts.sample_and_hold:
        return _continuous_step(model, plant, opts)
    acc = ca.SX.sym("acc", N_ACC)
    p = ca.SX.sym("p", N_P)
    x = acc[:N_X]
    s_held = acc[N_X + 42]
    noise = p[3 * N_REF:3 * N_REF + N_NOISE]
    forced = p[3 * N_REF + 14]
    q_meas = x[:6] + noise[:6]
    qdot_meas = x[6:12] + noise[6:]
    if opts.strata is not None and len(opts.strata.boundaries_m) > 0:
        stratum = stratum_expr(model, opts.strata, q_meas)
        crossed = ca.if_else(stratum != s_held, 1, 0)
    else:
        stratum = s_held
        crossed = ca.SX(0)
    decide = ca.Function("decide", [acc, p],
                         [ca.fmax(forced, crossed), stratum, q_meas, qdot_meas])

    qs, qds = ca.SX.sym("q", 6), ca.SX.sym("qd", 6)
    Mh, kh = ca.SX.sym("M_held", 6, 6), ca.SX.sym("k_held", 6)
    fresh = ca.Function("fresh", [qs, qds, Mh, kh], [model.functions["mass_matrix"](qs),
                                                      model.functions["bias"](qs, qds)])
    keep = ca.Function("keep", [qs, qds, Mh, kh], [Mh, kh])
    pick = ca.Function.if_else("pick", fresh, keep)

    Ms, ks = ca.SX.sym("M", 6, 6), ca.SX.sym("k", 6)
    kp, kd = p[3 * N_REF + 12], p[3 * N_REF + 13]
    q_ref, qdot_ref, qddot_ref = p[0:6], p[6:12], p[12:18]
    tau = torque_expr(Ms, ks, q_meas, qdot_meas, q_ref, qdot_ref, qddot_ref, kp, kd)
    if opts.torque_limits is not None:
        lim = ca.DM(opts.torque_limits)
        tau = ca.fmin(ca.fmax(tau, -lim), lim)
    torque = ca.Function("torque", [acc, p, Ms, ks], [tau])
    ode = plant_ode(plant)

    acc_mx, p_mx, th_mx = ca.MX.sym("acc", N_ACC), ca.MX.sym("p", N_P), ca.MX.sym("th", N_THETA)
    upd, st, qm, qdm = decide(acc_mx, p_mx)
    M_held = ca.reshape(acc_mx[N_X:N_X + 36], 6, 6)
    k_held = acc_mx[N_X + 36:N_X + 42]
    M, k = pick(upd, qm, qdm, M_held, k_held)
    tau_mx = torque(acc_mx, p_mx, M, k)
    if opts.integrator == "rk4":
        xs, us, ths = ca.SX.sym("x", N_X), ca.SX.sym("u", 6), ca.SX.sym("th", N_THETA)
        rk = ca.Function("rk4", [xs, us, ths], [_rk4(ode, xs, us, ths,
                                                     opts.period_s / opts.n_sub, opts.n_sub)])
        x_next = rk(acc_mx[:N_X], tau_mx, th_mx)
    elif opts.integrator == "cvodes":
        xs, us = ca.MX.sym("x", N_X), ca.MX.sym("u", 6 + N_THETA)
        F = ca.integrator("plant", "cvodes", {"x": xs, "u": us, "ode": ode(xs, us[:6], us[6:])},
                          0.0, opts.period_s, dict(abstol=opts.cvodes_tol, reltol=opts.cvodes_tol))
        x_next = F(x0=acc_mx[:N_X], u=ca.vertcat(tau_mx, th_mx))["xf"]
    else:
        raise InputError("integrator", f"must be 'rk4' or 'cvodes', got {opts.integrator!r}")
    acc_next = ca.vertcat(x_next, ca.vec(M), k, st, acc_mx[N_X + 43] + upd)
    return ca.Function("ct_step", [acc_mx, p_mx, th_mx], [acc_next, tau_mx, upd, st],
                       ["acc", "p", "theta"], ["acc_next", "tau", "updated", "stratum"])


def _continuous_step(model: Robot, plant: Robot, opts: StepOptions) -> ca.Function:
    """The ideal continuous computed torque: the law at every RK4 stage (one RK4 step)."""
    if opts.integrator != "rk4" or opts.n_sub != 1:
        raise InputError("integrator", "the continuous controller needs integrator='rk4' and "
                         f"n_sub=1, got {opts.integrator!r} and {opts.n_sub}")
    acc = ca.SX.sym("acc", N_ACC)
    p = ca.SX.sym("p", N_P)
    theta = ca.SX.sym("theta", N_THETA)
    x = acc[:N_X]
    refs = [p[18 * j:18 * (j + 1)] for j in range(3)]
    noise = p[3 * N_REF:3 * N_REF + N_NOISE]
    kp, kd = p[3 * N_REF + 12], p[3 * N_REF + 13]
    ode = plant_ode(plant)

    def law(xs: ca.SX, ref: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        qm, qdm = xs[:6] + noise[:6], xs[6:] + noise[6:]
        a = ref[12:18] + kp * (ref[0:6] - qm) + kd * (ref[6:12] - qdm)
        M = model.functions["mass_matrix"](qm)
        k = model.functions["bias"](qm, qdm)
        t_ = M @ a + k
        if opts.torque_limits is not None:
            t_ = ca.fmin(ca.fmax(t_, -ca.DM(opts.torque_limits)), ca.DM(opts.torque_limits))
        return t_, M, k

    h = opts.period_s
    tau, M0, k0 = law(x, refs[0])
    k1 = ode(x, tau, theta)
    x2 = x + 0.5 * h * k1
    k2 = ode(x2, law(x2, refs[1])[0], theta)
    x3 = x + 0.5 * h * k2
    k3 = ode(x3, law(x3, refs[1])[0], theta)
    x4 = x + h * k3
    k4 = ode(x4, law(x4, refs[2])[0], theta)
    x_next = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    acc_next = ca.vertcat(x_next, ca.vec(M0), k0, acc[N_X + 42], acc[N_X + 43] + 1)
    return ca.Function("ct_step", [acc, p, theta], [acc_next, tau, ca.SX(1), acc[N_X + 42]],
                       ["acc", "p", "theta"], ["acc_next", "tau", "updated", "stratum"])


def initial_accumulator(q0: np.ndarray, qd0: np.ndarray) -> np.ndarray:
    """The accumulated state at t = 0: plant state, nothing held yet (the first step updates)."""
    acc = np.zeros(N_ACC)
    acc[:6], acc[6:12] = q0, qd0
    acc[N_X + 42] = -1.0  # no stratum held: the first step always updates under 'strata'
    return acc
