"""Readers of robot-file fields: numbers, vectors, tables, inertia tensors, the drives table.

Each raises :class:`models.exceptions.RobotFileError` naming the file, the field and the
reason; :mod:`models.robot.robot_file` (both forms) and :mod:`models.robot.urdf.read` use them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from spraybench.models.exceptions import RobotFileError
from spraybench.models.fileio import visible
from spraybench.models.robot.joints import Drive
from spraybench.models.tolerances import INERTIA_TRIANGLE_SLACK

N_JOINTS = 6
#: Fields of the optional ``[drives]`` table: six values each, per joint base to gun.
DRIVE_FIELDS = ("armature_kg_m2", "viscous_N_m_s_rad", "coulomb_N_m")


def number(path: Path | None, field: str, value: Any) -> float:
    """A finite number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotFileError(path, field, f"must be a number, got {type(value).__name__} {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise RobotFileError(path, field, f"must be finite, got {value!r}")
    return x


def vector(path: Path | None, field: str, value: Any, n: int) -> tuple[float, ...]:
    """A list of ``n`` finite numbers."""
    if not isinstance(value, list):
        raise RobotFileError(
            path, field, f"must be a list of {n} numbers, got {type(value).__name__} {value!r}"
        )
    if len(value) != n:
        raise RobotFileError(path, field, f"must have {n} numbers, got {len(value)}")
    return tuple(number(path, f"{field}[{k}]", v) for k, v in enumerate(value))


def check_fields(path: Path | None, where: str, table: Any, fields: tuple[str, ...],
                  optional: tuple[str, ...] = ()) -> None:
    """Check that a table has every required field and no unknown one."""
    if not isinstance(table, dict):
        raise RobotFileError(path, where, f"must be a table, got {type(table).__name__}")
    for key in table:
        if key not in fields and key not in optional:
            raise RobotFileError(
                path, f"{where}.{visible(key)}" if where else visible(key),
                f"unknown field; allowed fields are {', '.join(fields + optional)}",
            )
    for key in fields:
        if key not in table:
            raise RobotFileError(
                path, f"{where}.{key}" if where else key, "missing required field"
            )


def optional_positive(path: Path | None, field: str, table: dict[str, Any], key: str,
                       unit: str) -> float | None:
    """An optional field that, when given, is a finite number > 0 (in ``unit``)."""
    if key not in table:
        return None
    x = number(path, f"{field}.{key}", table[key])
    if x <= 0.0:
        raise RobotFileError(path, f"{field}.{key}", f"must be > 0 {unit}, got {x:g}")
    return x


def check_inertia(path: Path | None, field: str, tensor: np.ndarray) -> None:
    """Check that a tensor is positive definite, triangle inequality."""
    eig = np.linalg.eigvalsh(tensor)
    if eig[0] <= 0.0:
        raise RobotFileError(
            path, field,
            f"inertia tensor is not positive definite (principal moments {eig.round(9).tolist()} "
            "kg m^2); every principal moment must be > 0",
        )
    a, b, c = eig
    if a + b < c * (1.0 - INERTIA_TRIANGLE_SLACK):
        raise RobotFileError(
            path, field,
            f"principal moments {eig.round(9).tolist()} kg m^2 break the triangle inequality "
            f"({a:.6g} + {b:.6g} < {c:.6g}); no rigid body has this inertia",
        )



def parse_drives(path: Path | None, raw: Any,
                 base: tuple[Drive, ...] | None = None) -> tuple[Drive, ...] | None:
    """The ``[drives]`` table: ``armature_kg_m2``, ``viscous_N_m_s_rad``, ``coulomb_N_m``.

    Each field is optional, six numbers >= 0 (base to gun); a field not given keeps ``base``
    (the URDF's ``<dynamics>``) or zero. Returns ``None`` when nothing is given anywhere.
    """
    if raw is None:
        return base
    check_fields(path, "drives", raw, (), DRIVE_FIELDS)
    cols = {}
    for key in DRIVE_FIELDS:
        if key in raw:
            vals = vector(path, f"drives.{key}", raw[key], N_JOINTS)
            for k, v in enumerate(vals):
                if v < 0.0:
                    raise RobotFileError(path, f"drives.{key}[{k}]", f"must be >= 0, got {v:g}")
            cols[key] = vals
    old = base or tuple(Drive() for _ in range(N_JOINTS))
    return tuple(
        Drive(armature=cols["armature_kg_m2"][i] if "armature_kg_m2" in cols else d.armature,
              viscous=cols["viscous_N_m_s_rad"][i] if "viscous_N_m_s_rad" in cols
              else d.viscous,
              coulomb=cols["coulomb_N_m"][i] if "coulomb_N_m" in cols else d.coulomb)
        for i, d in enumerate(old))
