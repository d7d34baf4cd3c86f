"""
Replay a recorded bag's inputs through the walk_planner node, deterministically.

The node runs on simulated time; before each MPC cycle every input message recorded up to
that time is published, so the same bag always produces the same plans. Used by the
bag-driven tests and to write each bag's golden summary.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import math
from pathlib import Path
import sys
from typing import Any

from geometry_msgs.msg import Twist
from mpc_walking.bag.mcap_bag import BagWriter, read_bag
from mpc_walking.core.legs.supervisor import SupervisorConfig
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.walk_types import Footstep
from mpc_walking.harness.plan_checks import (
    diagnostic_values,
    lipm_residual,
    min_separation_margin,
    zmp_violation,
)
from mpc_walking.harness.ros_graph import RosHarness, sim_time_override
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import trajectory_from_msgs
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory

INPUTS = {'/cmd_vel': (Twist, qos.COMMAND), '/joint_states': (JointState, qos.SENSOR),
          '/imu/data': (Imu, qos.SENSOR)}
"""The bag's inputs, absolute names as bags store them."""
OUTPUTS = ('walk/com_trajectory', 'walk/footsteps', '/diagnostics')


@dataclass
class Replay:
    """The walk planner's outputs for a bag, per topic, in publishing order."""

    outputs: dict[str, list[Any]] = field(default_factory=dict)


def replay_through_planner(bag: Path, duration: float | None = None,
                           with_leg_ik: bool = False, **parameters: Any) -> Replay:
    """
    Feed a bag's cmd_vel, joint_states and imu/data to a walk_planner node.

    :param bag: the bag.
    :param duration: how long to run [s] (default: the bag's length plus 3 s).
    :param with_leg_ik: also run leg_ik on the plans (200 Hz) and record its commands on
        ``joint_trajectory``.
    :param parameters: walk_planner parameter overrides.
    :return: everything the nodes published.
    """
    inputs = [m for m in read_bag(bag) if m.topic in INPUTS]
    start = inputs[0].log_time_ns
    span = (inputs[-1].log_time_ns - start) * 1e-9
    # The odometry's own timer is not what a replay checks, and it changes which
    # best-effort joint state a cycle sees.
    ros = RosHarness(WalkPlannerNode, **{'odometry_rate': 0.0, **parameters})
    publishers = {topic: ros.helper.create_publisher(t, topic, profile)
                  for topic, (t, profile) in INPUTS.items()}
    leg_ik = None
    if with_leg_ik:
        leg_ik = LegIkNode(context=ros.context, parameter_overrides=sim_time_override(
            startup_ramp_time=0.5, startup_wait=0.0))
        ros.executor.add_node(leg_ik)
        ros.listen('joint_trajectory', JointTrajectory, qos.JOINT_COMMAND)
    try:
        ros.listen_to_plans()
        ros.spin_for(0.2)
        period = ROBOT_GAIT.sample_period   # the node runs with its defaults
        cycles = math.ceil(((span + 3.0) if duration is None else duration) / period)
        index = 0
        node = ros.node
        assert isinstance(node, WalkPlannerNode)
        counters = node.counters
        for k in range(cycles):
            now = (k + 1) * period
            while index < len(inputs) and (inputs[index].log_time_ns - start) * 1e-9 <= now:
                topic = inputs[index].topic
                # One message at a time, each received before the next is sent and all
                # before this cycle's timer, whatever the machine's load: a burst let the
                # sensor queue drop some and a loaded machine's node receive others a
                # cycle late (another receive time, another replay).
                count = 'commands_received' if topic == '/cmd_vel' else 'measurements_received'
                received = getattr(counters, count)
                publishers[topic].publish(inputs[index].message)

                def taken(c: str = count, n: int = received) -> bool:
                    return bool(getattr(counters, c) > n)

                ros.spin_until(taken, timeout=2.0)
                index += 1
            if leg_ik is None:
                ros.tick()
            else:
                servo = SupervisorConfig().period
                ros.tick(count=round(period / servo), period=servo, topic='joint_trajectory')
        ros.spin_for(0.2)  # the last cycle's footsteps and diagnostics
        topics = OUTPUTS + (('joint_trajectory',) if leg_ik is not None else ())
        outputs = {topic: list(ros.received[topic]) for topic in topics}
        # The planner's statuses (leg_ik publishes its own on the same topic).
        outputs['/diagnostics'] = [d for d in outputs['/diagnostics']
                                   if d.status[0].name.endswith(': MPC')]
        return Replay(outputs)
    finally:
        if leg_ik is not None:
            ros.executor.remove_node(leg_ik)
            leg_ik.destroy_node()
        ros.close()


