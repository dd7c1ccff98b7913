"""URDF robots against Pinocchio loading the same URDF, the drives, and the export round trip."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import data_file
from spraybench.models.tolerances import COULOMB_SMOOTHING_RAD_S
from tests.conftest import random_states
from tests.tolerances import NE_VS_LAGRANGE_ATOL, URDF_PIN_RTOL, URDF_ROUNDTRIP_RTOL

ARMS = ("ur5", "puma560")
#: Random states leave the PUMA's joint limits: the models hold there too.
pytestmark = pytest.mark.filterwarnings("ignore::spraybench.models.exceptions.LimitWarning")


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - b) / max(np.linalg.norm(b), 1.0))


def _friction(robot: Robot, qd: np.ndarray) -> np.ndarray:
    d = robot.params.drives
    if d is None:
        return np.zeros(6)
    visc = np.array([x.viscous for x in d])
    coul = np.array([x.coulomb for x in d])
    return visc * qd + coul * np.tanh(qd / COULOMB_SMOOTHING_RAD_S)


@pytest.fixture(scope="module", params=ARMS)
def arm(request: pytest.FixtureRequest) -> Robot:
    return load_robot(data_file(f"{request.param}.toml"))


def _pin_model(pin: ModuleType, robot: Robot):
    model = pin.buildModelFromUrdf(robot.params.urdf)
    model.gravity.linear = np.array(robot.params.gravity)
    if robot.params.drives is not None:
        model.armature = np.array([d.armature for d in robot.params.drives])
    return model, model.createData(), model.getFrameId("link6")


def test_shipped_arms_against_pinocchio(arm: Robot, pin: ModuleType, rng) -> None:
    """FK, Jacobian, RNEA, mass matrix, gravity and ABA on random states (issue: <= 1e-10)."""
    model, data, fid = _pin_model(pin, arm)
    assert model.nq == 6
    q, qd, qdd = random_states(rng, 25)
    tau = rng.uniform(-30.0, 30.0, (25, 6))
    T, J = arm.fk(q), arm.jacobian(q)
    rnea, M = arm.rnea(q, qd, qdd, f_tool=np.zeros(3)), arm.mass_matrix(q)
    g, fd = arm.gravity(q), arm.forward_dynamics(q, qd, tau)
    worst = {}
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        Jp = pin.computeFrameJacobian(model, data, q[k], fid, pin.LOCAL_WORLD_ALIGNED)
        Mp = pin.crba(model, data, q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        fr = _friction(arm, qd[k])
        checks = {
            "fk": (T[k], data.oMf[fid].homogeneous),
            "jacobian": (J[k], Jp),
            "rnea": (rnea[k], pin.rnea(model, data, q[k], qd[k], qdd[k]) + fr),
            "mass_matrix": (M[k], Mp),
            "gravity": (g[k], pin.computeGeneralizedGravity(model, data, q[k])),
            "aba": (fd[k], pin.aba(model, data, q[k], qd[k], tau[k] - fr)),
        }
        for name, (ours, ref) in checks.items():
            worst[name] = max(worst.get(name, 0.0), _rel(ours, ref))
    assert max(worst.values()) <= URDF_PIN_RTOL, worst


def test_pinocchio_reads_the_same_drives(arm: Robot, pin: ModuleType) -> None:
    """Our parser and Pinocchio's read the same <dynamics damping friction> and limits."""
    model, _, _ = _pin_model(pin, arm)
    drives = arm.params.drives or ()
    np.testing.assert_array_equal(model.damping, [d.viscous for d in drives] or np.zeros(6))
    np.testing.assert_array_equal(model.friction, [d.coulomb for d in drives] or np.zeros(6))
    np.testing.assert_array_equal(model.lowerPositionLimit, arm.params.limits[:, 0])
    np.testing.assert_array_equal(model.upperPositionLimit, arm.params.limits[:, 1])


