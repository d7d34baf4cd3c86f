"""
A robot as the simulation tools run it: its URDF and its params file, read as the nodes read them.

A robot is one ROS params file (``config/robots/NAME.yaml``, or any path) with a section per
node: ``walk_planner`` and ``leg_ik`` (what the real robot runs; ``robot_description_file``
names the URDF) and ``mujoco_sim`` (the simulated robot's servo figures, for the tools).
Every parameter the file does not set keeps its declared default, as with
``ros2 run ... --params-file``; the values are checked by the same typed builders the nodes
use, so a file that a node would refuse is refused here with the same error. No robot
(``None``) is the package's OP3-like robot with the shipped defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from mpc_walking.core.errors import ConfigError
from mpc_walking.ros.parameters import (
    leg_ik_config,
    LEG_IK_PARAMETERS,
    LegIkConfig,
    ParameterSpec,
    ParameterValue,
    walk_planner_config,
    WALK_PLANNER_PARAMETERS,
    WalkPlannerConfig,
)
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.walking_loop import ControllerSetup
import yaml

ROBOTS_DIR = Path(__file__).resolve().parents[2] / 'config' / 'robots'
"""Where ``--robot NAME`` looks for ``NAME.yaml``."""
_SIM_FIELDS = frozenset(('servo_kp', 'servo_damping', 'armature', 'frictionloss',
                         'servo_torque_limit'))
"""The mujoco_sim parameters a robot file may set: the simulated servos' figures."""


@dataclass(frozen=True)
class RobotProfile:
    """
    One robot: its description, both nodes' configurations and its simulated servos.

    :param name: the params file's stem, or 'op3_like' for the defaults.
    :param urdf: the URDF file.
    :param planner: walk_planner's configuration.
    :param legs: leg_ik's configuration.
    :param sim: the nominal simulated robot (its servo figures; no variation).
    :param params_file: the file read, or None for the defaults.
    :param document: what the file holds, by node (read once, at loading).
    """

    name: str
    urdf: Path
    planner: WalkPlannerConfig
    legs: LegIkConfig
    sim: SimConfig
    params_file: Path | None = None
    document: Mapping[str, Any] = field(default_factory=dict)

    @property
    def sole_frames(self) -> dict[str, str]:
        """Return side ('left', 'right') -> the URDF's sole frame."""
        return {'left': self.legs.robot.left_sole_frame,
                'right': self.legs.robot.right_sole_frame}

    def controller_setup(self) -> ControllerSetup:
        """Return the in-process loop's controller: what the two nodes would run."""
        planner, legs = self.planner, self.legs
        feedback = planner.feedback
        return ControllerSetup(
            mpc=planner.mpc, limits=planner.limits, legs=legs.controller,
            stance_width=planner.node.stance_width,
            feedback_gain=feedback.gain if planner.node.state_feedback else None,
            feedback_velocity_gain=feedback.velocity_gain,
            measurement_timeout=feedback.timeout,
            push_threshold=feedback.push_threshold or None,
            replan_period=(1.0 / planner.node.replan_rate if planner.node.replan_rate > 0.0
                           else None),
            push_gain=feedback.push_gain, feedback_bias_time=feedback.bias_time,
            innovation_bound=feedback.innovation_bound,
            left_leg=legs.robot.left, right_leg=legs.robot.right)

    def node_parameters(self, node: str) -> dict[str, ParameterValue]:
        """
        Return the parameters to start a node of this robot with (the URDF resolved).

        :param node: 'walk_planner', 'leg_ik' or 'mujoco_sim'.
        :return: name -> value: what the params file sets, and for mujoco_sim the standing
            pose and legs of leg_ik's.
        """
        values: dict[str, ParameterValue] = dict(_section(self.document, node))
        values['robot_description_file'] = str(self.urdf)
        if node == 'mujoco_sim':
            legs, robot = self.legs.controller, self.legs.robot
            values.update(
                initial_com_height=legs.com_height, initial_stance_width=legs.stance_width,
                joint_order=list(legs.joint_order),
                left_leg_joints=list(robot.left_leg_joints),
                right_leg_joints=list(robot.right_leg_joints),
                left_sole_frame=robot.left_sole_frame, right_sole_frame=robot.right_sole_frame)
        return values


