"""
ROS parameters: declared from one table with descriptors, ranges and units.

Defaults come from the core dataclasses, so the node, the YAML file (a test checks it) and
the core cannot disagree. Ranges are enforced by rclpy (inclusive, step 0); relations between
values (a dead band below its limit, a window that is a multiple of the sample period) are
checked by building the core configuration, which raises a ConfigError with a reason.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Iterable

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.balance import BalanceConfig
from mpc_walking.core.legs.leg_controller import LEFT_LEG, LegControllerConfig, RIGHT_LEG
from mpc_walking.core.legs.sampler import SamplerConfig
from mpc_walking.core.legs.servo_compensation import ServoModel
from mpc_walking.core.legs.supervisor import SupervisorConfig
from mpc_walking.core.planning.command_filter import CommandLimits
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT, SolverConfig
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

ParameterValue = bool | int | float | str | list[str]

_MPC, _LIMITS, _SOLVER = ROBOT_GAIT, CommandLimits(), SolverConfig()


@dataclass(frozen=True)
class ParameterSpec:
    """
    One declared parameter.

    :param name: parameter name.
    :param default: default value; its type is the parameter's type.
    :param description: meaning and unit.
    :param minimum: inclusive lower bound, or None.
    :param maximum: inclusive upper bound, or None.
    :param read_only: True when it cannot change after start-up.
    """

    name: str
    default: ParameterValue
    description: str
    minimum: float | None = None
    maximum: float | None = None
    read_only: bool = True

    def descriptor(self) -> ParameterDescriptor:
        """Return the rclpy descriptor with the range."""
        descriptor = ParameterDescriptor(name=self.name, description=self.description,
                                         read_only=self.read_only)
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


def _spec(name: str, default: ParameterValue, description: str, low: float | None = None,
          high: float | None = None, read_only: bool = True) -> ParameterSpec:
    return ParameterSpec(name, default, description, low, high, read_only)


MPC_PARAMETERS = (
    _spec('sample_period', _MPC.sample_period, 'MPC sample time T and timer period [s]',
          0.01, 1.0),
    _spec('horizon_samples', _MPC.horizon_samples, 'predicted samples N [-]', 1, 200),
    _spec('com_height', _MPC.com_height, 'constant CoM height h [m]', 0.05, 2.0),
    _spec('gravity', _MPC.gravity, 'gravitational acceleration g [m/s^2]', 1.0, 20.0),
    _spec('step_duration', _MPC.step_duration, 'duration of one step [s]', 0.05, 5.0),
    _spec('double_support_ratio', _MPC.double_support_ratio,
          'share of a step in double support [-]', 0.0, 0.95),
    _spec('foot_length', _MPC.foot_length, 'ZMP support rectangle length l [m]', 1e-4, 0.5),
    _spec('foot_width', _MPC.foot_width, 'ZMP support rectangle width w [m]', 1e-4, 0.5),
    _spec('foot_separation', _MPC.foot_separation,
          'minimum lateral distance y_sep between footsteps [m]', 0.0, 1.0),
    _spec('max_foot_speed_x', _MPC.max_foot_speed_x,
          'swing foot speed limit along the support foot [m/s]', 1e-3, 10.0),
    _spec('max_foot_speed_y', _MPC.max_foot_speed_y,
          'swing foot speed limit across the support foot [m/s]', 1e-3, 10.0),
    _spec('max_step_length', _MPC.max_step_length,
          'how far a footstep may land ahead of or behind the one before it, along it '
          '(the reach of the legs; not in the paper, .inf: no limit) [m]', 0.01, math.inf),
    _spec('max_step_width', _MPC.max_step_width,
          'how far apart sideways two successive footsteps may land, more than '
          'foot_separation (.inf: no limit) [m]', 0.01, math.inf),
    _spec('jerk_weight', _MPC.jerk_weight, 'alpha, CoM jerk cost weight [s^6/m^2]',
          1e-12, 1e6, read_only=False),
    _spec('velocity_weight', _MPC.velocity_weight, 'beta, CoM velocity error weight [s^2/m^2]',
          0.0, 1e6, read_only=False),
    _spec('zmp_weight', _MPC.zmp_weight, 'gamma, ZMP to foot centre weight [1/m^2]',
          1e-12, 1e6, read_only=False),
    _spec('mean_velocity_window', _MPC.mean_velocity_window,
          'track the CoM velocity averaged over this window, 0 for instantaneous [s]',
          0.0, 20.0),
    _spec('instant_velocity_weight', _MPC.instant_velocity_weight,
          'with a mean-velocity window, weight of the instantaneous velocity error too '
          '[s^2/m^2]', 0.0, 1e6, read_only=False),
    _spec('footstep_weight', _MPC.footstep_weight,
          'weight of the footstep displacement error against the command [1/m^2]',
          0.0, 1e9, read_only=False),
    _spec('recovery_footstep_weight', _MPC.recovery_footstep_weight,
          'footstep weight while recovering from a push: the footsteps go where the state '
          'needs them [1/m^2]', 0.0, 1e9, read_only=False),
    _spec('recovery_time', _MPC.recovery_time,
          'a push recovery lasts this long after the last push detected, and to the end of '
          'the step it is in then [s]', 0.0, 10.0,
          read_only=False),
    _spec('recovery_step_timings', _MPC.recovery_step_timings,
          'a standing robot that must step to catch a push tries this many durations for '
          'the step (a whole step, then one sample shorter each) with either foot and takes '
          'the cheapest QP (1: a whole step with the foot on the push side) [-]', 1, 100,
          read_only=False),
    _spec('solver_method', _SOLVER.method,
          "QP solver: 'active_set' (dual active set hot-started from the last cycle's "
          "active set, proxsuite when it fails) or 'proxsuite'"),
    _spec('solver_eps_abs', _SOLVER.eps_abs,
          "QP absolute tolerance; the active set's allowed constraint violation [m]",
          1e-14, 1e-2),
    _spec('solver_max_iter', _SOLVER.max_iter, 'proxsuite iteration limit [-]', 1, 100_000),
    _spec('solver_active_set_max_iter', _SOLVER.active_set_max_iter,
          'active-set iteration limit, one row added or removed each [-]', 1, 100_000),
)

LIMIT_PARAMETERS = (
    _spec('max_forward', _LIMITS.max_forward, 'forward and backward speed limit [m/s]',
          0.01, 2.0, read_only=False),
    _spec('max_lateral', _LIMITS.max_lateral, 'sideways speed limit [m/s]', 0.01, 2.0,
          read_only=False),
    _spec('max_yaw_rate', _LIMITS.max_yaw_rate, 'turn rate limit [rad/s]', 0.01, 5.0,
          read_only=False),
    _spec('max_linear_acceleration', _LIMITS.max_linear_acceleration,
          'rate limit of the linear velocity reference [m/s^2]', 0.01, 10.0, read_only=False),
    _spec('max_yaw_acceleration', _LIMITS.max_yaw_acceleration,
          'rate limit of the yaw rate reference [rad/s^2]', 0.01, 20.0, read_only=False),
    _spec('dead_band_linear', _LIMITS.dead_band_linear,
          'linear commands below this are zero [m/s]', 0.0, 0.5, read_only=False),
    _spec('dead_band_yaw', _LIMITS.dead_band_yaw, 'yaw rates below this are zero [rad/s]',
          0.0, 1.0, read_only=False),
    _spec('cmd_vel_timeout', _LIMITS.timeout,
          'a cmd_vel older than this counts as zero [s]', 0.01, 60.0, read_only=False),
)

LIFECYCLE_PARAMETERS = (
    _spec('autostart', True,
          'configure and activate at start-up (off: a lifecycle manager does)'),
)

ROBOT_PARAMETERS = (
    _spec('left_leg_joints', list(LEFT_LEG),
          'left hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll joints'),
    _spec('right_leg_joints', list(RIGHT_LEG),
          'right hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll joints'),
    _spec('left_sole_frame', 'l_sole', 'URDF frame at the centre of the left sole'),
    _spec('right_sole_frame', 'r_sole', 'URDF frame at the centre of the right sole'),
    _spec('robot_description_file', '',
          'URDF of the robot (empty: the latched robot_description topic)'),
    _spec('robot_description_wait', 0.0,
          'with no robot_description_file, how long to wait for robot_description before '
          "using the package's URDF, with a warning (0: as long as it takes) [s]",
          0.0, 600.0),
)

NODE_PARAMETERS = (
    _spec('world_frame', 'odom', 'frame of the published plans'),
    _spec('stance_width', _MPC.foot_separation,
          'lateral distance between the feet when standing at start-up [m]', 0.0, 1.0),
    _spec('cmd_vel_stamped', False, 'subscribe to geometry_msgs/TwistStamped on cmd_vel'),
    _spec('state_feedback', True,
          'correct the MPC state from joint states and IMU (CoM relative to the measured '
          'support foot) instead of running on the prediction alone'),
    _spec('feedback_gain', 0.3, 'blend gain of the measured CoM position into the state [-]',
          0.0, 1.0, read_only=False),
    _spec('feedback_velocity_gain', 0.3,
          'blend gain of the measured CoM velocity into the state [-]', 0.0, 1.0,
          read_only=False),
    _spec('push_threshold', 0.0,
          'a measured capture point this far from the predicted one is a push: recover '
          '(0: never; the push trials use 0.04) [m]', 0.0, 1.0),
    _spec('push_gain', 0.0,
          'blend gain of the measured CoM state when a push is detected, if higher than '
          'the gains above [-]', 0.0, 1.0, read_only=False),
    _spec('replan_rate', 0.0,
          'how often between the MPC samples a push is looked for, re-planning at once '
          'with the first interval shortened; a multiple of 1 / sample_period (0: only at '
          'the samples) [Hz]', 0.0, 500.0),
    _spec('measurement_timeout', 0.2,
          'joint states or IMU older than this are stale; the prediction is used [s]',
          0.01, 10.0),
    _spec('publish_markers', True, 'publish walk/markers for RViz and Foxglove'),
    _spec('odometry_rate', 100.0,
          'rate of the leg odometry on odom, from the latest joint state and IMU; at least '
          'twice the joint state rate is not needed, the double support must be seen '
          '(0: off) [Hz]', 0.0, 1000.0),
    _spec('odometry_frame', 'odom', 'frame of the odometry (the torso start-up pose)'),
    _spec('base_frame', 'body_link',
          "child frame of the odometry and TF: the URDF's root link (the torso), so that "
          "odom joins robot_state_publisher's tree"),
    _spec('publish_tf', True,
          'publish odometry_frame -> base_frame on /tf with the odometry (needs tf2_msgs)'),
    _spec('tf_soles', False,
          'also publish base_frame -> the sole frames from the measured joints, for a stack '
          "without robot_state_publisher (with it, they come from the URDF's tree)"),
    _spec('odometry_imu_yaw', True,
          'the odometry heading from the IMU (else from the chained sole yaws)'),
)

WALK_PLANNER_PARAMETERS = (MPC_PARAMETERS + LIMIT_PARAMETERS + NODE_PARAMETERS
                           + ROBOT_PARAMETERS + LIFECYCLE_PARAMETERS)

_SAMPLER, _SUPERVISOR = SamplerConfig(), SupervisorConfig()
_SERVO, _BALANCE = ServoModel(), BalanceConfig()
_LEGS = LegControllerConfig(joint_order=LEFT_LEG + RIGHT_LEG)

LEG_IK_PARAMETERS = (
    _spec('servo_rate_hz', 1.0 / _SUPERVISOR.period, 'joint command rate [Hz]', 1.0, 1000.0),
    _spec('command_type', 'joint_trajectory',
          'joint_trajectory (trajectory_msgs/JointTrajectory on joint_trajectory) or '
          'forward_position (std_msgs/Float64MultiArray on '
          'forward_position_controller/commands)'),
    _spec('joint_order', list(LEFT_LEG + RIGHT_LEG),
          'order of the joints in the published commands'),
    *ROBOT_PARAMETERS,
    *LIFECYCLE_PARAMETERS,
    _spec('com_height', _MPC.com_height, 'CoM height of the standing pose [m]', 0.05, 2.0),
    _spec('stance_width', _MPC.foot_separation, 'distance between the soles standing [m]',
          0.0, 1.0),
    _spec('step_height', _SAMPLER.step_height, 'swing foot apex height [m]', 0.0, 0.2),
    _spec('quick_step_height', _SAMPLER.quick_step_height,
          'apex height of a swing shorter than quick_swing_duration (a recovery step) [m]',
          0.0, 0.2),
    _spec('quick_swing_duration', _SAMPLER.quick_swing_duration,
          'a swing shorter than this is quick (0: none) [s]', 0.0, 2.0),
    _spec('blend_time', _SAMPLER.blend_time, 'CoM blend time when a new plan arrives [s]',
          0.0, 1.0),
    _spec('com_iterations', 1, 'pelvis-from-CoM fixed-point iterations per command [-]', 1, 10),
    _spec('plan_timeout', _SUPERVISOR.plan_timeout,
          'a plan older than this is stale: finish the step, stand [s]', 0.05, 10.0),
    _spec('startup_ramp_time', _SUPERVISOR.startup_ramp_time,
          'ramp from the measured joint state to the standing pose at start-up [s]', 0.0, 30.0),
    _spec('startup_wait', _SUPERVISOR.startup_wait,
          'how long to wait for joint_states before starting [s]', 0.0, 10.0),
    _spec('servo_compensation', True,
          'command the servos ahead of their lag and gravity sag (the servo model below)'),
    _spec('servo_stiffness', _SERVO.stiffness, 'position servo stiffness k [N m/rad]',
          0.1, 1e4),
    _spec('servo_damping', _SERVO.damping, 'servo and joint damping b [N m s/rad]', 0.0, 1e3),
    _spec('servo_armature', _SERVO.armature, 'reflected rotor inertia J [kg m^2]', 0.0, 10.0),
    _spec('servo_torque_limit', _SERVO.torque_limit,
          'largest torque the compensation may ask of a servo [N m]', 0.01, 1e3),
    _spec('servo_tracking_gain', _SERVO.tracking_gain,
          'share of the measured joint tracking error added to the command [-]', 0.0, 2.0),
    _spec('servo_tracking_filter_time', _SERVO.tracking_filter_time,
          'time constant of the low-pass on that tracking error (0: none) [s]', 0.0, 5.0),
    _spec('balance_feedback', True,
          'correct the torso attitude from imu/data (hip and ankle strategies)'),
    _spec('balance_tilt_gain', _BALANCE.tilt_gain,
          'torso counter-rotation per radian of tilt error [-]', 0.0, 5.0),
    _spec('balance_com_gain', _BALANCE.com_gain,
          'CoM shift per CoM height times tilt error [-]', 0.0, 5.0),
    _spec('balance_rate_time', _BALANCE.rate_time,
          'weight of the gyro rate in the tilt error [s]', 0.0, 1.0),
    _spec('balance_max_tilt', _BALANCE.max_tilt, 'bound on the tilt error used [rad]',
          0.01, 1.0),
    _spec('balance_swing_ramp', _BALANCE.swing_ramp,
          "the swing foot is placed through the torso's measured tilt over the stance "
          'sole, not through the commanded counter-tilt, passing between the two over '
          'this time after lift-off and touchdown (0: off, through the commanded tilt; '
          'the push trials use 0.2) [s]', 0.0, 1.0),
    _spec('ground_slope', _LEGS.ground_slope,
          "land the swing foot on the floor's slope measured under the stance foot"),
    _spec('com_gain', _LEGS.com_gain,
          'share of the measured CoM error from the plan taken off the CoM target [-]',
          0.0, 1.0),
    _spec('com_filter_time', _LEGS.com_filter_time,
          'time constant of the low-pass on that CoM error (0: none) [s]', 0.0, 5.0),
    _spec('heading_gain', _LEGS.heading_gain,
          "share of the IMU's heading error taken off each step's landing yaw [-]", 0.0, 1.0),
    _spec('imu_timeout', _LEGS.imu_timeout,
          'an IMU reading older than this is not used: no balance feedback [s]', 0.001, 10.0),
)


def declare(node: Node, specs: Iterable[ParameterSpec]) -> dict[str, Any]:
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


def frame_id(name: str, value: str) -> str:
    """
    Return a valid TF frame id, or raise.

    :param name: the parameter's name, for the error.
    :param value: the frame id.
    :return: the frame id.
    :raises ConfigError: when empty, with whitespace, or with tf2's forbidden leading slash.
    """
    if not value or value != value.strip() or any(c.isspace() for c in value) \
            or value.startswith('/'):
        raise ConfigError(name, value, 'a non-empty frame id without spaces or a leading /')
    return value


def mpc_config(values: dict[str, Any]) -> MpcConfig:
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
    solver = SolverConfig(method=values['solver_method'], eps_abs=values['solver_eps_abs'],
                          max_iter=values['solver_max_iter'],
                          active_set_max_iter=values['solver_active_set_max_iter'])
    names = [spec.name for spec in MPC_PARAMETERS if not spec.name.startswith('solver_')]
    fields = {name: values[name] for name in names}
    period, step = float(fields['sample_period']), float(fields['step_duration'])
    per_step = round(step / period) if period > 0.0 else 0
    if per_step >= 1 and abs(per_step * period - step) < 1e-9 * max(1.0, step):
        horizon = int(fields['horizon_samples'])
        fields['horizon_samples'] = max(per_step, -(-horizon // per_step) * per_step)
    return MpcConfig(**fields, solver=solver)


def command_limits(values: dict[str, Any]) -> CommandLimits:
    """
    Build the command limits from parameter values.

    :param values: name -> value.
    :return: the validated limits.
    :raises ConfigError: when a value or a relation between values is invalid.
    """
    names = [spec.name for spec in LIMIT_PARAMETERS if spec.name != 'cmd_vel_timeout']
    return CommandLimits(**{name: values[name] for name in names},
                         timeout=values['cmd_vel_timeout'])


def sampler_config(values: dict[str, Any]) -> SamplerConfig:
    """
    Build leg_ik's swing and blending settings from parameter values.

    :param values: name -> value.
    :return: the validated settings.
    """
    return SamplerConfig(step_height=values['step_height'], blend_time=values['blend_time'],
                         quick_step_height=values['quick_step_height'],
                         quick_swing_duration=values['quick_swing_duration'])


def leg_controller_config(values: dict[str, Any]) -> LegControllerConfig:
    """
    Build leg_ik's controller configuration from parameter values.

    :param values: name -> value.
    :return: the validated configuration.
    :raises ConfigError: when a value is invalid.
    """
    servo = None
    if values['servo_compensation']:
        servo = ServoModel(stiffness=values['servo_stiffness'], damping=values['servo_damping'],
                           armature=values['servo_armature'],
                           torque_limit=values['servo_torque_limit'],
                           tracking_gain=values['servo_tracking_gain'],
                           tracking_filter_time=values['servo_tracking_filter_time'])
    balance = None
    if values['balance_feedback']:
        balance = BalanceConfig(tilt_gain=values['balance_tilt_gain'],
                                com_gain=values['balance_com_gain'],
                                rate_time=values['balance_rate_time'],
                                max_tilt=values['balance_max_tilt'],
                                swing_ramp=values['balance_swing_ramp'])
    return LegControllerConfig(
        joint_order=tuple(values['joint_order']), com_height=values['com_height'],
        stance_width=values['stance_width'], com_iterations=values['com_iterations'],
        sampler=sampler_config(values), supervisor=supervisor_config(values), servo=servo,
        balance=balance, imu_timeout=values['imu_timeout'], ground_slope=values['ground_slope'],
        com_gain=values['com_gain'], com_filter_time=values['com_filter_time'],
        heading_gain=values['heading_gain'])


def supervisor_config(values: dict[str, Any]) -> SupervisorConfig:
    """
    Build leg_ik's supervisor timing from parameter values.

    :param values: name -> value.
    :return: the validated timing.
    """
    return SupervisorConfig(period=1.0 / float(values['servo_rate_hz']),
                            plan_timeout=values['plan_timeout'],
                            startup_ramp_time=values['startup_ramp_time'],
                            startup_wait=values['startup_wait'])
