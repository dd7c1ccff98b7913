"""Problem 3, the receding-horizon NMPC against the law's fixed time-to-go (ocp/robot/mpc.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.ocp.nlp.scaling import Scaling
from spraybench.ocp.nlp.solvers import solve
from spraybench.ocp.nlp.transcription import TranscriptionOptions, transcribe
from spraybench.ocp.robot.forms import build_stage_model
from spraybench.ocp.robot.mpc import (
    MPCConfig,
    binding_limits_for_run,
    realtime_config,
    receding_law_closed_form,
    run_mpc,
)
from spraybench.ocp.robot.transfer import TransferConfig, default_reference, solve_transfer
from tests.tolerances import OCP_SOLVER_ATOL


def test_mpc_without_limits_tends_to_the_receding_law_at_first_order(seed_robot):
    """Without active limits the MPC's first control is the law's K·x; re-planning every h
    instead of continuously costs O(h) in the trajectory."""
    ref = default_reference()
    errs = []
    for N in (5, 10):
        r = run_mpc(seed_robot, ref, MPCConfig(duration_s=0.24, intervals=N))
        errs.append(np.abs(r.e - receding_law_closed_form(ref, 0.3, r.t)).max())
        assert r.iterations.min() >= 1 and np.all(r.solve_s > 0)
    assert 1.8 < errs[0] / errs[1] < 2.2, errs


def test_mpc_respects_binding_torque_limits(seed_robot):
    ref = default_reference()
    lim = binding_limits_for_run(seed_robot, ref, 0.3, 0.3)
    r = run_mpc(seed_robot, ref, MPCConfig(duration_s=0.3, intervals=10, torque_limits=lim))
    s = r.summary()
    # the applied torques, recomputed with the model's RNEA, at the sampled instants
    tau = seed_robot.rnea(r.q, r.qd, r.qdd)
    np.testing.assert_allclose(tau, r.tau, atol=1e-9)
    assert np.all(np.abs(tau) <= lim * (1 + 1e-6))
    free = run_mpc(seed_robot, ref, MPCConfig(duration_s=0.3, intervals=10))
    assert np.abs(free.tau[:, 0]).max() > lim[0]  # the limit on joint 1 binds without it
    assert s["solves"] == 10 and s["time_per_solve_max_s"] >= s["time_per_solve_mean_s"] > 0


def test_parametric_nlp_equals_the_rebuilt_one(seed_robot):
    """A parametric NLP shifted to t0 solves the same problem as one built at t0."""
    base = solve_transfer(seed_robot, None, TransferConfig(intervals=6))
    model = build_stage_model(base.problem)
    nlp = transcribe(model, TranscriptionOptions(parametric=True),
                     Scaling.from_guess(model, base.law_guess, base.energy_law))
    sol = solve(nlp, base.law_guess)
    np.testing.assert_allclose(sol.x, base.best.x, atol=OCP_SOLVER_ATOL)
    # a new initial state: the constraint row follows the parameter
    x0 = nlp.boundary_values("initial") + 0.01
    nlp.set_boundary("initial", x0)
    moved = solve(nlp, base.law_guess)
    np.testing.assert_allclose(moved.x[0, :12], x0, atol=1e-9)
    with pytest.raises(InputError, match="need 12 values"):
        nlp.set_boundary("initial", x0[:3])


def test_mpc_rejects_a_run_longer_than_the_reference(seed_robot):
    with pytest.raises(InputError, match="exceeds the reference"):
        run_mpc(seed_robot, None, MPCConfig(duration_s=1.9))


def test_realtime_nmpc_agrees_between_fatrop_and_ipopt_and_respects_the_limits(seed_robot):
    """The 100 Hz settings (10 ms period): fatrop and IPOPT apply the same motion."""
    ref = default_reference()
    cfg = realtime_config(duration_s=0.1, jit=False)
    assert cfg.period_s == pytest.approx(0.01) and cfg.solver == "fatrop"
    lim = binding_limits_for_run(seed_robot, ref, cfg.horizon_s, 0.1)
    a = run_mpc(seed_robot, ref, replace(cfg, torque_limits=lim))
    b = run_mpc(seed_robot, ref, replace(cfg, torque_limits=lim, solver="ipopt"))
    assert a.summary()["solves"] == 10
    np.testing.assert_allclose(a.q, b.q, atol=1e-6)
    assert np.all(np.abs(a.tau) <= lim * (1 + 1e-6))
    assert np.all(a.solve_cpu_s > 0)


def test_capped_nmpc_applies_the_last_iterate_only_within_the_tolerance(seed_robot):
    """With max_iter 1 no start-up solve converges: without ``accept_iterate_rel`` the run
    fails; with it the capped iterates are applied (feasible: linear dynamics, limits kept
    strictly), and the motion stays near the converged run's."""
    from spraybench.models.exceptions import SolveFailed
    from spraybench.models.tolerances import MPC_ITERATE_VIOLATION_REL
    from spraybench.ocp.nlp.solvers import SolverOptions

    ref = default_reference()
    cfg = realtime_config(duration_s=0.1, jit=False)
    lim = binding_limits_for_run(seed_robot, ref, cfg.horizon_s, 0.1)
    capped = SolverOptions(max_iter=1, extra={"mu_init": 1e-3})
    with pytest.raises(SolveFailed, match="MPC step 0"):
        run_mpc(seed_robot, ref, replace(cfg, torque_limits=lim, solver_options=capped))
    a = run_mpc(seed_robot, ref, replace(cfg, torque_limits=lim, solver_options=capped,
                                         accept_iterate_rel=MPC_ITERATE_VIOLATION_REL))
    full = run_mpc(seed_robot, ref, replace(cfg, torque_limits=lim))
    s = a.summary()
    assert s["unconverged_solves"] > 0 and full.summary()["unconverged_solves"] == 0
    assert s["iterations_max"] <= 2  # fatrop counts iteration 0
    assert np.all(np.abs(a.tau) <= lim * (1 + 1e-6))
    assert np.abs(a.q - full.q).max() < 1e-2