def robot_file(robot: str) -> Path:
    """
    Return the params file of a robot: a path, or the name of one in ``config/robots``.

    :param robot: e.g. ``tall_kid`` or ``~/my_robot.yaml``.
    :return: the file.
    :raises ConfigError: when there is no such file.
    """
    path = Path(robot).expanduser()
    if path.suffix not in ('.yaml', '.yml'):
        path = ROBOTS_DIR / f'{robot}.yaml'
    if not path.is_file():
        known = sorted(p.stem for p in ROBOTS_DIR.glob('*.yaml'))
        raise ConfigError('robot', robot, f'a params file, or one of {known}')
    return path


def load_robot(robot: str | Path | None = None) -> RobotProfile:
    """
    Read a robot's params file and build what the nodes would build from it.

    :param robot: a params file or a robot name (see :func:`robot_file`), or None for the
        package's OP3-like robot with the shipped defaults.
    :return: the robot.
    :raises ConfigError: for a file a node would refuse (an unknown parameter, a value out
        of range or of the wrong type, an inconsistent configuration).
    """
    if robot is None:
        document: Mapping[str, Any] = {}
        path = None
    else:
        path = robot_file(str(robot))
        document = _read(path)
    unknown = set(document) - {'walk_planner', 'leg_ik', 'mujoco_sim', '/**'}
    if unknown:
        raise ConfigError('params file', sorted(unknown),
                          'sections walk_planner, leg_ik, mujoco_sim or /**')
    planner = walk_planner_config(_values(document, 'walk_planner', WALK_PLANNER_PARAMETERS))
    legs = leg_ik_config(_values(document, 'leg_ik', LEG_IK_PARAMETERS))
    if planner.robot.robot_description_file != legs.robot.robot_description_file:
        raise ConfigError('robot_description_file',
                          (planner.robot.robot_description_file,
                           legs.robot.robot_description_file),
                          'the same URDF for walk_planner and leg_ik')
    sim = dict(_section(document, 'mujoco_sim'))
    extra = set(sim) - _SIM_FIELDS
    if extra:
        raise ConfigError('mujoco_sim', sorted(extra), f'only {sorted(_SIM_FIELDS)}')
    urdf = robot_description_path(legs.robot.robot_description_file)
    return RobotProfile(path.stem if path else urdf.stem, urdf, planner, legs,
                        SimConfig(**sim), path, document)


def _read(path: Path) -> Mapping[str, Any]:
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError('params file', str(path), f'a readable YAML file ({error})') from error
    if not isinstance(document, dict):
        raise ConfigError('params file', str(path), 'a mapping of node names')
    return document


def _section(document: Mapping[str, Any], node: str) -> Mapping[str, Any]:
    """Return ``/**`` then the node's own ``ros__parameters``, the node's winning."""
    values: dict[str, Any] = {}
    for key in ('/**', node):
        section = document.get(key) or {}
        values.update(section.get('ros__parameters') or {})
    return values


def _values(document: Mapping[str, Any], node: str, specs: Sequence[ParameterSpec]
            ) -> dict[str, ParameterValue]:
    """Return the node's parameter values: its defaults, then what the file sets, checked."""
    values: dict[str, ParameterValue] = {spec.name: spec.default for spec in specs}
    declared = {spec.name: spec for spec in specs}
    for name, value in _section(document, node).items():
        spec = declared.get(name)
        if spec is None:
            raise ConfigError(f'{node}.{name}', value, 'a parameter the node declares')
        # rclpy's own rule for a params file: the declared type exactly (1 is no double).
        if type(value) is not type(spec.default):
            raise ConfigError(f'{node}.{name}', value,
                              f'a {type(spec.default).__name__}, like its default '
                              f'{spec.default!r}')
        low, high = spec.minimum, spec.maximum
        if isinstance(value, (int, float)) and low is not None and high is not None and not (
                low <= value <= high):
            raise ConfigError(f'{node}.{name}', value, f'within [{low}, {high}]')
        values[name] = value
    return values
