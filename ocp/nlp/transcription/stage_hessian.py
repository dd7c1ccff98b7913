"""The Hessian of the Lagrangian from one stage function, compiled once and mapped.

CasADi's own Hessian of the expanded NLP is one large SX graph over all N stages; evaluated in
the virtual machine it was 70 % of the solve time of the ∫τᵀτ transfer (32 ms per evaluation
at N = 100, measured). A multiple-shooting NLP is separable: the Lagrangian is a sum of stage
terms σ·cost_k(x_k, w_k) + λ_kᵀ rows_k(x_k, w_k) (the defect x_{k+1} − F(x_k, w_k) is linear in
x_{k+1}, the boundary rows are linear), so its Hessian is block diagonal with one (nx + nw)
block per interval and one nx block at the last node. Here the block is the Hessian of *one*
SX stage function — the same for every interval, the stage's numbers (signal samples, stage
data) an input — compiled to C once (:func:`models.evaluation.codegen.compile_function`,
cached by the hash of its source) and mapped over the N intervals; the blocks' nonzeros,
stage after stage, are the nonzeros of the block-diagonal matrix in column order.

What a transcription provides is a :class:`StageParts`. The Hessian is in the scaled
variables of Opti's NLP: x = s ∘ x̃, rows g/s_g, objective f/s_f (the scales are applied
inside the stage function and to the multipliers). IPOPT takes it as ``hess_lag``
(the upper triangle); fatrop's nlpsol has no such option and keeps CasADi's Hessian.
tests/test_ocp_stage_hessian.py checks the result against CasADi's own Hessian.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from spraybench.models.evaluation.codegen import compile_function, compiler

#: gcc flags of the stage Hessian: -O1 (measured on the ∫τᵀτ transfer's block: -O3 took
#: minutes of gcc under load for a few per cent of speed).
HESSIAN_CFLAGS: tuple[str, ...] = ("-O1", "-fPIC", "-shared", "-fno-math-errno")


@dataclass(frozen=True)
class StageParts:
    """The stage-wise pieces of a separable NLP.

    Attributes:
        rows: SX ``(x, w, d) -> (cost, rows)``: the stage cost and the nonlinear part of every
            candidate row of an interval (rows not imposed at a stage get a zero multiplier).
        data: the stage numbers (nd, N), a DM or an MX expression of Opti parameters.
        index: (m, N) global row of each candidate row per interval, −1 where not imposed.
        terminal: SX ``(x, d) -> rows`` at the last node (or ``None``: no nonlinear rows).
        terminal_data: its numbers (ndT, 1).
        terminal_index: (mT,) global rows.
        state_scale: s_x (nx,).
        control_scale: s_w (nw,).
        row_scale: the scale of every NLP row (ng,).
        cost_scale: s_f.
    """

    rows: ca.Function
    data: ca.DM | ca.MX
    index: np.ndarray
    terminal: ca.Function | None
    terminal_data: ca.DM | ca.MX
    terminal_index: np.ndarray
    state_scale: np.ndarray
    control_scale: np.ndarray
    row_scale: np.ndarray
    cost_scale: float


def _block(parts: StageParts, fn: ca.Function, nz: int, with_cost: bool, name: str
           ) -> tuple[ca.Function, ca.Sparsity]:
    """The Hessian block of one stage as a function ``(z̃, d, σ, λ) -> nonzeros``."""
    nx = parts.state_scale.size
    z = ca.SX.sym("z", nz)
    d = ca.SX.sym("d", fn.size1_in(fn.n_in() - 1))
    sig = ca.SX.sym("sigma")
    lam = ca.SX.sym("lam", fn.size1_out(fn.n_out() - 1))
    x = ca.DM(parts.state_scale) * z[:nx]
    if with_cost:
        w = ca.DM(parts.control_scale) * z[nx:]
        cost, rows = fn(x, w, d)
        lag = sig * cost + ca.dot(lam, rows)
    else:
        lag = ca.dot(lam, fn(x, d))
    H = ca.triu(ca.hessian(lag, z)[0])
    sp = H.sparsity()
    nzs = ca.vertcat(*H.nonzeros()) if H.nnz() else ca.SX(0, 1)
    return ca.Function(name, [z, d, sig, lam], [nzs], ["z", "d", "sigma", "lam"], ["h"]), sp


def _maybe_compile(f: ca.Function, codegen: bool) -> ca.Function:
    if not codegen or compiler() is None:
        return f
    return compile_function(f, flags=HESSIAN_CFLAGS)


def _multipliers(lam: ca.MX, index: np.ndarray, row_scale: np.ndarray) -> ca.MX:
    """λ_g of the listed rows divided by their scales; 0 where the index is −1."""
    flat = index.reshape(-1, order="F")
    ext = ca.vertcat(lam, ca.MX(1, 1))  # a zero for the rows not imposed
    pick = np.where(flat >= 0, flat, lam.size1()).astype(int).tolist()
    weight = np.where(flat >= 0, 1.0 / row_scale[np.maximum(flat, 0)], 0.0)
    out = ext[pick] * ca.DM(weight)
    return ca.reshape(out, index.shape[0], index.shape[1])


def hessian_function(parts: StageParts, x: ca.MX, p: ca.MX, n_g: int, *,
                     codegen: bool) -> ca.Function:
    """The Hessian of the Lagrangian of the scaled NLP, ``(x, p, lam_f, lam_g) -> H``.

    Args:
        parts: the stage pieces.
        x: Opti's decision vector (its order: x_0, w_0, …, x_N).
        p: Opti's parameter vector (``parts.data`` may depend on it).
        n_g: number of NLP rows.
        codegen: compile the stage blocks to C.

    Returns:
        The function (IPOPT's ``hess_lag``: the upper triangle, block diagonal).
    """
    nx, nw = parts.state_scale.size, parts.control_scale.size
    N = parts.index.shape[1]
    xs = ca.MX.sym("x", x.size1())
    ps = ca.MX.sym("p", p.size1())
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", n_g)
    data_of = ca.Function("stage_data", [p], [parts.data, parts.terminal_data])
    D, DT = data_of(ps)
    sig = lam_f / parts.cost_scale
    stage, sp = _block(parts, parts.rows, nx + nw, True, "stage_hess")
    stage = _maybe_compile(stage, codegen)
    Z = ca.reshape(xs[:N * (nx + nw)], nx + nw, N)
    lam = _multipliers(lam_g, parts.index, parts.row_scale)
    blocks = stage.map(N)(Z, D, ca.repmat(sig, 1, N), lam)
    nz = [ca.vec(blocks)]
    pattern = [ca.DM(sp, 1.0)] * N
    if parts.terminal is not None:
        term, spT = _block(parts, parts.terminal, nx, False, "terminal_hess")
        lamT = _multipliers(lam_g, parts.terminal_index.reshape(-1, 1), parts.row_scale)
        nz.append(_maybe_compile(term, codegen)(xs[N * (nx + nw):], DT, sig, lamT))
        pattern.append(ca.DM(spT, 1.0))
    else:
        pattern.append(ca.DM(nx, nx))
    sparsity = ca.diagcat(*pattern).sparsity()
    H = ca.MX(sparsity, ca.vertcat(*nz))
    return ca.Function("nlp_hess_l", [xs, ps, lam_f, lam_g], [H],
                       ["x", "p", "lam_f", "lam_g"], ["hess"])


def check_layout(n_x: int, nx: int, nw: int, N: int) -> bool:
    """True if the decision vector is exactly x_0, w_0, …, x_{N−1}, w_{N−1}, x_N."""
    return n_x == N * (nx + nw) + nx


__all__ = ["HESSIAN_CFLAGS", "StageParts", "check_layout", "hessian_function"]
