"""The coat-optimal OCP (ocp/coat): film gradient, the start, a short solve, the CLI."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from spraybench.models import load_robot
from spraybench.models.exceptions import InputError
from spraybench.models.paint.gun import SprayGun
from spraybench.models.trajectory import JointMotion
from spraybench.ocp.coat.measure import film_agreement, motion_film, torque_ratio
from spraybench.ocp.coat.part import coat_part
from spraybench.ocp.coat.problem import CoatConfig, interval_lengths
from spraybench.ocp.coat.solve import setup_coat, solve_coat
from spraybench.ocp.coat.start import RasterPlan

GUN = SprayGun()
#: A small problem: 2 passes half a pattern width apart, coarse film samples.
PLAN = RasterPlan(2, 0.5 * GUN.width, 0.5, GUN.radius, GUN.standoff)
SMALL = CoatConfig(n_passes=2, film_step_u_m=0.05, film_points_per_pass=2, substeps=2,
                   pass_step_s=0.15, ramp_intervals=4, turn_intervals=4, max_iter=40)


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture(scope="module")
def setup(robot):
    return setup_coat("plate", robot, GUN, SMALL, baseline=PLAN)


def test_film_gradient_matches_finite_differences(setup) -> None:
    """dT/dz (AD) times seeded random directions against central differences of T(z)."""
    nlp = setup.nlp
    z = nlp.nlp["x"]
    dev, _, _, T = nlp.terms.call([z])
    dz = ca.MX.sym("dz", z.numel())
    jv = ca.Function("jv", [z, dz], [ca.jtimes(T, z, dz), ca.jtimes(dev, z, dz)])
    val = ca.Function("v", [z], [T, dev])
    rng = np.random.default_rng(7)
    z0 = setup.z0
    scale = np.maximum(np.abs(z0), 1e-2)
    for _ in range(3):
        d = rng.standard_normal(z0.size) * scale
        eps = 1e-6
        ad_T, ad_dev = (np.asarray(a).ravel() for a in jv(z0, d))
        tp, dp = (np.asarray(a).ravel() for a in val(z0 + eps * d))
        tm, dm = (np.asarray(a).ravel() for a in val(z0 - eps * d))
        fd_T, fd_dev = (tp - tm) / (2 * eps), (dp - dm) / (2 * eps)
        np.testing.assert_allclose(ad_T, fd_T, rtol=1e-4, atol=1e-5 * np.abs(fd_T).max())
        assert abs(ad_dev[0] - fd_dev[0]) <= 1e-4 * abs(fd_dev[0]) + 1e-12


def test_film_jacobian_of_the_rows_matches_finite_differences(robot) -> None:
    """The lifted film rows' Jacobian (the chain rule through the samples, given to IPOPT)
    times random directions against central differences of the rows."""
    setup = setup_coat("plate", robot, GUN, replace(SMALL, hessian="gauss-newton"),
                       baseline=PLAN)
    nlp = setup.nlp
    z = nlp.nlp["x"]
    P = nlp.n_film
    jac = ca.Function("j", [z], [nlp.jac_g[-P:, :]])
    rows = ca.Function("g", [z], [nlp.nlp["g"][-P:]])
    rng = np.random.default_rng(11)
    z0 = setup.z0
    J = np.asarray(jac(z0))
    scale = np.maximum(np.abs(z0), 1e-2)
    for _ in range(3):
        d = rng.standard_normal(z0.size) * scale
        eps = 1e-6
        gp, gm = np.asarray(rows(z0 + eps * d)), np.asarray(rows(z0 - eps * d))
        fd = (gp - gm).ravel() / (2 * eps)
        np.testing.assert_allclose(J @ d, fd, rtol=1e-4, atol=1e-5 * np.abs(fd).max())


def test_start_film_agrees_with_the_ordinary_path(setup, robot) -> None:
    """At the start the OCP's film is, within 5 % of the target, the ordinary film of the
    start's joint motion (its cubics between the nodes) at the same sample points."""
    from spraybench.models.paint.coating import coat_surface
    from spraybench.ocp.coat.measure import gun_history
    from spraybench.ocp.paint.evaluate import cubic_motion

    x, w, D, _ = setup.nlp.unpack(setup.z0)
    tn = np.concatenate([[0.0], np.cumsum(interval_lengths(setup.phases, D))])
    t = np.union1d(np.arange(0.0, tn[-1], 1e-3), [tn[-1]])
    q, qd, qdd = cubic_motion(tn, x, w, t)
    edges = np.concatenate([[0.0], np.cumsum(D)])
    on = np.zeros(t.size, dtype=bool)
    for i, p in enumerate(setup.phases):
        if p.kind == "paint":
            on |= (t >= edges[i]) & (t <= edges[i + 1])
    motion = JointMotion("start", t, q, qd, qdd)
    ordinary = coat_surface(gun_history(robot, motion, on), setup.film, GUN).thickness
    T = np.asarray(setup.nlp.terms(setup.z0)[3]).ravel()
    assert np.max(np.abs(T - ordinary)) < 0.05 * setup.target


