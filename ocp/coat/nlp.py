"""The coat-optimal NLP: the film in the objective, the robot's motion and limits as rows.

Decision variables (one vector ``z``): the node states x_k = (q, q̇, q̈) (k = 0…N), the jerks
w_k held over each interval (first-order hold, as :mod:`ocp.paint.model`), the phase durations
D_i, and the pass offsets v_j. Interval k of phase i lasts h_k = D_i/N_i.

- **Dynamics** (exact for the hold: the joints are cubics in time): x_{k+1} = Φ(h_k) x_k +
  Γ(h_k) w_k; the torque is the inverse dynamics τ = RNEA(q, q̇, q̈) of the state.
- **Limits**: the rows of :func:`ocp.robot.limits.limit_rows` (torque, joint position, rate)
  at every node.
- **Painting** (every node of a pass j): the nozzle's height above the part within
  ``standoff ± standoff_tol``; its ``v`` within ``v_j ± line_tol``; the gun axis within
  ``axis_tol`` of the inward normal; the speed along the pass in ``[speed_min, speed_max]``
  in the pass's direction (the speed profile is free); the first and last node within
  ``run_out_max`` beyond the part's edges (the run-out, and with the free durations the
  gun-on times, are free).
- **Cycle time**: Σ D_i ≤ the bound.
- **Objective**: ``Σ_p A_p (T_p − H)²/(A H²)`` (the film's mean squared relative deviation
  from the target over the part's sample points p) + ``w_os``·(overspray fraction) +
  ``w_eff``·(effort over the start's effort). The film T_p is the time integral of the smooth
  rate (:func:`models.paint.smooth.smooth_rate`) over ``substeps`` samples per painting
  interval of the cubic motion (trapezoid rule), the gun on exactly over the passes.

With ``hessian = "gauss-newton"`` the film is lifted: P more variables T̃ (the film over the
target) and P rows T̃ − T(z)/H = 0, the objective in T̃; IPOPT gets the rows' Jacobian (the
film's by the chain rule, :func:`_film`) and a Hessian exact but for the film rows' own
curvature (:meth:`CoatNLP.derivatives`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from spraybench.models.evaluation.codegen import compile_function, compiler
from spraybench.models.paint.gun import SprayGun
from spraybench.models.paint.smooth import smooth_rate_point
from spraybench.models.parts.surface import SurfaceSamples
from spraybench.models.robot.limits import Limits
from spraybench.models.robot.model import Robot
from spraybench.ocp.coat.part import CoatPart
from spraybench.ocp.coat.problem import GAUSS_NEWTON, PAINT, CoatConfig, CoatPhase, interval_phase
from spraybench.ocp.robot.limits import limit_rows

NX = 18


@dataclass(frozen=True)
class CoatNLP:
    """The NLP and the functions that unpack and evaluate it.

    Attributes:
        nlp: ``{"x", "f", "g"}`` MX expressions for ``nlpsol``.
        lbg: lower bounds of the rows.
        ubg: upper bounds of the rows.
        lbz: lower bounds of the variables.
        ubz: upper bounds of the variables.
        parts: ``z -> (x (18×N+1), w (6×N), D, v)`` as a CasADi function.
        terms: ``z -> (deviation, overspray fraction, effort, film (P,))``.
        row_names: one name per row group, with its slice.
        n_passes: number of passes.
        target: target thickness H [m] (the lifted film's unit).
        jac_g: the rows' Jacobian (MX of ``z``): CasADi's for the robot's rows, the film's
            by the chain rule through the samples (:func:`_film_jacobian`).
        n_film: number of film sample points P (the last P variables and rows).
        robot_rows: the rows other than the film's (MX of ``z``).
    """

    nlp: dict[str, ca.MX]
    lbg: np.ndarray
    ubg: np.ndarray
    lbz: np.ndarray
    ubz: np.ndarray
    parts: ca.Function
    terms: ca.Function
    row_names: tuple[tuple[str, slice], ...]
    n_passes: int
    target: float
    jac_g: ca.MX
    n_film: int
    robot_rows: ca.MX

    def pack(self, x: np.ndarray, w: np.ndarray, D: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The variable vector of states (N+1, 18), jerks (N, 6), durations and offsets.

        With the lifted film, its P variables follow: the film of that motion over H.
        """
        z = np.concatenate([np.asarray(x).ravel(), np.asarray(w).ravel(), D, v,
                            np.zeros(self.n_film)])
        if self.n_film:
            z[-self.n_film:] = np.asarray(self.terms(z)[3]).ravel() / self.target
        return z

    def derivatives(self, scale: float) -> dict[str, ca.Function]:
        """IPOPT's ``jac_g`` and ``hess_lag`` for the objective divided by ``scale``.

        Only with the lifted film (:data:`ocp.coat.problem.GAUSS_NEWTON`); else none (IPOPT's
        limited-memory Hessian).

        The Hessian of the Lagrangian is exact in the objective (quadratic in the lifted
        film) and in the robot's rows; the film rows' own curvature is left out (a
        Gauss-Newton Hessian: their multipliers are the film's residuals, small near a good
        fit).
        """
        if not self.n_film:
            return {}
        z, p = self.nlp["x"], ca.MX.sym("p", 0)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", self.lbg.size)
        n = self.robot_rows.numel()
        lag = lam_f * self.nlp["f"] / scale + ca.dot(lam_g[:n], self.robot_rows)
        hess = ca.triu(ca.hessian(lag, z)[0])
        return {"jac_g": ca.Function("nlp_jac_g", [z, p], [self.nlp["g"], self.jac_g],
                                     ["x", "p"], ["g", "jac_g_x"]),
                "hess_lag": ca.Function("nlp_hess_l", [z, p, lam_f, lam_g], [hess],
                                        ["x", "p", "lam_f", "lam_g"],
                                        ["triu_hess_gamma_x_x"])}

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(x (N+1, 18), w (N, 6), D, v)`` of a variable vector."""
        X, W, D, V = (np.asarray(a) for a in self.parts(z))
        return X.T, W.T, D.ravel(), V.ravel()


def _node_function(robot: Robot, part: CoatPart, limits: Limits) -> tuple[ca.Function, list]:
    """``x -> (τ, u, v, h, −z·n, u̇, limit rows)`` of one node, and the limit rows' bounds."""
    x = ca.SX.sym("x", NX)
    q, qd, qdd = x[0:6], x[6:12], x[12:18]
    T = robot.functions["fk_nozzle"](q)
    p, z = T[0:3, 3], T[0:3, 2]
    tau = robot.functions["rnea"](q, qd, qdd, ca.DM([0.0, 0.0, -robot.params.tool.thrust]))
    u, v, h, n = part.local_expr(p)
    udot = ca.jtimes(u, q, qd)
    w, r = ca.SX.sym("w", 6), ca.SX.sym("r", 0)
    rows = limit_rows(limits, x, w, r, q=q, qd=qd, tau=tau)
    lim = [pc.function(x, w, r) for pc in rows]
    out = ca.vertcat(tau, u, v, h, -ca.dot(z, n), udot, *lim)
    return ca.Function("coat_node", [x], [out]), list(rows)


def film_rate(gun: SprayGun, film: SurfaceSamples, softness: float) -> ca.Function:
    """``(p, a) -> rates (P×1)`` at the film's points for one gun pose [m/s].

    One point's smooth rate (:func:`models.paint.smooth.smooth_rate_point`) mapped over the
    points: a short loop that is compiled to C with its derivatives when a compiler exists
    (5x faster gradients than CasADi's virtual machine), the points passed in as data.
    """
    x, n, ps, as_ = (ca.SX.sym(s, 3) for s in ("x", "n", "p", "a"))
    one = ca.Function("coat_rate1", [x, n, ps, as_],
                      [smooth_rate_point(gun, x, n, ps, as_, softness=softness)])
    P = film.n_samples
    X, Nm, pm, am = ca.MX.sym("X", 3, P), ca.MX.sym("N", 3, P), ca.MX.sym("p", 3), ca.MX.sym("a", 3)
    block = ca.Function(f"coat_rate_{P}", [X, Nm, pm, am], [one.map(P)(X, Nm, pm, am).T])
    if compiler() is not None:
        block = compile_function(block, derivatives=True)
    p, a = ca.MX.sym("p", 3), ca.MX.sym("a", 3)
    return ca.Function("coat_rate", [p, a], [block(ca.DM(film.points.T), ca.DM(film.normals.T),
                                                   p, a)])


def _film_samples(X: ca.MX, W: ca.MX, h: ca.MX, phases: tuple[CoatPhase, ...], m: int
                  ) -> tuple[ca.MX, ca.MX]:
    """Joint angles (6×M) and trapezoid time weights (M) of the film's samples on the passes."""
    qs, ws = [], []
    starts = np.concatenate([[0], np.cumsum([p.intervals for p in phases])])
    for i, p in enumerate(phases):
        if p.kind != PAINT:
            continue
        ks = list(range(int(starts[i]), int(starts[i + 1])))
        for k in ks:
            for j in range(m):
                s = h[k] * (j / m)
                qs.append(X[0:6, k] + X[6:12, k] * s + X[12:18, k] * s ** 2 / 2
                          + W[:, k] * s ** 3 / 6)
                wt = h[k] / m * (0.5 if (j == 0 and k == ks[0]) else 1.0)
                ws.append(wt)
        qs.append(X[0:6, ks[-1] + 1])
        ws.append(h[ks[-1]] / (2 * m))
    return ca.horzcat(*qs), ca.vertcat(*ws)


class _Rows:
    """The NLP's rows, collected group by group with their bounds."""

    def __init__(self) -> None:
        self.g: list[ca.MX] = []
        self.lb: list[np.ndarray] = []
        self.ub: list[np.ndarray] = []
        self.names: list[tuple[str, int]] = []

    def add(self, name: str, expr: ca.MX, lo: np.ndarray | float, hi: np.ndarray | float
            ) -> None:
        """Add a row group ``lo ≤ expr ≤ hi`` (bounds broadcast)."""
        n = expr.numel()
        self.g.append(ca.vec(expr))
        self.lb.append(np.broadcast_to(np.asarray(lo, float), (n,)).copy())
        self.ub.append(np.broadcast_to(np.asarray(hi, float), (n,)).copy())
        self.names.append((name, n))

    def slices(self) -> tuple[tuple[str, slice], ...]:
        """Each group's name and rows."""
        offs = np.cumsum([0] + [n for _, n in self.names])
        return tuple((nm, slice(int(offs[i]), int(offs[i + 1])))
                     for i, (nm, _) in enumerate(self.names))


def _painting_rows(rows: _Rows, out: ca.MX, V: ca.MX, part: CoatPart, gun: SprayGun,
                   phases: tuple[CoatPhase, ...], config: CoatConfig) -> None:
    """Standoff, line, gun axis, speed and run-out rows at every node of every pass."""
    size_u = part.size[0]
    run = gun.radius + 0.05 if config.run_out_max_m is None else config.run_out_max_m
    starts = np.concatenate([[0], np.cumsum([p.intervals for p in phases])])
    cos_tol = math.cos(math.radians(config.axis_tol_deg))
    for i, p in enumerate(phases):
        if p.kind != PAINT:
            continue
        j = p.pass_index
        sl = slice(int(starts[i]), int(starts[i + 1]) + 1)
        u, v, hh, cz, ud = (out[6 + r, sl] for r in range(5))
        sgn = 1.0 if j % 2 == 0 else -1.0
        rows.add(f"pass {j + 1} standoff", hh - gun.standoff, -config.standoff_tol_m,
                 config.standoff_tol_m)
        rows.add(f"pass {j + 1} line", v - V[j], -config.line_tol_m, config.line_tol_m)
        rows.add(f"pass {j + 1} gun axis", cz, cos_tol, 1.0)
        rows.add(f"pass {j + 1} speed", sgn * ud, config.speed_min, config.speed_max)
        first, last = (0.0, size_u) if sgn > 0 else (size_u, 0.0)
        rows.add(f"pass {j + 1} run-out", ca.vertcat(sgn * (first - u[0]),
                                                     sgn * (u[-1] - last)),
                 -0.5 * gun.radius, run)


def _film(robot: Robot, gun: SprayGun, film: SurfaceSamples, X: ca.MX, W: ca.MX, h: ca.MX,
          z: ca.MX, phases: tuple[CoatPhase, ...], config: CoatConfig, *, jacobian: bool
          ) -> tuple[ca.MX, ca.MX]:
    """The film at the sample points (P×1) [m] and (if ``jacobian``) its Jacobian in ``z``.

    The film is Σ_m wt_m r(q_m): the smooth rate r (P,) of the nozzle pose at joint sample
    m, wt the trapezoid weights. Its Jacobian by the chain rule, sample by sample:
    Σ_m wt_m (∂r/∂q)(q_m) ∂q_m/∂z + R ∂wt/∂z, with ∂r/∂q (P×6) by six forward sweeps per
    sample and the sparse ∂q_m/∂z, ∂wt/∂z (CasADi's own Jacobian of the dense P-row film
    would take P reverse sweeps of the whole film).
    """
    Qs, wt = _film_samples(X, W, h, phases, config.substeps)
    M = Qs.shape[1]
    qn = ca.MX.sym("q", 6)
    Tn = robot.functions["fk_nozzle"](qn)
    r = film_rate(gun, film, config.softness)(Tn[0:3, 3], Tn[0:3, 2])
    R = ca.Function("film_q", [qn], [r]).map(M)(Qs)
    if not jacobian:
        return ca.mtimes(R, wt), ca.MX()
    JR = ca.Function("film_dq", [qn], [ca.jacobian(r, qn)]).map(M)(Qs)
    weights = ca.repmat(ca.kron(wt.T, ca.DM.ones(1, 6)), film.n_samples, 1)
    J = ca.mtimes(JR * weights, ca.jacobian(ca.vec(Qs), z)) + ca.mtimes(R, ca.jacobian(wt, z))
    return ca.mtimes(R, wt), J


def build_nlp(robot: Robot, part: CoatPart, gun: SprayGun, film: SurfaceSamples,
              phases: tuple[CoatPhase, ...], limits: Limits, config: CoatConfig, *,
              q0: np.ndarray, target: float, effort_ref: float, cycle_max_s: float
              ) -> CoatNLP:
    """Build the NLP (module docstring).

    Args:
        robot: the robot.
        part: the part.
        gun: the gun (circular pattern).
        film: the film's sample points (part only).
        phases: the phases.
        limits: the limits imposed.
        config: the options.
        q0: the joint angles at rest at the start (6,) [rad].
        target: target thickness H [m].
        effort_ref: the start's effort [N²m²s] (scales the effort term).
        cycle_max_s: the cycle-time bound [s].
    """
    N = sum(p.intervals for p in phases)
    nph, npass = len(phases), sum(p.kind == PAINT for p in phases)
    X, W = ca.MX.sym("X", NX, N + 1), ca.MX.sym("W", 6, N)
    D, V = ca.MX.sym("D", nph), ca.MX.sym("V", npass)
    lifted = config.hessian == GAUSS_NEWTON
    L = ca.MX.sym("T", film.n_samples if lifted else 0)  # the lifted film over the target
    z = ca.vertcat(ca.vec(X), ca.vec(W), D, V, L)
    ph = interval_phase(phases)
    S = np.zeros((N, nph))
    S[np.arange(N), ph] = [1.0 / phases[i].intervals for i in ph]
    h = ca.mtimes(ca.DM(S), D)
    hr = ca.repmat(h.T, 6, 1)
    q, qd, qdd = X[0:6, :-1], X[6:12, :-1], X[12:18, :-1]
    rows = _Rows()
    rows.add("dynamics", ca.vertcat(q + qd * hr + qdd * hr ** 2 / 2 + W * hr ** 3 / 6
                                    - X[0:6, 1:], qd + qdd * hr + W * hr ** 2 / 2 - X[6:12, 1:],
                                    qdd + W * hr - X[12:18, 1:]), 0.0, 0.0)
    node_fn, limit_pcs = _node_function(robot, part, limits)
    out = node_fn.map(N + 1)(X)
    rows.add("initial state", X[0:12, 0] - ca.DM(np.concatenate([q0, np.zeros(6)])), 0.0, 0.0)
    off = 11
    for pc in limit_pcs:
        n = pc.lower.size
        rows.add(pc.name, out[off:off + n, :], np.tile(pc.lower, N + 1),
                 np.tile(pc.upper, N + 1))
        off += n
    _painting_rows(rows, out, V, part, gun, phases, config)
    rows.add("cycle time", ca.sum1(D), 0.0, cycle_max_s)
    T, JT = _film(robot, gun, film, X, W, h, z, phases, config, jacobian=lifted)
    robot_rows = ca.vertcat(*rows.g)
    jac_g = ca.MX()
    if lifted:
        jac_g = ca.vertcat(ca.jacobian(robot_rows, z), ca.jacobian(L, z) - JT / target)
        rows.add("film (lifted)", L - T / target, 0.0, 0.0)
    area = ca.DM(film.weights)
    t_on = ca.sum1(ca.vertcat(*[D[i] for i, p in enumerate(phases) if p.kind == PAINT]))

    def fit(Th: ca.MX) -> tuple[ca.MX, ca.MX]:  # deviation and overspray of a film / H
        return (ca.dot(area, (Th - 1.0) ** 2) / float(film.weights.sum()),
                1.0 - target * ca.dot(area, Th) / (gun.flow_rate * t_on))

    dev, over = fit(L if lifted else T / target)
    hn = ca.vertcat(h[0] / 2, (h[:-1] + h[1:]) / 2, h[-1] / 2)
    effort = ca.mtimes(ca.sum1(out[0:6, :] ** 2 + X[12:18, :] ** 2), hn)
    f = dev + config.overspray_weight * over + config.effort_weight * effort / effort_ref
    dev_T, over_T = fit(T / target)
    lbz, ubz = np.full(z.numel(), -np.inf), np.full(z.numel(), np.inf)
    d0 = NX * (N + 1) + 6 * N
    lbz[d0:d0 + nph] = [p.bounds_s[0] for p in phases]
    ubz[d0:d0 + nph] = [p.bounds_s[1] for p in phases]
    return CoatNLP(
        nlp={"x": z, "f": f, "g": ca.vertcat(*rows.g)}, lbg=np.concatenate(rows.lb),
        ubg=np.concatenate(rows.ub), lbz=lbz, ubz=ubz,
        parts=ca.Function("coat_parts", [z], [X, W, D, V]),
        terms=ca.Function("coat_terms", [z], [dev_T, over_T, effort, T]),
        row_names=rows.slices(), n_passes=npass, target=float(target), jac_g=jac_g,
        n_film=L.numel(), robot_rows=robot_rows)


__all__ = ["NX", "CoatNLP", "build_nlp", "film_rate"]
