"""The controller exported as C (ocp/control/export): the library against the Python controller."""

from __future__ import annotations

import ctypes
import ctypes.util
import shutil
import subprocess

import numpy as np
import pytest

from spraybench.models.robot.model import Robot
from spraybench.ocp.control.computed_torque import (
    N_ACC,
    N_P,
    N_REF,
    N_X,
    StepOptions,
    build_step,
)
from spraybench.ocp.control.export.library import ExportedLibrary, write_library
from spraybench.ocp.control.export.native import (
    SB_ERR_HORIZON,
    SB_ERR_NONFINITE,
    SB_ERR_RESULT,
    SB_OK,
    NativeController,
    make,
)
from spraybench.ocp.control.law import MinEnergyLaw
from tests.tolerances import EXPORT_LOOP_ATOL, EXPORT_REL

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None or shutil.which("make") is None,
                                reason="building the exported library needs gcc and make")
N_STATES = 10_000


@pytest.fixture(scope="module", params=["seed", "heavy_wrist"])
def exported(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory,
             seed_robot: Robot, heavy_wrist_robot: Robot
             ) -> tuple[Robot, ExportedLibrary, NativeController]:
    """The library of one robot, written and built once per module (in a temporary dir)."""
    robot = seed_robot if request.param == "seed" else heavy_wrist_robot
    lib = write_library(robot, tmp_path_factory.mktemp(f"export-{request.param}"))
    make(lib.directory)
    return robot, lib, NativeController(lib.directory / "libsb_controller.so")


def _python_torques(robot: Robot, acc: np.ndarray, refs: np.ndarray, T: np.ndarray,
                    forced: np.ndarray, strata=None) -> tuple[np.ndarray, ...]:
    """The Python controller (the simulator's step function), one column per state."""
    step = build_step(robot, robot, StepOptions(period_s=1e-3, strata=strata))
    law = MinEnergyLaw(horizon=1.0)  # the simulator's gains: kp = c/T², kd = c/T
    n = acc.shape[0]
    P = np.zeros((n, N_P))
    P[:, :N_REF] = refs
    P[:, 3 * N_REF + 12] = law.kp / T**2
    P[:, 3 * N_REF + 13] = law.kd / T
    P[:, 3 * N_REF + 14] = forced
    out = step.map(n)(acc.T, P.T, np.ones((1, n)))  # theta = 1: the nominal plant
    return tuple(np.asarray(o).T for o in out)


def _random_states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    qd = rng.uniform(-2.0, 2.0, (n, 6))
    refs = np.hstack([q + rng.normal(0.0, 0.1, (n, 6)), rng.uniform(-2.0, 2.0, (n, 6)),
                      rng.uniform(-5.0, 5.0, (n, 6))])
    T = np.exp(rng.uniform(np.log(0.005), np.log(2.0), n))
    return q, qd, refs, T


