"""
The ``mujoco_sim`` node: the physics simulation of the robot as a ROS robot.

It owns the clock: it publishes ``/clock`` (the walking nodes run with
``use_sim_time: true``), ``joint_states`` and ``imu/data`` every step, and the ground truth
on ``sim/ground_truth`` (nav_msgs/Odometry of the torso, for evaluation only). It takes
joint commands as trajectory_msgs/JointTrajectory on ``joint_trajectory`` or
std_msgs/Float64MultiArray on ``forward_position_controller/commands`` (in ``joint_order``),
and pushes on ``sim/push`` (geometry_msgs/Wrench, the force applied for ``push_duration``).

Pacing: in ``lockstep`` it never steps past a command that is due (it waits, up to
``lockstep_timeout`` of wall time, for the command stamped with the current step), so the
loop runs as fast as the nodes keep up; ``real_time_factor`` > 0 also caps it at that
multiple of real time. Bad commands (NaN, unknown joints) are rejected with a throttled
warning and the servos keep their last targets.
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Any

from geometry_msgs.msg import Twist, Wrench
from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.leg_controller import LEFT_LEG, RIGHT_LEG
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import contact_schedule_from_msg, PlanMessageError
from mpc_walking.ros.node_settings import RobotSettings
from mpc_walking.ros.parameters import build, declare, parameter
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.run import run_node
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.model import DEFAULT_SOLES
from mpc_walking.sim.simulator import Simulator
from mpc_walking.sim.video import planned_steps, VideoRecorder
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

_THROTTLE = 2.0
_SIM = SimConfig()
INITIAL_POSES = ('standing', 'zero')
"""The legs bent for the walking controller's CoM height, or every joint at zero."""


@dataclass(frozen=True)
class SimNodeSettings:
    """
    mujoco_sim's own settings (the simulated robot's variations are :class:`SimConfig`).

    :param robot_description_file: URDF of the robot (empty: the package default).
    :param joint_order: joint order of forward_position_controller/commands.
    :param step_period: simulated time per step and per published state [s].
    :param lockstep: wait for the joint command due at each step.
    :param lockstep_timeout: longest wall-clock wait for a command [s].
    :param real_time_factor: at most this multiple of real time (0: no cap) [-].
    :param ground_truth_rate_hz: sim/ground_truth rate [Hz].
    :param push_duration: how long a sim/push force acts [s].
    :param initial_pose: 'standing' (legs bent for the walking controller's CoM height) or
        'zero'.
    :param initial_com_height: CoM height of the standing initial pose [m].
    :param initial_stance_width: distance between the soles in that pose [m].
    :param left_leg_joints: the left leg's joints, hip yaw to ankle roll (the standing pose).
    :param right_leg_joints: the same on the right.
    :param left_sole_frame: URDF frame at the centre of the left sole.
    :param right_sole_frame: URDF frame at the centre of the right sole.
    :param video_file: MP4 to render to (empty: none).
    :param video_fps: video frame rate [Hz].
    :raises ConfigError: when the initial pose is neither.
    """

    robot_description_file: str = ''
    joint_order: tuple[str, ...] = LEFT_LEG + RIGHT_LEG
    step_period: float = 0.005
    lockstep: bool = True
    lockstep_timeout: float = 0.5
    real_time_factor: float = 0.0
    ground_truth_rate_hz: float = 100.0
    push_duration: float = 0.1
    initial_pose: str = INITIAL_POSES[0]
    initial_com_height: float = ROBOT_GAIT.com_height
    initial_stance_width: float = ROBOT_GAIT.foot_separation
    left_leg_joints: tuple[str, ...] = LEFT_LEG
    right_leg_joints: tuple[str, ...] = RIGHT_LEG
    left_sole_frame: str = DEFAULT_SOLES['left']
    right_sole_frame: str = DEFAULT_SOLES['right']
    video_file: str = ''
    video_fps: float = 30.0

    def __post_init__(self) -> None:
        if self.initial_pose not in INITIAL_POSES:
            raise ConfigError('initial_pose', self.initial_pose, ' or '.join(INITIAL_POSES))


_NODE = SimNodeSettings()


