"""spraybench models: robot file, kinematics, dynamics, paths, teach-in, deposition.

The entry point is :func:`load_robot`::

    from spraybench.models import load_robot
    robot = load_robot()            # the seed robot, models/data/paint6r.toml
    T = robot.fk(q)                 # (4, 4); (N, 6) in gives (N, 4, 4) out
"""

from spraybench.models.exceptions import (
    IKUnsupported,
    InputError,
    RobotFileError,
    ShoulderSingularity,
    SolveFailed,
    SprayBenchError,
    UnreachablePose,
    WristSingularity,
)
from spraybench.models.robot.ik import Branch
from spraybench.models.robot.model import Robot, load_robot
from spraybench.models.robot.robot_file import RobotParams, read_robot_file

__all__ = [
    "Branch",
    "IKUnsupported",
    "InputError",
    "Robot",
    "RobotFileError",
    "RobotParams",
    "ShoulderSingularity",
    "SolveFailed",
    "SprayBenchError",
    "UnreachablePose",
    "WristSingularity",
    "load_robot",
    "read_robot_file",
]
