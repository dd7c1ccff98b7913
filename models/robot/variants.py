"""Variants of a robot's parameters: payloads and mass errors, for model-mismatch studies.

Both forms: the DH links or, for a URDF robot, its chain of joints.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from spraybench.models.exceptions import InputError
from spraybench.models.robot.joints import inertia_entries, merge_bodies
from spraybench.models.robot.robot_file import RobotParams


def with_payload(params: RobotParams, mass_kg: float,
                 com_in_frame6_m: tuple[float, float, float] | None = None) -> RobotParams:
    """Add a point mass to link 6 (the gun), e.g. a paint canister or a heavier gun.

    Args:
        params: the nominal robot.
        mass_kg: payload mass [kg] (>= 0).
        com_in_frame6_m: payload position in frame 6 [m]; default: at the nozzle.

    Returns:
        New parameters with link 6's mass, centre of mass and inertia updated (parallel-axis
        theorem about the combined centre of mass).
    """
    if not mass_kg >= 0.0:
        raise InputError("payload mass", f"must be >= 0 kg, got {mass_kg}")
    lk = params.joints[5] if params.chain is not None else params.links[5]
    p = np.array(com_in_frame6_m if com_in_frame6_m is not None
                 else (0.0, 0.0, params.tool.length))
    m, c, I = merge_bodies([(lk.mass, np.array(lk.com), lk.inertia_matrix()),
                            (mass_kg, p, np.zeros((3, 3)))])
    new = replace(lk, mass=m, com=tuple(c.tolist()),  # type: ignore[arg-type]
                  inertia=inertia_entries(I))
    name = f"{params.name}+payload{mass_kg:g}kg"
    if params.chain is not None:
        return replace(params, name=name, chain=(*params.chain[:5], new))  # type: ignore[arg-type]
    return replace(params, name=name, links=(*params.links[:5], new))  # type: ignore[arg-type]


def with_mass_scale(params: RobotParams, factor: float) -> RobotParams:
    """Scale every link's mass and inertia by ``factor`` (a uniform mass error)."""
    if not factor > 0.0:
        raise InputError("mass scale", f"must be > 0, got {factor}")

    def scaled(lk: Any) -> Any:
        return replace(lk, mass=lk.mass * factor,
                       inertia=tuple(x * factor for x in lk.inertia))  # type: ignore[arg-type]

    name = f"{params.name}*{factor:g}"
    if params.chain is not None:
        return replace(params, name=name, chain=tuple(scaled(jt) for jt in params.chain))
    return replace(params, name=name, links=tuple(scaled(lk) for lk in params.links))


def without_drives(params: RobotParams) -> RobotParams:
    """The rigid-body robot: no armature and no friction (an unmodelled-drive controller model)."""
    return replace(params, name=f"{params.name}-no-drives", drives=None)
