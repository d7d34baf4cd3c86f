"""
ROS parameters: declared from one table with descriptors, ranges and units.

Each parameter sets one field of one configuration dataclass (the core's, or the node's own
settings in :mod:`mpc_walking.ros.node_settings`) and takes its default from the
configuration the package ships, so the node, the YAML files (a test checks them), the
in-process trials and the core cannot disagree. Ranges are enforced by rclpy (inclusive,
step 0) and choices listed in the descriptor; values and relations between values (a dead
band below its limit, a window that is a multiple of the sample period, a choice) are
checked by building the typed configuration (:func:`walk_planner_config`,
:func:`leg_ik_config`), which raises a ConfigError with a reason.
"""

from __future__ import annotations

import array
from dataclasses import dataclass
import math
from typing import Any, Iterable, Mapping, TypeVar

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.state_feedback import StateFeedbackConfig
from mpc_walking.core.legs.balance import BalanceConfig
from mpc_walking.core.legs.leg_controller import LEFT_LEG, LegControllerConfig, RIGHT_LEG
from mpc_walking.core.legs.sampler import SamplerConfig
from mpc_walking.core.legs.servo_compensation import ServoModel
from mpc_walking.core.legs.supervisor import SupervisorConfig
from mpc_walking.core.planning.command_filter import CommandLimits
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT, SOLVER_METHODS, SolverConfig
from mpc_walking.ros.node_settings import (
    COMMAND_TYPES,
    LegIkNodeSettings,
    LifecycleSettings,
    PlannerNodeSettings,
    RobotSettings,
)
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

ParameterValue = bool | int | float | str | list[str] | list[float]
Config = TypeVar('Config')

SHIPPED_LEGS = LegControllerConfig(joint_order=LEFT_LEG + RIGHT_LEG,
                                   com_height=ROBOT_GAIT.com_height,
                                   stance_width=ROBOT_GAIT.foot_separation)
"""leg_ik's controller as shipped: the standing CoM height and stance of the shipped gait."""

_MPC, _SOLVER, _LIMITS = ROBOT_GAIT, SolverConfig(), CommandLimits()
_FEEDBACK, _PLANNER, _ROBOT = StateFeedbackConfig(), PlannerNodeSettings(), RobotSettings()
_LIFECYCLE, _LEG_IK = LifecycleSettings(), LegIkNodeSettings()
_SAMPLER, _SUPERVISOR = SamplerConfig(), SupervisorConfig()
_SERVO, _BALANCE, _LEGS = ServoModel(), BalanceConfig(), SHIPPED_LEGS


@dataclass(frozen=True)
class ParameterSpec:
    """
    One declared parameter: the field of a configuration it sets.

    :param name: parameter name.
    :param default: default value; its type is the parameter's type.
    :param description: meaning and unit.
    :param minimum: inclusive lower bound, or None.
    :param maximum: inclusive upper bound, or None.
    :param read_only: True when it cannot change after start-up.
    :param owner: the configuration dataclass it sets a field of (None: a tool's parameter
        read by name).
    :param field: that field's name.
    :param choices: the values a string parameter may take (empty: any).
    :param reciprocal: the parameter is the reciprocal of the field (a rate for a period).
    """

    name: str
    default: ParameterValue
    description: str
    minimum: float | None = None
    maximum: float | None = None
    read_only: bool = True
    owner: type | None = None
    field: str = ''
    choices: tuple[str, ...] = ()
    reciprocal: bool = False

    def descriptor(self) -> ParameterDescriptor:
        """Return the rclpy descriptor with the range and the choices."""
        descriptor = ParameterDescriptor(name=self.name, description=self.description,
                                         read_only=self.read_only)
        if self.choices:
            descriptor.additional_constraints = 'one of: ' + ', '.join(self.choices)
        if self.minimum is not None and self.maximum is not None:
            if isinstance(self.default, (bool, str, list)):
                pass
            elif isinstance(self.default, int):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.minimum), to_value=int(self.maximum), step=1)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.minimum), to_value=float(self.maximum), step=0.0)]
        return descriptor

    def field_value(self, value: ParameterValue) -> Any:
        """
        Return a parameter value as its configuration field takes it.

        :param value: the parameter's value.
        :return: a tuple for a list, the reciprocal for a rate, else the value.
        """
        if isinstance(value, (list, array.array)):   # rclpy gives double arrays as array
            return tuple(value)
        if self.reciprocal and isinstance(value, (int, float)) and value:
            return 1.0 / value
        return value