def test_drives_by_hand(seed_robot: Robot, rng) -> None:
    """Armature, viscous and Coulomb friction add exactly their hand-derived torques."""
    from spraybench.models.robot.joints import Drive

    arm_, visc, coul = (np.array([0.5, 0.4, 0.3, 0.2, 0.1, 0.05]), np.linspace(1, 6, 6),
                        np.linspace(0.5, 3, 6))
    drives = tuple(Drive(a, v, c) for a, v, c in zip(arm_, visc, coul, strict=True))
    driven = Robot(replace(seed_robot.params, drives=drives))
    q, qd, qdd = random_states(rng, 10)
    tau = rng.uniform(-50.0, 50.0, (10, 6))
    fric = visc * qd + coul * np.tanh(qd / COULOMB_SMOOTHING_RAD_S)
    np.testing.assert_allclose(driven.rnea(q, qd, qdd) - seed_robot.rnea(q, qd, qdd),
                               arm_ * qdd + fric, rtol=0, atol=1e-10)
    np.testing.assert_allclose(driven.mass_matrix(q) - seed_robot.mass_matrix(q),
                               np.broadcast_to(np.diag(arm_), (10, 6, 6)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(driven.bias(q, qd) - seed_robot.bias(q, qd), fric, atol=1e-10)
    # ABA with the drives = (M + diag(armature))^-1 (tau - k - friction)
    M = seed_robot.mass_matrix(q) + np.diag(arm_)
    rhs = tau - seed_robot.bias(q, qd) - fric
    np.testing.assert_allclose(driven.forward_dynamics(q, qd, tau),
                               np.linalg.solve(M, rhs[..., None])[..., 0], rtol=1e-10,
                               atol=1e-9)


def _assert_lagrangian_matches(robot: Robot, rng) -> None:
    """Robot.lagrange's tau, M, c and g equal the N–E functions (drives included)."""
    L = robot.lagrange
    q, qd, qdd = random_states(rng, 15)
    n = len(q)
    f_tool = np.array([0.0, 0.0, -robot.params.tool.thrust])
    tau_l = np.array(L["lagrange_tau"].map(n)(q.T, qd.T, qdd.T, f_tool)).T
    M_l = np.array(L["lagrange_mass_matrix"].map(n)(q.T)).reshape(6, n, 6).transpose(1, 0, 2)
    c_l = np.array(L["lagrange_coriolis"].map(n)(q.T, qd.T)).T
    g_l = np.array(L["lagrange_gravity"].map(n)(q.T)).T
    for mine, ne in ((tau_l, robot.rnea(q, qd, qdd)), (M_l, robot.mass_matrix(q)),
                     (c_l, robot.coriolis(q, qd)), (g_l, robot.gravity(q))):
        np.testing.assert_allclose(mine, ne, rtol=0, atol=NE_VS_LAGRANGE_ATOL)


def test_lagrangian_of_the_urdf_arms(arm: Robot, rng) -> None:
    """The independent Lagrangian holds for URDF robots too (the PUMA with its drives)."""
    _assert_lagrangian_matches(arm, rng)


def test_lagrangian_with_drives(seed_robot: Robot, rng) -> None:
    """A DH robot with [drives]: the Lagrangian has the armature and friction as N–E has."""
    from spraybench.models.robot.joints import Drive

    drives = tuple(Drive(a, v, c) for a, v, c in zip(
        [0.5, 0.4, 0.3, 0.2, 0.1, 0.05], np.linspace(1, 6, 6), np.linspace(0.5, 3, 6),
        strict=True))
    driven = Robot(replace(seed_robot.params, drives=drives))
    _assert_lagrangian_matches(driven, rng)


def test_armature_against_pinocchio_on_the_seed(seed_robot: Robot, pin: ModuleType,
                                                rng) -> None:
    """The seed's URDF with an armature: Pinocchio's model.armature gives the same dynamics."""
    from spraybench.models.robot.joints import Drive

    arm_ = np.array([0.9, 0.8, 0.7, 0.1, 0.1, 0.05])
    driven = Robot(replace(seed_robot.params, drives=tuple(Drive(armature=a) for a in arm_)))
    model = pin.buildModelFromXML(driven.to_urdf())
    model.armature = arm_
    data = model.createData()
    q, qd, qdd = random_states(rng, 10)
    M, tau = driven.mass_matrix(q), driven.rnea(q, qd, qdd, f_tool=np.zeros(3))
    fd = driven.forward_dynamics(q, qd, tau)
    for k in range(10):
        Mp = pin.crba(model, data, q[k])
        assert _rel(M[k], np.triu(Mp) + np.triu(Mp, 1).T) <= URDF_PIN_RTOL
        assert _rel(tau[k], pin.rnea(model, data, q[k], qd[k], qdd[k])) <= URDF_PIN_RTOL
        assert _rel(fd[k], qdd[k]) <= 1e-9  # ABA inverts RNEA (conditioning ~1e2)


def _reload(robot: Robot, tmp_path: Path) -> Robot:
    (tmp_path / "out.urdf").write_text(robot.to_urdf())
    drives = robot.params.drives
    arm = "" if drives is None else (
        "[drives]\narmature_kg_m2 = [" + ", ".join(repr(d.armature) for d in drives) + "]\n")
    t = robot.params.tool
    (tmp_path / "out.toml").write_text(
        f'name = "again"\nurdf = "out.urdf"\nbase_link = "link0"\ntip_link = "link6"\n'
        f"gravity = {list(robot.params.gravity)}\n[tool]\nlength = {t.length!r}\n"
        f"standoff = {t.standoff!r}\nthrust = {t.thrust!r}\n{arm}")
    return load_robot(tmp_path / "out.toml")


@pytest.mark.parametrize("name", [*ARMS, "paint6r"])
def test_export_round_trips(name: str, tmp_path: Path, rng) -> None:
    """Load, export, load again: the same kinematics, dynamics, limits and drives."""
    robot = load_robot(data_file(f"{name}.toml"))
    again = _reload(robot, tmp_path)
    q, qd, qdd = random_states(rng, 20)
    tau = rng.uniform(-30.0, 30.0, (20, 6))
    pairs = [(robot.fk(q), again.fk(q)), (robot.jacobian(q), again.jacobian(q)),
             (robot.rnea(q, qd, qdd), again.rnea(q, qd, qdd)),
             (robot.mass_matrix(q), again.mass_matrix(q)),
             (robot.forward_dynamics(q, qd, tau), again.forward_dynamics(q, qd, tau)),
             (robot.energy(q, qd)[0], again.energy(q, qd)[0])]
    for a, b in pairs:
        assert _rel(b, a) <= URDF_ROUNDTRIP_RTOL
    np.testing.assert_allclose(again.params.limits, robot.params.limits, rtol=1e-14)
    for mine, theirs in ((again.params.torque_limits, robot.params.torque_limits),
                         (again.params.rate_limits, robot.params.rate_limits)):
        assert (mine is None) == (theirs is None)
        if theirs is not None:
            np.testing.assert_allclose(mine, theirs)
    if robot.params.drives is not None:
        assert again.params.drives == robot.params.drives


def test_export_carries_geometry_and_limits() -> None:
    import xml.etree.ElementTree as ET

    robot = load_robot(data_file("ur5.toml"))
    root = ET.fromstring(robot.to_urdf())
    links = {el.get("name"): el for el in root.findall("link")}
    for i in range(1, 7):
        shapes = links[f"link{i}_rotor"].findall("visual/geometry/*")
        assert len(shapes) == 1 and shapes[0].tag in ("cylinder", "sphere")
        assert len(links[f"link{i}_rotor"].findall("collision")) == 1
    gun = links["link6"].findall("visual/geometry/cylinder")
    radii = [float(c.get("radius")) for c in gun]
    assert len(gun) >= 3 and radii == sorted(radii, reverse=True)  # a cone, tapering
    efforts = [float(j.find("limit").get("effort")) for j in root.findall("joint")
               if j.get("type") == "revolute"]
    assert efforts == [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]


def test_puma_link1_mass_does_not_enter_the_torques(rng) -> None:
    """The README's claim for the PUMA's m1 (0 in the source): any value, the same torques."""
    robot = load_robot(data_file("puma560.toml"))
    j1 = robot.params.joints[0]
    assert j1.axis == (0.0, 0.0, 1.0) and j1.com[:2] == (0.0, 0.0)  # com on the fixed axis
    other = Robot(replace(robot.params, chain=(replace(j1, mass=7.0, inertia=(
        0.3, 0.3, j1.inertia[2], 0.0, 0.0, 0.0)), *robot.params.joints[1:])))
    q, qd, qdd = random_states(rng, 10)
    np.testing.assert_allclose(other.rnea(q, qd, qdd), robot.rnea(q, qd, qdd), atol=1e-10)


def test_variants_on_a_urdf_robot(rng) -> None:
    """Mass scale and payload act on a URDF robot's chain as on DH links."""
    from spraybench.models.robot.variants import with_mass_scale, with_payload, without_drives

    robot = load_robot(data_file("ur5.toml"))
    q, qd, qdd = random_states(rng, 5)
    scaled = Robot(with_mass_scale(robot.params, 1.5))
    np.testing.assert_allclose(scaled.mass_matrix(q), 1.5 * robot.mass_matrix(q), rtol=1e-12)
    heavy = Robot(with_payload(robot.params, 2.0))
    # a point mass at the nozzle: its gravity torque is the transposed nozzle Jacobian's
    Jn = robot.jacobian_nozzle(q)
    f = 2.0 * np.array(robot.params.gravity)
    extra = -np.einsum("nij,i->nj", Jn[:, :3, :], f)
    np.testing.assert_allclose(heavy.gravity(q) - robot.gravity(q), extra, atol=1e-10)
    puma = load_robot(data_file("puma560.toml"))
    assert Robot(without_drives(puma.params)).params.drive_list is None
    np.testing.assert_allclose(
        puma.rnea(q, qd, qdd) - Robot(without_drives(puma.params)).rnea(q, qd, qdd),
        np.array([d.armature for d in puma.params.drives]) * qdd + _friction(puma, qd),
        atol=1e-10)
