"""Benchmark rows of the URDF robots (group ``urdf``): RNEA per state, side by side.

For each shipped URDF arm (and the seed's own export), in one run: CasADi's VM per call,
CasADi's VM batched (one ``map`` call), the generated C batched, and Pinocchio loading the
same URDF (``pin.buildModelFromUrdf``) in a Python loop. Ratios are against Pinocchio.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spraybench.studies.bench.timing import BenchRow, bound, interleaved

#: The URDF-form robot files the group times.
URDF_ROBOTS = ("ur5", "puma560")
#: States of the Python loops (Pinocchio, CasADi per call).
LOOP_STATES = 200


def _cases(name: str, n_states: int) -> tuple[dict[str, Callable[[], object]], int]:
    from spraybench.models.evaluation.codegen import compiler
    from spraybench.models.robot.model import Robot, load_robot
    from spraybench.models.robot.robot_file import data_file

    robot = load_robot(data_file(f"{name}.toml"))
    rng = np.random.default_rng(0)
    lim = robot.params.limits.clip(-np.pi, np.pi)
    q = rng.uniform(lim[:, 0], lim[:, 1], (n_states, 6))
    qd = rng.uniform(-2, 2, (n_states, 6))
    qdd = rng.uniform(-5, 5, (n_states, 6))
    m = min(LOOP_STATES, n_states)
    qs, qds, qdds = (list(a[:m]) for a in (q, qd, qdd))
    f = robot.function("rnea", compiled=False)
    f_tool = np.zeros(3)
    funcs: dict[str, Callable[[], object]] = {
        "casadi VM, per call": lambda: [f(a, b, c, f_tool) for a, b, c in
                                        zip(qs, qds, qdds, strict=True)],
        "casadi VM, batched map": bound(robot.rnea, (q, qd, qdd)),
    }
    if compiler() is not None:
        compiled = Robot(robot.params, codegen=True)
        funcs["generated C -O3, batched map"] = bound(compiled.rnea, (q, qd, qdd))
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(robot.params.urdf)
        model.gravity.linear = np.array(robot.params.gravity)
        data = model.createData()
        funcs["pinocchio per call"] = lambda: [pin.rnea(model, data, a, b, c)
                                               for a, b, c in zip(qs, qds, qdds, strict=True)]
    except ImportError:
        pass
    return funcs, m


def bench_urdf_robots(n_states: int = 2000, quick: bool = False) -> list[BenchRow]:
    """RNEA per state of each URDF arm: CasADi (VM, batched, compiled) against Pinocchio."""
    rows: list[BenchRow] = []
    for name in URDF_ROBOTS:
        funcs, m = _cases(name, n_states)
        times = interleaved(funcs, rounds=3 if quick else 7)
        loops = ("pinocchio per call", "casadi VM, per call")
        per_state = {k: v / (m if k in loops else n_states) * 1e6 for k, v in times.items()}
        ref = per_state.get("pinocchio per call")
        for impl, us in per_state.items():
            rows.append(BenchRow(
                group="urdf", case=f"RNEA, {name} (URDF)", implementation=impl,
                value=us, unit="us/state",
                ratio=None if ref is None or impl == "pinocchio per call" else us / ref,
                note=(f"Python loop over {m} states" if impl in loops
                      else f"one call on {n_states} states")))
    return rows
