"""Scaling of states, controls, constraints and cost, so convergence does not depend on luck.

The solver sees x/s_x, w/s_w and J/s_J (CasADi ``Opti.set_linear_scale`` and
``minimize(J, s_J)``); defects are divided by s_x and path-constraint rows by their own scale
(torque rows by the torque limit, joint rows by half the range). The scales come from a guess
(in practice the law's closed-loop trajectory): each component's largest magnitude over the
horizon, floored by a physical minimum (:data:`ocp.robot.forms.INVERSE_FLOORS` …) so that a
component that is zero in the guess is not blown up; the cost scale is the guess's cost on the same
index (for the transfer: the law's), so the scaled optimum is O(1).

State and control scales are rounded to powers of two. Scaling only needs the order of
magnitude, and a power of two keeps the coefficient of x_{k+1} in a scaled defect row exactly
1 in floating point (s·(1/s) is not always 1.0 otherwise): fatrop checks that the gap-closing
rows are exactly x_{k+1} − F(x_k, u_k) and refuses the problem if not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.guess import Guess
from spraybench.ocp.nlp.stage_model import StageModel


def power_of_two(values: np.ndarray) -> np.ndarray:
    """Round positive scales to the nearest power of two (in the log sense)."""
    return np.exp2(np.round(np.log2(np.asarray(values, dtype=float))))


@dataclass(frozen=True)
class Scaling:
    """Scale factors seen by the NLP.

    Attributes:
        state: s_x (nx,) in the state units.
        control: s_w (nw,) in the control units.
        cost: s_J in the objective's unit.
    """

    state: np.ndarray
    control: np.ndarray
    cost: float

    def __post_init__(self) -> None:
        for name in ("state", "control"):
            arr = np.asarray(getattr(self, name), dtype=float).reshape(-1)
            if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
                raise InputError(f"Scaling.{name}", "every scale must be finite and > 0")
            object.__setattr__(self, name, arr)
        if not np.isfinite(self.cost) or self.cost <= 0.0:
            raise InputError("Scaling.cost", f"must be finite and > 0, got {self.cost}")

    @classmethod
    def identity(cls, model: StageModel) -> Scaling:
        """No scaling (all factors 1)."""
        return cls(np.ones(model.nx), np.ones(model.nw), 1.0)

    @classmethod
    def from_guess(cls, model: StageModel, guess: Guess, cost: float | None = None) -> Scaling:
        """Scales from the magnitudes of a guess, floored by the model's physical minima.

        Args:
            model: the stage model (its ``state_scale_floor``/``control_scale_floor``).
            guess: a representative trajectory.
            cost: the guess's objective value; used as the cost scale if > 0.

        Returns:
            The :class:`Scaling`.
        """
        guess.check(model)
        fx = (np.full(model.nx, 1e-6) if model.state_scale_floor is None
              else model.state_scale_floor)
        fw = (np.full(model.nw, 1e-6) if model.control_scale_floor is None
              else model.control_scale_floor)
        sx = power_of_two(np.maximum(np.abs(guess.x).max(axis=0), fx))
        sw = power_of_two(np.maximum(np.abs(guess.w).max(axis=0), fw))
        s_cost = float(cost) if cost is not None and np.isfinite(cost) and cost > 0 else 1.0
        return cls(sx, sw, s_cost)