def parameter(shipped: object, field: str, description: str, low: float | None = None,
              high: float | None = None, *, name: str | None = None, read_only: bool = True,
              choices: tuple[str, ...] = (), reciprocal: bool = False) -> ParameterSpec:
    """
    Return the parameter that sets ``field`` of a configuration, its default from ``shipped``.

    :param shipped: the configuration as shipped (a dataclass instance).
    :param field: the field.
    :param description: meaning and unit.
    :param low: inclusive lower bound, or None.
    :param high: inclusive upper bound, or None.
    :param name: the parameter's name (None: the field's).
    :param read_only: True when it cannot change after start-up.
    :param choices: the values a string parameter may take.
    :param reciprocal: the parameter is the reciprocal of the field (a rate for a period).
    :return: the declared parameter.
    """
    default = getattr(shipped, field)
    if isinstance(default, tuple):
        default = list(default)
    elif reciprocal:
        default = 1.0 / default
    return ParameterSpec(name or field, default, description, low, high, read_only,
                         type(shipped), field, choices, reciprocal)


MPC_PARAMETERS = (
    parameter(_MPC, 'sample_period', 'MPC sample time T and timer period [s]', 0.01, 1.0),
    parameter(_MPC, 'horizon_samples', 'predicted samples N [-]', 1, 200),
    parameter(_MPC, 'com_height', 'constant CoM height h [m]', 0.05, 2.0),
    parameter(_MPC, 'gravity', 'gravitational acceleration g [m/s^2]', 1.0, 20.0),
    parameter(_MPC, 'step_duration', 'duration of one step [s]', 0.05, 5.0),
    parameter(_MPC, 'double_support_ratio', 'share of a step in double support [-]', 0.0, 0.95),
    parameter(_MPC, 'foot_length', 'ZMP support rectangle length l [m]', 1e-4, 0.5),
    parameter(_MPC, 'foot_width', 'ZMP support rectangle width w [m]', 1e-4, 0.5),
    parameter(_MPC, 'foot_separation', 'minimum lateral distance y_sep between footsteps [m]',
              0.0, 1.0),
    parameter(_MPC, 'max_foot_speed_x', 'swing foot speed limit along the support foot [m/s]',
              1e-3, 10.0),
    parameter(_MPC, 'max_foot_speed_y', 'swing foot speed limit across the support foot [m/s]',
              1e-3, 10.0),
    parameter(_MPC, 'max_step_length',
              'how far a footstep may land ahead of or behind the one before it, along it '
              '(the reach of the legs; not in the paper, .inf: no limit) [m]', 0.01, math.inf),
    parameter(_MPC, 'max_step_width',
              'how far apart sideways two successive footsteps may land, more than '
              'foot_separation (.inf: no limit) [m]', 0.01, math.inf),
    parameter(_MPC, 'jerk_weight', 'alpha, CoM jerk cost weight [s^6/m^2]', 1e-12, 1e6,
              read_only=False),
    parameter(_MPC, 'velocity_weight', 'beta, CoM velocity error weight [s^2/m^2]', 0.0, 1e6,
              read_only=False),
    parameter(_MPC, 'zmp_weight', 'gamma, ZMP to foot centre weight [1/m^2]', 1e-12, 1e6,
              read_only=False),
    parameter(_MPC, 'mean_velocity_window',
              'track the CoM velocity averaged over this window, 0 for instantaneous [s]',
              0.0, 20.0),
    parameter(_MPC, 'instant_velocity_weight',
              'with a mean-velocity window, weight of the instantaneous velocity error too '
              '[s^2/m^2]', 0.0, 1e6, read_only=False),
    parameter(_MPC, 'footstep_weight',
              'weight of the footstep displacement error against the command [1/m^2]',
              0.0, 1e9, read_only=False),
    parameter(_MPC, 'recovery_footstep_weight',
              'footstep weight while recovering from a push: the footsteps go where the state '
              'needs them [1/m^2]', 0.0, 1e9, read_only=False),
    parameter(_MPC, 'recovery_time',
              'a push recovery lasts this long after the last push detected, and to the end of '
              'the step it is in then [s]', 0.0, 10.0, read_only=False),
    parameter(_MPC, 'recovery_step_timings',
              'a standing robot that must step to catch a push tries this many durations for '
              'the step (a whole step, then one sample shorter each) with either foot and takes '
              'the cheapest QP (1: a whole step with the foot on the push side) [-]', 1, 100,
              read_only=False),
    parameter(_SOLVER, 'method',
              "QP solver: 'active_set' (dual active set hot-started from the last cycle's "
              "active set, proxsuite when it fails) or 'proxsuite'", name='solver_method',
              choices=SOLVER_METHODS),
    parameter(_SOLVER, 'eps_abs',
              "QP absolute tolerance; the active set's allowed constraint violation [m]",
              1e-14, 1e-2, name='solver_eps_abs'),
    parameter(_SOLVER, 'max_iter', 'proxsuite iteration limit [-]', 1, 100_000,
              name='solver_max_iter'),
    parameter(_SOLVER, 'active_set_max_iter',
              'active-set iteration limit, one row added or removed each [-]', 1, 100_000,
              name='solver_active_set_max_iter'),
)

