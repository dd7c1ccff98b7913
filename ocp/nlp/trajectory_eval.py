"""Robot trajectories reconstructed between the nodes and checked with the model's functions.

A transcription only sees the nodes (and its quadrature points). To report what the robot
really does, and to check a solution independently of the transcription, this module
rebuilds the motion on a dense grid with the robot's NumPy functions (:mod:`models.robot.model`):

- inverse form with a first-order hold: the error is exactly the cubic
  e(t_k + s) = e_k + ė_k s − u_k s²/2 − u̇_k s³/6 (ë = −u, u̇ held), so the reconstruction is
  exact; with a zero-order hold it is the quadratic with u̇ = 0;
- forward form: each interval is integrated with RK4 sub-steps of ``robot.forward_dynamics``
  (torque held or linear), batched over the intervals.

Torques are ``robot.rnea`` of the reconstructed (q, q̇, q̈) for the inverse form and the applied
torque for the forward form. Energies use Gauss–Legendre quadrature on each interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from spraybench.models.trajectory import JointMotion
from spraybench.ocp.nlp.layout import HELD, POSITION, RATE, robot_state_layout
from spraybench.ocp.nlp.problem import N_JOINTS, OCPProblem
from spraybench.ocp.nlp.solution import NO_VIOLATION, Violation

#: Gauss–Legendre points per interval for energies (exact for polynomials of degree 7).
QUAD_POINTS = 4


@dataclass(frozen=True)
class RobotTrajectory:
    """A robot motion at quadrature points (weighted, for ∫·dt) and at the nodes.

    The arrays ``t, q, qd, qdd, tau, u, weights`` are the quadrature points followed by the
    nodes (so ``t`` is not sorted; the nodes have weight zero and serve peaks and boundary
    checks).

    Attributes:
        quadrature: the motion at the quadrature points, with ``tau`` and ``u``.
        quadrature_weights: their weights (points,) [s].
        nodes: the motion at the nodes, with ``tau`` and ``u``.
    """

    quadrature: JointMotion
    quadrature_weights: np.ndarray = field(repr=False)
    nodes: JointMotion

    @classmethod
    def from_samples(cls, name: str, t: np.ndarray, weights: np.ndarray, q: np.ndarray,
                     qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray, u: np.ndarray,
                     nodes: int) -> RobotTrajectory:
        """Split samples laid out as quadrature points then ``nodes`` nodes."""
        k = t.size - nodes

        def part(sl: slice) -> JointMotion:
            return JointMotion(name, t[sl], q[sl], qd[sl], qdd[sl], tau=tau[sl], u=u[sl])

        return cls(part(slice(0, k)), weights[:k], part(slice(k, None)))

    def _joined(self, attr: str) -> np.ndarray:
        return np.concatenate([getattr(self.quadrature, attr), getattr(self.nodes, attr)])

    @property
    def name(self) -> str:
        """Where it comes from."""
        return self.quadrature.name

    @property
    def t(self) -> np.ndarray:
        """Sample times (n,) [s]: quadrature points, then nodes."""
        return self._joined("t")

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights (n,) [s], zero at the nodes."""
        return np.concatenate([self.quadrature_weights, np.zeros(self.nodes.t.size)])

    @property
    def q(self) -> np.ndarray:
        """Positions (n, 6) [rad]."""
        return self._joined("q")

    @property
    def qd(self) -> np.ndarray:
        """Rates (n, 6) [rad/s]."""
        return self._joined("qd")

    @property
    def qdd(self) -> np.ndarray:
        """Accelerations (n, 6) [rad/s²]."""
        return self._joined("qdd")

    @property
    def tau(self) -> np.ndarray:
        """Joint torques (n, 6) [N m]."""
        return self._joined("tau")

    @property
    def u(self) -> np.ndarray:
        """Decoupled input q̈ − q̈_d (n, 6) [rad/s²]."""
        return self._joined("u")

    def energy(self, objective: str, motor_weight: np.ndarray | None = None) -> float:
        """∫L dt of the objective: ``"u"`` [rad²/s³], ``"tau"`` [N²m²s], ``"electrical"`` [J]."""
        if objective == "u":
            L = np.sum(self.u ** 2, axis=1)
        elif objective == "tau":
            L = np.sum(self.tau ** 2, axis=1)
        elif objective == "electrical":
            if motor_weight is None:
                raise ValueError("the electrical energy needs the motor's copper weights")
            tau = self.tau
            L = np.sum(motor_weight * tau ** 2 + tau * self.qd, axis=1)
        else:
            raise ValueError(f"unknown objective {objective!r}")
        return float(np.dot(self.weights, L))

    def peak_torque(self) -> np.ndarray:
        """max_t |τ_i(t)| per joint (6,) [N m]."""
        return np.abs(self.tau).max(axis=0)

    def at(self, time: float) -> int:
        """Index of the sample closest to ``time`` (in the layout of ``t``)."""
        return int(np.argmin(np.abs(self.t - time)))