MUJOCO_SIM_PARAMETERS = (
    parameter(_NODE, 'robot_description_file', 'URDF of the robot (empty: the package default)'),
    parameter(_NODE, 'joint_order', 'joint order of forward_position_controller/commands'),
    parameter(_NODE, 'step_period', 'simulated time per step and per published state [s]',
              0.001, 0.1),
    parameter(_NODE, 'lockstep', 'wait for the joint command due at each step'),
    parameter(_NODE, 'lockstep_timeout', 'longest wall-clock wait for a command [s]', 0.001, 10.0),
    parameter(_NODE, 'real_time_factor', 'at most this multiple of real time (0: no cap) [-]',
              0.0, 1000.0),
    parameter(_NODE, 'ground_truth_rate_hz', 'sim/ground_truth rate [Hz]', 1.0, 1000.0),
    parameter(_NODE, 'push_duration', 'how long a sim/push force acts [s]', 0.001, 10.0),
    parameter(_NODE, 'initial_pose',
              "'standing' (legs bent for the walking controller's CoM height) or 'zero'"),
    parameter(_NODE, 'initial_com_height', 'CoM height of the standing initial pose [m]',
              0.1, 1.0),
    parameter(_NODE, 'initial_stance_width', 'distance between the soles in that pose [m]',
              0.0, 1.0),
    parameter(_NODE, 'left_leg_joints',
              "the left leg's joints, hip yaw to ankle roll (the standing pose)"),
    parameter(_NODE, 'right_leg_joints', "the right leg's joints, hip yaw to ankle roll"),
    parameter(_NODE, 'left_sole_frame', 'URDF frame at the centre of the left sole'),
    parameter(_NODE, 'right_sole_frame', 'URDF frame at the centre of the right sole'),
    parameter(_NODE, 'video_file', 'MP4 to render to (empty: none; needs MUJOCO_GL=egl)'),
    parameter(_NODE, 'video_fps', 'video frame rate [Hz]', 1.0, 120.0),
    parameter(_SIM, 'friction', 'floor friction coefficient [-]', 0.01, 5.0),
    parameter(_SIM, 'floor_tilt', 'floor slope about the world y axis [rad]', -0.3, 0.3),
    parameter(_SIM, 'servo_kp', 'position servo stiffness [N m/rad]', 0.1, 1000.0),
    parameter(_SIM, 'servo_damping', 'joint damping [N m s/rad]', 0.0, 100.0),
    parameter(_SIM, 'servo_gain_scale', 'factor on the servo stiffness [-]',
              0.1, 10.0),
    parameter(_SIM, 'servo_damping_scale', 'factor on the joint damping [-]',
              0.0, 10.0),
    parameter(_SIM, 'command_latency', 'command to servo delay [s]', 0.0, 0.5),
    parameter(_SIM, 'gyro_noise', 'gyro white noise, standard deviation [rad/s]',
              0.0, 1.0),
    parameter(_SIM, 'gyro_bias', 'gyro bias on each axis [rad/s]', -1.0, 1.0),
    parameter(_SIM, 'accel_noise',
              'accelerometer white noise, standard deviation [m/s^2]', 0.0, 10.0),
    parameter(_SIM, 'accel_bias', 'accelerometer bias on each axis [m/s^2]',
              -10.0, 10.0),
    parameter(_SIM, 'payload_mass', 'mass fixed on top of the torso [kg]', 0.0, 5.0),
    parameter(_SIM, 'seed', 'sensor noise, drawn masses and bumps seed [-]', 0, 2 ** 31 - 1),
    parameter(_SIM, 'servo_torque_limit', 'servo torque saturation [N m]',
              0.01, 100.0),
    parameter(_SIM, 'armature', 'reflected rotor inertia of each joint [kg m^2]',
              0.0, 1.0),
    parameter(_SIM, 'frictionloss', 'dry friction of each joint [N m]', 0.0, 10.0),
    parameter(_SIM, 'backlash', 'gearbox play of each servo, whole width [rad]',
              0.0, 0.1),
    parameter(_SIM, 'encoder_ticks',
              'joint encoder ticks per revolution (0: exact) [-]', 0, 1 << 20),
    parameter(_SIM, 'latency_jitter',
              'up to this much more command latency, uniform, in order [s]', 0.0, 0.5),
    parameter(_SIM, 'joint_state_period',
              'the encoders are sampled this often (0: every physics step) [s]', 0.0, 0.1),
    parameter(_SIM, 'joint_state_delay',
              'a joint sample is read this long after it was taken [s]', 0.0, 0.5),
    parameter(_SIM, 'imu_period',
              'the IMU is sampled this often (0: every physics step) [s]', 0.0, 0.1),
    parameter(_SIM, 'imu_delay', 'an IMU sample is read this long after it was taken [s]',
              0.0, 0.5),
    parameter(_SIM, 'link_mass_spread',
              "each link's mass scaled by a factor in [1 - spread, 1 + spread] [-]", 0.0, 0.5),
    parameter(_SIM, 'torso_com_offset', "shift of the torso's CoM in its frame, x y z [m]"),
    parameter(_SIM, 'pyramidal_cone', 'pyramidal friction cones (else elliptic)'),
    parameter(_SIM, 'contact_condim', 'contact dimensionality: 3, 4 or 6 [-]', 3, 6),
    parameter(_SIM, 'contact_timeconst', "the contacts' time constant (solref) [s]", 0.002, 1.0),
    parameter(_SIM, 'contact_dampratio', "the contacts' damping ratio [-]",
              0.01, 10.0),
    parameter(_SIM, 'contact_solimp',
              "the contacts' impedance d0, dwidth, width (solimp) [-, -, m]"),
    parameter(_SIM, 'bump_height', 'bumps on the floor up to this high (0: none) [m]',
              0.0, 0.05),
    parameter(_SIM, 'bump_count', 'how many bumps over 4 m x 4 m [-]', 0, 1000),
)


