"""Benchmark rows of the robot model and the closed loop (groups ``dynamics``, ``simulation``).

Batched RNEA, mass matrix and forward dynamics against Pinocchio per state, the cost of the
API's input checks on a batched call, and the closed-loop simulator's real-time factor.
"""

from __future__ import annotations

from collections.abc import Callable
from statistics import median

import numpy as np

from spraybench.studies.bench.timing import BenchRow, bound, interleaved


def bench_dynamics(n_states: int = 2000, quick: bool = False) -> list[BenchRow]:
    """Batched RNEA, mass matrix and forward dynamics against Pinocchio, per state."""
    from spraybench.models import load_robot
    from spraybench.models.evaluation.codegen import compiler

    robot = load_robot()
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (n_states, 6))
    qd = rng.uniform(-2, 2, (n_states, 6))
    qdd = rng.uniform(-5, 5, (n_states, 6))
    tau = robot.rnea(q, qd, qdd)
    compiled = None
    if compiler() is not None:
        from spraybench.models.robot.model import Robot

        compiled = Robot(robot.params, codegen=True)
    try:
        import pinocchio as pin

        from spraybench.studies.robot.pin_reference import build_pinocchio

        model, data, _ = build_pinocchio(robot.params)
    except ImportError:
        pin = None  # type: ignore[assignment]
    rounds = 3 if quick else 7
    rows: list[BenchRow] = []
    cases: list[tuple[str, dict[str, Callable[[], object]]]] = []
    m = 200  # Pinocchio is called per state in a Python loop over this many states
    qs, qds, qdds, taus = (list(a[:m]) for a in (q, qd, qdd, tau))
    for case, name, args, pin_fn in (
        ("RNEA", "rnea", (q, qd, qdd), "rnea"),
        ("mass matrix", "mass_matrix", (q,), "crba"),
        ("forward dynamics", "forward_dynamics", (q, qd, tau), "aba"),
    ):
        funcs: dict[str, Callable[[], object]] = {}
        if pin is not None:
            if pin_fn == "rnea":
                funcs["pinocchio per call"] = lambda: [
                    pin.rnea(model, data, a, b, c) for a, b, c in zip(qs, qds, qdds, strict=True)]
            elif pin_fn == "crba":
                funcs["pinocchio per call"] = lambda: [pin.crba(model, data, a) for a in qs]
            else:
                funcs["pinocchio per call"] = lambda: [
                    pin.aba(model, data, a, b, c) for a, b, c in zip(qs, qds, taus, strict=True)]
        funcs["casadi VM, batched map"] = bound(getattr(robot, name), args)
        if compiled is not None:
            funcs["generated C -O3, batched map"] = bound(getattr(compiled, name), args)
        cases.append((case, funcs))
    for case, funcs in cases:
        times = interleaved(funcs, rounds=rounds)
        per_state = {k: v / (m if k.startswith("pinocchio") else n_states) * 1e6
                     for k, v in times.items()}
        ref = per_state.get("pinocchio per call")
        for impl, us in per_state.items():
            rows.append(BenchRow(
                group="dynamics", case=case, implementation=impl, value=us, unit="us/state",
                ratio=None if ref is None or impl.startswith("pinocchio") else us / ref,
                note=(f"Python loop over {m} states" if impl.startswith("pinocchio")
                      else f"one call on {n_states} states"),
            ))
    return rows + _input_check_rows(robot, (q, qd, qdd), rounds)


def _input_check_rows(robot, states: tuple[np.ndarray, ...],  # type: ignore[no-untyped-def]
                      rounds: int) -> list[BenchRow]:
    """The input checks of ``Robot.rnea`` against the unchecked batched map they guard."""
    from spraybench.models.validate import batch_size, vector_batch

    f_tool = np.array([0.0, 0.0, -robot.params.tool.thrust])
    args = (*states, f_tool)
    names = ("q", "qd", "qdd", "f_tool")
    raw = robot.batch("rnea")

    def checks_alone() -> object:
        arrs = {k: vector_batch(a, f"Robot.rnea: {k}", a.shape[-1])
                for k, a in zip(names, args, strict=True)}
        return batch_size(arrs, "Robot.rnea")

    n = states[0].shape[0]
    times = interleaved({"unchecked batched map": bound(raw, args),
                         "Robot.rnea, checked": bound(robot.rnea, args),
                         "the checks alone": checks_alone}, rounds=rounds)
    ref = times["unchecked batched map"]
    notes = {"unchecked batched map": f"BatchEvaluator, casadi VM, one call on {n} states",
             "Robot.rnea, checked": "shapes, finite values and batch sizes, then the same map",
             "the checks alone": f"{times['the checks alone'] * 1e6:.1f} us per call of {n} "
                                 "states"}
    return [BenchRow(group="dynamics", case="RNEA input checks", implementation=k,
                     value=v / n * 1e6, unit="us/state",
                     ratio=None if k == "unchecked batched map" else v / ref, note=notes[k])
            for k, v in times.items()]


def _reaching_motion(duration: float):  # type: ignore[no-untyped-def]
    from spraybench.models.trajectory import PolynomialTrajectory

    c = np.zeros((4, 6))
    c[0] = [0.3, 0.8, -1.2, 0.4, 1.0, 0.2]
    c[1] = [0.2, -0.1, 0.15, 0.3, -0.2, 0.25]
    c[2] = [-0.02, 0.01, 0.004, -0.02, 0.02, 0.01]
    c[3] = [0.0005, -0.0005, 0.0002, 0.0005, -0.001, 0.0005]
    return PolynomialTrajectory("reaching", c, duration)


def bench_simulation(quick: bool = False) -> list[BenchRow]:
    """Closed loop: 10 s of the seed robot at 1 kHz with RK4, and the updating policies."""
    from spraybench.models import load_robot
    from spraybench.ocp.control.simulate import SimConfig, Simulator

    robot = load_robot()
    traj = _reaching_motion(10.0)
    sims = {
        "every-step, generated C": Simulator(robot, SimConfig(horizon_s=0.05)),
        "every-step, CasADi VM": Simulator(robot, SimConfig(horizon_s=0.05, codegen=False)),
        "strata, generated C": Simulator(robot, SimConfig(horizon_s=0.05, policy="strata")),
        "period 0.1 s, generated C": Simulator(robot, SimConfig(horizon_s=0.05, policy="period",
                                                               period_s=0.1)),
    }
    runs = {k: s.run(traj) for k, s in sims.items()}
    # interleaved rounds; the figure is the closed loop's own wall time (SimResult.wall_s),
    # which excludes sampling the reference and post-processing
    walls: dict[str, list[float]] = {k: [] for k in sims}
    for _ in range(3 if quick else 7):
        for k, s in sims.items():
            walls[k].append(s.run(traj).wall_s)
    times = {k: median(v) for k, v in walls.items()}
    ref = times["every-step, generated C"]
    rows = []
    for k, wall in times.items():
        m = runs[k].metrics()
        rows.append(BenchRow(
            group="simulation", case="10 s at 1 kHz, RK4, seed robot", implementation=k,
            value=wall, unit="s wall", ratio=None if k.startswith("every-step, generated")
            else wall / ref,
            note=f"real-time factor {10.0 / wall:.0f}x; {m['model_updates']} model updates; "
                 f"max |e| {m['max_position_error_rad']:.2e} rad"))
    return rows
