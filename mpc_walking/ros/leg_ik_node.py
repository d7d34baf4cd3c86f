"""
The ``leg_ik`` node: the walk trajectory in, joint commands out at the servo rate.

Wiring only: the callbacks read the plan messages into a
:class:`~mpc_walking.core.trajectory.WalkTrajectory` and store the joint state; the timer asks
the core's :class:`~mpc_walking.core.legs.supervisor.LegSupervisor` for the tick's command
(start-up ramp, tracking, finishing the step, return to standing; always through the joint
limiter) and publishes it.
"""

from __future__ import annotations

from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from mpc_walking.core.legs.balance import TorsoAttitude
from mpc_walking.core.legs.leg_controller import build_leg_supervisor
from mpc_walking.core.legs.supervisor import PlanDecision, ServoState
from mpc_walking.core.timing import is_fresh
from mpc_walking.ros import parameters, qos
from mpc_walking.ros.conversions import (
    com_samples,
    ComSamples,
    contact_schedule,
    PlanHalves,
    PlanMessageError,
    read_plan_bytes,
)
from mpc_walking.ros.diagnostics import level_and_message, RecentEvents, status_array
from mpc_walking.ros.joint_command_serialization import (
    float64_array_bytes,
    JointTrajectoryBytes,
)
from mpc_walking.ros.managed_node import ManagedNode
from mpc_walking.ros.node_time import NodeTime
from mpc_walking.ros.plan_serialization import com_trajectory_bytes, footsteps_bytes
from mpc_walking.ros.robot_description import robot_model
from mpc_walking.ros.run import run_node
from mpc_walking.ros.throttled_log import ThrottledLog
import numpy as np
from numpy.typing import NDArray
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

_THROTTLE = 2.0
COM_HEIGHT_TOLERANCE = 0.005
"""A plan's CoM height this far from leg_ik's standing one is a misconfiguration [m]."""
DIAGNOSTIC_PERIOD = 1.0
"""Period of leg_ik's /diagnostics status [s]."""
DIAGNOSTIC_WINDOW = 3.0
"""Events this recent make the status WARN [s]."""
_DECISION_WARNINGS = {
    PlanDecision.NOT_CONTINUOUS: 'a plan that does not continue the tracked one ignored (a '
                                 'second walk_planner on these topics, or a restarted one)',
    PlanDecision.NOT_AT_STANCE: 'standing: a plan that does not start from the stance '
                                '(mid-stride) not entered; waiting for the planner to stand',
    PlanDecision.CLOSING_STANCE: 'closing the stance after the plans stopped: plans wait',
}


def _in_order(names: Any, values: Any, order: tuple[str, ...]
              ) -> NDArray[np.float64] | None:
    """Return a JointState field in ``order``: None unless one per name, complete, finite."""
    if len(names) != len(values):
        return None
    by_name = dict(zip(names, values))
    if not all(name in by_name for name in order):
        return None
    ordered = np.array([by_name[name] for name in order], dtype=float)
    return ordered if np.all(np.isfinite(ordered)) else None


