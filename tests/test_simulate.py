"""The computed-torque closed loop on the full nonlinear robot."""

from __future__ import annotations

import numpy as np
import pytest

from spraybench.models.exceptions import InputError
from spraybench.models.robot.model import Robot
from spraybench.models.robot.variants import with_mass_scale, with_payload
from spraybench.models.trajectory import PolynomialTrajectory
from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.control.simulate import SimConfig, Simulator, simulate
from spraybench.ocp.control.strata import derive_strata


@pytest.fixture(scope="module")
def cubic() -> PolynomialTrajectory:
    """A smooth reaching motion: a cubic per joint over 2 s (all joints move)."""
    c = np.zeros((4, 6))
    c[0] = [0.3, 0.8, -1.2, 0.4, 1.0, 0.2]
    c[1] = [0.2, -0.1, 0.15, 0.3, -0.2, 0.25]
    c[2] = [-0.1, 0.05, 0.02, -0.1, 0.1, 0.05]
    c[3] = [0.01, -0.01, 0.005, 0.01, -0.02, 0.01]
    return PolynomialTrajectory("cubic", c, 2.0)


def test_exact_model_tracks_to_round_off(seed_robot, cubic) -> None:
    """Continuous computed torque, exact model, zero initial error: e stays at round-off.

    RK4 integrates the linear error dynamics exactly for a cubic reference, so anything above
    round-off would be a modelling or wiring error (e.g. a sign of erratum 4).
    """
    cfg = SimConfig(horizon_s=0.05, start_at_rest=False, sample_and_hold=False)
    res = simulate(seed_robot, cubic, cfg)
    assert np.abs(res.position_error).max() < 1e-10
    assert np.abs(res.speed_error).max() < 1e-9


def test_sample_and_hold_error_is_first_order(seed_robot, cubic) -> None:
    """Holding the torque over a period lags by ~h/2: the error halves with the period."""
    errs = []
    for rate in (250.0, 500.0, 1000.0):
        cfg = SimConfig(horizon_s=0.05, start_at_rest=False, rate_hz=rate)
        errs.append(np.abs(simulate(seed_robot, cubic, cfg).position_error).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 1.8) & (ratios < 2.2)), ratios


def test_initial_error_decays_at_zeta_and_omega_n(seed_robot) -> None:
    """From an initial offset the error follows ë + (4/T)ė + (6/T²)e = 0 (ζ = 2/√6)."""
    T = 0.2
    hold = PolynomialTrajectory("hold", np.array([[0.3, 0.8, -1.2, 0.4, 1.0, 0.2]]), 1.0)
    e0 = np.array([0.02, -0.01, 0.015, 0.03, -0.02, 0.01])
    cfg = SimConfig(horizon_s=T, start_at_rest=True, sample_and_hold=False,
                    q0_offset_rad=tuple(-e0), rate_hz=2000.0)
    res = simulate(seed_robot, hold, cfg)
    law = MinEnergyLaw(horizon=T)
    zeta, wn = law.zeta, law.omega_n
    assert zeta == pytest.approx(2 / np.sqrt(6), abs=1e-12)
    wd = wn * np.sqrt(1 - zeta ** 2)
    t = res.t
    # e(0) = e0, ė(0) = 0 for an underdamped second-order system
    shape = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    np.testing.assert_allclose(res.position_error, shape[:, None] * e0, atol=1e-9)


def test_rk4_agrees_with_cvodes(seed_robot, cubic) -> None:
    short = PolynomialTrajectory("short", cubic.coeffs, 0.3)
    base = dict(horizon_s=0.05, rate_hz=500.0)
    rk = simulate(seed_robot, short, SimConfig(**base, n_sub=4))
    cv = simulate(seed_robot, short, SimConfig(**base, integrator="cvodes"))
    assert np.abs(rk.q - cv.q).max() < 1e-8
    # the law amplifies state differences by J·kp (kp = 6/T² = 2400/s²): compare relatively
    assert np.abs(rk.tau - cv.tau).max() < 1e-6 * np.abs(cv.tau).max()


