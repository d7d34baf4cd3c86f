"""Find the robot description and build the robot model from ROS parameters."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from mpc_walking.core.legs.robot_model import LegSpec, RobotModel

DEFAULT_URDF = 'op3_like.urdf'


def robot_description_path(configured: str) -> Path:
    """
    Return the URDF to load: the configured file, else the package's default.

    :param configured: a path, or '' for the default.
    :return: the path (installed share directory first, then the source tree).
    """
    if configured:
        return Path(configured).expanduser()
    try:
        return Path(get_package_share_directory('mpc_walking')) / 'urdf' / DEFAULT_URDF
    except (PackageNotFoundError, OSError):  # not installed, or no ament environment
        return Path(__file__).resolve().parents[2] / 'urdf' / DEFAULT_URDF


def robot_model(values: dict[str, Any]) -> RobotModel:
    """
    Build the robot model from leg_ik-style parameter values.

    :param values: name -> value (robot_description_file, leg joints, sole frames).
    :return: the model.
    :raises ModelError: when the URDF is missing or its legs do not fit.
    """
    path = robot_description_path(str(values.get('robot_description_file', '')))
    left = LegSpec(tuple(values['left_leg_joints']), str(values['left_sole_frame']))
    right = LegSpec(tuple(values['right_leg_joints']), str(values['right_sole_frame']))
    return RobotModel(str(path), left, right)
