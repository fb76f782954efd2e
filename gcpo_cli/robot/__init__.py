"""The parametric ANYmal description and its URDF emitter."""

from gcpo_cli.robot.description import RobotDescription
from gcpo_cli.robot.names import FOOT_NAMES, JOINT_NAMES, LEG_NAMES, LINK_NAMES
from gcpo_cli.robot.urdf import to_urdf

__all__ = ["FOOT_NAMES", "JOINT_NAMES", "LEG_NAMES", "LINK_NAMES", "RobotDescription", "to_urdf"]
