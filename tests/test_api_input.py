"""The Robot API checks its input like the CLI (issue 12, item 8).

Every public method of :class:`models.robot.model.Robot` rejects a wrong shape, a NaN or an
inf, and a pose that is not a rigid transform, with one :class:`InputError` line naming the
argument, the expected shape and what was given; valid calls return exactly what the
underlying CasADi functions return.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from spraybench.models.evaluation.batch import BatchEvaluator, call_columns
from spraybench.models.exceptions import InputError, SprayBenchError
from spraybench.models.robot.ik import ik_all
from tests.conftest import random_states

Q = np.array([0.3, 0.5, -0.7, 0.2, 0.9, -0.4])
QB = np.tile(Q, (4, 1))
NAN_Q = np.array([0.3, np.nan, -0.7, 0.2, 0.9, -0.4])
INF_QB = QB.copy()
INF_QB[2, 3] = np.inf


def _pose() -> np.ndarray:
    from spraybench.models import load_robot

    return load_robot().fk(Q)


def _scaled_pose() -> np.ndarray:
    T = _pose()
    T[:3, :3] *= 1.1
    return T


def _mirrored_pose() -> np.ndarray:
    T = _pose()
    T[:3, 0] *= -1.0
    return T


def _bottom_row_pose() -> np.ndarray:
    T = _pose()
    T[3] = [0.0, 0.0, 0.1, 1.0]
    return T


def _nan_pose_batch() -> np.ndarray:
    T = np.stack([_pose()] * 3)
    T[1, 0, 3] = np.nan
    return T


def _bad_pose_in_batch() -> np.ndarray:
    T = np.stack([_pose()] * 3)
    T[2, :3, :3] *= 0.9
    return T


# (method, args, match): each row must raise InputError with a message matching ``match``
CASES = [
    ("fk", (np.zeros(5),), r"Robot\.fk: q: must have shape \(6,\) or \(N, 6\), got shape \(5,\)"),
    ("fk", (np.zeros(7),), r"q: must have shape \(6,\) or \(N, 6\), got shape \(7,\)"),
    ("fk", (np.zeros((3, 5)),), r"q: must have shape \(6,\) or \(N, 6\), got shape \(3, 5\)"),
    ("fk", (np.zeros((2, 3, 6)),), r"got shape \(2, 3, 6\)"),
    ("fk", (np.float64(0.3),), r"got shape \(\)"),
    ("fk", (np.zeros((0, 6)),), r"q: must have shape .*N >= 1.*got shape \(0, 6\)"),
    ("fk", (NAN_Q,), r"Robot\.fk: q: must be finite, got nan at \[1\]"),
    ("fk", (INF_QB,), r"q: must be finite, got inf at \[2, 3\]"),
    ("fk", (["a"] * 6,), r"Robot\.fk: q: must be numbers"),
    ("fk", (np.array([1j] * 6),), r"q: must be real numbers"),
    ("fk_nozzle", (NAN_Q,), r"Robot\.fk_nozzle: q: must be finite"),
    ("jacobian", (np.zeros(5),), r"Robot\.jacobian: q: must have shape"),
    ("jacobian_nozzle", (INF_QB,), r"Robot\.jacobian_nozzle: q: must be finite"),
    ("origins", (np.zeros(4),), r"Robot\.origins: q: must have shape"),
    ("mass_matrix", (NAN_Q,), r"Robot\.mass_matrix: q: must be finite"),
    ("gravity", (np.zeros((2, 7)),), r"Robot\.gravity: q: must have shape"),
    ("hand", (NAN_Q,), r"Robot\.hand: q: must be finite"),
    ("coriolis", (Q, np.zeros(5)), r"Robot\.coriolis: qd: must have shape \(6,\) or \(N, 6\)"),
    ("coriolis", (QB, np.zeros((3, 6))), r"Robot\.coriolis: batch sizes differ: q has 4 "
                                          r"states, qd has 3"),
    ("bias", (Q, NAN_Q), r"Robot\.bias: qd: must be finite"),
    ("energy", (Q, np.zeros(3)), r"Robot\.energy: qd: must have shape"),
    ("rnea", (Q, Q, NAN_Q), r"Robot\.rnea: qdd: must be finite"),
    ("rnea", (Q, Q, Q, np.zeros(2)), r"Robot\.rnea: f_tool: must have shape \(3,\) or "
                                     r"\(N, 3\), got shape \(2,\)"),
    ("rnea", (QB, QB, QB, np.zeros((2, 3))), r"batch sizes differ: q has 4 states, .*"
                                             r"f_tool has 2"),
    ("forward_dynamics", (Q, Q, INF_QB), r"Robot\.forward_dynamics: tau: must be finite"),
    ("ik", (np.ones((4, 4)),), r"Robot\.ik: T: the bottom row must be \[0 0 0 1\], got "
                               r"\[1 1 1 1\]"),
    ("ik", ("scaled",), r"Robot\.ik: T: the rotation part must be orthonormal "
                        r"\(\|R\^T R - I\| = 0\.21 > 1e-06\)"),
    ("ik", ("mirrored",), r"Robot\.ik: T: the rotation part must be a proper rotation "
                          r"\(det R = -1\)"),
    ("ik", ("bottom",), r"T: the bottom row must be \[0 0 0 1\], got \[0 0 0\.1 1\]"),
    ("ik", (np.eye(3),), r"Robot\.ik: T: must have shape \(4, 4\) or \(N, 4, 4\), got shape "
                         r"\(3, 3\)"),
    ("ik", ("nan batch",), r"Robot\.ik: T: must be finite, got nan at \[1, 0, 3\]"),
    ("ik", ("bad in batch",), r"T\[2\]: the rotation part must be orthonormal"),
    ("ik_branch", ("scaled",), r"Robot\.ik_branch: T: the rotation part must be orthonormal"),
    ("ik_paint", (np.zeros(2), np.array([0, 0, 1.0]), np.array([1.0, 0, 0])),
     r"Robot\.ik_paint: point: must have shape \(3,\) or \(N, 3\), got shape \(2,\)"),
    ("ik_paint", (np.array([1.8, 0.6, np.nan]), np.array([0, 0, 1.0]), np.array([1.0, 0, 0])),
     r"Robot\.ik_paint: point: must be finite"),
    ("ik_paint", (np.array([1.8, 0.6, 0.9]), np.array([0, 0, 2.0]), np.array([1.0, 0, 0])),
     r"Robot\.ik_paint: tangent and normal: the rotation part must be orthonormal"),
]

POSES = {"scaled": _scaled_pose, "mirrored": _mirrored_pose, "bottom": _bottom_row_pose,
         "nan batch": _nan_pose_batch, "bad in batch": _bad_pose_in_batch}


@pytest.mark.parametrize(("method", "args", "match"), CASES,
                         ids=[f"{c[0]}-{k}" for k, c in enumerate(CASES)])
def test_bad_input_raises_one_line_input_error(seed_robot, method, args, match) -> None:
    args = tuple(POSES[a]() if isinstance(a, str) and a in POSES else a for a in args)
    if method == "ik_branch":
        from spraybench.models.robot.ik import ALL_BRANCHES

        args = (*args, ALL_BRANCHES[0])
    with pytest.raises(InputError, match=match) as exc:
        getattr(seed_robot, method)(*args)
    assert "\n" not in str(exc.value)
    assert isinstance(exc.value, ValueError)  # callers that caught ValueError still work


def test_the_issue_examples(seed_robot) -> None:
    """``ik(np.ones((4, 4)))`` gave 8 "solutions" and a scaled rotation gave 4: both raise."""
    with pytest.raises(InputError):
        seed_robot.ik(np.ones((4, 4)))
    with pytest.raises(InputError):
        seed_robot.ik(_scaled_pose())


def test_rounded_pose_is_accepted(seed_robot) -> None:
    """A pose typed with 7 significant digits is within the rotation tolerance."""
    T = np.round(_pose(), 7)
    assert len(seed_robot.ik(T)) >= 1


def test_module_errors_are_family_errors(seed_robot) -> None:
    from spraybench.models.robot.ik import Branch

    with pytest.raises(InputError, match=r"ik_all: T: must be one \(4, 4\) pose"):
        ik_all(seed_robot.params, np.stack([_pose()] * 2))
    with pytest.raises(InputError, match="branch"):
        Branch.parse("front/elbow/wrist")
    with pytest.raises(InputError, match=r"needs 6 numbers, got 5"):
        call_columns(seed_robot.function("fk"), [np.zeros(5)])
    assert issubclass(InputError, SprayBenchError) and issubclass(InputError, ValueError)
    assert BatchEvaluator  # imported for its error type below
    import casadi as ca

    x = ca.SX.sym("x", ca.Sparsity.diag(2))
    with pytest.raises(InputError, match="sparse"):
        BatchEvaluator(ca.Function("f", [x], [ca.sum1(ca.sum2(x))]))


# ----------------------------------------------------------- valid calls are unchanged

def test_valid_batched_calls_are_unchanged_to_the_bit(seed_robot, rng) -> None:
    """A valid call returns exactly what the CasADi map returns: the checks copy nothing in."""
    q, qd, qdd = random_states(rng, 257)
    f = np.array([0.0, 0.0, -seed_robot.params.tool.thrust])
    tau = seed_robot.batch("rnea")(q, qd, qdd, f)[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = {
            "fk": seed_robot.fk(q), "jacobian": seed_robot.jacobian(q),
            "rnea": seed_robot.rnea(q, qd, qdd),
            "mass_matrix": seed_robot.mass_matrix(q),
            "forward_dynamics": seed_robot.forward_dynamics(q, qd, tau),
            "coriolis": seed_robot.coriolis(q, qd),
        }
    args = {"fk": (q,), "jacobian": (q,), "rnea": (q, qd, qdd, f), "mass_matrix": (q,),
            "forward_dynamics": (q, qd, tau), "coriolis": (q, qd)}
    for name, value in got.items():
        ref = seed_robot.batch(name)(*args[name])[0]
        ref = ref[:, 0] if ref.ndim == 2 and ref.shape[1] == 1 else ref
        np.testing.assert_array_equal(value, ref, err_msg=name)
    # one state: the same numbers as the CasADi function called directly
    np.testing.assert_array_equal(seed_robot.fk(q[0]), np.array(seed_robot.function("fk")(q[0])))
    np.testing.assert_array_equal(seed_robot.rnea(q[0], qd[0], qdd[0]),
                                  np.array(seed_robot.function("rnea")(q[0], qd[0], qdd[0],
                                                                       f)).ravel())


def test_checks_do_not_modify_the_input(seed_robot, rng) -> None:
    q, _, _ = random_states(rng, 5)
    before = q.copy()
    T = seed_robot.fk(q)
    Tb = T.copy()
    seed_robot.ik(T)
    np.testing.assert_array_equal(q, before)
    np.testing.assert_array_equal(T, Tb)


def test_valid_lists_and_broadcast_states_are_accepted(seed_robot, rng) -> None:
    q, qd, _ = random_states(rng, 3)
    np.testing.assert_array_equal(seed_robot.fk(list(Q)), seed_robot.fk(Q))
    np.testing.assert_array_equal(seed_robot.coriolis(q, qd[0]),
                                  seed_robot.coriolis(q, np.tile(qd[0], (3, 1))))
