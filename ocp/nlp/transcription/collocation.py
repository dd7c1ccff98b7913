"""Direct collocation on Legendre or Radau points, the helper states ordered per stage.

On interval k the state is the polynomial of degree d through x_k (at τ = 0) and the helper
states Z_k = (z_k1 … z_kd) at the collocation points τ_1 … τ_d ∈ (0, 1] (CasADi's
``collocation_points``). The collocation equations Σ_j C_jr X_j = h f(z_kr, w_k, r(t_k + τ_r h)),
r = 1…d, are path equalities of stage k; continuity x_{k+1} = Σ_j D_j X_j closes the gap; the
cost is the interpolatory quadrature h Σ_j B_j L(X_j) (B_0 = 0 for Legendre, and for Radau with
d ≥ 2). Legendre points give order 2d at the nodes, Radau 2d − 1; both integrate the
inverse-form dynamics exactly for d ≥ 3 and a piecewise-linear u (the state is cubic).

For fatrop the helpers of interval k count as controls of stage k: variables x_k, w_k, Z_k,
then x_{k+1}. With ``path_inside`` the path constraints are also imposed at the collocation
points (on the helper states).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from spraybench.models.tolerances import QUADRATURE_ZERO_WEIGHT
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.transcription.base import TranscribedOCP


def collocation_coefficients(degree: int, scheme: str) -> tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray, np.ndarray]:
    """Points and the derivative, continuity and quadrature coefficients.

    Args:
        degree: d, the number of collocation points.
        scheme: ``"legendre"`` or ``"radau"``.

    Returns:
        ``(tau, C, D, B)``: tau (d + 1,) with tau[0] = 0; C (d + 1, d + 1) with
        C[j, r] = ℓ_j'(τ_r); D (d + 1,) = ℓ_j(1); B (d + 1,) = ∫₀¹ ℓ_j, for the Lagrange basis
        ℓ_j of the points tau.
    """
    tau = np.concatenate([[0.0], np.asarray(ca.collocation_points(degree, scheme), dtype=float)])
    n = degree + 1
    C = np.zeros((n, n))
    D = np.zeros(n)
    B = np.zeros(n)
    for j in range(n):
        others = np.delete(tau, j)
        basis = np.poly1d(np.poly(others)) / np.prod(tau[j] - others)
        D[j] = basis(1.0)
        deriv = np.polyder(basis)
        C[j] = deriv(tau)
        integral = np.polyint(basis)
        B[j] = integral(1.0) - integral(0.0)
    return tau, C, D, B


class Collocation(TranscribedOCP):
    """Direct collocation of a :class:`ocp.nlp.stage_model.StageModel`."""

    method = "collocation"

    def _build(self) -> None:
        m = self.model
        N, h, d = m.intervals, m.step, self.options.degree
        tau, C, D, B = collocation_coefficients(d, self.options.scheme)
        self._tau = tau
        x = ca.SX.sym("x", m.nx)
        w = ca.SX.sym("w", m.nw)
        Z = ca.SX.sym("Z", m.nx, d)
        R = ca.SX.sym("R", m.nr, d + 1)
        pts = [x] + [Z[:, j] for j in range(d)]
        residuals = []
        for r in range(1, d + 1):
            slope = sum(C[j, r] * pts[j] for j in range(d + 1))
            residuals.append(slope - h * m.ode(pts[r], w, R[:, r]))
        x_end = sum(D[j] * pts[j] for j in range(d + 1))
        cost = sum(h * B[j] * m.lagrange(pts[j], w, R[:, j]) for j in range(d + 1)
                   if abs(B[j]) > QUADRATURE_ZERO_WEIGHT)
        F = ca.Function("collocation_interval", [x, w, Z, R],
                        [x_end, ca.vertcat(*residuals), cost], ["x", "w", "Z", "R"],
                        ["x_end", "residual", "cost"], self._jit("collocation_interval"))
        for _ in range(N):
            self._new_state()
            self._new_control()
            self._new_helper(m.nx, d, self.scaling.state)
        self._new_state()
        t_pts = (np.arange(N)[:, None] * h + tau[None, :] * h).ravel()
        Rv = self._signal(t_pts, m.interval_data(d + 1))
        Xm = ca.horzcat(*self.X)
        x_end_m, res_m, cost_m = F.map(N)(Xm[:, :N], ca.horzcat(*self.W), ca.horzcat(*self.Z),
                                         Rv)
        self.objective = ca.sum2(cost_m)
        path = self._node_path_values()
        inside: list[list[ca.MX]] = []
        if self.options.path_inside and m.path:
            Zm = ca.horzcat(*self.Z)
            Wcols = ca.horzcat(*[self.W[k] for k in range(N) for _ in range(d)])
            t_in = (np.arange(N)[:, None] * h + tau[None, 1:] * h).ravel()
            inside = self._path_values(Zm, Wcols, t_in, points=d, data=m.interval_data(d))
        labels = tuple(f"{name}@tau{r}" for r in range(1, d + 1) for name in m.state_names)
        units = m.state_unit * d
        zeros = np.zeros(m.nx * d)
        scale = np.tile(self.scaling.state, d)
        self._add_stages(x_end_m, path, inside, extra=lambda k: self._add(
            "collocation", k, res_m[:, k], zeros, zeros, scale, labels, units))

    def helper_guess(self, guess: Guess) -> list[np.ndarray]:
        """The helper states at the collocation points.

        From the guess's dense states if it has them, else interpolated linearly between nodes.
        """
        m = self.model
        h = m.step
        tau = self._tau[1:]
        out = []
        for k in range(m.intervals):
            if guess.dense is not None:
                zk = np.asarray(guess.dense(k * h + tau * h), dtype=float).reshape(tau.size,
                                                                                   m.nx)
            else:
                zk = (1.0 - tau)[:, None] * guess.x[k] + tau[:, None] * guess.x[k + 1]
            out.append(zk.T.copy())
        return out
