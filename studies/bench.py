"""Benchmarks: measured side by side in one run, reported as ratios.

``spraybench bench`` (``make bench``) runs every benchmark group and writes
``reports/performance.md`` and ``reports/performance.csv``. These two files are the only
machine-dependent outputs of the project: they vary from run to run.

Timing method: the implementations of one comparison are run in interleaved rounds (A, B, A,
B, …) so that a noisy neighbour slows both alike; each figure is the median over rounds.
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from statistics import median

import numpy as np

from studies.io import atomic_write_text, csv_text, format_number


@dataclass
class BenchRow:
    """One measured line of the benchmark table.

    Attributes:
        group: the comparison this row belongs to (rows of a group are compared).
        case: what is measured.
        implementation: who does it.
        value: the measurement.
        unit: its unit (``us/state``, ``s``, ``x real time``, ``iterations``…).
        ratio: value relative to the group's reference row (``None`` for the reference).
        note: anything a reader needs to interpret the row.
    """

    group: str
    case: str
    implementation: str
    value: float
    unit: str
    ratio: float | None = None
    note: str = ""


def interleaved(funcs: dict[str, Callable[[], object]], *, rounds: int = 7,
                min_time: float = 0.05) -> dict[str, float]:
    """Median wall time [s] of one call of each function, measured in interleaved rounds.

    Each round calls every function repeatedly for at least ``min_time`` seconds (the repeat
    count is fixed after a warm-up), in the same order.
    """
    reps = {}
    for name, f in funcs.items():
        f()
        t0 = time.perf_counter()
        f()
        dt = max(time.perf_counter() - t0, 1e-7)
        reps[name] = max(1, int(min_time / dt))
    samples: dict[str, list[float]] = {name: [] for name in funcs}
    for _ in range(rounds):
        for name, f in funcs.items():
            n = reps[name]
            t0 = time.perf_counter()
            for _ in range(n):
                f()
            samples[name].append((time.perf_counter() - t0) / n)
    return {name: median(v) for name, v in samples.items()}


def _bound(f: Callable[..., object], args: tuple[object, ...]) -> Callable[[], object]:
    return lambda: f(*args)


def bench_dynamics(n_states: int = 2000, quick: bool = False) -> list[BenchRow]:
    """Batched RNEA, mass matrix and forward dynamics against Pinocchio, per state."""
    from models import load_robot
    from models.codegen import compiler

    robot = load_robot()
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (n_states, 6))
    qd = rng.uniform(-2, 2, (n_states, 6))
    qdd = rng.uniform(-5, 5, (n_states, 6))
    tau = robot.rnea(q, qd, qdd)
    compiled = None
    if compiler() is not None:
        from models.robot import Robot

        compiled = Robot(robot.params, codegen=True)
    try:
        import pinocchio as pin

        from studies.pin_reference import build_pinocchio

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
        funcs["casadi VM, batched map"] = _bound(getattr(robot, name), args)
        if compiled is not None:
            funcs["generated C -O3, batched map"] = _bound(getattr(compiled, name), args)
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
    return rows


def _reaching_motion(duration: float):  # type: ignore[no-untyped-def]
    from models.trajectory import PolynomialTrajectory

    c = np.zeros((4, 6))
    c[0] = [0.3, 0.8, -1.2, 0.4, 1.0, 0.2]
    c[1] = [0.2, -0.1, 0.15, 0.3, -0.2, 0.25]
    c[2] = [-0.02, 0.01, 0.004, -0.02, 0.02, 0.01]
    c[3] = [0.0005, -0.0005, 0.0002, 0.0005, -0.001, 0.0005]
    return PolynomialTrajectory("reaching", c, duration)


def bench_simulation(quick: bool = False) -> list[BenchRow]:
    """Closed loop: 10 s of the seed robot at 1 kHz with RK4, and the updating policies."""
    from models import load_robot
    from ocp.simulate import SimConfig, Simulator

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


def bench_ocp(quick: bool = False) -> list[BenchRow]:
    """The optimal-control rows (:mod:`studies.ocp_bench`)."""
    from studies.ocp_bench import bench_ocp as rows

    return rows(quick=quick)


#: Benchmark groups, run in this order.
GROUPS: dict[str, Callable[..., list[BenchRow]]] = {
    "dynamics": bench_dynamics,
    "simulation": bench_simulation,
    "ocp": bench_ocp,
}


def machine_line() -> str:
    """CPU model, core count, Python and CasADi versions."""
    import casadi

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"CasADi {casadi.__version__}")


def render(rows: list[BenchRow]) -> tuple[str, str]:
    """The Markdown and CSV texts of the benchmark table."""
    header = ["group", "case", "implementation", "value", "unit", "ratio", "note"]
    csv_rows = [[r.group, r.case, r.implementation, r.value, r.unit,
                 "" if r.ratio is None else r.ratio, r.note] for r in rows]
    md = ["# Performance", "",
          "**These numbers vary from run to run**: they are wall-clock timings on a shared, "
          "noisy machine. Every comparison was measured side by side in one run (interleaved "
          "rounds, median), so read the *ratios*, not the absolute values. "
          "`ratio` is value / reference row of the same case (Pinocchio for dynamics); "
          "below 1 means faster than the reference.", "",
          f"Machine: {machine_line()}.", "",
          "| group | case | implementation | value | unit | ratio | note |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r.group} | {r.case} | {r.implementation} | {format_number(r.value, 4)} | "
                  f"{r.unit} | {'' if r.ratio is None else format_number(r.ratio, 3)} | "
                  f"{r.note} |")
    md += ["", "CSV: [performance.csv](performance.csv)", ""]
    return "\n".join(md), csv_text(header, csv_rows)


def run_benchmarks(out_dir: str | Path = "reports", *, quick: bool = False,
                   groups: list[str] | None = None) -> list[BenchRow]:
    """Run the benchmark groups and write ``performance.md`` and ``performance.csv``."""
    from studies.progress import progress

    names = groups or list(GROUPS)
    rows: list[BenchRow] = []
    for name in progress(names, desc="bench"):
        rows += GROUPS[name](quick=quick)
    md, csv = render(rows)
    out = Path(out_dir)
    atomic_write_text(out / "performance.md", md)
    atomic_write_text(out / "performance.csv", csv)
    return rows
