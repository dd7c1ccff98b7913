"""Problem 2, the painting OCPs: phases, stage data, path constraints at the solution (checked
with the robot's own FK), the levers (free roll, free ramp-up), fatrop against IPOPT, failures,
and the ``ocp paint`` CLI."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from spraybench.models.exceptions import InputError, SolveFailed
from spraybench.models.paths.scenarios import paint_path
from spraybench.models.robot.model import load_robot
from spraybench.models.robot.spot import spot_kinematics
from spraybench.ocp.nlp.solvers import SolverOptions
from spraybench.ocp.nlp.stage_model import StageData
from spraybench.ocp.paint.evaluate import cubic_motion, travel_frame
from spraybench.ocp.paint.model import QD, QDD, U, build_paint_model
from spraybench.ocp.paint.phases import (
    PhaseOptions,
    painting_nodes,
    path_phases,
    segment_entry_nodes,
    segment_exit_nodes,
)
from spraybench.ocp.paint.scenario import PaintConfig, paint_problem
from spraybench.ocp.paint.solve import PaintResult, node_times, solve_paint
from spraybench.studies.cli import main

#: A coarse grid keeps the solves short (N ≈ 33 on the line).
COARSE = PhaseOptions(step_s=0.1)


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture(scope="module")
def line(robot) -> PaintResult:
    return solve_paint("line", robot, PaintConfig(phases=COARSE))


# ---------------------------------------------------------------------- phases and data
def test_curve_phases_are_a_ramp_and_one_painting_segment() -> None:
    path = paint_path("helix")
    ph = path_phases(path, 0.5)
    assert [p.kind for p in ph] == ["ramp", "paint"]
    assert ph[0].free and not ph[1].free
    assert ph[1].duration_s == pytest.approx(path.length / 0.5)
    assert ph[1].intervals == math.ceil(path.length / 0.5 / 0.05 - 1e-9)
    assert ph[0].u_start == ph[0].u_end == ph[1].u_start == path.curve.u_min


def test_raster_phases_paint_the_passes_and_free_the_turnarounds() -> None:
    path = paint_path("teach-plate")
    ph = path_phases(path, 0.5)
    assert [p.kind for p in ph] == ["ramp", "paint", "turn", "paint", "turn", "paint"]
    sv = path.vertex_arc_lengths
    for p, k in zip([p for p in ph if p.painting], (0, 2, 4), strict=True):
        assert (p.s_start, p.s_end, p.segment) == (sv[k], sv[k + 1], k)
    nodes = painting_nodes(ph)
    entry, exit_ = segment_entry_nodes(ph), segment_exit_nodes(ph)
    assert entry <= nodes and exit_ <= nodes and len(entry) == len(exit_) == 3
    assert 0 not in nodes  # the ramp-up's first node is off the path


def test_no_ramp_up_starts_painting_at_node_zero() -> None:
    ph = path_phases(paint_path("line"), 0.5, ramp_up=False)
    assert [p.kind for p in ph] == ["paint"]
    assert 0 in painting_nodes(ph)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"step_s": 0.0}, "step_s"),
    ({"ramp_intervals": 0}, "ramp_intervals"),
    ({"ramp_bounds_s": (0.5, 0.1)}, "ramp_bounds_s"),
    ({"ramp_up_s": -1.0}, "ramp_up_s"),
    ({"ramp_guess_s": 5.0}, "ramp_guess_s"),
])
def test_bad_phase_options_are_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        PhaseOptions(**kwargs)


def test_bad_speed_and_scenario_are_rejected(robot) -> None:
    with pytest.raises(InputError, match="S > 0"):
        path_phases(paint_path("line"), -0.5)
    with pytest.raises(InputError, match="no painting OCP"):
        paint_problem("nonsense", robot)
    with pytest.raises(InputError, match="axis_tol_deg"):
        paint_problem("line", robot, PaintConfig(axis_tol_deg=0.0))


def test_stage_data_shapes_are_checked() -> None:
    with pytest.raises(InputError, match="StageData"):
        StageData(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(InputError, match="StageData"):
        StageData(np.zeros((4, 2)), np.full((5, 2), np.nan))


def test_holding_torque_above_the_limits_is_refused_before_any_solve(robot) -> None:
    with pytest.raises(InputError, match="holding the arm at rest takes"):
        paint_problem("line", robot, PaintConfig(torque_limits=np.full(6, 1.0)))


def test_model_time_scale_adds_up_to_the_phase_durations(robot) -> None:
    problem, _ = paint_problem("teach-plate", robot, PaintConfig(phases=COARSE))
    model, lay = build_paint_model(problem)
    data = model.stage_data
    assert data is not None
    d = problem.durations()
    free = np.array([d[i] for i in problem.free])
    # dt/dτ = N (α + β·D) integrated over τ ∈ [0, 1] is the whole duration
    per_interval = data.intervals[:, 0] + data.intervals[:, 1:1 + lay.m] @ free
    assert per_interval.sum() == pytest.approx(d.sum(), rel=1e-12)


# ---------------------------------------------------------------------- the solution
def test_line_solves_and_starts_from_rest_at_the_reference(line: PaintResult) -> None:
    assert line.solution.success
    x = line.solution.x
    q0, _, _ = line.reference.sample(np.array([0.0]))
    np.testing.assert_allclose(x[0, 0:6], q0[0], atol=1e-9)
    np.testing.assert_allclose(x[0, QD:QD + 6], 0.0, atol=1e-9)
    lo, hi = line.problem.phases[0].bounds_s
    assert lo - 1e-7 <= line.ramp_up_s <= hi + 1e-7


def test_path_constraints_hold_at_the_nodes_by_the_robots_fk(line: PaintResult, robot) -> None:
    """At every painting node: spot on p(u) within the tolerance, gun axis within 1°, and the
    spot speed S at the segment ends — all from robot.fk_nozzle / jacobian_nozzle."""
    problem = line.problem
    x = line.solution.x
    nodes = sorted(painting_nodes(problem.phases) - {0})
    q, qd = x[nodes, 0:6], x[nodes, QD:QD + 6]
    spot, v, R = spot_kinematics(robot, q, qd, robot.params.tool.standoff, origin="nozzle")
    z = R[:, :, 2]
    s = problem.path.s_of_u(x[nodes, U])  # the progress is the curve parameter u
    p, T, n = travel_frame(problem.path, s)
    assert np.abs(spot - p).max() <= problem.position_tol_m * (1 + 1e-6)
    angle = np.degrees(np.arccos(np.clip(np.einsum("mi,mi->m", z, n), -1, 1)))
    assert angle.max() <= problem.axis_tol_deg + 1e-6
    ends = [nodes.index(k) for k in sorted(segment_exit_nodes(problem.phases)
                                           | segment_entry_nodes(problem.phases))]
    speed = np.einsum("mi,mi->m", v[ends], T[ends])
    np.testing.assert_allclose(speed, problem.speed, rtol=1e-6)


def test_excess_between_the_checked_points_is_a_discretisation_effect(line: PaintResult,
                                                                      robot) -> None:
    """The constraints hold at the nodes and interval midpoints; between them (dense 1 ms FK)
    the gun axis may pass the 1° tolerance a little. Halving the step must shrink that excess
    like h² (measured ratio ≈ 4.8), so it is discretisation, not a formulation error."""
    fine = solve_paint("line", robot, PaintConfig(phases=PhaseOptions(step_s=0.05)))
    tol = line.problem.axis_tol_deg
    coarse_excess = line.measures["max_orientation_error_deg"] - tol
    fine_excess = fine.measures["max_orientation_error_deg"] - tol
    assert 0.0 <= fine_excess < coarse_excess / 3
    assert fine.measures["max_path_error_m"] <= line.measures["max_path_error_m"]
    assert fine.measures["max_path_error_m"] < 2 * fine.problem.position_tol_m
    assert fine.measures["speed_error_rel"] < 0.01


def test_reconstruction_is_exact_at_the_nodes(line: PaintResult) -> None:
    """The first-order hold of the jerk makes the joint motion a cubic per interval: the
    reconstruction from node k reaches node k + 1 (the shooting defects are closed)."""
    x, w = line.solution.x, line.solution.w
    tn = node_times(line.problem, x)
    q, qd, qdd = cubic_motion(tn, x, w, tn[1:] - 1e-12)
    np.testing.assert_allclose(q, x[1:, 0:6], atol=1e-7)
    np.testing.assert_allclose(qd, x[1:, QD:QD + 6], atol=1e-6)
    np.testing.assert_allclose(qdd, x[1:, QDD:QDD + 6], atol=1e-5)


def test_imposing_the_roll_or_fixing_the_ramp_up_never_costs_less(line: PaintResult,
                                                                  robot) -> None:
    """Both shrink the feasible set around the same warm start; a lower optimum would be a
    bug (or a better local optimum the baseline missed, which the study would have to say)."""
    base = line.solution.objective
    rolled = solve_paint("line", robot, PaintConfig(phases=COARSE, roll="path"))
    fixed = solve_paint("line", robot, PaintConfig(
        phases=PhaseOptions(step_s=0.1, ramp_up_s=0.3)))
    assert rolled.solution.objective >= base * (1 - 1e-6)
    assert fixed.solution.objective >= base * (1 - 1e-6)
    assert fixed.ramp_up_s == pytest.approx(0.3, rel=1e-9)
    # the imposed roll holds by the robot's FK: at the painting nodes the gun's x axis has
    # at most sin(1°) along the path frame's b = n × t (the free roll's does not need to)
    x = rolled.solution.x
    nodes = sorted(painting_nodes(rolled.problem.phases) - {0})
    T = robot.fk_nozzle(x[nodes, 0:6])
    fr = rolled.problem.path.frame(rolled.problem.path.s_of_u(x[nodes, U]))
    b = np.cross(fr.n, fr.t)
    sin_roll = np.einsum("mi,mi->m", T[:, :3, 0], b)
    assert np.abs(sin_roll).max() <= math.sin(math.radians(rolled.problem.roll_tol_deg)) + 1e-9


def test_fatrop_is_refused_with_a_reason(robot) -> None:
    """fatrop stalls on this NLP (measured); asking for it is a clear error, not a hang."""
    with pytest.raises(InputError, match=r"fatrop .*stalls on the painting NLP.*; use ipopt, "
                                         r"or entry .speed.$"):
        solve_paint("line", robot, PaintConfig(phases=COARSE), solver="fatrop")


def test_on_path_ocp_never_costs_more_than_the_feasible_reference_spline(robot) -> None:
    """Without a ramp-up the clamped cubic spline of the reference through the nodes is a
    feasible point of the NLP imposed at the nodes (on the path at every node, at speed at the
    ends); the optimum can only cost less. Checked with the transcription's own evaluation."""
    from spraybench.ocp.nlp.transcription import TranscriptionOptions
    from spraybench.ocp.paint.guess import clamped_spline_guess, reference_windows
    from spraybench.ocp.paint.solve import build_paint_nlp

    cfg = PaintConfig(phases=COARSE, from_rest=False,
                      transcription=TranscriptionOptions(path_inside=False))
    problem, ref = paint_problem("line", robot, cfg)
    spline = clamped_spline_guess(problem, ref, reference_windows(problem.path, ref,
                                                                  problem.speed))
    nlp = build_paint_nlp(problem, spline, cfg.transcription)
    cost_spline, g = nlp.evaluate(spline)
    worst, _ = nlp.violations(g)
    assert worst.relative < 1e-3, worst  # feasible, up to round-off in the row scales
    res = solve_paint("line", robot, cfg, nlp=nlp, guess=spline)
    assert res.solution.success
    assert res.solution.objective <= cost_spline * (1 + 1e-9)


