"""The messages written as CDR bytes are exactly rclpy's serialisation of the objects."""

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros.conversions import com_trajectory_msg, footsteps_msg
from mpc_walking.ros.diagnostics import status_array, status_array_bytes
from mpc_walking.ros.plan_serialization import com_trajectory_bytes, footsteps_bytes
from mpc_walking.tools.analysis import standing_feet
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import MultiDOFJointTrajectory


@pytest.mark.parametrize('config', [MpcConfig(), ROBOT_GAIT])
@pytest.mark.parametrize('frame', ['odom', 'map', 'a_longer_frame_id', 'x'])
def test_the_bytes_deserialise_to_the_object_built_messages(config, frame):
    planner = WalkPlanner(config, *standing_feet(config))
    commands = ([VelocityCommand()] * 2 + [VelocityCommand(0.1, 0.05, 0.3)] * 14
                + [VelocityCommand()] * 12)
    stamp = Time(sec=1_234, nanosec=987_654_321)
    for command in commands:
        trajectory = planner.step(command).trajectory
        for build, write in ((com_trajectory_msg, com_trajectory_bytes),
                             (footsteps_msg, footsteps_bytes)):
            reference = build(trajectory, stamp, frame)
            written = write(trajectory, stamp, frame)
            assert deserialize_message(written, MultiDOFJointTrajectory) == reference
            # Same layout, padding aside: the same length as rclpy's own.
            assert len(written) == len(serialize_message(reference))


@pytest.mark.parametrize('level', [DiagnosticStatus.OK, DiagnosticStatus.WARN,
                                   DiagnosticStatus.ERROR])
@pytest.mark.parametrize('name', ['/walk_planner', '/robot_1/walk_planner'])
def test_the_diagnostics_bytes_deserialise_to_the_status_array(level, name):
    stamp = Time(sec=12, nanosec=5)
    for values in ({}, {'mode': 'walking'}, {'a': '', 'longer key': 'é 1.000', 'c': 'xyz'}):
        for message in ('', 'walking', 'QP failing; 3 deadline misses recently'):
            reference = status_array(stamp, name, 'MPC', level, message, values)
            written = status_array_bytes(stamp, name, 'MPC', level, message, values)
            assert deserialize_message(written, DiagnosticArray) == reference
            assert len(written) == len(serialize_message(reference))
