"""A primal point of a transcribed OCP: states at the nodes and controls per interval."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.stage_model import StageModel


@dataclass(frozen=True)
class Guess:
    """States at the N + 1 nodes and controls on the N intervals of a stage model.

    Used as an initial guess (warm start) and to evaluate a known trajectory (the law's) on the
    transcribed objective and constraints.

    Attributes:
        name: where it comes from (``"law"``, ``"linear"``…).
        x: states (N + 1, nx).
        w: controls (N, nw).
        dense: optional ``t (n,) -> x (n, nx)`` between the nodes (collocation states); if
            absent, transcriptions interpolate linearly.
    """

    name: str
    x: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    dense: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False,
                                                              compare=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        w = np.asarray(self.w, dtype=float)
        if x.ndim != 2 or w.ndim != 2 or x.shape[0] != w.shape[0] + 1:
            raise InputError(f"guess '{self.name}'", f"need x (N+1, nx) and w (N, nw), got "
                             f"{x.shape} and {w.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(w))):
            raise InputError(f"guess '{self.name}'", "contains NaN or inf")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "w", w)

    def check(self, model: StageModel) -> Guess:
        """Return self after checking the shapes against ``model``."""
        N = model.intervals
        if self.x.shape != (N + 1, model.nx) or self.w.shape != (N, model.nw):
            raise InputError(f"guess '{self.name}'", f"shapes {self.x.shape}, {self.w.shape} do "
                             f"not fit the model ({N + 1}, {model.nx}), ({N}, {model.nw})")
        return self


def boundary_interpolation(model: StageModel, name: str = "linear") -> Guess:
    """Linear interpolation in time between the boundary values, zero controls.

    Components fixed by the initial (terminal) condition start (end) at their values; free
    components are zero. Without a terminal condition the initial values are held.

    Args:
        model: the stage model.
        name: the guess's name.

    Returns:
        The :class:`Guess`.
    """
    nx, N = model.nx, model.intervals
    x0 = np.zeros(nx)
    x0[list(model.initial.indices)] = model.initial.values
    xT = x0.copy()
    if model.terminal is not None:
        xT = np.zeros(nx)
        xT[list(model.terminal.indices)] = model.terminal.values
    s = np.linspace(0.0, 1.0, N + 1)[:, None]
    return Guess(name, (1.0 - s) * x0 + s * xT, np.zeros((N, model.nw)))