def test_a_failed_solve_names_the_constraint_node_and_time(robot) -> None:
    cfg = PaintConfig(phases=COARSE, solver_options=SolverOptions(max_iter=3))
    with pytest.raises(SolveFailed) as err:
        solve_paint("line", robot, cfg)
    msg = str(err.value)
    assert "Maximum_Iterations_Exceeded" in msg
    assert re.search(r"largest violation: .+ at node \d+ \(t = [\d.e+-]+ s", msg), msg
    assert err.value.result is not None


# ---------------------------------------------------------------------- CLI
def run_cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = int(exc.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run_cli(capsys, ["ocp", "paint", "line", "--step", "0.1", "--json"])
    assert rc == 0
    data = json.loads(out)
    for key in ("status", "energy_J", "max_path_error_m", "speed_error_rel",
                "max_orientation_error_deg", "iterations", "wall_s"):
        assert key in data, key
    assert data["status"] == "success"
    assert data["max_path_error_m"] < 5e-5
    cl = data["closed_loop"]
    assert cl["speed_error_rel"] == pytest.approx(1.0, abs=1e-6)  # from rest: 100 %
    assert max(cl["peak_torque_Nm"]) > max(data["peak_torque_Nm"])


@pytest.mark.parametrize(("argv", "match"), [
    (["ocp", "paint", "nonsense"], "invalid choice"),
    (["ocp", "paint", "line", "--ramp-up", "-1"], "--ramp-up must be 'free' or a duration"),
    (["ocp", "paint", "line", "--axis-tol", "95"], r"--axis-tol must be in \(0, 90\)"),
    (["ocp", "paint", "line", "--speed", "0"], "--speed"),
    (["ocp", "paint", "line", "--torque-limits", "1"], "holding the arm at rest"),
    (["ocp", "paint", "line", "--solver", "fatrop"], "stalls on the painting NLP"),
])
def test_cli_bad_input_gets_one_line(capsys: pytest.CaptureFixture[str], argv: list[str],
                                     match: str) -> None:
    rc, _out, err = run_cli(capsys, argv)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert re.search(match, lines[0]), lines[0]


def test_painting_energy_of_a_raster_leaves_out_the_turnarounds(robot) -> None:
    """Over the three passes of the plate the effort is the whole effort minus the time
    between the windows, never more (a trapezoid across the gaps would count them)."""
    from spraybench.ocp.paint.compare import motion_energies, reference_motion

    problem, ref = paint_problem("teach-plate", robot)
    motion = reference_motion(problem, ref)
    whole, painting = motion_energies(problem, motion)
    assert len(motion.windows) == 3
    on = motion.painting()
    tau2 = np.sum(motion.tau ** 2, axis=1)
    inside = [(motion.t >= w.t0 - 1e-12) & (motion.t <= w.t1 + 1e-12) for w in motion.windows]
    per_window = sum(np.trapezoid(tau2[m], motion.t[m]) for m in inside)
    assert on.sum() < on.size
    assert painting["effort_N2m2s"] < whole["effort_N2m2s"]
    assert painting["effort_N2m2s"] == pytest.approx(per_window, rel=1e-12)