def test_start_is_a_jerk_hold_motion(setup) -> None:
    """The start satisfies the dynamics and initial rows exactly (a feasible fallback)."""
    nlp = setup.nlp
    g = np.asarray(ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])(setup.z0)).ravel()
    for name, sl in nlp.row_names:
        if name in ("dynamics", "initial state"):
            assert np.max(np.abs(g[sl])) < 1e-9, name


def test_short_solve_improves_and_replays(setup, robot, tmp_path) -> None:
    from spraybench.studies.motion_csv import read_motion_csv, write_motion_csv

    sol = solve_coat("plate", robot, GUN, SMALL, baseline=PLAN)
    assert sol.objective <= sol.objective_start
    assert sol.max_violation < 1e-5
    motion, on = sol.motion(robot)
    path = write_motion_csv(tmp_path / "trajectory.csv", motion, on)
    back, gun_on = read_motion_csv(path)
    assert gun_on is not None and gun_on.any()
    # the ordinary film at the OCP's sample points: within 5 % of the target everywhere
    # (softness 0.02 rounds the cone edge; the OCP's time quadrature is coarse here)
    agree = film_agreement(robot, GUN, back, gun_on, sol.film_samples, sol.film, sol.target)
    assert agree < 0.05
    film = motion_film(robot, sol.part, GUN, back, gun_on, resolution=0.01)
    assert film.metrics.part.mean > 0
    assert torque_ratio(motion, sol.limits) <= 1.0 + 1e-6


def test_cylinder_setup(robot) -> None:
    st = setup_coat("cylinder", robot, GUN, SMALL, baseline=PLAN)
    T = np.asarray(st.nlp.terms(st.z0)[3]).ravel()
    assert st.film.n_samples == T.size and T.mean() > 0


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"softness": 0.0}, "softness"),
    ({"speed_min": 1.0, "speed_max": 0.5}, "speed_max"),
    ({"n_passes": 0}, "n_passes"),
    ({"cycle_factor": 0.5}, "cycle_factor"),
    ({"overspray_weight": -1.0}, "overspray_weight"),
])
def test_bad_config(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        replace(CoatConfig(), **kwargs)


def test_unknown_part() -> None:
    with pytest.raises(InputError, match="unknown part"):
        coat_part("teapot")


def test_cli_a_missing_job_file_is_one_line(capsys, tmp_path) -> None:
    from spraybench.studies.cli import main

    rc = main(["coat", "optimize", str(tmp_path / "job.toml"), "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and "job.toml" in err[0]
    assert not (tmp_path / "trajectory.csv").exists()


def test_unreachable_target_is_one_line(robot) -> None:
    """A film the gun cannot lay within the speed limits is refused before the solve."""
    with pytest.raises(InputError, match="speed limits"):
        setup_coat("plate", robot, GUN, replace(SMALL, target_um=5000.0), baseline=PLAN)
