"""URDF robots: reading a URDF chain (``read``) and the export of any robot (``export``).

``robot_to_urdf`` is loaded on first use: the export needs :mod:`models.robot.robot_file`,
which needs ``read``.
"""

from typing import Any

from spraybench.models.robot.urdf.read import URDF_NO_EFFORT_LIMIT, URDF_NO_VELOCITY_LIMIT

__all__ = ["URDF_NO_EFFORT_LIMIT", "URDF_NO_VELOCITY_LIMIT", "robot_to_urdf"]


def __getattr__(name: str) -> Any:
    if name == "robot_to_urdf":
        from spraybench.models.robot.urdf.export import robot_to_urdf

        return robot_to_urdf
    raise AttributeError(name)
