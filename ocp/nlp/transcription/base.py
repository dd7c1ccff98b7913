"""What every transcription produces: an Opti NLP laid out stage by stage, with named rows.

Decision variables are created in the order x0, w0, (z0), x1, w1, (z1), …, xN and constraints
are added stage by stage — the defect closing interval k first, then the rows of stage k
(collocation equations, the initial condition at k = 0, path constraints at node k), the
terminal condition and the last node's rows at the end. That is the block structure fatrop's
``structure_detection: "auto"`` looks for (gap-closing rows x_{k+1} − F(x_k, w_k) with an
identity in x_{k+1}; the scaling keeps that coefficient exactly 1 by scaling each defect row
with the state scale). IPOPT does not care about the order.

Every row is recorded as a :class:`ocp.nlp.transcription.rows.ConstraintBlock` (family,
labels, stage, time, bounds, scale), so the largest violation at any point — a solution, a
failed iterate, the law's trajectory — can be named. The options are in
:mod:`ocp.nlp.transcription.options`.

The stage computations are single CasADi ``map`` calls over the intervals; with
``expand=True`` the NLP becomes one SX graph (CasADi's virtual machine); with
``codegen=True`` the stage functions (and the derivative functions CasADi derives from them)
are compiled to C by CasADi's JIT (gcc, options
:data:`ocp.nlp.transcription.options.JIT_FLAGS`) and the NLP stays an MX
graph around them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solution import Violation
from spraybench.ocp.nlp.stage_model import StageModel
from spraybench.ocp.nlp.transcription.options import TranscriptionOptions, jit_options
from spraybench.ocp.nlp.transcription.rows import ConstraintBlock, binding_rows, violations
from spraybench.ocp.nlp.transcription.stage_hessian import StageParts, hessian_function


class TranscribedOCP:
    """An Opti NLP of a stage model (built by a subclass), with named rows.

    Attributes:
        model: the stage model.
        options: the transcription options.
        scaling: the scales used.
        opti: the CasADi ``Opti`` instance.
        X: state variables per node (N + 1).
        W: control variables per interval (N).
        Z: helper variables per interval (collocation states; empty for shooting).
        objective: the unscaled objective expression.
        blocks: the constraint blocks in row order.
        build_s: time spent building the NLP in Python [s].
    """

    method = "base"

    def __init__(self, model: StageModel, options: TranscriptionOptions,
                 scaling: Scaling | None = None) -> None:
        t0 = time.perf_counter()
        self.model = model
        self.options = options
        self.scaling = scaling if scaling is not None and options.scale else Scaling.identity(
            model)
        if self.scaling.state.size != model.nx or self.scaling.control.size != model.nw:
            raise InputError("transcription scaling", "scale sizes do not match the model")
        self.opti = ca.Opti()
        self.X: list[ca.MX] = []
        self.W: list[ca.MX] = []
        self.Z: list[ca.MX] = []
        self._order: list[ca.MX] = []
        self._rows: list[ca.MX] = []
        self.blocks: list[ConstraintBlock] = []
        self._n_rows = 0
        self.t0 = 0.0
        self._signals: list[tuple[ca.MX, np.ndarray, np.ndarray | None]] = []
        self._params: list[ca.MX] = []
        self._param_values: dict[int, np.ndarray] = {}
        self._boundary: dict[str, tuple[ca.MX, int]] = {}  # which -> (parameter, block index)
        self.solver_key: tuple[str, str] | None = None  # the configured backend and options
        self.configure_s = 0.0  # time to set up the configured backend (its Hessian…) [s]
        self.adapter: Any = None  # its adapter (spraybench.ocp.nlp.solvers.base.SolverAdapter)
        self.objective: ca.MX = ca.MX(0)
        self.samples: dict[str, Any] = {}  # signal samples by use (MX, DM or None)
        self._hessians: dict[str, ca.Function | None] = {}
        self._build()
        self.opti.minimize(self.objective, self.scaling.cost)
        g = ca.vertcat(*self._rows) if self._rows else ca.MX(0, 1)
        self.g = g
        self._eval = ca.Function("nlp_eval", self._order + self._params, [self.objective, g])
        self.t = model.node_times()
        self.build_s = time.perf_counter() - t0

    # ------------------------------------------------------------------ building blocks
    def _parameter(self, value: np.ndarray) -> ca.MX:
        p = self.opti.parameter(*value.shape) if value.ndim == 2 else self.opti.parameter(
            value.size)
        self._params.append(p)
        self._set_param(p, value)
        return p

    def _set_param(self, p: ca.MX, value: np.ndarray) -> None:
        self.opti.set_value(p, ca.DM(value))
        self._param_values[id(p)] = np.asarray(value, dtype=float)

    def _signal(self, t_local: np.ndarray, data: np.ndarray | None = None) -> ca.MX | ca.DM:
        """The signal at local times ``t_local`` (+ the time offset): a parameter or numbers.

        ``data`` is the stage-data row of each sample (models with stage data).
        """
        t_local = np.asarray(t_local, dtype=float).ravel()
        value = self.model.sample_signal(t_local + self.t0, data)
        if not self.options.parametric:
            return ca.DM(value)
        p = self._parameter(value)
        self._signals.append((p, t_local, data))
        return p

    def set_time_offset(self, t0: float) -> None:
        """Shift the signal by ``t0`` [s] (parametric NLPs only).

        The NLP's t = 0 is then the signal's time t0.
        """
        if not self.options.parametric:
            raise InputError("set_time_offset", "the NLP was built without parametric=True")
        self.t0 = float(t0)
        for p, t_local, data in self._signals:
            self._set_param(p, self.model.sample_signal(t_local + self.t0, data))

    def set_boundary(self, which: str, values: np.ndarray) -> None:
        """New values of the initial or terminal condition (parametric NLPs only).

        Args:
            which: ``"initial"`` or ``"terminal"``.
            values: one value per fixed component of that condition.
        """
        if which not in self._boundary:
            raise InputError("set_boundary", f"no parametric {which} condition in this NLP")
        p, _ = self._boundary[which]
        values = np.asarray(values, dtype=float).ravel()
        if values.size != p.numel():
            raise InputError("set_boundary", f"need {p.numel()} values, got {values.size}")
        self._set_param(p, values)

    def boundary_values(self, which: str) -> np.ndarray:
        """The current values of a condition (``"initial"`` or ``"terminal"``)."""
        bc = self.model.initial if which == "initial" else self.model.terminal
        if which in self._boundary:
            p, _ = self._boundary[which]
            return self._param_values[id(p)].copy()
        return np.zeros(0) if bc is None else np.asarray(bc.values, dtype=float).copy()

    def _jit(self, name: str) -> dict[str, Any]:
        return jit_options(name) if self.options.codegen else {}

    def _new_state(self) -> ca.MX:
        v = self.opti.variable(self.model.nx)
        self.opti.set_linear_scale(v, ca.DM(self.scaling.state))
        self.X.append(v)
        self._order.append(v)
        return v

    def _new_control(self) -> ca.MX:
        v = self.opti.variable(self.model.nw)
        self.opti.set_linear_scale(v, ca.DM(self.scaling.control))
        self.W.append(v)
        self._order.append(v)
        return v

    def _new_helper(self, rows: int, cols: int, scale: np.ndarray) -> ca.MX:
        v = self.opti.variable(rows, cols)
        self.opti.set_linear_scale(v, ca.DM(np.tile(scale.reshape(-1, 1), (1, cols))))
        self.Z.append(v)
        self._order.append(v)
        return v

    def _add(self, name: str, stage: int, expr: ca.MX, lower: np.ndarray, upper: np.ndarray,
             scale: np.ndarray, labels: tuple[str, ...], units: tuple[str, ...]) -> None:
        """Add rows lower ≤ expr ≤ upper (equality if lower == upper), scaled by ``scale``."""
        n = expr.size1()
        lower, upper, scale = (np.asarray(a, dtype=float).reshape(n) for a in (lower, upper,
                                                                                scale))
        s = ca.DM(scale)
        if np.array_equal(lower, upper):
            self.opti.subject_to(expr == ca.DM(lower), s)
        else:
            self.opti.subject_to(self.opti.bounded(ca.DM(lower), expr, ca.DM(upper)), s)
        self.blocks.append(ConstraintBlock(name, stage, stage * self.model.step, labels, units,
                                           lower, upper, scale, self._n_rows))
        self._rows.append(expr)
        self._n_rows += n

    def _add_defect(self, k: int, x_next: ca.MX, x_end: ca.MX) -> None:
        """The gap-closing rows x_{k+1} − F(x_k, w_k) = 0 of interval k (identity in x_{k+1})."""
        nx = self.model.nx
        self._add("dynamics", k, x_next - x_end, np.zeros(nx), np.zeros(nx),
                  self.scaling.state, self.model.state_names, self.model.state_unit)

    def _add_boundary(self, which: str, k: int) -> None:
        bc = self.model.initial if which == "initial" else self.model.terminal
        if bc is None or not bc.indices:
            return
        idx = list(bc.indices)
        if self.options.parametric:
            p = self._parameter(np.asarray(bc.values, dtype=float))
            self._boundary[which] = (p, len(self.blocks))
            zeros = np.zeros(len(idx))
            self._add(bc.name, k, self.X[k][idx] - p, zeros, zeros, self.scaling.state[idx],
                      bc.labels, bc.unit)
            return
        self._add(bc.name, k, self.X[k][idx], bc.values, bc.values, self.scaling.state[idx],
                  bc.labels, bc.unit)

    def _add_stages(self, x_end: ca.MX, path: list[list[ca.MX]], inside: list[list[ca.MX]],
                    extra: Callable[[int], None] | None = None) -> None:
        """Every stage's rows in the order fatrop's structure detection needs.

        Per interval k: the defect, ``extra(k)`` (a transcription's own rows, e.g. the
        collocation equations), the initial boundary at k = 0, the node's path rows, the rows
        inside the interval; then the terminal boundary and the last node's path rows.
        """
        N = self.model.intervals
        for k in range(N):
            self._add_defect(k, self.X[k + 1], x_end[:, k])
            if extra is not None:
                extra(k)
            if k == 0:
                self._add_boundary("initial", 0)
            self._add_path(k, path[k])
            if inside:
                self._add_path(k, inside[k], inside=True)
        self._add_boundary("terminal", N)
        self._add_path(N, path[N])

    def _add_path(self, k: int, values: list[ca.MX], *, inside: bool = False) -> None:
        """Path rows of stage k; ``values`` holds each constraint's value there.

        ``inside`` marks rows at points inside interval k (named ``"<family> (inside)"``);
        node rows that need a control are skipped at the last node.
        """
        for pc, c in zip(self.model.path, values, strict=True):
            if not inside and k == self.model.intervals and pc.uses_control:
                continue
            if not (pc.inside(k) if inside else pc.at_node(k)):
                continue
            n_pts = c.size1() // pc.size
            name = f"{pc.name} (inside)" if inside else pc.name
            labels = pc.labels if n_pts == 1 else tuple(
                f"{lab}@{j + 1}" for j in range(n_pts) for lab in pc.labels)
            self._add(name, k, c, np.tile(pc.lower, n_pts), np.tile(pc.upper, n_pts),
                      np.tile(pc.scale, n_pts), labels, (pc.unit,) * (pc.size * n_pts))

    def _path_values(self, X: ca.MX, W: ca.MX, t_local: np.ndarray, points: int = 1,
                     data: np.ndarray | None = None, key: str = "") -> list[list[ca.MX]]:
        """Each path constraint at the columns of X (controls W, signal R), grouped per stage.

        One map call per constraint; ``points`` consecutive columns form one stage, their rows
        stacked: the result is ``[stage][constraint]``. ``data``: the stage data per column.
        The signal samples are kept under ``key`` (for the stage-wise Hessian).
        """
        n = X.size2()
        R = self._signal(t_local, data) if self.model.path else None
        self.samples[key] = R
        per_constraint = []
        for pc in self.model.path:
            fn = pc.function
            if self.options.codegen:
                xs, ws, rs = (ca.SX.sym(name, fn.size1_in(i)) for i, name in enumerate("xwr"))
                fn = ca.Function(f"{pc.name.replace(' ', '_')}_c", [xs, ws, rs],
                                 [fn(xs, ws, rs)], self._jit(pc.name.replace(" ", "_")))
            per_constraint.append(fn.map(n)(X, W, R))
        return [[ca.vec(C[:, k * points:(k + 1) * points]) for C in per_constraint]
                for k in range(n // points)]

    def _node_path_values(self) -> list[list[ca.MX]]:
        """Each path constraint at every node: ``[node][constraint]``."""
        Xm = ca.horzcat(*self.X)
        Wm = ca.horzcat(*self.W, self.W[-1])
        return self._path_values(Xm, Wm, self.model.node_times(), data=self.model.node_data(),
                                 key="nodes")

    def _build(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    # ------------------------------------------------------------------ stage-wise Hessian
    def stage_parts(self) -> StageParts | None:
        """The NLP's stage function (None: CasADi's own Hessian is used)."""
        return None

    def _parts(self, fn: ca.Function, data: ca.DM | ca.MX, offsets: dict[str, int],
               m_rows: int) -> StageParts | None:
        """:class:`StageParts` from a stage function whose candidate rows sit at ``offsets``.

        Returns ``None`` if a nonlinear row family is not among the stage function's rows.
        """
        m = self.model
        N = m.intervals
        linear = {bc.name for bc in (m.initial, m.terminal) if bc is not None}
        by_name = {pc.name: pc for pc in m.path}
        index = -np.ones((m_rows, N), dtype=int)
        last: list[ConstraintBlock] = []
        for b in self.blocks:
            if b.name in linear:
                continue
            if b.stage == N:
                if b.name not in by_name:
                    return None
                last.append(b)
                continue
            if b.name not in offsets:
                return None
            o = offsets[b.name]
            index[o:o + b.stop - b.start, b.stage] = np.arange(b.start, b.stop)
        terminal, t_data, t_index = None, ca.DM(0, 1), np.zeros(0, dtype=int)
        if last:
            x = ca.SX.sym("x", m.nx)
            d = ca.SX.sym("d", m.nr)
            w0 = ca.SX.zeros(m.nw)  # node N rows do not use the control
            terminal = ca.Function("terminal_rows", [x, d], [ca.vertcat(
                *[by_name[b.name].function(x, w0, d) for b in last])])
            t_data = self.samples["nodes"][:, N]
            t_index = np.concatenate([np.arange(b.start, b.stop) for b in last])
        scales = np.concatenate([b.scale for b in self.blocks])
        return StageParts(fn, data, index, terminal, t_data, t_index, self.scaling.state,
                          self.scaling.control, scales, float(self.scaling.cost))

    def stage_hessian(self) -> ca.Function | None:
        """The upper triangle of the Hessian of the Lagrangian from the stage function.

        ``None`` with ``hessian="casadi"`` or for an NLP without a stage function. Built once
        (compiling it is part of the build time).
        """
        if self.options.hessian == "casadi":
            return None
        if "triu" not in self._hessians:
            parts = self.stage_parts()
            self._hessians["triu"] = None if parts is None else hessian_function(
                parts, self.opti.x, self.opti.p, self._n_rows,
                codegen=self.options.hessian == "stage-c")
        return self._hessians["triu"]

    # ------------------------------------------------------------------ guesses and values
    def helper_guess(self, guess: Guess) -> list[np.ndarray]:
        """Values of the helper variables for a guess (none for shooting)."""
        return []

    def _flat(self, guess: Guess) -> list[np.ndarray]:
        guess.check(self.model)
        helpers = self.helper_guess(guess)
        values: list[np.ndarray] = []
        N = self.model.intervals
        for k in range(N):
            values.append(guess.x[k])
            values.append(guess.w[k])
            if helpers:
                values.append(helpers[k])
        values.append(guess.x[N])
        return values

    def set_initial(self, guess: Guess) -> None:
        """Use ``guess`` as the solver's initial point (helpers derived from it)."""
        for var, val in zip(self._order, self._flat(guess), strict=True):
            self.opti.set_initial(var, ca.DM(val.reshape(var.shape, order="F")))

    def evaluate(self, guess: Guess) -> tuple[float, np.ndarray]:
        """The unscaled objective and the constraint rows g at ``guess``."""
        return self.evaluate_values(self._flat(guess))

    def evaluate_values(self, values: list[np.ndarray]) -> tuple[float, np.ndarray]:
        """The unscaled objective and the rows g at variable values given in creation order."""
        args = [ca.DM(np.asarray(v, dtype=float).reshape(var.shape, order="F"))
                for var, v in zip(self._order, values, strict=True)]
        args += [ca.DM(self._param_values[id(p)]) for p in self._params]
        f, g = self._eval(*args)
        return float(f), np.asarray(g, dtype=float).ravel()

    def violations(self, g: np.ndarray) -> tuple[Violation, dict[str, Violation]]:
        """The largest violation overall (relative to row scales) and per constraint family."""
        return violations(self.blocks, g)

    def binding_rows(self, g: np.ndarray, rtol: float = 1e-6, top: int = 3) -> str:
        """The inequality rows most often at a bound, for failure messages.

        See :func:`ocp.nlp.transcription.rows.binding_rows`.
        """
        return binding_rows(self.blocks, g, rtol, top)

    def node_outputs(self, x: np.ndarray, w: np.ndarray) -> dict[str, np.ndarray]:
        """The model's named outputs at the nodes (last node: last interval's control)."""
        fn = self.model.outputs
        if fn is None:
            return {}
        N = self.model.intervals
        wn = np.vstack([w, w[-1:]])
        r_nodes = self.model.sample_signal(self.t + self.t0, self.model.node_data())
        res = fn.map(N + 1)(ca.DM(x.T), ca.DM(wn.T), ca.DM(r_nodes))
        res = res if isinstance(res, tuple) else (res,)
        return {fn.name_out(i): np.asarray(v, dtype=float).T for i, v in enumerate(res)}

    def read_values(self, value: Callable[[ca.MX], Any]) -> list[np.ndarray]:
        """Every variable's value (creation order) through an Opti ``value`` accessor."""
        flat = np.asarray(value(ca.vertcat(*[ca.vec(v) for v in self._order])),
                          dtype=float).ravel()
        out, i = [], 0
        for var in self._order:
            n = int(var.numel())
            out.append(flat[i:i + n].reshape(var.shape, order="F"))
            i += n
        return out

    def split(self, values: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """States (N + 1, nx) and controls (N, nw) from values in creation order."""
        by_id = {id(v): k for k, v in enumerate(self._order)}
        x = np.vstack([values[by_id[id(v)]].reshape(-1) for v in self.X])
        w = np.vstack([values[by_id[id(v)]].reshape(-1) for v in self.W])
        return x, w

    def describe(self) -> dict[str, Any]:
        """Sizes of the NLP."""
        n_var = sum(int(v.numel()) for v in self._order)
        return {"method": self.method, "N": self.model.intervals, "nx": self.model.nx,
                "nw": self.model.nw, "variables": n_var, "constraints": self._n_rows,
                "evaluation": self.options.evaluation}


__all__ = ["TranscribedOCP"]
