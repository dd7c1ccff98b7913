"""Gain tuning with python-control: tests of ocp/control/tuning.py."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy import signal

from spraybench.models.exceptions import InputError
from spraybench.ocp.control.law import MinEnergyLaw
from spraybench.ocp.control.tuning import (
    choose_horizon_for_bandwidth,
    choose_horizon_for_error_budget,
    closed_loop_tf,
    compare_designs,
    disturbance_tf,
    law_metrics,
    loop_metrics,
    lqr_gains,
    pole_placement_gains,
    sensitivity_peak,
    sensitivity_tf,
    tuning_table,
)

# Tolerances, in one place.
REL = 1e-9  # quantities with an exact analytic reference
STEP = 1e-6  # step-response figures vs an independent dense simulation
BW = 1e-9  # bandwidth vs its analytic value

ZETA_LAW = 2.0 / math.sqrt(6.0)


def bandwidth_by_hand(kp: float, kd: float, db: float = -3.0) -> float:
    """Solve |T(jω)| = 10^(db/20) for T = (kd s + kp)/(s² + kd s + kp): a quadratic in ω²."""
    g2 = 10 ** (db / 10)
    a, b, c = g2, g2 * kd**2 - 2 * g2 * kp - kd**2, (g2 - 1) * kp**2
    return math.sqrt((-b + math.sqrt(b * b - 4 * a * c)) / (2 * a))


def ms_by_hand(zeta: float) -> float:
    """sup |S| for S = s²/(s² + 2ζωn s + ωn²): interior peak for ζ < 1/√2, else 1 (ω → ∞)."""
    if zeta >= 1 / math.sqrt(2):
        return 1.0
    x = 1 / (1 - 2 * zeta**2)
    return math.sqrt(x**2 / ((1 - x) ** 2 + 4 * zeta**2 * x))


def test_transfer_functions_are_consistent():
    kp, kd = 6.0, 4.0
    S, T = sensitivity_tf(kp, kd), closed_loop_tf(kp, kd)
    w = np.logspace(-2, 2, 50)
    np.testing.assert_allclose(S(1j * w) + T(1j * w), 1.0, atol=1e-12)
    assert float(control.dcgain(T)) == pytest.approx(1.0, rel=REL)
    assert float(control.dcgain(disturbance_tf(kp, kd))) == pytest.approx(-1 / kp, rel=REL)
    np.testing.assert_allclose(np.sort_complex(T.poles()),
                               np.sort_complex(np.roots([1, kd, kp])), rtol=1e-10)


@pytest.mark.parametrize("T", [0.02, 0.3, 1.0, 4.0])
def test_law_metrics_against_analytic_values(T):
    law = MinEnergyLaw(T)
    m = law_metrics(T)
    assert m.zeta == pytest.approx(ZETA_LAW, rel=REL)
    assert m.omega_n == pytest.approx(math.sqrt(6) / T, rel=REL)
    assert m.bandwidth == pytest.approx(bandwidth_by_hand(law.kp, law.kd), rel=BW)
    assert m.sensitivity_peak == pytest.approx(1.0, abs=1e-12)
    assert math.isinf(m.sensitivity_peak_frequency)
    ref = 100 * math.exp(-ZETA_LAW * math.pi / math.sqrt(1 - ZETA_LAW**2))
    assert m.overshoot_no_kick_pct == pytest.approx(ref, rel=REL)
    assert m.steady_error_per_disturbance == pytest.approx(T**2 / 6, rel=REL)


def test_step_figures_against_the_closed_form_response():
    """Y = 1/s − s/(s² + kd s + kp), so y = 1 − e^{−at}(cos ωd t − (a/ωd) sin ωd t)."""
    kp, kd = 6.0, 4.0
    m = loop_metrics(kp, kd)
    a, wd = kd / 2, math.sqrt(kp - kd**2 / 4)
    t = np.linspace(0.0, 12.0, 1_200_001)
    y = 1 - np.exp(-a * t) * (np.cos(wd * t) - a / wd * np.sin(wd * t))
    assert m.overshoot_pct == pytest.approx(100 * (y.max() - 1.0), rel=STEP)
    outside = np.flatnonzero(np.abs(y - 1.0) > 0.02)
    assert m.settling_time == pytest.approx(t[outside[-1]], abs=2 * (t[1] - t[0]))


def test_figures_scale_with_the_horizon():
    rows = tuning_table([0.05, 0.5, 5.0])
    for T, m in rows:
        assert m.bandwidth * T == pytest.approx(rows[0][1].bandwidth * rows[0][0], rel=1e-9)
        assert m.settling_time / T == pytest.approx(rows[0][1].settling_time / rows[0][0],
                                                    rel=1e-9)
        assert m.overshoot_pct == pytest.approx(rows[0][1].overshoot_pct, rel=1e-9)


@pytest.mark.parametrize("zeta", [0.2, 0.4, 0.5, 0.65, 0.8, 1.2])
def test_sensitivity_peak_against_analytic(zeta):
    wn = 3.0
    ms, w = sensitivity_peak(wn**2, 2 * zeta * wn)
    assert ms == pytest.approx(ms_by_hand(zeta), rel=REL)
    if zeta < 1 / math.sqrt(2):
        assert w == pytest.approx(wn / math.sqrt(1 - 2 * zeta**2), rel=1e-6)
        # python-control's stability margin is 1/Ms
        _, _, sm, _, _, _ = control.stability_margins(control.tf([2 * zeta * wn, wn**2],
                                                                 [1, 0, 0]))
        assert 1 / sm == pytest.approx(ms, rel=1e-5)


@pytest.mark.parametrize("omega_b", [0.5, 10.0, 300.0])
def test_choose_horizon_for_bandwidth(omega_b):
    T = choose_horizon_for_bandwidth(omega_b)
    law = MinEnergyLaw(T)
    assert float(control.bandwidth(closed_loop_tf(law.kp, law.kd))) == pytest.approx(
        omega_b, rel=1e-9)


@pytest.mark.parametrize("e_max,d", [(1e-3, 0.5), (0.01, 20.0)])
def test_choose_horizon_for_error_budget(e_max, d):
    T = choose_horizon_for_error_budget(e_max, d)
    assert T == pytest.approx(math.sqrt(6 * e_max / d), rel=REL)
    law = MinEnergyLaw(T)
    # an independent simulation (scipy) of ë + kd ė + kp e = −d from rest
    t = np.linspace(0.0, 20 * T, 20001)
    _, e = signal.step(signal.lti([-d], [1.0, law.kd, law.kp]), T=t)
    assert abs(e[-1]) == pytest.approx(e_max, rel=1e-6)
    # the transient overshoots the steady error; the 'peak' bound keeps it within budget
    assert np.abs(e).max() > e_max
    Tp = choose_horizon_for_error_budget(e_max, d, bound="peak")
    lp = MinEnergyLaw(Tp)
    tp = np.linspace(0.0, 2.5 * Tp, 50001)  # the peak is at π/ωd ≈ 2.22 T
    _, ep = signal.step(signal.lti([-d], [1.0, lp.kd, lp.kp]), T=tp)
    assert np.abs(ep).max() == pytest.approx(e_max, rel=1e-7)


@pytest.mark.parametrize("q1,q2", [(1.0, 0.0), (36.0, 4.0), (100.0, 50.0)])
def test_lqr_gains_closed_form(q1, q2):
    kp, kd = lqr_gains(q1, q2)
    assert kp == pytest.approx(math.sqrt(q1), rel=1e-9)
    assert kd == pytest.approx(math.sqrt(q2 + 2 * math.sqrt(q1)), rel=1e-9)


@pytest.mark.parametrize("zeta", [0.3, 1 / math.sqrt(2), 1.0, 2.0])
def test_pole_placement_gains(zeta):
    kp, kd = pole_placement_gains(zeta, 5.0)
    assert kp == pytest.approx(25.0, rel=1e-10)
    assert kd == pytest.approx(10.0 * zeta, rel=1e-10)


def test_law_sits_in_the_lqr_family():
    rows = compare_designs(0.7)
    law = rows[0]
    assert law.family == "min-energy"
    twins = [r for r in rows[1:] if r.family == "LQR"
             and abs(r.metrics.kp - law.metrics.kp) < 1e-9 * law.metrics.kp
             and abs(r.metrics.kd - law.metrics.kd) < 1e-9 * law.metrics.kd]
    assert len(twins) == 1
    for r in rows:
        if r.family == "LQR":
            assert r.metrics.zeta >= 1 / math.sqrt(2) - 1e-12
            assert r.metrics.sensitivity_peak == pytest.approx(1.0, abs=1e-12)
    placed = {round(r.metrics.zeta, 6): r.metrics for r in rows if r.family == "pole placement"}
    assert placed[0.4].sensitivity_peak > 1.0
    assert placed[0.4].overshoot_pct > law.metrics.overshoot_pct


@pytest.mark.parametrize("call,match", [
    (lambda: choose_horizon_for_bandwidth(0.0), "bandwidth"),
    (lambda: choose_horizon_for_bandwidth(math.inf), "bandwidth"),
    (lambda: choose_horizon_for_error_budget(-1.0, 1.0), "e_max"),
    (lambda: choose_horizon_for_error_budget(1.0, 0.0), "disturbance"),
    (lambda: choose_horizon_for_error_budget(1.0, 1.0, bound="mean"), "bound"),  # type: ignore
    (lambda: lqr_gains(0.0, 1.0), "q1"),
    (lambda: pole_placement_gains(-0.5, 1.0), "zeta"),
    (lambda: closed_loop_tf(-1.0, 1.0), "gains"),
])
def test_bad_input(call, match):
    with pytest.raises(InputError, match=match):
        call()