def test_strata_update_less_often_with_bounded_loss(seed_robot, cubic) -> None:
    every = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05))
    strata, _ = derive_strata(seed_robot)
    st = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, policy="strata", strata=strata))
    period = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, policy="period",
                                                   period_s=0.1))
    n_every = every.metrics()["model_updates"]
    n_strata = st.metrics()["model_updates"]
    assert n_every == every.metrics()["steps"] == 2000
    assert 1 <= n_strata < n_every / 10
    assert period.metrics()["model_updates"] == 20
    # The held J, k act on the error dynamics as a disturbance d(t) = J⁻¹(J_held − J)(q̈_d+u)
    # + J⁻¹(k_held − k): |e| <= |e_every| + max|d| · ∫|g| with g the law's impulse response.
    law = MinEnergyLaw(horizon=0.05)
    tt = np.linspace(0, 20 * 0.05, 20001)
    zeta, wn = law.zeta, law.omega_n
    wd = wn * np.sqrt(1 - zeta ** 2)
    g = np.exp(-zeta * wn * tt) * np.sin(wd * tt) / wd
    l1 = np.abs(g).sum() * (tt[1] - tt[0])
    d = st.meta["disturbance"] if "disturbance" in st.meta else None
    assert d is not None
    bound = np.abs(every.position_error).max() + np.abs(d).max() * l1
    assert np.abs(st.position_error).max() <= 1.05 * bound
    assert np.abs(st.position_error).max() > np.abs(every.position_error).max()


def test_mismatch_and_limits_and_noise(seed_robot, cubic) -> None:
    plant = Robot(with_payload(seed_robot.params, 2.0))
    nominal = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, start_at_rest=False))
    off = Simulator(seed_robot, SimConfig(horizon_s=0.05, start_at_rest=False), plant).run(cubic)
    assert np.abs(off.position_error).max() > 10 * np.abs(nominal.position_error).max()
    heavy = Robot(with_mass_scale(seed_robot.params, 1.1))
    off2 = Simulator(seed_robot, SimConfig(horizon_s=0.05, start_at_rest=False), heavy).run(cubic)
    assert np.abs(off2.position_error).max() > np.abs(nominal.position_error).max()
    lim = (200.0, 800.0, 400.0, 50.0, 20.0, 5.0)
    limited = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, torque_limits=lim))
    assert np.all(np.abs(limited.tau) <= np.array(lim) + 1e-9)
    noisy = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, noise_q_rad=1e-4, seed=3))
    again = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, noise_q_rad=1e-4, seed=3))
    np.testing.assert_array_equal(noisy.q, again.q)  # deterministic with a seed
    assert np.abs(noisy.position_error[-100:]).max() > 1e-5


def test_start_from_rest_gives_the_seeds_torque_peak(seed_robot, cubic) -> None:
    rest = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05))
    moving = simulate(seed_robot, cubic, SimConfig(horizon_s=0.05, start_at_rest=False))
    m_rest = rest.metrics()
    assert m_rest["max_speed_error_rad_s"] == pytest.approx(np.abs(cubic.coeffs[1]).max())
    peak_rest = np.abs(rest.tau[:20]).max()
    assert peak_rest > 2 * np.abs(moving.tau[:20]).max()


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"horizon_s": 0.0}, "horizon_s: must be a finite number > 0"),
    ({"rate_hz": -5.0}, "rate_hz: must be a finite number > 0"),
    ({"policy": "sometimes"}, "policy: must be one of"),
    ({"horizon_mode": "forever"}, "horizon_mode"),
    ({"integrator": "euler"}, "integrator"),
    ({"torque_limits": (1.0, 2.0)}, "six limits"),
    ({"sample_and_hold": False, "policy": "strata"}, "continuous controller"),
])
def test_bad_config(kwargs, match) -> None:
    with pytest.raises(InputError, match=match):
        SimConfig(**kwargs)
