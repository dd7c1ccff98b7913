"""fatrop on the painting NLP: why it stalls with ``entry="state"`` (a minimal reproducer, run in
a subprocess with a timeout because fatrop does not return) and that it solves the ``"speed"``
entry to IPOPT's optimum.

The reproducer is the painting NLP of the line reduced to what still hangs: a fixed ramp-up
(no duration state), two ramp intervals, N = 12, no interior rows, and of all path rows only
the two segment-entry families (spot velocity and acceleration, six state-only equalities at
node 2). Each family alone returns; IPOPT solves both together.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest

#: The families of the reproducer.
ENTRY_ROWS = ("segment entry velocity", "segment entry acceleration")
#: Seconds a fatrop solve of the reproducer may take before it counts as not returning
#: (each family alone returns in about 1 s of CPU; IPOPT takes 30 iterations).
HANG_S = 60.0


def _reproducer(solver: str, families: tuple[str, ...]) -> dict[str, object]:
    """Solve the reduced painting NLP of the line with ``solver``, keeping ``families``."""
    from spraybench.models.robot.model import load_robot
    from spraybench.ocp.nlp.scaling import Scaling
    from spraybench.ocp.nlp.solvers import SolverOptions, solve
    from spraybench.ocp.nlp.transcription import TranscriptionOptions, transcribe
    from spraybench.ocp.paint.guess import reference_guess, reference_windows
    from spraybench.ocp.paint.model import build_paint_model
    from spraybench.ocp.paint.phases import PhaseOptions
    from spraybench.ocp.paint.scenario import PaintConfig, paint_problem

    cfg = PaintConfig(phases=PhaseOptions(ramp_up_s=0.3, step_s=0.25, ramp_intervals=2),
                      transcription=TranscriptionOptions(hessian="casadi"))
    problem, ref = paint_problem("line", load_robot(), cfg)
    guess = reference_guess(problem, ref, reference_windows(problem.path, ref, problem.speed))
    model, _ = build_paint_model(problem)
    model = dataclasses.replace(model, path=tuple(p for p in model.path
                                                  if p.name in families))
    scaling = Scaling.from_guess(model, guess.check(model), 1.0)
    cost, _ = transcribe(model, cfg.transcription, scaling).evaluate(guess)
    nlp = transcribe(model, cfg.transcription, dataclasses.replace(scaling, cost=float(cost)))
    sol = solve(nlp, guess, solver, SolverOptions(max_iter=100), raise_on_failure=False)
    return {"success": sol.success, "iterations": sol.iterations, "objective": sol.objective,
            "N": problem.intervals, "families": [p.name for p in model.path],
            "structure": sol.stats.get("extras", {}).get("structure")}


def _run(solver: str, families: tuple[str, ...]) -> dict[str, object] | None:
    """The reproducer in a subprocess: its result, or None if it did not return in time."""
    try:
        out = subprocess.run([sys.executable, __file__, solver, *families], check=True,
                             capture_output=True, text=True, timeout=HANG_S)
    except subprocess.TimeoutExpired:
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_fatrop_does_not_return_with_both_entry_families() -> None:
    both = _run("ipopt", ENTRY_ROWS)
    assert both is not None and both["success"], both
    assert both["families"] == list(ENTRY_ROWS) and both["N"] == 12
    for family in ENTRY_ROWS:  # each family alone: fatrop returns (a result, not a hang)
        alone = _run("fatrop", (family,))
        assert alone is not None, f"fatrop did not return with {family} alone"
        assert alone["structure"]["N"] == 12
    assert _run("fatrop", ENTRY_ROWS) is None, "fatrop returned: the stall is gone, " \
        "lift the refusal in ocp/paint/solve.py"


@pytest.mark.slow
def test_fatrop_solves_the_speed_entry_to_ipopts_optimum() -> None:
    """The line with ``entry="speed"`` on the default grid (N = 58): fatrop from mu_init 1e-3
    reaches IPOPT's optimum (measured: to 2e-12; from fatrop's default 0.1 it stops 6e-7
    away, and on the 0.1 s grid it does not converge, docs/ocp.md)."""
    from spraybench.models.robot.model import load_robot
    from spraybench.ocp.nlp.solvers import SolverOptions
    from spraybench.ocp.paint.scenario import PaintConfig
    from spraybench.ocp.paint.solve import solve_paint

    robot = load_robot()
    cfg = PaintConfig(entry="speed", solver_options=SolverOptions(extra={"mu_init": 1e-3}))
    ip = solve_paint("line", robot, cfg)
    fa = solve_paint("line", robot, cfg, solver="fatrop")
    assert fa.solution.success and fa.solution.solver == "fatrop"
    assert fa.solution.stats["extras"]["structure"]["N"] == fa.problem.intervals == 58
    assert fa.solution.objective == pytest.approx(ip.solution.objective, rel=1e-8)
    assert fa.duration_s == pytest.approx(ip.duration_s, abs=1e-6)
    assert fa.measures["max_path_error_m"] < 5e-5


if __name__ == "__main__":
    print(json.dumps(_reproducer(sys.argv[1], tuple(sys.argv[2:]))), flush=True)
