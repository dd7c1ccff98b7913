"""The strata study (studies/control/strata.py): its policy errors against an independent
simulation of the held-model computed torque, written here in NumPy."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.paths.scenarios import reference_trajectory
from spraybench.models.robot.model import Robot
from spraybench.ocp.control.strata import derive_strata, shoulder
from spraybench.studies.control.strata import HORIZON_S, TRANSIENT_S
from tests.tolerances import SIMULATION_AGREEMENT

#: The study's controller: 1 kHz, torque held over a period, one RK4 step per period.
RATE_HZ = 1000.0


def _held_model_closed_loop(robot: Robot, scenario: str) -> dict[str, np.ndarray]:
    """The seed's policy (4.1)–(4.4), independently of ocp/control: from rest at q_d(0),
    τ = J_held(q̈_d + kp e + kd ė) + k_held with kp = 6/T², kd = 4/T (closed forms), J and k
    recomputed on the first step and whenever the wrist point enters another stratum around
    the shoulder, the plant integrated by RK4 over each period with τ held."""
    traj = reference_trajectory(scenario, robot)
    boundaries = np.asarray(derive_strata(robot)[0].boundaries_m)
    centre = shoulder(robot)
    h = 1.0 / RATE_HZ
    n = max(1, round(traj.duration / h))
    t = np.arange(n + 1) * h
    q_ref, qd_ref, qdd_ref = traj.sample(t)
    kp, kd = 6.0 / HORIZON_S**2, 4.0 / HORIZON_S
    q, qd = np.empty((n + 1, 6)), np.empty((n + 1, 6))
    q[0], qd[0] = q_ref[0], 0.0
    updated = np.zeros(n, dtype=bool)
    held_stratum = -1

    def f(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return np.concatenate([x[6:], robot.forward_dynamics(x[:6], x[6:], tau)])

    for k in range(n):
        radius = np.linalg.norm(robot.fk(q[k])[:3, 3] - centre)
        stratum = int(np.searchsorted(boundaries, radius, side="right"))
        if stratum != held_stratum:
            M, bias = robot.mass_matrix(q[k]), robot.bias(q[k], qd[k])
            held_stratum, updated[k] = stratum, True
        tau = M @ (qdd_ref[k] + kp * (q_ref[k] - q[k]) + kd * (qd_ref[k] - qd[k])) + bias
        x = np.concatenate([q[k], qd[k]])
        k1 = f(x, tau)
        k2 = f(x + 0.5 * h * k1, tau)
        k3 = f(x + 0.5 * h * k2, tau)
        k4 = f(x + h * k3, tau)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        q[k + 1], qd[k + 1] = x[:6], x[6:]
    return {"t": t, "e": q_ref - q, "updated": updated}


@pytest.fixture(scope="module")
def strata_keys(quick_report) -> dict[str, float]:
    return quick_report[1]["strata_study"].key_numbers


@pytest.mark.parametrize("scenario", ["line", "helix"])
def test_strata_policy_errors_against_an_independent_simulation(seed_robot, strata_keys,
                                                                scenario):
    ref = _held_model_closed_loop(seed_robot, scenario)
    e = np.abs(ref["e"])
    assert strata_keys[f"{scenario}_strata_updates"] == ref["updated"].sum() > 1
    assert strata_keys[f"{scenario}_strata_max_position_error_rad"] == pytest.approx(
        e.max(), rel=0, abs=SIMULATION_AGREEMENT)
    assert strata_keys[f"{scenario}_strata_error_after_transient_rad"] == pytest.approx(
        e[ref["t"] >= TRANSIENT_S].max(), rel=0, abs=SIMULATION_AGREEMENT)
