"""
The ``walk_planner`` node: cmd_vel in, the MPC at 1/T Hz, plans and diagnostics out.

Callbacks only convert and store; the timer (on the node's clock, so sim time works) runs
the command filter, the MPC and the publishers. Bad commands are rejected or clamped with a
throttled warning and counted in /diagnostics; a failed QP still yields a finite plan.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped
from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.leg_odometry import LegOdometry
from mpc_walking.core.estimation.state_estimator import StateEstimator
from mpc_walking.core.estimation.state_feedback import (
    FeedbackStatus,
    fresh_estimate,
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
)
from mpc_walking.core.geometry import rotation_quaternion
from mpc_walking.core.legs.supervisor import PlanDecision
from mpc_walking.core.planning.command_filter import CommandFilter, CommandStatus
from mpc_walking.core.planning.command_gate import CommandGate
from mpc_walking.core.planning.cycle_budget import require_cycle_budget
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.planning.walking_state import WalkingPhase, WalkingState
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
from mpc_walking.ros import parameters, qos
from mpc_walking.ros.conversions import (
    com_samples,
    ComSamples,
    contact_schedule,
    ContactSchedule,
    odometry_values,
    PlanHalves,
    PlanMessageError,
    read_plan_bytes,
    twist_to_command,
)
from mpc_walking.ros.diagnostics import (
    planner_problems,
    planner_status,
    PlannerCounters,
    RecentEvents,
    status_array_bytes,
)
from mpc_walking.ros.managed_node import ManagedNode
from mpc_walking.ros.markers import markers_msg
from mpc_walking.ros.node_time import NodeTime
from mpc_walking.ros.plan_serialization import (
    com_trajectory_bytes,
    footsteps_bytes,
    odometry_bytes,
)
from mpc_walking.ros.robot_description import robot_model
from mpc_walking.ros.run import run_node
from mpc_walking.ros.throttled_log import ThrottledLog
from mpc_walking.ros.transforms import TfPublisher
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

_THROTTLE = 2.0  # seconds between repeated warnings
DIAGNOSTIC_WINDOW = 2.0
"""Events this recent (rejected commands, deadline misses...) make the status WARN [s]."""
GRAPH_CHECK_PERIOD = 1.0
"""Period of the checks of who else publishes on the node's topics [s]."""
GRAPH_WARNING_PERIOD = 10.0
"""Shortest time between two warnings of one graph problem [s]."""


def _type_name(msg_type: type) -> str:
    """Return a message class's ROS type name, e.g. ``geometry_msgs/msg/Twist``."""
    module = msg_type.__module__.split('.')[0]
    return f'{module}/msg/{msg_type.__name__}'