LIMIT_PARAMETERS = (
    parameter(_LIMITS, 'max_forward', 'forward and backward speed limit [m/s]', 0.01, 2.0,
              read_only=False),
    parameter(_LIMITS, 'max_lateral', 'sideways speed limit [m/s]', 0.01, 2.0, read_only=False),
    parameter(_LIMITS, 'max_yaw_rate', 'turn rate limit [rad/s]', 0.01, 5.0, read_only=False),
    parameter(_LIMITS, 'max_linear_acceleration',
              'rate limit of the linear velocity reference [m/s^2]', 0.01, 10.0,
              read_only=False),
    parameter(_LIMITS, 'max_yaw_acceleration', 'rate limit of the yaw rate reference [rad/s^2]',
              0.01, 20.0, read_only=False),
    parameter(_LIMITS, 'dead_band_linear', 'linear commands below this are zero [m/s]', 0.0, 0.5,
              read_only=False),
    parameter(_LIMITS, 'dead_band_yaw', 'yaw rates below this are zero [rad/s]', 0.0, 1.0,
              read_only=False),
    parameter(_LIMITS, 'timeout', 'a cmd_vel older than this counts as zero [s]', 0.01, 60.0,
              name='cmd_vel_timeout', read_only=False),
)

LIFECYCLE_PARAMETERS = (
    parameter(_LIFECYCLE, 'autostart',
              'configure and activate at start-up (off: a lifecycle manager does)'),
)

ROBOT_PARAMETERS = (
    parameter(_ROBOT, 'left_leg_joints',
              'left hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll joints'),
    parameter(_ROBOT, 'right_leg_joints',
              'right hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll joints'),
    parameter(_ROBOT, 'left_sole_frame', 'URDF frame at the centre of the left sole'),
    parameter(_ROBOT, 'right_sole_frame', 'URDF frame at the centre of the right sole'),
    parameter(_ROBOT, 'robot_description_file',
              'URDF of the robot (empty: the latched robot_description topic)'),
    parameter(_ROBOT, 'robot_description_wait',
              'with no robot_description_file, how long to wait for robot_description before '
              "using the package's URDF, with a warning (0: as long as it takes) [s]",
              0.0, 600.0),
)

