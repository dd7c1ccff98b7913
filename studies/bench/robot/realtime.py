"""Benchmark rows of the exported C controller and of dynamics called from C (group ``realtime``).

- The tick time of ``sb_controller`` and ``sb_controller_updating`` (:mod:`ocp.control.export`,
  built with the Makefile's ``-O2``) in the C timing harness, along the closed loop of the seed
  robot's 10 s reaching motion at 1 kHz: median, p99 and max against the 1 ms budget of a
  1 kHz loop, and the same law called from Python as a CasADi function.
- RNEA, mass matrix and forward dynamics per state: the CasADi-generated C of the export
  against Pinocchio called from C++ (:mod:`studies.bench.robot.pinocchio_cpp`, both ``-O3
  -march=native``) and Pinocchio's Python loop. If the C++ harness cannot be built, a row says
  why and the Python comparison stays.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path
from statistics import median
from typing import Any

import numpy as np

from spraybench.models.evaluation.codegen import CodegenError
from spraybench.models.robot.model import Robot
from spraybench.studies.bench.timing import BenchRow, interleaved

#: The period of a 1 kHz control loop [us].
TICK_BUDGET_US = 1000.0
GROUP = "realtime"


def loop_states(robot: Robot, duration_s: float) -> np.ndarray:
    """The ticks of the simulated closed loop: rows (q, qd, q_ref, qd_ref, qdd_ref) at 1 kHz."""
    from spraybench.ocp.control.simulate import SimConfig, simulate
    from spraybench.studies.bench.robot.dynamics import _reaching_motion

    res = simulate(robot, _reaching_motion(duration_s), SimConfig())
    n = len(res.tau)
    ref = res.reference
    return np.hstack([res.q[:n], res.qd[:n], ref.q[:n], ref.qd[:n], ref.qdd[:n]])


def _python_tick(robot: Robot, states: np.ndarray, rounds: int) -> float:
    """Median time [us] of one call of the law's CasADi function from Python (VM)."""
    from spraybench.ocp.control.export.functions import controller_functions
    from spraybench.ocp.control.simulate import SimConfig
    from spraybench.ocp.control.strata import Strata

    torque = controller_functions(robot, Strata(()))["torque"]
    s = states[len(states) // 2]
    args = (s[:6], s[6:12], s[12:18], s[18:24], s[24:30], SimConfig().horizon_s)  # its default T
    return interleaved({"vm": lambda: torque(*args)}, rounds=rounds)["vm"] * 1e6


def tick_rows(directory: Path, states: np.ndarray, rounds: int,
              python_us: float | None = None) -> list[BenchRow]:
    """The controller's tick time, plain and updating, in interleaved rounds of the harness."""
    from spraybench.ocp.control.export.native import run_bench

    n = len(states)
    runs: dict[str, list[dict[str, Any]]] = {"controller": [], "updating": []}
    for _ in range(rounds):
        for mode, out in runs.items():
            out.append(run_bench(directory, mode, n, states))
    stats = {mode: {"median": median(r["median_us"] for r in out),
                    "p99": median(r["p99_us"] for r in out),
                    "max": max(r["max_us"] for r in out),
                    "updates": out[0]["updates"],
                    "clock": median(r["clock_overhead_us"] for r in out)}
             for mode, out in runs.items()}
    plain, upd = stats["controller"], stats["updating"]
    case = "controller tick, 1 kHz loop (budget 1000 us)"
    rows = []
    for stat in ("median", "p99", "max"):
        share = plain[stat] / TICK_BUDGET_US * 100
        saved = plain[stat] - upd[stat]
        if stat == "max":  # one preempted tick: the scheduler's figure, not the controller's
            notes = [f"{share:.3g} % of the budget; the worst of {n * rounds} ticks on a "
                     "shared machine without a real-time kernel (preemption)"] * 2
        else:
            notes = [f"{share:.3g} % of the budget; {n} ticks x {rounds} runs; timer cost "
                     f"{plain['clock']:.3f} us included",
                     f"{upd['updates']} model updates in {n} ticks; saves {saved:.3g} us = "
                     f"{saved / TICK_BUDGET_US * 100:.2g} % of the budget"]
        rows.append(BenchRow(GROUP, f"{case}: {stat}", "sb_controller (C -O2)", plain[stat],
                             "us", None, notes[0]))
        rows.append(BenchRow(GROUP, f"{case}: {stat}", "sb_controller_updating (C -O2)",
                             upd[stat], "us", upd[stat] / plain[stat], notes[1]))
    if python_us is not None:
        rows.append(BenchRow(GROUP, f"{case}: median", "CasADi Function from Python (VM)",
                             python_us, "us", python_us / plain["median"],
                             "the same law, one Python call per tick"))
    return rows


def _python_pinocchio(robot: Robot, m: int) -> dict[str, float]:
    """Pinocchio from Python, one call per state, on the model of the robot's URDF [us]."""
    import pinocchio as pin

    model = pin.buildModelFromXML(robot.to_urdf())
    data = model.createData()
    rng = np.random.default_rng(0)
    q, qd, x = (list(rng.uniform(lo, hi, (m, 6))) for lo, hi in ((-3, 3), (-2, 2), (-5, 5)))
    out = {}
    chunk = 50  # timed in chunks, the median rejects the ones the scheduler preempted
    for key, call in (("rnea_us", lambda a, b, c: pin.rnea(model, data, a, b, c)),
                      ("mass_matrix_us", lambda a, b, c: pin.crba(model, data, a)),
                      ("forward_dynamics_us", lambda a, b, c: pin.aba(model, data, a, b, c))):
        times = []
        for c0 in range(0, m - chunk + 1, chunk):
            t0 = time.perf_counter()
            for i in range(c0, c0 + chunk):
                call(q[i], qd[i], x[i])
            times.append((time.perf_counter() - t0) / chunk * 1e6)
        out[key] = median(times)
    return out


def _harness_check(robot: Robot, result: dict[str, Any]) -> float:
    """Largest difference of the C++ harness's first-state results from Python Pinocchio."""
    import pinocchio as pin

    model = pin.buildModelFromXML(robot.to_urdf())
    data = model.createData()
    q, qd, x = (np.array(result[k]) for k in ("q0", "qd0", "x0"))
    M = pin.crba(model, data, q)
    ref = {"rnea0": pin.rnea(model, data, q, qd, x), "mass_matrix0": M.T.ravel(),
           "forward_dynamics0": pin.aba(model, data, q, qd, x)}
    return max(float(np.max(np.abs(np.array(result[k]) - v))) for k, v in ref.items())


def dynamics_rows(robot: Robot, directory: Path, rounds: int, n_states: int
                  ) -> list[BenchRow]:
    """RNEA, mass matrix and forward dynamics per state: generated C, Pinocchio C++, Python."""
    from spraybench.ocp.control.export.native import make, run_bench
    from spraybench.studies.bench.robot.pinocchio_cpp import OPT_FLAGS, run_harness

    make(directory, f"OPT={' '.join(OPT_FLAGS)}", "sb_bench")
    impls: dict[str, list[dict[str, Any]]] = {"CasADi generated C (export)": [],
                                              "Pinocchio C++ (pin wheel)": [],
                                              "Pinocchio Python loop": []}
    cpp_error = None
    check = None
    for _ in range(rounds):
        impls["CasADi generated C (export)"].append(run_bench(directory, "dynamics", n_states))
        if cpp_error is None:
            try:
                res = run_harness(robot, n_states)
                impls["Pinocchio C++ (pin wheel)"].append(res)
                check = _harness_check(robot, res) if check is None else check
            except (CodegenError, ImportError) as err:
                cpp_error = str(err)
        impls["Pinocchio Python loop"].append(_python_pinocchio(robot, 1000))
    impls = {k: v for k, v in impls.items() if v}
    reference = next(iter(k for k in impls if "C++" in k), "Pinocchio Python loop")
    notes = {"CasADi generated C (export)": f"{n_states} random states, from C, with the tool "
                                            f"thrust, {' '.join(OPT_FLAGS)}",
             "Pinocchio C++ (pin wheel)": f"{n_states} random states, model built in code from "
                                          f"the URDF, {' '.join(OPT_FLAGS)}; agrees with "
                                          f"Python Pinocchio to {check or 0:.1e}",
             "Pinocchio Python loop": "1000 random states, one Python call each"}
    method = "median over chunks of 100 (Python: 50) states, rounds interleaved"
    rows = []
    for case, key in (("RNEA", "rnea_us"), ("mass matrix", "mass_matrix_us"),
                      ("forward dynamics", "forward_dynamics_us")):
        per = {k: median(r[key] for r in v) for k, v in impls.items()}
        for impl, us in per.items():
            rows.append(BenchRow(GROUP, f"{case} per state, called from C/C++", impl, us,
                                 "us/state", None if impl == reference else us / per[reference],
                                 f"{notes[impl]}; {method}"))
    if cpp_error is not None:
        rows.append(BenchRow(GROUP, "Pinocchio from C++", "not built", float("nan"), "",
                             None, f"the Python comparison stays: {cpp_error}"))
    return rows


def bench_realtime(quick: bool = False) -> list[BenchRow]:
    """The exported controller's tick time and the per-state dynamics from C (see module)."""
    from spraybench.models import load_robot
    from spraybench.ocp.control.export.library import write_library
    from spraybench.ocp.control.export.native import make

    robot = load_robot()
    rounds = 3 if quick else 7
    states = loop_states(robot, 2.0 if quick else 10.0)
    with tempfile.TemporaryDirectory(prefix="spraybench-export-") as tmp:
        ticks_dir, dyn_dir = Path(tmp, "o2"), Path(tmp, "native")
        try:
            write_library(robot, ticks_dir)
            shutil.copytree(ticks_dir, dyn_dir)
            make(ticks_dir)
        except CodegenError as err:
            return [BenchRow(GROUP, "exported controller", "not built", float("nan"), "",
                             None, str(err))]
        rows = tick_rows(ticks_dir, states, rounds, _python_tick(robot, states, rounds))
        rows += dynamics_rows(robot, dyn_dir, 3 if quick else 5, 5000 if quick else 20000)
    return rows