class WalkPlannerNode(ManagedNode):
    """
    Run the walking MPC on velocity commands and publish its plans.

    A managed (lifecycle) node; it comes up active unless ``autostart`` is off.

    :param kwargs: passed to :class:`rclpy.node.Node` (context, parameter overrides...).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('walk_planner', **kwargs)
        self._values = parameters.declare(self, parameters.WALK_PLANNER_PARAMETERS)
        self._log = ThrottledLog(self.get_logger(), _THROTTLE)
        self._graph_log = ThrottledLog(self.get_logger(), GRAPH_WARNING_PERIOD)
        # Invalid start-up parameters raise ConfigError here, before anything runs.
        self.config = settings = parameters.walk_planner_config(self._values)
        config, node = settings.mpc, settings.node
        self._filter = CommandFilter(settings.limits)
        self._gate = CommandGate()
        self._gate_changed = False
        half = node.stance_width / 2.0
        self.planner = WalkPlanner(config, Footstep(0.0, half, 0.0, Side.LEFT),
                                   Footstep(0.0, -half, 0.0, Side.RIGHT))
        self._frame = node.world_frame
        # A horizon valid in itself may still be too long for this computer: refused here.
        # (Kept: the median cycle time measured at start-up [s].)
        cycle = self.startup_cycle_time = require_cycle_budget(config, 2.0 * half)
        self._pending: dict[str, parameters.ParameterValue] = {}
        self._time = NodeTime(self, config.sample_period)
        self.counters = PlannerCounters()
        self._last_cycle: float | None = None
        self._clock_jumps = 0
        self._joints: JointMeasurement | None = None
        self._imu: ImuMeasurement | None = None
        model = self.robot_model = robot_model(settings.robot, self)
        self._leg_joints = tuple(n for spec in model.legs.values() for n in spec.joints)
        self._feedback = (StateFeedback.from_config(StateEstimator(model), settings.feedback,
                                                    config.omega)
                          if node.state_feedback else None)
        self._feedback_status = FeedbackStatus.OFF
        self.add_on_set_parameters_callback(self._on_set_parameters)

        command_type = TwistStamped if node.cmd_vel_stamped else Twist
        self._cmd_topic = self.create_subscription(command_type, 'cmd_vel', self._on_cmd_vel,
                                                   qos.COMMAND).topic_name
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, qos.SENSOR)
        self.create_subscription(Imu, 'imu/data', self._on_imu, qos.SENSOR)
        self.create_subscription(String, 'walk/plan_decision', self._on_plan_decision,
                                 qos.STATE)
        self._legs_refuse = False
        self._legs_closing = False
        self._closing_restands = 0
        # What the legs follow when they refuse the plans: planned on from (take_over).
        self.create_subscription(MultiDOFJointTrajectory, 'walk/legs/com_trajectory',
                                 self._on_followed_com, qos.PLAN, raw=True)
        self.create_subscription(MultiDOFJointTrajectory, 'walk/legs/footsteps',
                                 self._on_followed_footsteps, qos.PLAN, raw=True)
        self._followed_halves = PlanHalves()
        self._followed: WalkTrajectory | None = None
        self._com_pub = self.create_publisher(MultiDOFJointTrajectory, 'walk/com_trajectory',
                                              qos.PLAN)
        self._footsteps_pub = self.create_publisher(MultiDOFJointTrajectory, 'walk/footsteps',
                                                    qos.PLAN)
        self._markers_pub = self.create_publisher(MarkerArray, 'walk/markers', qos.PLAN)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                                      qos.DIAGNOSTICS)
        self._state_pub = self.create_publisher(String, 'walk/state', qos.STATE)
        self._state_text = ''
        self._odometry: tuple[StateEstimator, LegOdometry] | None = None
        if node.odometry_rate > 0.0:
            # Its own estimator: the contact hysteresis must see every sample it is given.
            self._odometry = (StateEstimator(model), LegOdometry(node.odometry_imu_yaw))
            self._odometry_frames = (node.odometry_frame, node.base_frame)
            self._odometry_pub = self.create_publisher(Odometry, 'odom', qos.SENSOR)
            self._tf = TfPublisher(self) if node.publish_tf else None
            if self._odometry_frames[1] != model.root_link:
                self.get_logger().warning(
                    f'base_frame {self._odometry_frames[1]!r} is not the URDF root link '
                    f'{model.root_link!r}: odom -> {self._odometry_frames[1]} does not join '
                    "robot_state_publisher's tree")
            self._odometry_timer = self.create_timer(1.0 / node.odometry_rate,
                                                     self._on_odometry_timer)
        self.create_service(SetBool, 'walk/enable', self._on_enable)
        self.create_service(Trigger, 'walk/stop', self._on_stop)
        # Every tick between two samples only looks for a push (and re-plans if found).
        self._ticks_per_sample = max(1, round(node.replan_rate * config.sample_period))
        self._tick = 0
        """Ticks since the last sample (a re-plan between samples starts that far in)."""
        self._reference = VelocityCommand()
        self._timer = self.create_timer(config.sample_period / self._ticks_per_sample,
                                        self._on_timer)
        self._command_type = command_type
        self._recent = RecentEvents(round(DIAGNOSTIC_WINDOW / config.sample_period))
        self._graph_problems: list[str] = []
        self._graph_timer = self.create_timer(GRAPH_CHECK_PERIOD, self._check_graph)
        rate = node.replan_rate
        if rate and abs(rate - self._ticks_per_sample / config.sample_period) > 1e-6:
            self.get_logger().info(f'replan_rate {rate} Hz rounded to '
                                   f'{self._ticks_per_sample / config.sample_period:g} Hz: '
                                   'whole ticks per MPC sample')
        if config.horizon_samples != self._values['horizon_samples']:
            self.get_logger().info(f'horizon_samples {self._values["horizon_samples"]} rounded '
                                   f'up to {config.horizon_samples}: whole steps of '
                                   f'{config.samples_per_step} samples')
        self.manage([self._timer] + ([] if self._odometry is None else [self._odometry_timer]),
                    settings.lifecycle.autostart)
        self.get_logger().info(
            f'walk_planner: MPC every {config.sample_period} s over {config.horizon_samples} '
            f'samples, {config.footstep_count} footsteps ({cycle * 1e3:.1f} ms a cycle here); '
            'standing until cmd_vel')

    # The lifecycle.
    def busy(self) -> str | None:
        """Return why the planner may not deactivate now (walking), or None."""
        state = WalkingState.of(self.planner, self._gate.enabled, self._reference.is_zero)
        if state.phase is WalkingPhase.STANDING:
            return None
        return (f'{state.phase.value}: stop first (walk/stop), deactivate once walk/state '
                'says standing')

    def resume(self) -> None:
        """Start the MPC cycle afresh: the time inactive is no missed deadline."""
        self._last_cycle = None

    # Callbacks: convert and store.
    def _on_cmd_vel(self, msg: Twist | TwistStamped) -> None:
        self.counters.commands_received += 1
        now = self._time.now()
        if now is None:
            return
        command = twist_to_command(msg)
        status = self._filter.receive(self._gate.gate(command) if command.is_finite
                                      else command, now)
        if status is CommandStatus.REJECTED_NOT_FINITE:
            self.counters.rejected_commands += 1
            self._log.warning('rejected', 'cmd_vel with NaN or infinite values rejected; '
                              'keeping the last valid command')
        elif status is CommandStatus.CLAMPED:
            self.counters.clamped_commands += 1
            self._log.warning('clamped', 'cmd_vel beyond the velocity limits clamped')

    def _on_joint_state(self, msg: JointState) -> None:
        self.counters.measurements_received += 1
        now = self._time.now()
        if now is None:
            return
        positions = dict(zip(msg.name, msg.position)) if len(msg.name) == len(msg.position) else {}
        velocities = (dict(zip(msg.name, msg.velocity)) if len(msg.name) == len(msg.velocity)
                      else {})
        self._joints = JointMeasurement(now, positions, velocities)

    def _on_imu(self, msg: Imu) -> None:
        self.counters.measurements_received += 1
        now = self._time.now()
        if now is None:
            return
        q, w = msg.orientation, msg.angular_velocity
        self._imu = ImuMeasurement(now, np.array([q.x, q.y, q.z, q.w]),
                                   np.array([w.x, w.y, w.z]))

    def _on_plan_decision(self, msg: String) -> None:
        # leg_ik stands and takes only a plan that starts from its stance; or it closes its
        # stance (sent once, latched: it lasts until the next decision).
        self._legs_refuse = msg.data == PlanDecision.NOT_AT_STANCE.value
        closing = msg.data == PlanDecision.CLOSING_STANCE.value
        if closing and not self._legs_closing:
            self._closing_restands = 0
        self._legs_closing = closing

    def _on_followed_com(self, data: bytes) -> None:
        self._receive_followed(
            lambda: com_samples(read_plan_bytes(data, 'walk/legs/com_trajectory')))

    def _on_followed_footsteps(self, data: bytes) -> None:
        self._receive_followed(
            lambda: contact_schedule(read_plan_bytes(data, 'walk/legs/footsteps')))

    def _receive_followed(self, read: Callable[[], ComSamples | ContactSchedule]) -> None:
        if self._time.now() is None:
            return
        try:
            trajectory = self._followed_halves.add(read())
        except PlanMessageError as error:
            self._log.warning('followed', f'walk/legs trajectory rejected: {error}')
            return
        if trajectory is not None:
            # On ROS time: onto this node's timeline.
            self._followed = trajectory.shifted(self._time.timeline.offset)

    def _on_enable(self, request: SetBool.Request, response: SetBool.Response
                   ) -> SetBool.Response:
        self._gate.enable(bool(request.data))
        self._gate_changed = True
        response.success = True
        response.message = ('walking enabled' if request.data
                            else 'walking disabled: stopping at the next safe point, cmd_vel '
                            'ignored')
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response
                 ) -> Trigger.Response:
        self._gate.stop()
        self._gate_changed = True
        response.success = True
        response.message = 'stopping at the next safe point; a new cmd_vel walks again'
        return response

    def _on_set_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        candidate = {**self._values, **self._pending, **{p.name: p.value for p in changes}}
        try:
            parameters.walk_planner_config(candidate)
        except ConfigError as error:
            self.counters.rejected_parameters += 1
            return SetParametersResult(successful=False, reason=str(error))
        self._pending.update({p.name: p.value for p in changes})
        return SetParametersResult(successful=True)

    def _check_graph(self) -> None:
        """Find a second plan publisher and cmd_vel publishers of another type."""
        problems = []
        planners = self.count_publishers(self._com_pub.topic_name)
        if planners > 1:
            problems.append(f'{planners} publishers on {self._com_pub.topic_name}: a second '
                            'walk_planner?')
        ours = _type_name(self._command_type)
        for info in self.get_publishers_info_by_topic(self._cmd_topic):
            if info.topic_type != ours:
                problems.append(f'{info.node_namespace.rstrip("/")}/{info.node_name} publishes '
                                f'{info.topic_type} on {self._cmd_topic}, this node takes '
                                f'{ours} (cmd_vel_stamped): its commands are ignored')
        for problem in problems:
            self._graph_log.warning(problem, problem)
        self._graph_problems = problems

    # The MPC cycle.
    def _apply_pending_parameters(self) -> None:
        if not self._pending:
            return
        self._values.update(self._pending)
        self._pending.clear()
        self.config = parameters.walk_planner_config(self._values)
        self.planner.reconfigure(self.config.mpc)
        if self._feedback is not None:
            self._feedback.set_gains(self.config.feedback)
        self._filter.limits = self.config.limits

    def _on_timer(self) -> None:
        start = time.perf_counter()
        now = self._time.now()
        if now is None:
            return
        self.counters.ticks += 1
        period = self.planner.config.sample_period
        tick = period / self._ticks_per_sample
        # Samples are instants of a grid (the first cycle's time plus whole periods), not
        # counted ticks: after a stall the first tick comes late, off the grid.
        missed, at = 0, now
        if self._time.timeline.jumps != self._clock_jumps:
            # The clock jumped back: the timeline credited a step, not the tick's time, so
            # the grid starts again from this tick (plans stamped at the clock's time).
            self._clock_jumps = self._time.timeline.jumps
            self._last_cycle = None
        if self._last_cycle is not None:
            elapsed = now - self._last_cycle
            if elapsed < period - tick / 2.0:
                self._tick = max(1, round(elapsed / tick))
                self._look_for_push(now)
                return
            samples = max(1, math.floor((elapsed + tick / 2.0) / period))
            at = self._last_cycle + samples * period
            missed = samples - 1
            if elapsed > 1.5 * period:
                self.counters.deadline_misses += 1
        self._tick = 0
        dt = period if self._last_cycle is None else min(at - self._last_cycle, 2 * period)
        self._last_cycle = at
        self._apply_pending_parameters()
        if self._gate_changed and not self._gate.passes:
            # At once, not at the next cmd_vel: the reference ramps down to zero.
            self._filter.receive(VelocityCommand(), now)
        self._gate_changed = False
        if not missed:
            reference = self._reference = self._filter.update(now, dt)
        else:
            # After a stall the commands sent meanwhile still wait in this node's queue: the
            # missed cycles and this one follow the reference from before it (as the plan
            # the legs tracked did), not a command timeout that the stall itself made (it
            # stopped a walk after a 1 s outage: docs/faults.md).
            reference = self._reference
        followed, self._followed = self._followed, None
        resumed_at = None if followed is None else self._take_over(followed, now, reference)
        if resumed_at is not None:
            at, missed, self._last_cycle, self._legs_refuse = resumed_at, 0, resumed_at, False
        if missed:
            # The process stalled: the legs kept tracking the last plan, which walked on.
            self.counters.fallback_plans += self.planner.catch_up(reference, missed)
            self.counters.caught_up_samples += missed
        if self._legs_closing and self.planner.state.mode is not GaitMode.STANDING:
            # The legs close their stance (the plans stopped for longer than their
            # plan_timeout: a restarted planner's came late) and will take only a plan that
            # starts from it: each plan starts over from the stance, so that the first one
            # after the closing step is taken (a plan walked on from the first refused one
            # was refused again at the stance: 0.3-0.5 s more standing; docs/faults.md).
            self.planner.stand_again()
            if not self._closing_restands:
                self.counters.restands += 1
                self.get_logger().info('leg_ik closes its stance: planning from a stance '
                                       'until it takes a plan')
            self._closing_restands += 1
        elif self._legs_refuse:
            self._legs_refuse = False
            if self.planner.state.mode is not GaitMode.STANDING:
                # The legs closed their stance (a plan outage, leg_ik restarted) and take
                # only a plan that starts from one: start over standing; the command walks
                # on from there.
                self.planner.stand_again()
                self.counters.restands += 1
                self.get_logger().info('leg_ik stands and refuses plans in mid-stride: '
                                       're-planning from a stance')
        if self._feedback is not None:
            self._feedback_status = self._feedback.correct(self.planner, now, self._joints,
                                                           self._imu)
            if self._feedback_status.is_fault:
                self.counters.stale_measurements += 1
                self._log.warning('feedback', f'state feedback: {self._feedback_status.value}')
        plan = self.planner.step(reference)
        if plan.status is not PlanStatus.OPTIMAL:
            self.counters.fallback_plans += 1
            self._log.warning('fallback', f'plan {plan.status.value}, not the optimum of the '
                              f'QP (solver: {plan.solve_status.value})')
        self._publish(plan, now, min(at, now))   # (a tick early by jitter: never ahead)
        self._publish_state(reference)
        elapsed = time.perf_counter() - start
        if elapsed > period:
            self.counters.deadline_misses += 1
        self.counters.record_cycle(elapsed)

    def _take_over(self, followed: WalkTrajectory, now: float,
                   reference: VelocityCommand) -> float | None:
        """
        Plan on from the trajectory the legs follow instead of this node's plans.

        From its last sample instant at or before now (its steps land on those), so the
        next plan continues it.

        :return: that instant [s], or None when the planner cannot continue it there.
        """
        period = self.planner.config.sample_period
        step = followed.next_step(now)
        anchor = followed.start if step is None else step.touchdown
        at = anchor - math.ceil((anchor - now) / period - 1e-6) * period
        if not self.planner.take_over(followed, at, reference):
            return None
        self.counters.takeovers += 1
        self.get_logger().info(f'the legs follow a trajectory of their own '
                               f'({self.planner.state.mode.value}): planning on from it')
        return at

    def _on_odometry_timer(self) -> None:
        now = self._time.now()
        if now is None or self._odometry is None:
            return
        estimator, odometry = self._odometry
        estimate = fresh_estimate(estimator, now, self.config.feedback.timeout,
                                  self._joints, self._imu)
        if isinstance(estimate, FeedbackStatus):
            return
        pose = odometry.update(now, estimate)
        stamp = self.get_clock().now().to_msg()
        frame, child = self._odometry_frames
        # As bytes, like the plans: at 100 Hz the message objects cost 5 % of a core.
        self._odometry_pub.publish(odometry_bytes(pose, stamp, frame, child))
        if self._tf is not None:
            values = odometry_values(pose)[0]
            self._tf.publish_poses(stamp, [(frame, child, values)] + self._sole_poses(child))

    def _sole_poses(self, base: str) -> list[tuple[str, str, list[float]]]:
        """Return base_frame -> the soles from the joints the estimate used (tf_soles)."""
        if not self.config.node.tf_soles or self._joints is None:
            return []
        names = self._leg_joints
        poses = self.robot_model.soles_in_base(
            names, np.array([self._joints.positions[n] for n in names]))
        return [(base, spec.sole_frame, [float(v) for v in poses[side][0]]
                 + [float(v) for v in rotation_quaternion(poses[side][1])])
                for side, spec in self.robot_model.legs.items()]

    def _publish_state(self, reference: VelocityCommand) -> None:
        """Publish walk/state when it changes (latched)."""
        text = WalkingState.of(self.planner, self._gate.enabled, reference.is_zero).text()
        if text != self._state_text:
            self._state_text = text
            self._state_pub.publish(String(data=text))

    def _look_for_push(self, now: float) -> None:
        """Between two samples: re-plan at once when the robot is pushed."""
        offset = self._tick * self.planner.config.sample_period / self._ticks_per_sample
        if self._feedback is None or not self._feedback.check(
                self.planner, now, offset, self._joints, self._imu):
            return
        plan = self.planner.step(self._reference)
        if plan.status is not PlanStatus.OPTIMAL:
            self.counters.fallback_plans += 1
        self._publish(plan, now)

    def _publish(self, plan: WalkPlan, now: float, at: float | None = None) -> None:
        """Publish a plan that starts at ``at`` (default: now), on the node's timeline [s]."""
        if not plan.is_finite:
            # Never reached by construction; guards the motors if it ever is.
            self._log.error('non-finite', 'non-finite plan not published')
            return
        clock = self.get_clock().now().nanoseconds
        lead = 0 if at is None else round((now - at) * 1e9)
        stamp = Time(nanoseconds=clock - lead).to_msg()
        config = self.planner.config
        # Written as CDR bytes: the same messages at a tenth of the cost of message objects.
        self._com_pub.publish(com_trajectory_bytes(plan.trajectory, stamp, self._frame))
        self._footsteps_pub.publish(footsteps_bytes(plan.trajectory, stamp, self._frame))
        if self.config.node.publish_markers and self._markers_pub.get_subscription_count():
            # Nobody looking (RViz closed): the markers are not worth building.
            self._markers_pub.publish(markers_msg(plan, stamp, self._frame, config.foot_length,
                                                  config.foot_width, config.com_height))
        counters = self.counters
        recent = self._recent.update({
            'fallback_plans': counters.fallback_plans,
            'deadline_misses': counters.deadline_misses,
            'rejected_commands': counters.rejected_commands,
            'clamped_commands': counters.clamped_commands,
            'pushes': 0 if self._feedback is None else self._feedback.pushes})
        window = min(counters.cycles, round(DIAGNOSTIC_WINDOW / config.sample_period))
        problems = planner_problems(plan, recent, window, self._feedback_status.value,
                                    self._graph_problems, self.planner.recovering)
        level, message, values = planner_status(
            plan, counters, self._filter.requested, self._filter.achievable,
            self._filter.output, self._filter.is_stale(now), self._feedback_status.value,
            problems, {
                'recovering': str(self.planner.recovering).lower(),
                'pushes_detected': str(0 if self._feedback is None else self._feedback.pushes),
                'capture_error_mm': ('n/a' if self._feedback is None
                                     else f'{1e3 * self._feedback.capture_error:.1f}'),
                **self._gate_values()})
        # As bytes, like the plans: 24 key-value objects a cycle cost more than the MPC's setup.
        self._diagnostics_pub.publish(status_array_bytes(
            stamp, self.get_fully_qualified_name(), 'MPC', level, message, values))

    def _gate_values(self) -> dict[str, str]:
        """Return the innovation gate's diagnostics: the bias it holds, how often it bounded."""
        feedback = self._feedback
        if feedback is None or feedback.gate is None:
            return {}
        return {'feedback_bias_mm': f'{1e3 * feedback.gate.bias_capture(feedback.support):.1f}',
                'innovations_bounded': str(feedback.gate.bounded)}


def main(args: list[str] | None = None) -> None:
    """
    Run the node until shutdown (``ros2 run mpc_walking walk_planner``).

    :param args: command-line arguments (ROS arguments included).
    """
    run_node(WalkPlannerNode, 'walk_planner', args)


if __name__ == '__main__':
    main()