NODE_PARAMETERS = (
    parameter(_PLANNER, 'world_frame', 'frame of the published plans'),
    parameter(_PLANNER, 'stance_width',
              'lateral distance between the feet when standing at start-up [m]', 0.0, 1.0),
    parameter(_PLANNER, 'cmd_vel_stamped', 'subscribe to geometry_msgs/TwistStamped on cmd_vel'),
    parameter(_PLANNER, 'state_feedback',
              'correct the MPC state from joint states and IMU (CoM relative to the measured '
              'support foot) instead of running on the prediction alone'),
    parameter(_FEEDBACK, 'gain', 'blend gain of the measured CoM position into the state [-]',
              0.0, 1.0, name='feedback_gain', read_only=False),
    parameter(_FEEDBACK, 'velocity_gain',
              'blend gain of the measured CoM velocity into the state [-]', 0.0, 1.0,
              name='feedback_velocity_gain', read_only=False),
    parameter(_FEEDBACK, 'push_threshold',
              'a measured capture point this far from the predicted one is a push: recover '
              '(0: never; the push trials use 0.02) [m]', 0.0, 1.0),
    parameter(_FEEDBACK, 'push_gain',
              'blend gain of the measured CoM state when a push is detected, if higher than '
              'the gains above [-]', 0.0, 1.0, read_only=False),
    parameter(_FEEDBACK, 'bias_time',
              'time constant of the estimate of the persistent disagreement between the '
              'measured and the predicted CoM state (servo sag, a lead read back), which is '
              'not blended into the plan (0: all of it is) [s]', 0.0, 100.0,
              name='feedback_bias_time'),
    parameter(_FEEDBACK, 'innovation_bound',
              'the largest measured-minus-predicted capture point blended into the plan in '
              'one cycle outside a push recovery (0: no bound) [m]', 0.0, 1.0),
    parameter(_PLANNER, 'replan_rate',
              'how often between the MPC samples a push is looked for, re-planning at once '
              'with the first interval shortened; a multiple of 1 / sample_period (0: only at '
              'the samples) [Hz]', 0.0, 500.0),
    parameter(_FEEDBACK, 'timeout',
              'joint states or IMU older than this are stale; the prediction is used [s]',
              0.01, 10.0, name='measurement_timeout'),
    parameter(_PLANNER, 'publish_markers', 'publish walk/markers for RViz and Foxglove'),
    parameter(_PLANNER, 'odometry_rate',
              'rate of the leg odometry on odom, from the latest joint state and IMU; at least '
              'twice the joint state rate is not needed, the double support must be seen '
              '(0: off) [Hz]', 0.0, 1000.0),
    parameter(_PLANNER, 'odometry_frame', 'frame of the odometry (the torso start-up pose)'),
    parameter(_PLANNER, 'base_frame',
              "child frame of the odometry and TF: the URDF's root link (the torso), so that "
              "odom joins robot_state_publisher's tree"),
    parameter(_PLANNER, 'publish_tf',
              'publish odometry_frame -> base_frame on /tf with the odometry (needs tf2_msgs)'),
    parameter(_PLANNER, 'tf_soles',
              'also publish base_frame -> the sole frames from the measured joints, for a stack '
              "without robot_state_publisher (with it, they come from the URDF's tree)"),
    parameter(_PLANNER, 'odometry_imu_yaw',
              'the odometry heading from the IMU (else from the chained sole yaws)'),
)

WALK_PLANNER_PARAMETERS = (MPC_PARAMETERS + LIMIT_PARAMETERS + NODE_PARAMETERS
                           + ROBOT_PARAMETERS + LIFECYCLE_PARAMETERS)

