"""The exported URDF loads into Pinocchio and agrees with our FK and inertias."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import random_states
from tests.tolerances import DYN_ATOL, KIN_ATOL


def test_urdf_structure(seed_robot) -> None:
    text = seed_robot.to_urdf()
    for name in [f"link{i}" for i in range(1, 7)] + ["tool"]:
        assert f'<link name="{name}"' in text


def test_urdf_loads_and_agrees(any_robot, rng, pin) -> None:
    model = pin.buildModelFromXML(any_robot.to_urdf())
    data = model.createData()
    assert model.nq == 6
    f6, ftool = model.getFrameId("link6"), model.getFrameId("tool")
    q, qd, qdd = random_states(rng, 20)
    T6, Tn = any_robot.fk(q), any_robot.fk_nozzle(q)
    M = any_robot.mass_matrix(q)
    tau0 = any_robot.rnea(q, qd, qdd, f_tool=np.zeros(3))
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        np.testing.assert_allclose(data.oMf[f6].homogeneous, T6[k], atol=KIN_ATOL)
        np.testing.assert_allclose(data.oMf[ftool].homogeneous, Tn[k], atol=KIN_ATOL)
        Mp = pin.crba(model, data, q[k])
        np.testing.assert_allclose(np.triu(Mp) + np.triu(Mp, 1).T, M[k], atol=DYN_ATOL)
        np.testing.assert_allclose(pin.rnea(model, data, q[k], qd[k], qdd[k]), tau0[k],
                                   atol=DYN_ATOL)


def test_urdf_inertias(any_robot, pin) -> None:
    """Each link's mass, com and rotational inertia survive the export unchanged."""
    model = pin.buildModelFromXML(any_robot.to_urdf())
    total = sum(model.inertias[j].mass for j in range(1, model.njoints))
    assert total == pytest.approx(sum(lk.mass for lk in any_robot.params.links), abs=1e-12)
    for i, lk in enumerate(any_robot.params.links, start=1):
        # joint i's body = link i's inertia, moved from DH frame i into the joint frame
        fid = model.getFrameId(f"link{i}")
        placement = model.frames[fid].placement
        inertia = model.inertias[i]
        back = placement.actInv(inertia)
        assert back.mass == pytest.approx(lk.mass, abs=1e-12)
        np.testing.assert_allclose(back.lever, lk.com, atol=1e-12)
        np.testing.assert_allclose(back.inertia, lk.inertia_matrix(), atol=1e-12)
