"""The painting-OCP study (studies/ocp/paint.py): its energies recomputed independently."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from spraybench.models.robot.model import load_robot
from spraybench.ocp.paint.solve import node_times, solve_paint

#: Sub-intervals of the composite Simpson rule on each OCP interval.
SIMPSON_PANELS = 64
#: Relative agreement with the study's quadrature (3-point Gauss–Legendre on ≤ 5 ms panels):
#: τᵀτ is smooth inside each interval, so both rules are converged (measured 7e-14); the
#: positive work ∫Σ max(τᵢq̇ᵢ, 0) has kinks where a joint's power changes sign, which limits
#: both rules to O(h²) near them (measured 5.5e-7).
EFFORT_RTOL = 1e-10
ENERGY_RTOL = 5e-6
#: The key numbers have six significant digits.
KEY_RTOL = 5e-6


def _energies_by_simpson(robot, tn: np.ndarray, x: np.ndarray, w: np.ndarray,
                         f_tool: np.ndarray) -> tuple[float, float]:
    """∫τᵀτ dt and ∫Σ max(τᵢq̇ᵢ, 0) dt of the jerk-hold motion, interval by interval: q, q̇
    and q̈ from the node states (q, q̇, q̈) and the constant jerk, τ from the robot's RNEA."""
    effort = energy = 0.0
    s = np.linspace(0.0, 1.0, SIMPSON_PANELS + 1)[:, None]
    for k in range(len(w)):
        h = tn[k + 1] - tn[k]
        q0, v0, a0, j = x[k, 0:6], x[k, 6:12], x[k, 12:18], w[k]
        dt = s * h
        q = q0 + v0 * dt + a0 * dt**2 / 2 + j * dt**3 / 6
        qd = v0 + a0 * dt + j * dt**2 / 2
        qdd = a0 + j * dt
        tau = robot.rnea(q, qd, qdd, f_tool)
        effort += simpson(np.sum(tau**2, axis=1), x=dt[:, 0])
        energy += simpson(np.sum(np.maximum(tau * qd, 0.0), axis=1), x=dt[:, 0])
    return float(effort), float(energy)


def test_line_ocp_energies_against_a_second_quadrature(quick_report) -> None:
    keys = quick_report[1]["paint_ocp"].key_numbers
    res = solve_paint("line", load_robot())  # the study's problem (default settings)
    x, w = res.solution.x, res.solution.w
    tn = node_times(res.problem, x)
    assert np.all(np.diff(tn) > 0) and np.abs(x[0, 6:12]).max() < 1e-12  # from rest
    effort, energy = _energies_by_simpson(res.problem.robot, tn, x, w, res.problem.tool_force())
    assert effort == pytest.approx(res.energy["effort_N2m2s"], rel=EFFORT_RTOL)
    assert energy == pytest.approx(res.energy["energy_J"], rel=ENERGY_RTOL)
    # the key numbers are these to six digits
    assert keys["paint_line_ocp_effort_N2m2s"] == pytest.approx(effort, rel=KEY_RTOL)
    assert keys["paint_line_ocp_energy_J"] == pytest.approx(energy, rel=KEY_RTOL + ENERGY_RTOL)