class LegIkNode(ManagedNode):
    """
    Turn walk trajectories into leg joint commands.

    A managed (lifecycle) node; it comes up active unless ``autostart`` is off.

    :param kwargs: passed to :class:`rclpy.node.Node`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('leg_ik', **kwargs)
        settings = parameters.leg_ik_config(parameters.declare(self,
                                                               parameters.LEG_IK_PARAMETERS))
        self.config = settings
        self._log = ThrottledLog(self.get_logger(), _THROTTLE)
        self.command_type = settings.node.command_type
        config = settings.controller
        self.joint_order = config.joint_order
        self.robot_model = robot_model(settings.robot, self)
        self.supervisor = build_leg_supervisor(self.robot_model, config)
        self._imu_timeout = config.imu_timeout
        self._com_height = config.com_height
        self.rejected_plans = 0
        self.rejected_imu = 0
        self.late_ticks = 0
        self._last_tick: float | None = None
        self._halves = PlanHalves()
        self._measured: NDArray[np.float64] | None = None
        self._measured_velocity: NDArray[np.float64] | None = None
        self._attitude: tuple[float, TorsoAttitude] | None = None

        # Raw: the plans are read from their bytes (a fifth of the node's load as objects).
        self.create_subscription(MultiDOFJointTrajectory, 'walk/com_trajectory',
                                 self._on_com, qos.PLAN, raw=True)
        self.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps', self._on_footsteps,
                                 qos.PLAN, raw=True)
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, qos.SENSOR)
        self.create_subscription(Imu, 'imu/data', self._on_imu, qos.SENSOR)
        # The emergency stop: True freezes the joints; only a reset (with it released)
        # lets them move again.
        self._stop_asserted = False
        self._stop_requested = self._reset_requested = False
        self.create_subscription(Bool, 'emergency_stop', self._on_emergency_stop, qos.STATE)
        self.create_service(Trigger, 'emergency_stop_reset', self._on_reset)
        if self.command_type == 'joint_trajectory':
            self._publisher = self.create_publisher(JointTrajectory, 'joint_trajectory',
                                                    qos.JOINT_COMMAND)
        else:
            self._publisher = self.create_publisher(
                Float64MultiArray, 'forward_position_controller/commands', qos.JOINT_COMMAND)
        self._period = self.supervisor.config.period
        self._command_bytes = JointTrajectoryBytes(tuple(self.joint_order), self._period)
        self._time = NodeTime(self, self._period)
        self._timer = self.create_timer(self._period, self._on_timer)
        self._plan_topic = self.resolve_topic_name('walk/com_trajectory')
        self._decisions_seen = sum(self.supervisor.decisions.values())
        self._recent = RecentEvents(round(DIAGNOSTIC_WINDOW / DIAGNOSTIC_PERIOD))
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                      qos.DIAGNOSTICS)
        self._diagnostics_timer = self.create_timer(DIAGNOSTIC_PERIOD, self._on_diagnostics)
        # What became of the plans, for the planner: refused as not starting from the
        # stance, it starts over from one (after a plan outage, or this node restarted).
        self._plans_pub = self.create_publisher(String, 'walk/plan_decision', qos.STATE)
        self._decision_sent: PlanDecision | None = None
        # With a plan refused as not continuous, the plan the legs follow instead (the last
        # one of a planner that went silent, a restarted one's predecessor): the planner
        # plans its continuation.
        self._followed_com_pub = self.create_publisher(
            MultiDOFJointTrajectory, 'walk/legs/com_trajectory', qos.PLAN)
        self._followed_footsteps_pub = self.create_publisher(
            MultiDOFJointTrajectory, 'walk/legs/footsteps', qos.PLAN)
        self._plan_frame = ''
        self.manage([self._timer], settings.lifecycle.autostart)
        self.get_logger().info(f'leg_ik: {len(self.joint_order)} joints at '
                               f'{1.0 / self._period:g} Hz ({self.command_type})')

    # The lifecycle.
    def busy(self) -> str | None:
        """Return why the legs may not stop now (a step under way or planned), or None."""
        now = self._time.now()
        if now is None or not self.supervisor.is_stepping(now):
            return None
        return 'the robot steps: stop the walk first, deactivate once it stands'

    def resume(self) -> None:
        """Count no late tick for the time inactive."""
        self._last_tick = None

    # Callbacks: convert, validate and store; a trajectory once both halves of a cycle are in.
    def _on_com(self, data: bytes) -> None:
        def read(raw: bytes) -> ComSamples:
            decoded = read_plan_bytes(raw, 'walk/com_trajectory')
            self._plan_frame = decoded.frame_id
            return com_samples(decoded)
        self._receive(read, data)

    def _on_footsteps(self, data: bytes) -> None:
        self._receive(lambda raw: contact_schedule(read_plan_bytes(raw, 'walk/footsteps')),
                      data)

    def _receive(self, read: Callable[[bytes], Any], msg: bytes) -> None:
        if self._time.now() is None:
            return  # (reading the clock first maps the stamp after any jump)
        try:
            half = read(msg)
        except PlanMessageError as error:
            self.rejected_plans += 1
            self._log.warning('rejected', f'plan rejected: {error}')
            return
        trajectory = self._halves.add(half)
        if trajectory is not None:
            height = float(trajectory.com_position[0, 2])
            if abs(height - self._com_height) > COM_HEIGHT_TOLERANCE:
                # The standing pose (start-up, stale plans) is built for leg_ik's own height.
                self._log.warning(
                    'height', f'the plan walks at a CoM height of {height:.3f} m, leg_ik stands '
                    f'at {self._com_height:.3f} m (com_height): set both alike')
            # Plans are stamped on ROS time; the supervisor lives on this node's timeline.
            self.supervisor.receive(trajectory.shifted(self._time.timeline.offset))

    def _on_joint_state(self, msg: JointState) -> None:
        self._measured = _in_order(msg.name, msg.position, self.joint_order)
        # Velocities are optional in JointState: without them the servo compensation adds
        # no damping.
        self._measured_velocity = (None if self._measured is None
                                   else _in_order(msg.name, msg.velocity, self.joint_order))

    def _on_imu(self, msg: Imu) -> None:
        q, w = msg.orientation, msg.angular_velocity
        attitude = TorsoAttitude.from_imu(np.array([q.x, q.y, q.z, q.w]),
                                          np.array([w.x, w.y, w.z]))
        if attitude is None:
            self.rejected_imu += 1
            self._log.warning('imu', 'imu/data with a non-finite or non-unit orientation '
                              'ignored: no balance feedback')
            return
        now = self._time.now()
        if now is not None:
            self._attitude = (now, attitude)

    def _on_emergency_stop(self, msg: Bool) -> None:
        self._stop_asserted = bool(msg.data)
        if self._stop_asserted:
            self._stop_requested = True

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        if self._stop_asserted:
            response.success = False
            response.message = 'emergency_stop is still asserted: release it first'
        elif not (self.supervisor.stopped or self._stop_requested):
            response.success = True
            response.message = 'not stopped'
        else:
            self._reset_requested = True
            response.success = True
            response.message = 'reset: ramping to the standing pose, then standing'
        return response

    # The servo loop.
    def _on_timer(self) -> None:
        now = self._time.now()
        if now is None:
            return  # nothing is commanded from a clock that has not started
        if self._stop_requested:
            self._stop_requested = False
            self.supervisor.emergency_stop()
            self.get_logger().error('emergency stop: joints frozen until '
                                    'emergency_stop_reset')
        elif self._reset_requested:
            self._reset_requested = False
            self.supervisor.reset_stop(now)
            self.get_logger().info('emergency stop reset: back to the standing pose')
        if self._last_tick is not None and now - self._last_tick > 1.5 * self._period:
            # A servo loop that runs late feeds the balance feedback stale: worth a warning.
            self.late_ticks += 1
        self._last_tick = now
        previous = self.supervisor.state
        attitude = None
        if self._attitude is not None and is_fresh(self._attitude[0], now, self._imu_timeout):
            attitude = self._attitude[1]
        command = self.supervisor.tick(now, self._measured, attitude, self._measured_velocity)
        if command is None:
            return
        if command.state is ServoState.HOLDING:
            self._log.error('holding', f'holding the last command: {command.error}')
        elif command.state is ServoState.RETURNING and previous is not ServoState.RETURNING:
            self.get_logger().warning('plans stopped: closing the stance, then standing')
        decisions = sum(self.supervisor.decisions.values())
        if decisions != self._decisions_seen:
            self._decisions_seen = decisions
            decision = self.supervisor.plan_decision
            warning = None if decision is None else _DECISION_WARNINGS.get(decision)
            if warning is not None:
                self._log.warning(warning, warning)
            if decision is not None and decision is not self._decision_sent:
                self._decision_sent = decision
                self._plans_pub.publish(String(data=decision.value))
            if decision is PlanDecision.NOT_CONTINUOUS:
                self._publish_followed()
        self._publish(command.positions, command.velocities)

    def _on_diagnostics(self) -> None:
        supervisor = self.supervisor
        counts = {d.value: n for d, n in supervisor.decisions.items()}
        recent = self._recent.update({**counts, 'malformed': self.rejected_plans,
                                      'imu': self.rejected_imu, 'late': self.late_ticks})
        errors, warnings = [], []
        if supervisor.state is ServoState.HOLDING:
            errors.append('holding the last command: the pose cannot be computed')
        if supervisor.stopped:
            errors.append('emergency stop: joints frozen until emergency_stop_reset')
        for decision, text in _DECISION_WARNINGS.items():
            if recent[decision.value]:
                warnings.append(f'{recent[decision.value]} x {text}')
        if recent['malformed']:
            warnings.append(f'{recent["malformed"]} malformed plan messages rejected')
        if recent['late']:
            warnings.append(f'{recent["late"]} servo ticks late (over 1.5 periods) recently')
        if recent['imu']:
            warnings.append(f'{recent["imu"]} IMU readings rejected: no balance feedback')
        planners = self.count_publishers(self._plan_topic)
        if planners > 1:
            warnings.append(f'{planners} publishers on {self._plan_topic}: a second '
                            'walk_planner?')
        if self._measured is None:
            warnings.append('no valid joint state: open loop')
        level, message = level_and_message(errors, warnings, supervisor.state.value)
        values = {'state': supervisor.state.value,
                  'last_plan': 'none' if supervisor.plan_decision is None
                  else supervisor.plan_decision.value,
                  'plan_publishers': str(planners),
                  'malformed_plans': str(self.rejected_plans),
                  'rejected_imu': str(self.rejected_imu),
                  'late_ticks': str(self.late_ticks),
                  **{f'plans_{k}': str(v) for k, v in counts.items()}}
        self._diagnostics_pub.publish(status_array(
            self.get_clock().now().to_msg(), self.get_fully_qualified_name(), 'legs', level,
            message, values))

    def _publish_followed(self) -> None:
        """Publish the plan the legs follow, on ROS time (walk/legs/*)."""
        followed = self.supervisor.tracked_plan
        if followed is None:
            return
        trajectory = followed.shifted(-self._time.timeline.offset)
        stamp = Time(nanoseconds=round(trajectory.start * 1e9)).to_msg()
        self._followed_com_pub.publish(com_trajectory_bytes(trajectory, stamp,
                                                            self._plan_frame))
        self._followed_footsteps_pub.publish(footsteps_bytes(trajectory, stamp,
                                                             self._plan_frame))

    def _publish(self, positions: NDArray[np.float64], velocities: NDArray[np.float64]) -> None:
        # As CDR bytes: a message object and its conversion cost 6 % of a core at 200 Hz.
        if self.command_type == 'forward_position':
            self._publisher.publish(float64_array_bytes(positions))
            return
        self._publisher.publish(self._command_bytes(self.get_clock().now().to_msg(), positions,
                                                    velocities))


def main(args: list[str] | None = None) -> None:
    """
    Run the node until shutdown (``ros2 run mpc_walking leg_ik``).

    :param args: command-line arguments (ROS arguments included).
    """
    run_node(LegIkNode, 'leg_ik', args)


if __name__ == '__main__':
    main()
