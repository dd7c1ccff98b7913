"""The robot file's URDF form: a general chain against Pinocchio, and every bad URDF (one line)."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from spraybench.models.exceptions import RobotFileError
from spraybench.models.robot.model import load_robot
from tests.conftest import random_states
from tests.tolerances import URDF_PIN_RTOL

TOML = """name = "general"
urdf = "arm.urdf"
base_link = "base"
tip_link = "{tip}"
gravity = [0.0, 0.0, -9.81]
[tool]
length = 0.1
standoff = 0.2
thrust = 0.0
"""

#: (axis, origin xyz, origin rpy, joint type) of six joints, deliberately not DH.
JOINTS = [("0 0 1", "0 0 0.2", "0 0 0", "revolute"),
          ("0 1 0", "0.05 0.02 0.1", "0.3 0 0", "revolute"),
          ("0 0.6 0.8", "0.4 0 0.03", "0 0.2 -0.1", "continuous"),
          ("1 0 0", "0.3 -0.02 0", "0 0 0.5", "revolute"),
          ("0 -1 0", "0.1 0 0", "0.1 0.2 0.3", "revolute"),
          ("0 0 -1", "0 0.05 0.08", "-0.4 0 0", "revolute")]


def _inertial(k: int) -> str:
    return (f'<inertial><origin xyz="0.0{k} -0.01 0.1" rpy="0.{k} -0.2 0.3"/>'
            f'<mass value="{2.0 + k}"/><inertia ixx="{0.03 + 0.002 * k:.3f}" iyy="0.04" izz="0.05" '
            f'ixy="0.002" ixz="-0.001" iyz="0.003"/></inertial>')


def arm_urdf(*, drop: str = "", extra: str = "", joint_patch: tuple[int, str, str] | None = None,
             link_patch: tuple[int, str] | None = None) -> str:
    """A six-joint arm with fixed joints between, a rigid fixed branch and a tip frame."""
    out = ['<?xml version="1.0"?>', '<robot name="general">', '<link name="world"/>',
           '<joint name="mount" type="fixed"><parent link="world"/><child link="base"/>'
           '</joint>', '<link name="base"/>']
    parent = "base"
    for k, (axis, xyz, rpy, jtype) in enumerate(JOINTS, start=1):
        if k == 3:  # a fixed joint on the chain, folded into joint 3's origin
            out += [f'<joint name="spacer" type="fixed"><parent link="{parent}"/>'
                    '<child link="spacer_link"/><origin xyz="0.01 0 0.02" rpy="0 0.1 0"/>'
                    '</joint>', f'<link name="spacer_link">{_inertial(9)}</link>']
            parent = "spacer_link"
        body = (f'<joint name="j{k}" type="{jtype}"><parent link="{parent}"/>'
                f'<child link="l{k}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
                f'<axis xyz="{axis}"/><limit lower="-2.5" upper="2.5" effort="80" '
                f'velocity="3"/><dynamics damping="0.{k}" friction="0.0{k}"/></joint>')
        if joint_patch is not None and joint_patch[0] == k:
            body = body.replace(joint_patch[1], joint_patch[2])
        link = f'<link name="l{k}">{_inertial(k)}</link>'
        if link_patch is not None and link_patch[0] == k:
            link = link_patch[1]
        out += [body, link]
        parent = f"l{k}"
    out += ['<joint name="camera_mount" type="fixed"><parent link="l2"/><child link="camera"/>'
            '<origin xyz="0 0.1 0" rpy="0 0 1"/></joint>', f'<link name="camera">{_inertial(4)}'
            '</link>', '<joint name="flange" type="fixed"><parent link="l6"/>'
            '<child link="tool0"/><origin xyz="0 0 0.05" rpy="0 1.5707963267948966 0"/>'
            '</joint>', f'<link name="tool0">{_inertial(1)}</link>', extra, '</robot>']
    text = "\n".join(out)
    return text.replace(drop, "") if drop else text


def _write(tmp_path: Path, urdf: str, tip: str = "tool0") -> Path:
    (tmp_path / "arm.urdf").write_text(urdf)
    toml = tmp_path / "arm.toml"
    toml.write_text(TOML.format(tip=tip))
    return toml


def test_general_chain_against_pinocchio(tmp_path: Path, pin: ModuleType, rng) -> None:
    """Off-z axes, origins with rpy, fixed joints folded in, a rigid branch, inertials with
    rpy and products of inertia, a tip frame after joint 6: all as Pinocchio reads them."""
    robot = load_robot(_write(tmp_path, arm_urdf()))
    model = pin.buildModelFromUrdf(str(tmp_path / "arm.urdf"))
    data = model.createData()
    fid = model.getFrameId("tool0")
    q, qd, qdd = random_states(rng, 20)
    q = np.clip(q, -2.5, 2.5)
    tau = rng.uniform(-20, 20, (20, 6))
    visc = np.array([0.1 * k for k in range(1, 7)])
    coul = np.array([0.01 * k for k in range(1, 7)])
    from spraybench.models.tolerances import COULOMB_SMOOTHING_RAD_S

    T, J, M = robot.fk(q), robot.jacobian(q), robot.mass_matrix(q)
    tq, fd = robot.rnea(q, qd, qdd, f_tool=np.zeros(3)), robot.forward_dynamics(q, qd, tau)
    def pin_q(qk: np.ndarray) -> np.ndarray:  # a continuous joint is (cos, sin) in Pinocchio
        parts = [[np.cos(x), np.sin(x)] if model.joints[i + 1].nq == 2 else [x]
                 for i, x in enumerate(qk)]
        return np.concatenate(parts)

    for k in range(20):
        fr = visc * qd[k] + coul * np.tanh(qd[k] / COULOMB_SMOOTHING_RAD_S)
        qp = pin_q(q[k])
        pin.framesForwardKinematics(model, data, qp)
        Mp = pin.crba(model, data, qp)
        for ours, ref in ((T[k], data.oMf[fid].homogeneous),
                          (J[k], pin.computeFrameJacobian(model, data, qp, fid,
                                                          pin.LOCAL_WORLD_ALIGNED)),
                          (M[k], np.triu(Mp) + np.triu(Mp, 1).T),
                          (tq[k], pin.rnea(model, data, qp, qd[k], qdd[k]) + fr),
                          (fd[k], pin.aba(model, data, qp, qd[k], tau[k] - fr))):
            assert np.linalg.norm(ours - ref) <= URDF_PIN_RTOL * max(1.0, np.linalg.norm(ref))
    assert robot.params.limits[2].tolist() == pytest.approx([-2 * np.pi, 2 * np.pi])
    assert robot.params.rate_limits.tolist() == [3.0] * 6


BAD = {
    "prismatic": (dict(joint_patch=(3, 'type="continuous"', 'type="prismatic"')),
                  '<joint name="j3">', "prismatic"),
    "floating": (dict(joint_patch=(4, 'type="revolute"', 'type="floating"')),
                 '<joint name="j4">', "floating"),
    "branch": (dict(extra='<joint name="finger" type="revolute"><parent link="l5"/>'
                          '<child link="finger_link"/><axis xyz="0 0 1"/><limit lower="0" '
                          'upper="1" effort="1" velocity="1"/></joint><link name="finger_link"/>'),
               '<joint name="finger">', "branch that leaves the chain"),
    "missing link": (dict(joint_patch=(5, '<child link="l5"/>', '<child link="l55"/>')),
                     '<joint name="j5">', "no <link>"),
    "mesh-only inertia": (dict(link_patch=(4, '<link name="l4"><visual><geometry><mesh '
                                              'filename="l4.stl"/></geometry></visual></link>')),
                          '<link name="l4">', "only mesh geometry"),
    "missing inertial": (dict(link_patch=(5, '<link name="l5"/>')), '<link name="l5">',
                         "no <inertial>"),
    "not positive definite": (dict(link_patch=(2, '<link name="l2"><inertial><mass value="1"/>'
                                                  '<inertia ixx="-0.1" iyy="0.2" izz="0.2"/>'
                                                  '</inertial></link>')),
                              '<link name="l2">/inertial/inertia', "not positive definite"),
    "no axis": (dict(joint_patch=(2, '<axis xyz="0 1 0"/>', '')), '<joint name="j2">',
                "has no <axis"),
    "zero axis": (dict(joint_patch=(2, '<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>')),
                  '<joint name="j2">/axis xyz', "non-zero"),
    "revolute without limit": (dict(joint_patch=(1, '<limit lower="-2.5" upper="2.5" '
                                                    'effort="80" velocity="3"/>', '')),
                               '<joint name="j1">/limit', "needs <limit"),
    "bad number": (dict(joint_patch=(1, 'xyz="0 0 0.2"', 'xyz="0 0 x"')),
                   '<joint name="j1">/origin xyz', "3 numbers"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_one_line_naming_file_element_reason(case: str, tmp_path: Path) -> None:
    kwargs, element, reason = BAD[case]
    toml = _write(tmp_path, arm_urdf(**kwargs))
    with pytest.raises(RobotFileError) as err:
        load_robot(toml)
    msg = str(err.value)
    assert "\n" not in msg
    assert str(tmp_path / "arm.urdf") in msg and element in msg and reason in msg, msg


@pytest.mark.parametrize(("tip", "reason"), [("nowhere", "tip_link is missing"),
                                             ("l5", "has 5 revolute/continuous joints")])
def test_bad_chain_ends(tip: str, reason: str, tmp_path: Path) -> None:
    with pytest.raises(RobotFileError, match=reason):
        load_robot(_write(tmp_path, arm_urdf(), tip=tip))


def test_not_xml_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(RobotFileError, match="not valid XML"):
        load_robot(_write(tmp_path, "<robot><link></robot>"))
    toml = _write(tmp_path, arm_urdf())
    (tmp_path / "arm.urdf").unlink()
    with pytest.raises(RobotFileError, match="does not exist"):
        load_robot(toml)


def test_drives_table_overrides_the_urdf(tmp_path: Path) -> None:
    toml = _write(tmp_path, arm_urdf())
    toml.write_text(toml.read_text() + "[drives]\nviscous_N_m_s_rad = [1, 2, 3, 4, 5, 6]\n"
                    "armature_kg_m2 = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n")
    drives = load_robot(toml).params.drives
    assert [d.viscous for d in drives] == [1, 2, 3, 4, 5, 6]
    assert [d.coulomb for d in drives] == pytest.approx([0.01 * k for k in range(1, 7)])
    toml.write_text(toml.read_text() + "coulomb_N_m = [1, 2, 3, 4, 5, -6]\n")
    with pytest.raises(RobotFileError, match=r"drives.coulomb_N_m\[5\]: must be >= 0"):
        load_robot(toml)


def test_cli_with_urdf_robots(tmp_path: Path) -> None:
    """summary, fk, urdf, law, simulate quintic take a URDF robot; IK commands: one line."""
    import json
    import subprocess
    import sys

    from spraybench.models.robot.robot_file import data_file

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "spraybench.studies.cli", *args],
                              capture_output=True, text=True, cwd=tmp_path, check=False)

    puma = str(data_file("puma560.toml"))
    s = run("summary", "--robot", puma, "--json")
    assert s.returncode == 0, s.stderr
    summary = json.loads(s.stdout)
    assert summary["name"] == "puma560" and len(summary["joints"]) == 6
    assert summary["drives"][1]["armature_kg_m2"] > 0
    assert run("fk", "0", "0", "0", "0", "0", "0", "--robot", puma).returncode == 0
    out = tmp_path / "p.urdf"
    assert run("urdf", "--robot", puma, "--out", str(out)).returncode == 0
    assert "<dynamics damping=" in out.read_text()
    law = run("law", "--horizon", "0.3", "--quick", "--json", "--robot", puma)
    assert law.returncode == 0, law.stderr
    assert json.loads(law.stdout)["robot_transfer"]["tau_effort_N2m2s"] > 0
    ik = run("path", "line", "--robot", puma)  # the seed's line lies beyond the PUMA's reach
    assert ik.returncode == 2 and ik.stderr.count("\n") == 1 and "unreachable" in ik.stderr
    ran = {}
    for flag in ((), ("--unmodelled-drives",)):
        r = run("simulate", "quintic", "--robot", puma, "--rate", "500", "--json", *flag)
        assert r.returncode == 0, r.stderr
        ran[flag] = json.loads(r.stdout)["final_position_error_rad"]
    # unmodelled armature and friction (the wrist's armature is 100-5000x its links' inertia)
    assert ran[("--unmodelled-drives",)] > 100 * ran[()]
