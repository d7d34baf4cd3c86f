"""
The ``leg_ik`` node: the walking plan in, joint commands out at the servo rate.

Each tick samples the latest plan (CoM exact between MPC samples, swing foot, torso yaw),
places the pelvis under the planned CoM, solves both legs in closed form and sends the
result through the joint limiter (position and velocity limits, no NaN). Before any plan it
ramps from the measured joint state into the standing pose; when plans stop it finishes the
step and returns to standing.
"""

from __future__ import annotations

from typing import Any

from mpc_walking.core.errors import ConfigError, MpcWalkingError
from mpc_walking.core.plan_sampling import PlanSampler, SamplerConfig
from mpc_walking.core.whole_body import JointLimiter, SIDES, standing_targets, WholeBodyIk
from mpc_walking.ros import parameters, qos
from mpc_walking.ros.conversions import (
    com_trajectory_from_msg,
    duration,
    footsteps_from_msg,
    PlanMessageError,
)
from mpc_walking.ros.robot_description import robot_model
from mpc_walking.ros.run import run_node
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory

_THROTTLE = 2.0
_STAND_BLEND = 1.0  # s, joint-space blend back to standing after a stale plan


def _smoothstep(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class LegIkNode(Node):
    """
    Turn walk plans into leg joint commands.

    :param kwargs: passed to :class:`rclpy.node.Node`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('leg_ik', **kwargs)
        values = parameters.declare(self, parameters.LEG_IK_PARAMETERS)
        self._values = values
        if values['command_type'] not in ('joint_trajectory', 'forward_position'):
            raise ConfigError('command_type', values['command_type'],
                              "'joint_trajectory' or 'forward_position'")
        self._model = robot_model(values)
        self._joints = tuple(values['joint_order'])
        leg_joints = {'left': tuple(values['left_leg_joints']),
                      'right': tuple(values['right_leg_joints'])}
        missing = set(leg_joints['left'] + leg_joints['right']) - set(self._joints)
        if missing:
            raise ConfigError('joint_order', self._joints, f'to contain {sorted(missing)}')
        self._leg_joints = leg_joints
        self._columns = {side: [self._joints.index(n) for n in leg_joints[side]]
                         for side in SIDES}
        limits = self._limits()
        self._limiter = JointLimiter(*limits)
        self._sampler = PlanSampler(SamplerConfig(
            values['step_duration'], values['double_support_ratio'], values['step_height'],
            values['blend_time']))
        self._whole_body = WholeBodyIk(self._model, int(values['com_iterations']))
        # Joints outside the legs (if any are listed) hold 0, or the nearest limit.
        self._rest = np.clip(np.zeros(len(self._joints)), limits[0], limits[1])
        self._standing = self._pose(standing_targets(values['com_height'],
                                                     values['stance_width']))
        self._pending: dict[str, Any] = {}
        self._plan_received: float | None = None
        self._measured: tuple[float, JointState] | None = None
        self._started_at: float | None = None
        self._ramp: tuple[float, np.ndarray] | None = None
        self._stale_from: tuple[float, np.ndarray] | None = None
        self._last_tick: float | None = None
        self.rejected_plans = 0

        self.create_subscription(MultiDOFJointTrajectory, 'walk/com_trajectory',
                                 self._on_com, qos.PLAN)
        self.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps', self._on_footsteps,
                                 qos.PLAN)
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, qos.SENSOR)
        if values['command_type'] == 'joint_trajectory':
            self._publisher = self.create_publisher(JointTrajectory, 'joint_trajectory',
                                                    qos.JOINT_COMMAND)
        else:
            self._publisher = self.create_publisher(
                Float64MultiArray, 'forward_position_controller/commands', qos.JOINT_COMMAND)
        self._period = 1.0 / float(values['servo_rate_hz'])
        self._timer = self.create_timer(self._period, self._on_timer)
        self.get_logger().info(f'leg_ik: {len(self._joints)} joints at '
                               f'{values["servo_rate_hz"]:g} Hz ({values["command_type"]})')

    def _limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lower, upper, velocity = (np.zeros(len(self._joints)) for _ in range(3))
        model = self._model.model
        for i, name in enumerate(self._joints):
            if not model.existJointName(name):
                raise ConfigError('joint_order', name, 'joints of the robot description')
            joint = model.joints[model.getJointId(name)]
            lower[i] = model.lowerPositionLimit[joint.idx_q]
            upper[i] = model.upperPositionLimit[joint.idx_q]
            velocity[i] = model.velocityLimit[joint.idx_v]
        return lower, upper, velocity

    def _pose(self, targets) -> np.ndarray:  # type: ignore[no-untyped-def]
        solution = self._whole_body.solve(targets)
        q = self._rest.copy()
        for side in SIDES:
            q[self._columns[side]] = solution.legs[side]
        return q

    # Callbacks: convert, validate and store.
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _store(self, key: str, msg: MultiDOFJointTrajectory, convert: Any) -> None:
        try:
            self._pending[key] = convert(msg)
        except PlanMessageError as error:
            self.rejected_plans += 1
            self.get_logger().warning(f'plan rejected: {error}', throttle_duration_sec=_THROTTLE)

    def _on_com(self, msg: MultiDOFJointTrajectory) -> None:
        self._store('com', msg, com_trajectory_from_msg)

    def _on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        self._store('footsteps', msg, footsteps_from_msg)

    def _on_joint_state(self, msg: JointState) -> None:
        self._measured = (self._now(), msg)

    # The servo loop.
    def _take_plan(self, now: float) -> None:
        com, footsteps = self._pending.get('com'), self._pending.get('footsteps')
        if com is None or footsteps is None or com.start != footsteps.start:
            return
        self._pending.clear()
        self._sampler.set_plan(com, footsteps, now)
        self._plan_received = now
        self._stale_from = None

    def _measured_legs(self) -> np.ndarray | None:
        if self._measured is None:
            return None
        msg = self._measured[1]
        if len(msg.name) != len(msg.position):
            return None
        by_name = dict(zip(msg.name, msg.position))
        if not all(name in by_name for name in self._joints):
            return None
        values = np.array([by_name[name] for name in self._joints], dtype=float)
        return values if np.all(np.isfinite(values)) else None

    def _target(self, now: float) -> np.ndarray:
        if self._ramp is not None:
            start, q0 = self._ramp
            ramp_time = float(self._values['startup_ramp_time'])
            if ramp_time > 0.0 and now - start < ramp_time:
                return q0 + _smoothstep((now - start) / ramp_time) * (self._standing - q0)
            self._ramp = None
        self._take_plan(now)
        fresh = (self._plan_received is not None
                 and now - self._plan_received <= float(self._values['plan_timeout']))
        swing_end = self._sampler.current_touchdown()
        if fresh or (self._plan_received is not None and self._stale_from is None
                     and swing_end is not None and now < swing_end):
            targets = self._sampler.sample(now)
            if targets is not None:
                return self._pose(targets)
        if self._plan_received is None:
            return self._standing
        if self._stale_from is None:
            self.get_logger().warning('plan stale: returning to the standing pose',
                                      throttle_duration_sec=_THROTTLE)
            assert self._limiter.last is not None
            self._stale_from = (now, self._limiter.last.copy())
        start, q0 = self._stale_from
        return q0 + _smoothstep((now - start) / _STAND_BLEND) * (self._standing - q0)

    def _on_timer(self) -> None:
        now = self._now()
        if self._started_at is None:
            self._started_at = now
        if self._ramp is None and self._limiter.last is None:
            measured = self._measured_legs()
            if measured is None and now - self._started_at < float(self._values['startup_wait']):
                return
            q0 = self._standing if measured is None else measured
            self._limiter.reset(q0)
            self._ramp = (now, self._limiter.last.copy())
        # Never more than one period's worth of motion per command: after a stall (or the
        # first jump of a simulated clock) the joints must not leap towards the target.
        elapsed = self._period if self._last_tick is None else now - self._last_tick
        dt = min(max(elapsed, 0.0), self._period)
        self._last_tick = now
        try:
            target = self._target(now)
        except MpcWalkingError as error:
            self.get_logger().error(f'holding the last command: {error}',
                                    throttle_duration_sec=_THROTTLE)
            target = self._limiter.last
        positions, velocities, _ = self._limiter.limit(target, dt)
        self._publish(positions, velocities)

    def _publish(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        if self._values['command_type'] == 'forward_position':
            self._publisher.publish(Float64MultiArray(data=positions.tolist()))
            return
        msg = JointTrajectory(joint_names=list(self._joints))
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.points = [JointTrajectoryPoint(positions=positions.tolist(),
                                           velocities=velocities.tolist(),
                                           time_from_start=duration(self._period))]
        self._publisher.publish(msg)


def main(args: list[str] | None = None) -> None:
    """
    Run the node until shutdown (``ros2 run mpc_walking leg_ik``).

    :param args: command-line arguments (ROS arguments included).
    """
    run_node(LegIkNode, 'leg_ik', args)


if __name__ == '__main__':
    main()