def _moved(before: tuple[Footstep, Footstep], after: tuple[Footstep, Footstep]) -> bool:
    """Return whether a foot moved: by more than rounding (1e-9 m or rad), not bitwise."""
    return any(abs(a.x - b.x) > 1e-9 or abs(a.y - b.y) > 1e-9 or abs(a.yaw - b.yaw) > 1e-9
               for a, b in zip(before, after))


def summary(replay: Replay) -> dict[str, Any]:
    """
    Return a few numbers that guard a bag's behaviour (its golden summary).

    Figures are checked against the planner's default geometry, which the bags use.

    :param replay: the outputs of :func:`replay_through_planner`.
    :return: JSON-serialisable figures.
    """
    coms, feet = replay.outputs['walk/com_trajectory'], replay.outputs['walk/footsteps']
    diagnostics = [diagnostic_values(d) for d in replay.outputs['/diagnostics']]
    config = ROBOT_GAIT   # the node's defaults
    violations, margins, residuals = [], [], []
    placed, last_feet = 0, None
    for com, steps in zip(coms, feet):
        trajectory = trajectory_from_msgs(com, steps)
        violations.append(zmp_violation(trajectory, config.foot_length, config.foot_width))
        margins.append(min_separation_margin(trajectory, config.foot_separation))
        residuals.append(lipm_residual(trajectory, config.com_height, config.gravity))
        now = trajectory.feet_on_ground(trajectory.start)
        if last_feet is not None and _moved(last_feet, now):
            placed += 1
        last_feet = now
    assert last_feet is not None
    final = diagnostics[-1]
    return {
        'plans': len(coms),
        'footsteps_placed': placed,
        'final_left_foot': [round(last_feet[0].x, 6), round(last_feet[0].y, 6),
                            round(last_feet[0].yaw, 6)],
        'final_right_foot': [round(last_feet[1].x, 6), round(last_feet[1].y, 6),
                             round(last_feet[1].yaw, 6)],
        'max_zmp_violation_m': max(violations),
        'min_separation_margin_m': min(m for m in margins if math.isfinite(m))
        if any(math.isfinite(m) for m in margins) else None,
        'max_lipm_residual_m': max(residuals),
        'final_mode': final['mode'],
        'fallback_plans': int(final['fallback_plans']),
        'rejected_commands': int(final['rejected_commands']),
        'clamped_commands': int(final['clamped_commands']),
        'stale_measurements': int(final['stale_measurements']),
    }


def record_replay(bag: Path, out: Path, **parameters: Any) -> None:
    """
    Replay a bag through the walk planner and record its outputs to another bag.

    :param bag: the input bag.
    :param out: the MCAP file written.
    :param parameters: walk_planner parameter overrides.
    """
    replay = replay_through_planner(bag, **parameters)
    with BagWriter(out) as writer:
        for topic, messages in replay.outputs.items():
            for msg in messages:
                stamp = msg.header.stamp
                writer.write(topic, msg, stamp.sec * 10**9 + stamp.nanosec)


def main(argv: list[str] | None = None) -> int:
    """
    ``python -m mpc_walking.harness.replay BAG OUT``: record a replay's outputs.

    :param argv: arguments (default: sys.argv).
    :return: exit code.
    """
    parser = argparse.ArgumentParser(description='Replay a bag through walk_planner.')
    parser.add_argument('bag', type=Path)
    parser.add_argument('out', type=Path)
    args = parser.parse_args(argv)
    record_replay(args.bag, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
