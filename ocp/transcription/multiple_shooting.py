"""Multiple shooting with RK4: x_{k+1} = F(x_k, w_k), the cost integrated along with the state.

Each interval [t_k, t_k + h] is covered by ``rk4_steps`` classical RK4 steps of length
h_s = h/m with the control held; the Lagrange term is integrated as an extra state by the same
steps (so ∫L is exact wherever RK4 is, e.g. ∫uᵀu for a piecewise-linear u, and 4th order
otherwise). The signal r(t) is sampled at the RK4 stage times t_k + j·h_s/2, j = 0…2m.

With ``path_inside`` the path constraints are also imposed at the interval midpoint, on the
state of one RK4 step of length h/2 from x_k (exact for the inverse form, whose dynamics are
linear with a nilpotent matrix).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ocp.transcription.base import TranscribedOCP


def rk4_interval(model_ode: ca.Function, lagrange: ca.Function, nx: int, nw: int, nr: int,
                 h: float, steps: int) -> ca.Function:
    """One shooting interval as an SX function ``(x, w, R) -> (x_end, cost)``.

    Args:
        model_ode: ``(x, w, r) -> xdot``.
        lagrange: ``(x, w, r) -> L``.
        nx: number of states.
        nw: number of controls.
        nr: size of the signal.
        h: interval length [s].
        steps: RK4 steps m per interval.

    Returns:
        The function; R is (nr, 2m + 1), the signal at t_k + j·h/(2m).
    """
    x = ca.SX.sym("x", nx)
    w = ca.SX.sym("w", nw)
    R = ca.SX.sym("R", nr, 2 * steps + 1)
    hs = h / steps
    xk, cost = x, ca.SX(0)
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
    """Direct multiple shooting (RK4) of a :class:`ocp.stage_model.StageModel`."""

    method = "multiple-shooting"

    def _build(self) -> None:
        m = self.model
        N, h, steps = m.intervals, m.step, self.options.rk4_steps
        F = rk4_interval(m.ode, m.lagrange, m.nx, m.nw, m.nr, h, steps)
        if self.options.codegen:
            F = ca.Function("rk4_interval_c", F.sx_in(), F.call(F.sx_in()),
                            F.name_in(), F.name_out(), self._jit("rk4_interval"))
        for _ in range(N):
            self._new_state()
            self._new_control()
        self._new_state()
        t_stages = (np.arange(N)[:, None] * h
                    + np.arange(2 * steps + 1)[None, :] * (h / (2 * steps))).ravel()
        R = ca.DM(m.sample_signal(t_stages))
        Xm = ca.horzcat(*self.X)
        Wm = ca.horzcat(*self.W)
        x_end, cost = F.map(N)(Xm[:, :N], Wm, R)
        self.objective = ca.sum2(cost)
        path = self._node_path_values()
        inside: list[list[ca.MX]] = []
        if self.options.path_inside and m.path:
            half = rk4_half(m.ode, m.nx, m.nw, m.nr, h)
            t_half = (np.arange(N)[:, None] * h + np.array([0.0, 0.25, 0.5])[None, :] * h)
            x_mid = half.map(N)(Xm[:, :N], Wm, ca.DM(m.sample_signal(t_half.ravel())))
            inside = self._path_values(x_mid, Wm, m.sample_signal(np.arange(N) * h + 0.5 * h))
        for k in range(N):
            self._add_defect(k, self.X[k + 1], x_end[:, k])
            if k == 0:
                self._add_boundary("initial", 0)
            self._add_path(k, path[k])
            if inside:
                self._add_path(k, inside[k], inside=True)
        self._add_boundary("terminal", N)
        self._add_path(N, path[N])
