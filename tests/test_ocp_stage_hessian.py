"""The stage-wise Hessian (ocp/nlp/transcription/stage_hessian.py) against CasADi's own.

The reference is the Hessian of the Lagrangian that CasADi derives from the whole NLP graph
(the ``nlp_hess_l`` of IPOPT's nlpsol built without ``hess_lag``), at random points and
multipliers; then the same NLP solved with either Hessian reaches the same optimum.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from spraybench.models import load_robot
from spraybench.ocp.nlp.solvers import solve
from spraybench.ocp.nlp.transcription import TranscriptionOptions
from spraybench.ocp.robot.forms import guess_from_motion
from spraybench.ocp.robot.transfer import (
    TransferConfig,
    binding_torque_limits,
    build_transfer_nlp,
    default_reference,
    law_motion,
    motion_trajectory,
    transfer_problem,
)
from tests.tolerances import REL_ROUNDOFF

N = 6


def _nlp(hessian: str, *, parametric: bool = False, objective: str = "tau",
         limits: bool = True):
    robot = load_robot()
    cfg = TransferConfig(intervals=N, objective=objective)
    p = transfer_problem(robot, default_reference(), cfg)
    law = law_motion(p)
    traj = motion_trajectory(p, law, "law")
    if limits:
        cfg = TransferConfig(intervals=N, objective=objective,
                             torque_limits=binding_torque_limits(p, traj))
        p = transfer_problem(robot, default_reference(), cfg)
    guess = guess_from_motion(p, "law", law)
    opts = TranscriptionOptions(path_inside=True, hessian=hessian, parametric=parametric)
    return build_transfer_nlp(p, opts, guess, traj.energy(objective)), guess


def _casadi_hessian(nlp) -> ca.Function:
    """CasADi's own Hessian of this NLP (an nlpsol built without hess_lag)."""
    nlp.opti.solver("ipopt", {"expand": True, "print_time": False},
                    {"print_level": 0, "sb": "yes", "max_iter": 0})
    nlp.opti.solve_limited()
    return nlp.opti.debug.casadi_solver.get_function("nlp_hess_l")


@pytest.mark.parametrize("parametric", [False, True])
def test_stage_hessian_equals_casadis(parametric):
    nlp, _ = _nlp("stage", parametric=parametric)
    mine = nlp.stage_hessian()
    assert mine is not None
    p_val = nlp.opti.value(nlp.opti.p) if nlp.opti.p.numel() else ca.DM(0, 1)
    ref = _casadi_hessian(nlp)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x = rng.normal(size=ref.size1_in(0))
        lam_f = rng.uniform(0.5, 2.0)
        lam_g = rng.normal(size=ref.size1_in(3))
        a = np.array(ca.densify(ref(x, p_val, lam_f, lam_g)))
        b = np.array(ca.densify(mine(x, p_val, lam_f, lam_g)))
        assert np.abs(a).max() > 0
        assert np.abs(a - b).max() <= 1e3 * REL_ROUNDOFF * np.abs(a).max()


def test_stage_hessian_sees_every_multiplier():
    """A multiplier of a torque row changes the Hessian: the row map is not empty."""
    nlp, _ = _nlp("stage")
    mine = nlp.stage_hessian()
    torque = next(b for b in nlp.blocks if b.name == "torque limit")
    x = np.random.default_rng(1).normal(size=mine.size1_in(0))
    p_val = ca.DM(0, 1)
    lam = np.zeros(mine.size1_in(3))
    base = np.array(ca.densify(mine(x, p_val, 0.0, lam)))
    lam[torque.start] = 1.0
    moved = np.array(ca.densify(mine(x, p_val, 0.0, lam)))
    assert np.abs(base).max() == 0.0
    assert np.abs(moved).max() > 0.0


def test_compiled_stage_hessian_reaches_the_same_optimum():
    """IPOPT with the compiled stage Hessian and with CasADi's: same optimum, same path."""
    ours, guess = _nlp("stage-c")
    theirs, _ = _nlp("casadi")
    a = solve(ours, guess, "ipopt")
    b = solve(theirs, guess, "ipopt")
    assert a.success and b.success
    assert abs(a.objective - b.objective) <= 1e-9 * abs(b.objective)
    assert abs(a.iterations - b.iterations) <= 1


def test_casadi_option_and_fatrop_use_casadis_hessian():
    nlp, _ = _nlp("casadi")
    assert nlp.stage_hessian() is None
    ours, guess = _nlp("stage")
    sol = solve(ours, guess, "fatrop")
    assert sol.success


def test_fatrop_needs_no_more_iterations_than_ipopt_at_n_200():
    """At N = 200 fatrop took 414 iterations with its default LU pivot tolerance 1e-5 (the
    terminal state reaches the last jerks with coefficients ~h³); with FATROP_LU_PIVOT_TOL
    it converges like IPOPT, to the same optimum."""
    from spraybench.studies.bench.ocp.fast import tau_nlp

    nlp, start = tau_nlp(load_robot(), default_reference(), 200, "casadi")
    a = solve(nlp, start, "ipopt")
    b = solve(nlp, start, "fatrop")
    assert a.success and b.success
    assert b.iterations <= a.iterations
    assert abs(a.objective - b.objective) <= 1e-7 * abs(a.objective)