LEG_IK_PARAMETERS = (
    parameter(_SUPERVISOR, 'period', 'joint command rate [Hz]', 1.0, 1000.0,
              name='servo_rate_hz', reciprocal=True),
    parameter(_LEG_IK, 'command_type',
              'joint_trajectory (trajectory_msgs/JointTrajectory on joint_trajectory) or '
              'forward_position (std_msgs/Float64MultiArray on '
              'forward_position_controller/commands)', choices=COMMAND_TYPES),
    parameter(_LEGS, 'joint_order', 'order of the joints in the published commands'),
    *ROBOT_PARAMETERS,
    *LIFECYCLE_PARAMETERS,
    parameter(_LEGS, 'com_height', 'CoM height of the standing pose [m]', 0.05, 2.0),
    parameter(_LEGS, 'stance_width', 'distance between the soles standing [m]', 0.0, 1.0),
    parameter(_SAMPLER, 'step_height', 'swing foot apex height [m]', 0.0, 0.2),
    parameter(_SAMPLER, 'quick_step_height',
              'apex height of a swing shorter than quick_swing_duration (a recovery step) [m]',
              0.0, 0.2),
    parameter(_SAMPLER, 'quick_swing_duration',
              'a swing shorter than this is quick (0: none) [s]', 0.0, 2.0),
    parameter(_SAMPLER, 'blend_time', 'CoM blend time when a new plan arrives [s]', 0.0, 1.0),
    parameter(_LEGS, 'com_iterations', 'pelvis-from-CoM fixed-point iterations per command [-]',
              1, 10),
    parameter(_SUPERVISOR, 'plan_timeout',
              'a plan older than this is stale: finish the step, stand [s]', 0.05, 10.0),
    parameter(_SUPERVISOR, 'startup_ramp_time',
              'ramp from the measured joint state to the standing pose at start-up, at most '
              '[s]', 0.0, 30.0),
    parameter(_SUPERVISOR, 'startup_ramp_speed',
              "the start-up ramp's peak joint speed: it lasts what the farthest joint and the "
              "servo compensation's offset need (0: always startup_ramp_time) [rad/s]",
              0.0, 10.0),
    parameter(_SUPERVISOR, 'startup_wait',
              'how long to wait for joint_states before starting [s]', 0.0, 10.0),
    parameter(_LEG_IK, 'servo_compensation',
              'command the servos ahead of their lag and gravity sag (the servo model below)'),
    parameter(_SERVO, 'stiffness', 'position servo stiffness k [N m/rad]', 0.1, 1e4,
              name='servo_stiffness'),
    parameter(_SERVO, 'damping', 'servo and joint damping b [N m s/rad]', 0.0, 1e3,
              name='servo_damping'),
    parameter(_SERVO, 'armature', 'reflected rotor inertia J [kg m^2]', 0.0, 10.0,
              name='servo_armature'),
    parameter(_SERVO, 'torque_limit', 'largest torque the compensation may ask of a servo [N m]',
              0.01, 1e3, name='servo_torque_limit'),
    parameter(_SERVO, 'tracking_gain',
              'share of the measured joint tracking error added to the command [-]', 0.0, 2.0,
              name='servo_tracking_gain'),
    parameter(_SERVO, 'tracking_filter_time',
              'time constant of the low-pass on that tracking error (0: none) [s]', 0.0, 5.0,
              name='servo_tracking_filter_time'),
    parameter(_SERVO, 'tracking_lag',
              'lag of the measured joints behind their targets the tracking error is taken '
              'at (at least one period) [s]', 0.0, 0.5, name='servo_tracking_lag'),
    parameter(_SERVO, 'tracking_damping',
              'damping added on the joint velocity error: the targets rate minus the '
              'joint_states velocity (none without velocities) [N m s/rad]', 0.0, 100.0,
              name='servo_tracking_damping'),
    parameter(_LEG_IK, 'balance_feedback',
              'correct the torso attitude from imu/data (hip and ankle strategies)'),
    parameter(_BALANCE, 'tilt_gain', 'torso counter-rotation per radian of tilt error [-]',
              0.0, 5.0, name='balance_tilt_gain'),
    parameter(_BALANCE, 'com_gain', 'CoM shift per CoM height times tilt error [-]', 0.0, 5.0,
              name='balance_com_gain'),
    parameter(_BALANCE, 'rate_time', 'weight of the gyro rate in the tilt error [s]', 0.0, 1.0,
              name='balance_rate_time'),
    parameter(_BALANCE, 'max_tilt', 'bound on the tilt error used [rad]', 0.01, 1.0,
              name='balance_max_tilt'),
    parameter(_BALANCE, 'swing_ramp',
              "the swing foot is placed through the torso's measured tilt over the stance "
              'sole, not through the commanded counter-tilt, passing between the two over '
              'this time after lift-off and touchdown (0: off, through the commanded tilt; '
              'the push trials use 0.2) [s]', 0.0, 1.0, name='balance_swing_ramp'),
    parameter(_LEGS, 'ground_slope',
              "land the swing foot on the floor's slope measured under the stance foot"),
    parameter(_LEGS, 'com_gain',
              'share of the measured CoM error from the plan taken off the CoM target [-]',
              0.0, 1.0),
    parameter(_LEGS, 'com_filter_time',
              'time constant of the low-pass on that CoM error (0: none) [s]', 0.0, 5.0),
    parameter(_LEGS, 'heading_gain',
              "share of the IMU's heading error taken off each step's landing yaw [-]", 0.0, 1.0),
    parameter(_LEGS, 'imu_timeout',
              'an IMU reading older than this is not used: no balance feedback [s]', 0.001, 10.0),
)


