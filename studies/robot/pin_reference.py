"""An independent reference model in Pinocchio (test and benchmark only), from the same parameters.

Built directly from the DH table (not from our URDF): joint i is an RZ joint whose frame is DH
frame i-1 rotated by q_i; its placement in the parent joint frame is the constant part
Tz(d) Tx(a) Rx(alpha) of link i-1. Link i's inertia, given about its com in DH frame i, is moved
into the joint frame with Pinocchio's own SE3 action.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from spraybench.models.robot.robot_file import RobotParams


def _static(a: float, d: float, alpha: float) -> pin.SE3:
    ca, sa = math.cos(alpha), math.sin(alpha)
    R = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    return pin.SE3(R, np.array([a, 0.0, d]))


def build_pinocchio(params: RobotParams) -> tuple[pin.Model, pin.Data, int]:
    """A Pinocchio model of the robot; returns (model, data, id of the DH-frame-6 frame)."""
    model = pin.Model()
    model.gravity.linear = np.array(params.gravity)
    parent = 0
    placement = pin.SE3.Identity()
    for i, lk in enumerate(params.links, start=1):
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i}")
        to_dh = _static(lk.a, lk.d, lk.alpha)
        inertia = pin.Inertia(lk.mass, np.array(lk.com), lk.inertia_matrix())
        model.appendBodyToJoint(jid, to_dh.act(inertia), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"dh{i}", jid, 0, to_dh, pin.FrameType.OP_FRAME))
        parent = jid
        placement = to_dh
    fid = model.getFrameId("dh6")
    return model, model.createData(), fid


def tool_fext(model: pin.Model, data: pin.Data, params: RobotParams, q: np.ndarray,
              f_tool: np.ndarray) -> list[pin.Force]:
    """External forces (per joint, in the joint frame) for a force on the gun at the nozzle."""
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    lk = params.links[5]
    to_dh = _static(lk.a, lk.d, lk.alpha)
    r = to_dh.act(np.array([0.0, 0.0, params.tool.length]))
    f = to_dh.rotation @ np.asarray(f_tool)
    fext[6] = pin.Force(f, np.cross(r, f))
    return fext