_OP3_LEGS = (LegSpec(LEFT_LEG, DEFAULT_SOLES['left']), LegSpec(RIGHT_LEG, DEFAULT_SOLES['right']))


def standing_pose(urdf: str, com_height: float, stance_width: float = 0.1,
                  left: LegSpec = _OP3_LEGS[0], right: LegSpec = _OP3_LEGS[1]
                  ) -> dict[str, float]:
    """
    Return the leg joints of the standing pose for a CoM height.

    :param urdf: the robot description.
    :param com_height: [m].
    :param stance_width: distance between the soles [m].
    :param left: the left leg's joints and sole frame.
    :param right: the right leg's.
    :return: joint name -> position [rad].
    """
    from mpc_walking.core.legs.whole_body import JointSpacePose, standing_targets, WholeBodyIk
    from mpc_walking.core.robot.robot_model import RobotModel

    model = RobotModel(urdf, left, right)
    joints = left.joints + right.joints
    pose = JointSpacePose(WholeBodyIk(model, 20), joints)
    return dict(zip(joints, pose(standing_targets(com_height, stance_width)).tolist()))


class MujocoSimNode(Node):
    """
    Simulate the robot and serve it over ROS.

    :param kwargs: passed to :class:`rclpy.node.Node`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('mujoco_sim', **kwargs)
        values = declare(self, MUJOCO_SIM_PARAMETERS)
        self.config = build(SimConfig, MUJOCO_SIM_PARAMETERS, values)
        settings = build(SimNodeSettings, MUJOCO_SIM_PARAMETERS, values)
        urdf = robot_description_path(settings.robot_description_file)
        self.sim = Simulator(urdf, self.config, {'left': settings.left_sole_frame,
                                                 'right': settings.right_sole_frame})
        robot = RobotSettings(settings.left_leg_joints, settings.right_leg_joints,
                              settings.left_sole_frame, settings.right_sole_frame)
        legs = (robot.left, robot.right)
        initial = (standing_pose(str(urdf), settings.initial_com_height,
                                 settings.initial_stance_width, *legs)
                   if settings.initial_pose == 'standing' else {})
        self.sim.reset(initial)
        self._period = settings.step_period
        self._lockstep = settings.lockstep
        self._timeout = settings.lockstep_timeout
        self._factor = settings.real_time_factor
        self._push_duration = settings.push_duration
        self._joint_order = settings.joint_order
        self._truth_every = max(1, round(1.0 / (settings.ground_truth_rate_hz * self._period)))
        self._known = set(self.sim.joint_names)
        self.rejected_commands = 0
        self.steps = 0
        self._last_command_time: float | None = None
        self._waiting_since: float | None = None
        self._wall_start = time.monotonic()
        self.video = (VideoRecorder(self.sim, settings.video_file, settings.video_fps)
                      if settings.video_file else None)

        self._clock_pub = self.create_publisher(ClockMsg, '/clock', 10)
        self._states = self.create_publisher(JointState, 'joint_states', qos.SENSOR)
        self._imu = self.create_publisher(Imu, 'imu/data', qos.SENSOR)
        self._truth = self.create_publisher(Odometry, 'sim/ground_truth', qos.SENSOR)
        self.create_subscription(JointTrajectory, 'joint_trajectory', self._on_trajectory,
                                 qos.JOINT_COMMAND)
        self.create_subscription(Float64MultiArray, 'forward_position_controller/commands',
                                 self._on_forward, qos.JOINT_COMMAND)
        self.create_subscription(Wrench, 'sim/push', self._on_push, qos.COMMAND)
        if self.video is not None:
            # What the video shows beside the robot: the command and the planned footsteps.
            self.create_subscription(Twist, 'cmd_vel', self._on_cmd_vel, qos.COMMAND)
            self.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps',
                                     self._on_footsteps, qos.PLAN)
        # The simulator owns simulated time: it is paced by the wall clock.
        self._timer = self.create_timer(min(self._period, 0.001), self._on_timer,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._publish_state()
        self.get_logger().info(f'mujoco_sim: {len(self.sim.joint_names)} servos, '
                               f'{1.0 / self._period:g} Hz steps, lockstep {self._lockstep}')

    # Callbacks: validate and store (the simulator applies commands after its latency).
    def _on_trajectory(self, msg: JointTrajectory) -> None:
        if not msg.points:
            return self._reject('a joint_trajectory without points')
        self._command(list(msg.joint_names), np.asarray(msg.points[0].positions, dtype=float),
                      Time.from_msg(msg.header.stamp).nanoseconds * 1e-9)

    def _on_cmd_vel(self, msg: Twist) -> None:
        if self.video is not None:
            self.video.command = (msg.linear.x, msg.linear.y, msg.angular.z)

    def _on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        if self.video is None:
            return
        try:
            schedule = contact_schedule_from_msg(msg)
        except PlanMessageError:
            return   # the planner's business: nothing to draw
        first = schedule.steps[0].side if schedule.steps else None
        self.video.plan = planned_steps(schedule.feet, [s.target for s in schedule.steps],
                                        first)

    def _on_forward(self, msg: Float64MultiArray) -> None:
        self._command(list(self._joint_order), np.asarray(msg.data, dtype=float), None)

    def _command(self, names: list[str], positions: np.ndarray, stamp: float | None) -> None:
        if len(names) != len(positions) or not set(names) <= self._known:
            return self._reject('a command with unknown joints or a wrong length')
        if not np.all(np.isfinite(positions)):
            return self._reject('a command with NaN or infinite positions')
        self.sim.command(names, positions)
        self._last_command_time = self.sim.time if stamp is None or stamp <= 0.0 else stamp

    def _reject(self, what: str) -> None:
        self.rejected_commands += 1
        self.get_logger().warning(f'{what} rejected: the servos keep their targets',
                                  throttle_duration_sec=_THROTTLE)

    def _on_push(self, msg: Wrench) -> None:
        force = np.array([msg.force.x, msg.force.y, msg.force.z])
        if not np.all(np.isfinite(force)) or np.linalg.norm(force) > 1000.0:
            return self._reject('a push that is not finite or beyond 1000 N')
        self.sim.push(force, self._push_duration)
        self.get_logger().info(f'push {force.tolist()} N for {self._push_duration} s')

    # The step.
    def _on_timer(self) -> None:
        now = time.monotonic()
        if self._factor > 0.0 and self.sim.time > (now - self._wall_start) * self._factor:
            return
        if self._lockstep and self._last_command_time is not None:
            due = self.sim.time - 0.5 * self._period
            if self._last_command_time < due:
                if self._waiting_since is None:
                    self._waiting_since = now
                if now - self._waiting_since < self._timeout:
                    return
        self._waiting_since = None
        self.sim.step(self._period)
        self.steps += 1
        if self.video is not None:
            self.video.maybe_capture()
        self._publish_state()

    def _publish_state(self) -> None:
        t = self.sim.time
        stamp = Time(nanoseconds=round(t * 1e9)).to_msg()
        self._clock_pub.publish(ClockMsg(clock=stamp))
        reading = self.sim.sensors()
        state = JointState(name=list(reading.joint_names), position=reading.positions.tolist(),
                           velocity=reading.velocities.tolist(),
                           effort=reading.efforts.tolist())
        state.header.stamp = stamp
        self._states.publish(state)
        imu = Imu()
        imu.header.stamp = stamp
        imu.header.frame_id = 'imu_link'
        x, y, z, w = reading.orientation
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = x, y, z, w
        gx, gy, gz = reading.angular_velocity
        imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = gx, gy, gz
        ax, ay, az = reading.linear_acceleration
        imu.linear_acceleration.x = ax
        imu.linear_acceleration.y = ay
        imu.linear_acceleration.z = az
        self._imu.publish(imu)
        if self.steps % self._truth_every == 0:
            self._truth.publish(self._odometry(stamp))

    def _odometry(self, stamp: Any) -> Odometry:
        truth = self.sim.ground_truth()
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = 'world'
        msg.child_frame_id = 'body_link'
        p, q = truth.base_position, truth.base_orientation
        msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = p
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        v, w = truth.base_linear_velocity, truth.base_angular_velocity
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = v
        msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = w
        return msg

    def destroy_node(self) -> None:
        """Close the video, then the node."""
        if self.video is not None:
            self.video.close()
            self.video = None
        super().destroy_node()

    @property
    def fallen(self) -> bool:
        """Return True when the simulated robot has fallen."""
        return self.sim.fallen()


def main(args: list[str] | None = None) -> None:
    """
    Run the node until shutdown (``ros2 run mpc_walking mujoco_sim``).

    :param args: command-line arguments (ROS arguments included).
    """
    run_node(MujocoSimNode, 'mujoco_sim', args)


if __name__ == '__main__':
    main()
