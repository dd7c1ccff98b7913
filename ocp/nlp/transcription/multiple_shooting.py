"""Multiple shooting with RK4: x_{k+1} = F(x_k, w_k), the cost integrated along with the state.

Each interval [t_k, t_k + h] is covered by ``rk4_steps`` classical RK4 steps of length
h_s = h/m with the control held. The Lagrange term is integrated either

- ``quadrature="rk4"``: as an extra state by the same steps (L at the four RK4 stage states,
  two of which are Euler predictions, not points of the trajectory), or
- ``quadrature="gauss2"``/``"gauss3"``: by 2- or 3-point Gauss–Legendre quadrature, with the
  state at each Gauss time t_k + c_j h from one RK4 step of length c_j h from x_k — on the
  trajectory exactly for the inverse form (linear dynamics with a nilpotent matrix), to 4th
  order otherwise. Two points need half the L evaluations of RK4 for the same degree (3), and
  the quadrature cannot be gamed by the predictor states (measured: at coarse N the ∫τᵀτ and
  electrical optima exploit the RK4-stage quadrature).

The signal r(t) is sampled at every stage time it needs.

With ``path_inside`` the path constraints are also imposed at the interval midpoint, on the
state of one RK4 step of length h/2 from x_k (exact for the inverse form, whose dynamics are
linear with a nilpotent matrix).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from spraybench.ocp.nlp.transcription.base import TranscribedOCP
from spraybench.ocp.nlp.transcription.stage_hessian import StageParts, check_layout

QUADRATURES: tuple[str, ...] = ("rk4", "gauss2", "gauss3")


def gauss_nodes(quadrature: str) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes c_j ∈ (0, 1) and weights (summing to 1) of a Gauss quadrature.

    Empty for ``"rk4"``.
    """
    if quadrature == "rk4":
        return np.zeros(0), np.zeros(0)
    xi, wi = np.polynomial.legendre.leggauss(int(quadrature[-1]))
    return 0.5 * (xi + 1.0), 0.5 * wi


def signal_offsets(h: float, steps: int, quadrature: str) -> np.ndarray:
    """Times within an interval where :func:`rk4_interval` samples the signal [s]."""
    main = np.arange(2 * steps + 1) * (h / (2 * steps))
    c, _ = gauss_nodes(quadrature)
    extra = np.concatenate([[0.5 * cj * h, cj * h] for cj in c]) if c.size else np.zeros(0)
    return np.concatenate([main, extra])


def rk4_step(model_ode: ca.Function, x: ca.SX, w: ca.SX, r0: ca.SX, r1: ca.SX, r2: ca.SX,
             length: float) -> tuple[ca.SX, list[ca.SX]]:
    """One classical RK4 step; returns the end state and the four stage states."""
    k1 = model_ode(x, w, r0)
    x2 = x + 0.5 * length * k1
    k2 = model_ode(x2, w, r1)
    x3 = x + 0.5 * length * k2
    k3 = model_ode(x3, w, r1)
    x4 = x + length * k3
    k4 = model_ode(x4, w, r2)
    return x + length / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), [x, x2, x3, x4]


def rk4_interval(model_ode: ca.Function, lagrange: ca.Function, nx: int, nw: int, nr: int,
                 h: float, steps: int, quadrature: str = "rk4") -> ca.Function:
    """One shooting interval as an SX function ``(x, w, R) -> (x_end, cost)``.

    Args:
        model_ode: ``(x, w, r) -> xdot``.
        lagrange: ``(x, w, r) -> L``.
        nx: number of states.
        nw: number of controls.
        nr: size of the signal.
        h: interval length [s].
        steps: RK4 steps m per interval.
        quadrature: ``"rk4"``, ``"gauss2"`` or ``"gauss3"`` (module docstring).

    Returns:
        The function; R holds the signal at t_k + :func:`signal_offsets` (columns).
    """
    x = ca.SX.sym("x", nx)
    w = ca.SX.sym("w", nw)
    offsets = signal_offsets(h, steps, quadrature)
    R = ca.SX.sym("R", nr, offsets.size)
    hs = h / steps
    xk, cost = x, ca.SX(0)
    if quadrature != "rk4":
        c, wg = gauss_nodes(quadrature)
        base = 2 * steps + 1
        for j, (cj, wj) in enumerate(zip(c, wg, strict=True)):
            xj, _ = rk4_step(model_ode, x, w, R[:, 0], R[:, base + 2 * j],
                             R[:, base + 2 * j + 1], cj * h)
            cost = cost + h * wj * lagrange(xj, w, R[:, base + 2 * j + 1])
        for i in range(steps):
            xk, _ = rk4_step(model_ode, xk, w, R[:, 2 * i], R[:, 2 * i + 1], R[:, 2 * i + 2],
                             hs)
        return ca.Function("rk4_interval", [x, w, R], [xk, cost], ["x", "w", "R"],
                           ["x_end", "cost"])
    for i in range(steps):
        r0, r1, r2 = R[:, 2 * i], R[:, 2 * i + 1], R[:, 2 * i + 2]
        k1, l1 = model_ode(xk, w, r0), lagrange(xk, w, r0)
        x2 = xk + 0.5 * hs * k1
        k2, l2 = model_ode(x2, w, r1), lagrange(x2, w, r1)
        x3 = xk + 0.5 * hs * k2
        k3, l3 = model_ode(x3, w, r1), lagrange(x3, w, r1)
        x4 = xk + hs * k3
        k4, l4 = model_ode(x4, w, r2), lagrange(x4, w, r2)
        xk = xk + hs / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        cost = cost + hs / 6.0 * (l1 + 2 * l2 + 2 * l3 + l4)
    return ca.Function("rk4_interval", [x, w, R], [xk, cost], ["x", "w", "R"],
                       ["x_end", "cost"])