def error_interval(e0: np.ndarray, ed0: np.ndarray, u0: np.ndarray, ud: np.ndarray,
                   s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e, ė, u at offsets ``s`` (n,) [s] into an interval of the inverse form (exact).

    ë = −u with u = u0 + u̇·s: e = e0 + ė0 s − u0 s²/2 − u̇ s³/6 (u̇ = 0 for a zero-order hold).
    """
    ss = s[:, None]
    e = e0 + ed0 * ss - u0 * ss ** 2 / 2 - ud * ss ** 3 / 6
    ed = ed0 - u0 * ss - ud * ss ** 2 / 2
    return e, ed, u0 + ud * ss


def gauss_grid(horizon: float, panels: int, points: int = QUAD_POINTS
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre nodes on [0, T].

    Returns:
        ``(t, weights, panel, s)``: times (panels·points,), weights, the panel index of each
        point and its offset s from the panel start [s].
    """
    xi, wi = np.polynomial.legendre.leggauss(points)
    h = horizon / panels
    s = 0.5 * h * (xi + 1.0)
    panel = np.repeat(np.arange(panels), points)
    offs = np.tile(s, panels)
    t = panel * h + offs
    return t, np.tile(0.5 * h * wi, panels), panel, offs


def reconstruct(problem: OCPProblem, x: np.ndarray, w: np.ndarray, name: str = "ocp",
                substeps: int = 8) -> RobotTrajectory:
    """Rebuild a transcribed solution between its nodes with the robot's functions.

    Args:
        problem: the problem the solution belongs to.
        x: node states (N + 1, nx) in the form's layout (:func:`ocp.robot.forms.build_stage_model`).
        w: interval controls (N, nw).
        name: label.
        substeps: RK4 sub-steps per interval (forward form only).

    Returns:
        The :class:`RobotTrajectory` at Gauss points (weighted) followed by the N + 1 nodes.
    """
    robot, N, h = problem.robot, problem.intervals, problem.step
    foh = problem.hold == "foh"
    lay = robot_state_layout(problem.dynamics, problem.hold)
    tg, wg, panel, s = gauss_grid(problem.horizon, N)
    nodes = problem.node_times()
    if problem.dynamics == "inverse":
        def state(k: np.ndarray, sk: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            kk = np.minimum(k, N - 1)
            u0 = x[kk, lay[HELD]] if foh else w[kk]
            ud = w[kk] if foh else np.zeros_like(u0)
            return error_interval(x[kk, lay[POSITION]], x[kk, lay[RATE]], u0, ud, sk)

        kn = np.minimum(np.arange(N + 1), N - 1)
        sn = nodes - kn * h
        eg, edg, ug = state(panel, s)
        en, edn, un = state(kn, sn)
        t = np.concatenate([tg, nodes])
        e, ed, u = np.vstack([eg, en]), np.vstack([edg, edn]), np.vstack([ug, un])
        qr, qdr, qddr = problem.reference_samples(t)
        q, qd, qdd = qr - e, qdr - ed, qddr + u
        tau = robot.rnea(q, qd, qdd, problem.tool_force())
    else:
        t = np.concatenate([tg, nodes])
        q, qd, tau = _integrate_forward(problem, x, w, t, substeps)
        qdd = robot.forward_dynamics(q, qd, tau)
        _, _, qddr = problem.reference_samples(t)
        u = qdd - qddr
    weights = np.concatenate([wg, np.zeros(N + 1)])
    return RobotTrajectory.from_samples(name, t, weights, q, qd, qdd, tau, u, N + 1)


def _integrate_forward(problem: OCPProblem, x: np.ndarray, w: np.ndarray, t: np.ndarray,
                       substeps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇ and the applied τ at times t, integrating each interval from its node (RK4)."""
    robot, N, h = problem.robot, problem.intervals, problem.step
    foh = problem.hold == "foh"
    lay = robot_state_layout(problem.dynamics, problem.hold)
    k = np.minimum((t / h).astype(int), N - 1)
    k = np.where(t >= problem.horizon, N - 1, k)
    s = t - k * h
    q, qd = x[k, lay[POSITION]].copy(), x[k, lay[RATE]].copy()
    tau0 = x[k, lay[HELD]] if foh else w[k]
    rate = w[k] if foh else np.zeros_like(tau0)
    hs = s / substeps

    def f(qq: np.ndarray, vv: np.ndarray, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return vv, robot.forward_dynamics(qq, vv, tt)

    tloc = np.zeros_like(s)
    for _ in range(substeps):
        H = hs[:, None]
        tq = tau0 + rate * tloc[:, None]
        tm = tau0 + rate * (tloc + 0.5 * hs)[:, None]
        te = tau0 + rate * (tloc + hs)[:, None]
        k1q, k1v = f(q, qd, tq)
        k2q, k2v = f(q + 0.5 * H * k1q, qd + 0.5 * H * k1v, tm)
        k3q, k3v = f(q + 0.5 * H * k2q, qd + 0.5 * H * k2v, tm)
        k4q, k4v = f(q + H * k3q, qd + H * k3v, te)
        q = q + H / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + H / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        tloc = tloc + hs
    return q, qd, tau0 + rate * s[:, None]


def model_violations(problem: OCPProblem, traj: RobotTrajectory) -> dict[str, Violation]:
    """The largest violation per constraint family, recomputed on a dense trajectory.

    Uses only the problem data and the trajectory's (q, q̇, τ), which come from the robot's own
    functions (:func:`reconstruct`), not the transcription. Between the nodes a transcription
    does not impose the path constraints, so a small excess there is expected and reported.

    Returns:
        ``{family: Violation}`` for ``"initial state"``, ``"terminal state"`` and each limit.
    """
    out: dict[str, Violation] = {}
    order = np.argsort(traj.t, kind="stable")
    t = traj.t[order]

    def worst(name: str, values: np.ndarray, lower: np.ndarray, upper: np.ndarray,
              scale: np.ndarray, unit: str) -> None:
        excess = np.maximum(np.maximum(lower - values, values - upper), 0.0)
        rel = excess / scale
        i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
        out[name] = Violation(name, f"joint {j + 1}", round(float(t[i]) / problem.step),
                              float(t[i]), float(excess[i, j]), unit, float(rel[i, j]))

    q, qd, tau = traj.q[order], traj.qd[order], traj.tau[order]
    values = {"q": q, "qd": qd, "tau": tau}
    for b in problem.limits.bounds():
        worst(b.name, values[b.quantity], b.lower, b.upper, b.scale, b.unit)
    for name, idx, state in (("initial state", 0, problem.initial),
                             ("terminal state", -1, problem.terminal)):
        if state is None:
            continue
        dq = np.abs(q[idx] - state.q)
        dv = np.abs(qd[idx] - state.qd)
        j = int(np.argmax(np.maximum(dq, dv)))
        amount = float(max(dq[j], dv[j]))
        unit = "rad" if dq[j] >= dv[j] else "rad/s"
        out[name] = Violation(name, f"joint {j + 1}", 0 if idx == 0 else problem.intervals,
                              float(t[idx]), amount, unit, amount)
    return out


def largest(violations: dict[str, Violation]) -> Violation:
    """The violation with the largest relative amount (``NO_VIOLATION`` if empty)."""
    best = NO_VIOLATION
    for v in violations.values():
        if v.relative > best.relative:
            best = v
    return best


def final_error(problem: OCPProblem, traj: RobotTrajectory) -> tuple[float, float]:
    """Max |q(T) − q_d(T)| [rad] and max |q̇(T) − q̇_d(T)| [rad/s] against the reference."""
    i = int(np.argmax(traj.t))
    qr, qdr, _ = problem.reference_samples(np.array([problem.horizon]))
    return (float(np.abs(traj.q[i] - qr[0]).max()), float(np.abs(traj.qd[i] - qdr[0]).max()))


__all__ = ["N_JOINTS", "RobotTrajectory", "error_interval", "final_error", "gauss_grid", "largest",
           "model_violations", "reconstruct"]