def _close(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference relative to the state's largest torque (at least 1 N m)."""
    scale = np.maximum(1.0, np.abs(b).max(axis=-1, keepdims=True))
    return float(np.max(np.abs(a - b) / scale))


def test_controller_equals_the_python_controller(exported, rng) -> None:
    robot, _, native = exported
    q, qd, refs, T = _random_states(rng, N_STATES)
    acc = np.zeros((N_STATES, N_ACC))
    acc[:, :6], acc[:, 6:12] = q, qd
    tau_py = _python_torques(robot, acc, refs, T, np.ones(N_STATES))[1]
    tau_c = np.empty((N_STATES, 6))
    for i in range(N_STATES):
        rc, tau_c[i] = native.controller(q[i], qd[i], refs[i, :6], refs[i, 6:12],
                                         refs[i, 12:], T[i])
        assert rc == SB_OK
    assert np.abs(tau_py).max() > 10.0  # the states exercise the dynamics
    assert _close(tau_c, tau_py) <= EXPORT_REL


def _smooth_states(n: int) -> tuple[np.ndarray, ...]:
    """A 1 kHz motion from extended to contracted and back (it crosses strata)."""
    t = np.arange(n) * 1e-3
    w = 2 * np.pi * 0.5
    mid, amp = np.array([0.2, -0.4, 0.6, 0.1, 0.9, 0.0]), np.array([0.3, 0.4, 0.7, 0.3, 0.3, 0.5])
    q_ref = mid + amp * np.sin(w * t)[:, None]
    qd_ref = amp * w * np.cos(w * t)[:, None]
    qdd_ref = -amp * w**2 * np.sin(w * t)[:, None]
    q = q_ref + 1e-3 * np.cos(3 * w * t)[:, None]
    qd = qd_ref - 1e-2 * np.sin(3 * w * t)[:, None]
    return q, qd, np.hstack([q_ref, qd_ref, qdd_ref])


def test_updating_variant_equals_the_python_strata_policy(exported) -> None:
    """Along a motion, tau, the update instants and the held stratum match the Python step."""
    robot, lib, native = exported
    n, T = 2000, 0.05
    q, qd, refs = _smooth_states(n)
    step = build_step(robot, robot, StepOptions(period_s=1e-3, strata=lib.strata))
    law = MinEnergyLaw(horizon=1.0)
    acc = np.zeros(N_ACC)
    acc[N_X + 42] = -1.0  # nothing held
    p = np.zeros(N_P)
    p[3 * N_REF + 12], p[3 * N_REF + 13] = law.kp / T**2, law.kd / T
    state = native.new_state()
    updates = 0
    worst = 0.0
    for k in range(n):
        acc[:6], acc[6:12] = q[k], qd[k]
        p[:N_REF] = refs[k]
        acc_next, tau_py, upd, _ = (np.asarray(v).ravel() for v in step(acc, p, [1.0]))
        rc, tau_c = native.controller_updating(state, q[k], qd[k], refs[k, :6], refs[k, 6:12],
                                               refs[k, 12:], T)
        assert rc == SB_OK
        assert state.updated == int(upd[0]), f"update decision differs at tick {k}"
        assert state.stratum == int(acc_next[N_X + 42])
        worst = max(worst, _close(tau_c[None], tau_py[None]))
        updates += int(upd[0])
        acc[N_X:] = acc_next[N_X:]
    assert state.updates == updates
    assert 1 < updates < n // 10  # the policy updates, but rarely
    assert worst <= EXPORT_REL


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(("where", "value", "code"), [
    (0, NAN, SB_ERR_NONFINITE), (1, INF, SB_ERR_NONFINITE), (2, -INF, SB_ERR_NONFINITE),
    (3, NAN, SB_ERR_NONFINITE), (4, INF, SB_ERR_NONFINITE), ("T", NAN, SB_ERR_NONFINITE),
    ("T", INF, SB_ERR_NONFINITE), ("T", 0.0, SB_ERR_HORIZON), ("T", -0.1, SB_ERR_HORIZON),
    ("T", 1e-200, SB_ERR_RESULT),
])
def test_bad_input_returns_a_code_and_leaves_tau(exported, where, value, code) -> None:
    _, _, native = exported
    args = [np.full(6, 0.3), np.full(6, 0.1), np.full(6, 0.35), np.zeros(6), np.zeros(6)]
    T = 0.05
    if where == "T":
        T = value
    else:
        args[where][where % 6] = value
    sentinel = np.full(6, 123.25)
    tau = sentinel.copy()
    assert native.controller(*args, T, tau)[0] == code
    np.testing.assert_array_equal(tau, sentinel)
    state = native.new_state()
    before = bytes(state)
    assert native.controller_updating(state, *args, T, tau)[0] == code
    np.testing.assert_array_equal(tau, sentinel)
    assert bytes(state) == before  # the held model is untouched too
    qdd = native.forward_dynamics(np.full(6, NAN), np.zeros(6), np.zeros(6))
    assert qdd[0] == SB_ERR_NONFINITE


def test_builds_with_werror_and_links_only_libm(exported) -> None:
    """The Makefile's flags are the strict ones; the library needs nothing beyond libc/libm and
    has no writable globals (no .data/.bss symbols in its objects)."""
    _, lib, _ = exported
    makefile = (lib.directory / "Makefile").read_text()
    assert "CFLAGS = -std=c99 $(OPT) -Wall -Wextra -Werror" in makefile
    assert "OPT = -O2" in makefile
    # the fixture's make compiled every library source with exactly these flags
    if shutil.which("nm") is None:
        pytest.skip("nm is not on PATH")
    objects = sorted(lib.directory.glob("sb_*.o"))
    assert len(objects) == 5
    out = subprocess.run(["nm", *map(str, objects)], capture_output=True, text=True,
                         check=True).stdout
    kinds = {line.split()[-2] for line in out.splitlines() if len(line.split()) >= 2}
    assert not kinds & set("bBdDcCgGsS"), f"writable globals: {out}"
    undefined = subprocess.run(["nm", "-u", *map(str, objects)], capture_output=True,
                               text=True, check=True).stdout
    defined = {line.split()[-1] for line in out.splitlines() if len(line.split()) == 3}
    external = {line.split()[-1] for line in undefined.splitlines()
                if line.strip() and not line.endswith(":")}
    external -= defined  # calls between the library's own objects
    external.discard("_GLOBAL_OFFSET_TABLE_")  # provided by the linker for -fPIC code
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    assert external, "the dynamics use at least sin and cos"
    assert all(hasattr(libm, s) for s in external), external
    assert not external & {"malloc", "calloc", "realloc", "free"}
    if shutil.which("readelf") is not None:
        dyn = subprocess.run(["readelf", "-d", str(lib.directory / "libsb_controller.so")],
                             capture_output=True, text=True, check=True).stdout
        needed = {line.split("[")[1].split("]")[0] for line in dyn.splitlines()
                  if "(NEEDED)" in line}
        assert needed <= {"libm.so.6", "libc.so.6"}, needed


def test_closed_loop_in_c_reproduces_the_python_closed_loop(exported, tmp_path) -> None:
    """The example program (controller + RK4 on sb_forward_dynamics) against the simulator."""
    from spraybench.models.trajectory import PolynomialTrajectory
    from spraybench.ocp.control.simulate import SimConfig, simulate

    robot, lib, _ = exported
    make(lib.directory, "example")
    c = np.zeros((4, 6))
    c[0] = [0.3, 0.8, -1.2, 0.4, 1.0, 0.2]
    c[1] = [0.2, -0.1, 0.15, 0.3, -0.2, 0.25]
    c[2] = [-0.1, 0.05, 0.02, -0.1, 0.1, 0.05]
    traj = PolynomialTrajectory("cubic", c, 0.5)
    for policy in ("every-step", "strata"):
        res = simulate(robot, traj, SimConfig(horizon_s=0.05, policy=policy,
                                               strata=lib.strata))
        n = len(res.tau)
        lines = [f"{n} 0.05 0.001", " ".join(f"{v:.17g}" for v in [*res.q[0], *res.qd[0]])]
        ref = res.reference
        lines += [" ".join(f"{v:.17g}" for v in row)
                  for row in np.hstack([ref.q, ref.qd, ref.qdd])[:n]]
        mode = "plain" if policy == "every-step" else "updating"
        proc = subprocess.run([str(lib.directory / "sb_closed_loop"), mode],
                              input="\n".join(lines) + "\n", capture_output=True, text=True,
                              check=True)
        out = np.array([row.split() for row in proc.stdout.splitlines()], dtype=float)
        assert out.shape == (n, 19)
        np.testing.assert_array_equal(out[:, 18], res.updated)
        dq = np.abs(out[:, :6] - res.q[1:]).max()
        dqd = np.abs(out[:, 6:12] - res.qd[1:]).max()
        dtau = _close(out[:, 12:18], res.tau)
        assert max(dq, dqd) <= EXPORT_LOOP_ATOL, (policy, dq, dqd)
        assert dtau <= EXPORT_REL, (policy, dtau)


def test_cli_writes_the_library(tmp_path, capsys) -> None:
    import json

    from spraybench.studies.cli import main

    out = tmp_path / "ctrl"
    assert main(["export", "controller", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert {"sb_controller.h", "sb_controller_updating.h", "sb_dynamics.h", "sb_casadi.c",
            "Makefile"} <= set(report["files"])
    assert set(report["files"]) == {p.name for p in out.iterdir()}
    header = (out / "sb_controller.h").read_text()
    assert ("int sb_controller(const double q[6], const double qd[6], const double q_ref[6],\n"
            "                  const double qd_ref[6], const double qdd_ref[6], double T, "
            "double tau[6]);") in header
    assert report["kp_T2"] == pytest.approx(6.0, rel=1e-14)
    assert report["kd_T"] == pytest.approx(4.0, rel=1e-14)


def test_cli_rejects_a_file_as_output(tmp_path, capsys) -> None:
    from spraybench.studies.cli import main

    target = tmp_path / "file"
    target.write_text("x")
    assert main(["export", "controller", "--out", str(target)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert target.read_text() == "x"


def test_make_bench_prints_one_json_object(exported) -> None:
    import json

    _, lib, _ = exported
    out = make(lib.directory, "bench").strip().splitlines()
    result = json.loads(out[-1])
    assert {"ticks", "median_us", "p99_us", "max_us"} <= set(result)
    assert result["ticks"] == 100_000
    assert 0 < result["median_us"] <= result["p99_us"] <= result["max_us"]


def test_two_updating_states_do_not_interfere(exported) -> None:
    """Reentrancy: two robots' held models, interleaved tick by tick, match separate runs."""
    _, _, native = exported
    q, qd, refs = _smooth_states(300)
    motions = [(q, qd, refs), (q[::-1].copy(), -qd[::-1], refs[::-1].copy())]

    def run(states, order):
        taus = {0: [], 1: []}
        for m in order:
            k = len(taus[m])
            a, b, r = motions[m]
            taus[m].append(native.controller_updating(states[m], a[k], b[k], r[k, :6],
                                                      r[k, 6:12], r[k, 12:], 0.05)[1].copy())
        return {m: np.array(v) for m, v in taus.items()}

    apart = run([native.new_state(), native.new_state()], [0] * 300 + [1] * 300)
    mixed = run([native.new_state(), native.new_state()], [0, 1] * 300)
    for m in (0, 1):
        np.testing.assert_array_equal(mixed[m], apart[m])
    assert not np.allclose(apart[0], apart[1])
