"""The JSON-friendly description of a robot (``spraybench summary``), for both file forms."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spraybench.models.robot.robot_file import RobotParams


def _common(p: RobotParams) -> dict[str, Any]:
    return {"name": p.name, "source": p.source, "gravity_m_s2": list(p.gravity),
            "tool": {"length_m": p.tool.length, "standoff_m": p.tool.standoff,
                     "thrust_N": p.tool.thrust}}


def _drives(p: RobotParams) -> dict[str, Any]:
    d = p.drive_list
    if d is None:
        return {}
    return {"drives": [{"armature_kg_m2": x.armature, "viscous_N_m_s_rad": x.viscous,
                        "coulomb_N_m": x.coulomb} for x in d]}


def robot_summary(p: RobotParams, ik_method: str, origins: np.ndarray | None = None
                  ) -> dict[str, Any]:
    """The robot's parameters and capabilities.

    A DH robot lists its links; a URDF robot lists its joints (name, axis, mass, com, inertia,
    limits) and its ``urdf``, and its reach is the length of the chain of frame origins 1…6
    at q = 0 (``origins``: the (3, 8) frame origins of :meth:`models.robot.model.Robot.origins`
    at q = 0). Drives, when the file gives any, are listed under ``drives``.

    Args:
        p: the robot parameters.
        ik_method: ``"closed-form"`` or ``"numeric"``, the IK the robot uses.
        origins: frame origins at q = 0 (needed for a URDF robot).
    """
    if p.chain is None:
        out = _common(p) | {
            "links": [
                {"a_m": lk.a, "d_m": lk.d, "alpha_deg": round(math.degrees(lk.alpha), 9),
                 "mass_kg": lk.mass, "com_m": list(lk.com), "inertia_kg_m2": list(lk.inertia),
                 "limits_deg": [round(math.degrees(x), 9) for x in lk.limits]}
                for lk in p.links
            ],
            "total_mass_kg": sum(lk.mass for lk in p.links),
            "ik_supported": p.ik_unsupported_reason() is None,
            "ik_method": ik_method,
            "ik_note": p.ik_unsupported_reason(),
            "reach_m": p.links[1].a + p.links[2].a + p.links[3].a,
        }
        return out | _drives(p)
    P = np.zeros((3, 8)) if origins is None else origins
    out = _common(p) | {
        "urdf": p.urdf,
        "joints": [
            {"name": jt.name, "axis": list(jt.axis), "mass_kg": jt.mass, "com_m": list(jt.com),
             "inertia_kg_m2": list(jt.inertia),
             "limits_deg": [round(math.degrees(x), 9) for x in jt.limits]}
            for jt in p.joints
        ],
        "total_mass_kg": sum(jt.mass for jt in p.joints),
        "ik_supported": False,
        "ik_method": ik_method,
        "ik_note": p.ik_unsupported_reason(),
        "reach_m": float(np.linalg.norm(np.diff(P[:, 1:7], axis=1), axis=0).sum()),
    }
    return out | _drives(p)