def declare(node: Node, specs: Iterable[ParameterSpec]) -> dict[str, ParameterValue]:
    """
    Declare parameters and return their values (overrides applied).

    :param node: the node.
    :param specs: the parameter table.
    :return: name -> value.
    """
    values = {}
    for spec in specs:
        values[spec.name] = node.declare_parameter(spec.name, spec.default,
                                                   spec.descriptor()).value
    return values


def build(owner: type[Config], specs: Iterable[ParameterSpec],
          values: Mapping[str, ParameterValue], **given: Any) -> Config:
    """
    Build one configuration from the parameters that set its fields.

    :param owner: the configuration dataclass.
    :param specs: the parameter table.
    :param values: name -> value.
    :param given: fields set otherwise (nested configurations, a value rounded).
    :return: the validated configuration.
    :raises ConfigError: when a value or a relation between values is invalid.
    """
    settings = {spec.field: spec.field_value(values[spec.name])
                for spec in specs if spec.owner is owner}
    return owner(**{**settings, **given})


def mpc_config(values: Mapping[str, ParameterValue]) -> MpcConfig:
    """
    Build the MPC configuration from parameter values.

    The horizon holds whole steps (the number of footstep variables is constant): when
    ``horizon_samples`` is not a multiple of the samples per step it is rounded up to the
    next one, so any ``step_duration`` that is a multiple of ``sample_period`` works with the
    default horizon (0.7 s steps: 35 samples).

    :param values: name -> value.
    :return: the validated configuration.
    :raises ConfigError: when a value or a relation between values is invalid.
    """
    period, step = _number(values, 'sample_period'), _number(values, 'step_duration')
    per_step = round(step / period) if period > 0.0 else 0
    rounded = {}
    if per_step >= 1 and abs(per_step * period - step) < 1e-9 * max(1.0, step):
        horizon = int(_number(values, 'horizon_samples'))
        rounded['horizon_samples'] = max(per_step, -(-horizon // per_step) * per_step)
    return build(MpcConfig, MPC_PARAMETERS, values,
                 solver=build(SolverConfig, MPC_PARAMETERS, values), **rounded)


def _number(values: Mapping[str, ParameterValue], name: str) -> float:
    value = values[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(name, value, 'a number')
    return value


@dataclass(frozen=True)
class WalkPlannerConfig:
    """
    walk_planner's whole configuration, typed.

    :param mpc: the MPC.
    :param limits: the command limits.
    :param feedback: the state feedback (on when ``node.state_feedback``); its timeout also
        bounds the measurements' age for the odometry.
    :param node: the node's frames, topics and rates.
    :param robot: the robot model's source and legs.
    :param lifecycle: how it starts.
    """

    mpc: MpcConfig
    limits: CommandLimits
    feedback: StateFeedbackConfig
    node: PlannerNodeSettings
    robot: RobotSettings
    lifecycle: LifecycleSettings


def walk_planner_config(values: Mapping[str, ParameterValue]) -> WalkPlannerConfig:
    """
    Build walk_planner's configuration from its parameter values.

    :param values: name -> value, every parameter of :data:`WALK_PLANNER_PARAMETERS`.
    :return: the validated configuration.
    :raises ConfigError: when a value or a relation between values is invalid.
    """
    specs = WALK_PLANNER_PARAMETERS
    return WalkPlannerConfig(mpc_config(values), build(CommandLimits, specs, values),
                             build(StateFeedbackConfig, specs, values),
                             build(PlannerNodeSettings, specs, values),
                             build(RobotSettings, specs, values),
                             build(LifecycleSettings, specs, values))


@dataclass(frozen=True)
class LegIkConfig:
    """
    leg_ik's whole configuration, typed.

    :param controller: the servo-side controller (sampler, supervisor, servo, balance).
    :param node: the node's command interface and switches.
    :param robot: the robot model's source and legs.
    :param lifecycle: how it starts.
    """

    controller: LegControllerConfig
    node: LegIkNodeSettings
    robot: RobotSettings
    lifecycle: LifecycleSettings


def leg_ik_config(values: Mapping[str, ParameterValue]) -> LegIkConfig:
    """
    Build leg_ik's configuration from its parameter values.

    :param values: name -> value, every parameter of :data:`LEG_IK_PARAMETERS`.
    :return: the validated configuration.
    :raises ConfigError: when a value is invalid.
    """
    specs = LEG_IK_PARAMETERS
    node = build(LegIkNodeSettings, specs, values)
    servo = build(ServoModel, specs, values) if node.servo_compensation else None
    balance = build(BalanceConfig, specs, values) if node.balance_feedback else None
    controller = build(LegControllerConfig, specs, values,
                       sampler=build(SamplerConfig, specs, values),
                       supervisor=build(SupervisorConfig, specs, values),
                       servo=servo, balance=balance)
    return LegIkConfig(controller, node, build(RobotSettings, specs, values),
                       build(LifecycleSettings, specs, values))


NODE_PARAMETERS_BY_NAME = {'walk_planner': WALK_PLANNER_PARAMETERS, 'leg_ik': LEG_IK_PARAMETERS}
"""The walking nodes' parameter tables, by node name."""


def parse_override(text: str) -> tuple[str, str, ParameterValue]:
    """
    Read a ``NODE:NAME:=VALUE`` override (a tool's sweep), typed like the declared parameter.

    :param text: e.g. ``leg_ik:com_gain:=0.1`` or ``walk_planner:state_feedback:=false``.
    :return: node name, parameter name, value.
    :raises ConfigError: for another node, a name neither node declares, a list parameter or
        a value of another type.
    """
    node, _, assignment = text.partition(':')
    name, equals, value = assignment.partition(':=')
    specs = {spec.name: spec for spec in NODE_PARAMETERS_BY_NAME.get(node, ())}
    if not equals or name not in specs:
        raise ConfigError('override', text, 'walk_planner:NAME:=VALUE or leg_ik:NAME:=VALUE '
                          'naming a declared parameter')
    default = specs[name].default
    try:
        if isinstance(default, bool):
            if value in ('true', 'false'):
                return node, name, value == 'true'
        elif isinstance(default, int):
            return node, name, int(value)
        elif isinstance(default, float):
            return node, name, float(value)
        elif isinstance(default, str):
            return node, name, value
    except ValueError:
        pass
    raise ConfigError(name, value, f'a {type(default).__name__} (its default is {default!r})')
