"""The real-time benchmark (studies/bench/robot/realtime.py) and the C++ harness's model."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from spraybench.models.evaluation.codegen import CodegenError
from spraybench.models.robot.model import Robot
from spraybench.studies.bench.robot import realtime
from tests.tolerances import DYN_ATOL

needs_cc = pytest.mark.skipif(shutil.which("gcc") is None or shutil.which("make") is None,
                              reason="building the exported library needs gcc and make")


def _model_from_description(pin, text: str):
    """The harness's model-building steps, done with Pinocchio's Python binding."""
    model = pin.Model()
    joints = {"RX": pin.JointModelRX, "RY": pin.JointModelRY, "RZ": pin.JointModelRZ}
    for line in text.splitlines():
        kind, *rest = line.split()
        if kind == "gravity":
            model.gravity.linear = np.array([float(v) for v in rest])
            continue
        jtype, parent, *nums = rest
        v = np.array([float(x) for x in nums])
        X = pin.SE3(v[:9].reshape(3, 3), v[9:12])
        jid = model.addJoint(int(parent), joints[jtype](), X, f"j{model.njoints}")
        Ixx, Ixy, Iyy, Ixz, Iyz, Izz = v[16:22]
        I3 = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
        model.appendBodyToJoint(jid, pin.Inertia(v[12], v[13:16], I3), pin.SE3.Identity())
    return model


def test_harness_model_description_reproduces_our_dynamics(pin, any_robot: Robot, rng) -> None:
    """The description the C++ harness reads gives our N–E dynamics (no tool force)."""
    from spraybench.studies.bench.robot.pinocchio_cpp import model_description

    model = _model_from_description(pin, model_description(any_robot))
    data = model.createData()
    q, qd, qdd = (rng.uniform(-2, 2, 6) for _ in range(3))
    tau = pin.rnea(model, data, q, qd, qdd)
    np.testing.assert_allclose(tau, any_robot.rnea(q, qd, qdd, np.zeros(3)), atol=DYN_ATOL)
    assert model.nv == 6


@pytest.fixture(scope="module")
def seed_export(tmp_path_factory, seed_robot):
    from spraybench.ocp.control.export.library import write_library
    from spraybench.ocp.control.export.native import make

    lib = write_library(seed_robot, tmp_path_factory.mktemp("rt"))
    make(lib.directory)
    return lib.directory


@needs_cc
def test_tick_rows_from_the_harness(seed_robot, seed_export) -> None:
    states = realtime.loop_states(seed_robot, 0.5)
    assert states.shape == (500, 30)
    rows = realtime.tick_rows(seed_export, states, rounds=1, python_us=10.0)
    names = {(r.case.rsplit(": ", 1)[1], r.implementation) for r in rows}
    assert ("p99", "sb_controller (C -O2)") in names
    assert ("max", "sb_controller_updating (C -O2)") in names
    plain = {r.case.rsplit(": ", 1)[1]: r.value for r in rows
             if r.implementation == "sb_controller (C -O2)"}
    assert 0 < plain["median"] <= plain["p99"] <= plain["max"]
    assert all(r.ratio is None for r in rows if r.implementation == "sb_controller (C -O2)")


@needs_cc
def test_a_failed_cpp_build_keeps_the_python_comparison(seed_robot, seed_export, pin,
                                                        monkeypatch) -> None:
    from spraybench.studies.bench.robot import pinocchio_cpp

    def fail(*_a, **_k):
        raise CodegenError("no C++ compiler (g++) on PATH")

    monkeypatch.setattr(pinocchio_cpp, "run_harness", fail)
    rows = realtime.dynamics_rows(seed_robot, seed_export, rounds=1, n_states=200)
    impls = {r.implementation for r in rows}
    assert "Pinocchio C++ (pin wheel)" not in impls
    assert {"CasADi generated C (export)", "Pinocchio Python loop", "not built"} <= impls
    (missing,) = [r for r in rows if r.implementation == "not built"]
    assert "g++" in missing.note and math.isnan(missing.value)
    python = [r for r in rows if r.implementation == "Pinocchio Python loop"]
    assert all(r.ratio is None for r in python)  # the reference when C++ is missing