def rk4_half(model_ode: ca.Function, nx: int, nw: int, nr: int, h: float) -> ca.Function:
    """One RK4 step of length h/2: ``(x, w, R) -> x_mid``, R at t_k, t_k + h/4, t_k + h/2."""
    x = ca.SX.sym("x", nx)
    w = ca.SX.sym("w", nw)
    R = ca.SX.sym("R", nr, 3)
    hs = 0.5 * h
    k1 = model_ode(x, w, R[:, 0])
    k2 = model_ode(x + 0.5 * hs * k1, w, R[:, 1])
    k3 = model_ode(x + 0.5 * hs * k2, w, R[:, 1])
    k4 = model_ode(x + hs * k3, w, R[:, 2])
    return ca.Function("rk4_half", [x, w, R], [x + hs / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)],
                       ["x", "w", "R"], ["x_mid"])


class MultipleShooting(TranscribedOCP):
    """Direct multiple shooting (RK4) of a :class:`ocp.nlp.stage_model.StageModel`."""

    method = "multiple-shooting"

    def _build(self) -> None:
        m = self.model
        N, h, steps = m.intervals, m.step, self.options.rk4_steps
        quad = self.options.quadrature
        self._half: ca.Function | None = None  # the half-interval step, with path_inside
        # the SX interval (stage_parts calls it symbolically) and the one the NLP maps
        self._F = rk4_interval(m.ode, m.lagrange, m.nx, m.nw, m.nr, h, steps, quad)
        F = self._F
        if self.options.codegen:
            F = ca.Function("rk4_interval_c", F.sx_in(), F.call(F.sx_in()),
                            F.name_in(), F.name_out(), self._jit("rk4_interval"))
        for _ in range(N):
            self._new_state()
            self._new_control()
        self._new_state()
        t_stages = (np.arange(N)[:, None] * h
                    + signal_offsets(h, steps, quad)[None, :]).ravel()
        R = self._signal(t_stages, m.interval_data(signal_offsets(h, steps, quad).size))
        self.samples["intervals"] = R
        Xm = ca.horzcat(*self.X)
        Wm = ca.horzcat(*self.W)
        x_end, cost = F.map(N)(Xm[:, :N], Wm, R)
        self.objective = ca.sum2(cost)
        path = self._node_path_values()
        inside: list[list[ca.MX]] = []
        if self.options.path_inside and m.path:
            half = self._half = rk4_half(m.ode, m.nx, m.nw, m.nr, h)
            t_half = (np.arange(N)[:, None] * h + np.array([0.0, 0.25, 0.5])[None, :] * h)
            R_half = self._signal(t_half.ravel(), m.interval_data(3))
            self.samples["half"] = R_half
            x_mid = half.map(N)(Xm[:, :N], Wm, R_half)
            inside = self._path_values(x_mid, Wm, np.arange(N) * h + 0.5 * h,
                                       data=m.interval_data(1), key="inside")
        self._add_stages(x_end, path, inside)

    def stage_parts(self) -> StageParts | None:
        """The stage function of an interval (:mod:`ocp.nlp.transcription.stage_hessian`).

        Its rows: −F (the defect's nonlinear part), every path row at the node, every path
        row inside the interval.
        """
        m = self.model
        N, nx, nw, nr = m.intervals, m.nx, m.nw, m.nr
        if not check_layout(sum(int(v.numel()) for v in self._order), nx, nw, N):
            return None
        inside = "inside" in self.samples
        x, w = ca.SX.sym("x", nx), ca.SX.sym("w", nw)
        pieces = [("intervals", self.samples["intervals"])]
        if m.path:
            pieces.append(("nodes", self.samples["nodes"][:, :N]))
            if inside:
                pieces += [("half", self.samples["half"]), ("inside", self.samples["inside"])]
        sizes = [int(v.numel()) // N for _, v in pieces]
        d = ca.SX.sym("d", sum(sizes))
        parts = dict(zip((k for k, _ in pieces),
                         ca.vertsplit(d, list(np.cumsum([0, *sizes]))), strict=True))
        x_end, cost = self._F(x, w, ca.reshape(parts["intervals"], nr, -1))
        rows = [-x_end]
        offsets: dict[str, int] = {"dynamics": 0}
        at = nx
        for pc in m.path:
            offsets[pc.name] = at
            rows.append(pc.function(x, w, parts["nodes"]))
            at += pc.size
        if inside:
            assert self._half is not None
            x_mid = self._half(x, w, ca.reshape(parts["half"], nr, 3))
            for pc in m.path:
                offsets[f"{pc.name} (inside)"] = at
                rows.append(pc.function(x_mid, w, parts["inside"]))
                at += pc.size
        fn = ca.Function("stage_rows", [x, w, d], [cost, ca.vertcat(*rows)])
        data = ca.vertcat(*[ca.reshape(v, size, N) for (_, v), size in zip(pieces, sizes,
                                                                               strict=True)])
        return self._parts(fn, data, offsets, at)

