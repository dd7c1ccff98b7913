"""URDF robots: reading a URDF chain (``read``) and the export of any robot (``export``)."""

from spraybench.models.robot.urdf.export import robot_to_urdf
from spraybench.models.robot.urdf.read import URDF_NO_EFFORT_LIMIT, URDF_NO_VELOCITY_LIMIT

__all__ = ["URDF_NO_EFFORT_LIMIT", "URDF_NO_VELOCITY_LIMIT", "robot_to_urdf"]
