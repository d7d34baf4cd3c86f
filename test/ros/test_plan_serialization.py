"""The messages written as CDR bytes are exactly rclpy's serialisation of the objects."""

import struct

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mpc_walking.core.estimation.leg_odometry import OdometryPose
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros.conversions import (
    com_samples,
    com_trajectory_msg,
    ComSamples,
    contact_schedule,
    decoded_from_msg,
    duration,
    footsteps_msg,
    odometry_msg,
    PlanMessageError,
    read_plan_bytes,
)
from mpc_walking.ros.diagnostics import status_array, status_array_bytes
from mpc_walking.ros.joint_command_serialization import float64_array_bytes, JointTrajectoryBytes
from mpc_walking.ros.plan_deserialization import CdrError, read_multi_dof_trajectory
from mpc_walking.ros.plan_serialization import (
    com_trajectory_bytes,
    footsteps_bytes,
    odometry_bytes,
    transforms_bytes,
)
from mpc_walking.ros.transforms import TFMessage
from mpc_walking.tools.analysis import standing_feet
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory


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


@pytest.mark.parametrize('names', [('a',), ('l_hip_yaw', 'l_hip_roll', 'knee', 'x' * 13)])
@pytest.mark.parametrize('period', [0.005, 0.002, 1.0 / 300.0])
def test_the_joint_command_bytes_deserialise_to_the_message(names, period):
    write = JointTrajectoryBytes(names, period)
    rng = np.random.default_rng(len(names))
    for sec, nanosec in ((0, 0), (1_797_000_000, 999_999_999)):
        positions, velocities = rng.normal(size=len(names)), rng.normal(size=len(names))
        stamp = Time(sec=sec, nanosec=nanosec)
        reference = JointTrajectory(joint_names=list(names))
        reference.header.stamp = stamp
        reference.points = [JointTrajectoryPoint(positions=positions.tolist(),
                                                 velocities=velocities.tolist(),
                                                 time_from_start=duration(period))]
        written = write(stamp, positions, velocities)
        assert deserialize_message(written, JointTrajectory) == reference
        # (rclpy's own buffer is no length reference here: it carries 8 stray bytes after
        # the last field.) Every field read back, and nothing after it:
        assert written.endswith(struct.pack('<iI', *divmod(round(period * 1e9), 10 ** 9)))
        array = deserialize_message(float64_array_bytes(positions), Float64MultiArray)
        assert array == Float64MultiArray(data=positions.tolist())


@pytest.mark.parametrize('frame', ['odom', 'a_longer_frame_id'])
def test_plans_read_from_bytes_equal_plans_read_from_messages(frame):
    config = ROBOT_GAIT
    planner = WalkPlanner(config, *standing_feet(config))
    stamp = Time(sec=77, nanosec=123_456_789)
    commands = [VelocityCommand()] + [VelocityCommand(0.1, 0.05, 0.3)] * 9
    for command in commands:
        trajectory = planner.step(command).trajectory
        for build, write, read, topic in (
                (com_trajectory_msg, com_trajectory_bytes, com_samples, 'walk/com_trajectory'),
                (footsteps_msg, footsteps_bytes, contact_schedule, 'walk/footsteps')):
            msg = build(trajectory, stamp, frame)
            expected = read(decoded_from_msg(msg))
            # rclpy's serialisation (any publisher) and ours (walk_planner's) alike.
            for data in (serialize_message(msg), write(trajectory, stamp, frame)):
                got = read(read_plan_bytes(data, topic))
                if isinstance(expected, ComSamples):
                    assert got.start == expected.start
                    np.testing.assert_array_equal(got.data, expected.data)
                else:
                    assert got == expected


def test_malformed_plan_bytes_are_rejected_never_raised_otherwise():
    config = ROBOT_GAIT
    planner = WalkPlanner(config, *standing_feet(config))
    for _ in range(8):
        trajectory = planner.step(VelocityCommand(0.1, 0.0, 0.0)).trajectory
    data = com_trajectory_bytes(trajectory, Time(sec=1), 'odom')
    rng = np.random.default_rng(3)
    candidates = [b'', b'\x00\x01\x00\x00', data[:len(data) // 2], data[:-1],
                  b'\x01\x00\x00\x00' + data[4:], bytes(rng.integers(0, 256, 300, np.uint8))]
    for _ in range(200):
        corrupted = bytearray(data)
        corrupted[rng.integers(4, len(data))] = rng.integers(0, 256)
        candidates.append(bytes(corrupted))
    for candidate in candidates:
        try:
            com_samples(read_plan_bytes(candidate, 'walk/com_trajectory'))
        except PlanMessageError:
            pass
    # A count that claims more elements than there are bytes is refused before allocating.
    huge = data[:44] + struct.pack('<I', 0xFFFFFFFF) + data[48:]  # the point count
    with pytest.raises(PlanMessageError):
        com_samples(read_plan_bytes(huge, 'walk/com_trajectory'))


def test_the_odometry_and_tf_bytes_deserialise_to_the_messages():
    rng = np.random.default_rng(5)
    stamp = Time(sec=3, nanosec=14)
    for yaw in (0.0, 0.7, -2.9):
        pose = OdometryPose(rng.normal(size=3), yaw, rng.normal(size=2), 0.3, 1.2, 0.4)
        reference = odometry_msg(pose, stamp, 'odom', 'body_link')
        assert deserialize_message(odometry_bytes(pose, stamp, 'odom', 'body_link'),
                                   Odometry) == reference
    if TFMessage is None:
        pytest.skip('tf2_msgs is not installed')
    values = [[0.1, -0.2, 0.3, 0.0, 0.0, 0.38941834, 0.92106099],
              [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0]]
    transforms = [('odom', 'body_link', values[0]), ('body_link', 'l_sole', values[1])]
    message = deserialize_message(transforms_bytes(stamp, transforms), TFMessage)
    assert len(message.transforms) == 2
    for got, (parent, child, numbers) in zip(message.transforms, transforms):
        header = (got.header.stamp, got.header.frame_id, got.child_frame_id)
        assert header == (stamp, parent, child)
        t, q = got.transform.translation, got.transform.rotation
        assert [t.x, t.y, t.z, q.x, q.y, q.z, q.w] == numbers


@pytest.mark.parametrize('velocity_count', [0, 1, 3])
def test_an_empty_sequence_of_doubles_adds_no_padding(velocity_count):
    # CDR aligns a double where one is written: an empty sequence has none to align, and a
    # padding written for it shifts every field after it.
    names = ('a', 'b', 'c')
    write = JointTrajectoryBytes(names, 0.005)
    positions, velocities = np.array([0.1, 0.2, 0.3]), np.arange(velocity_count, dtype=float)
    stamp = Time(sec=3, nanosec=5)
    reference = JointTrajectory(joint_names=list(names))
    reference.header.stamp = stamp
    reference.points = [JointTrajectoryPoint(positions=positions.tolist(),
                                             velocities=velocities.tolist(),
                                             time_from_start=duration(0.005))]
    assert deserialize_message(write(stamp, positions, velocities), JointTrajectory) == reference
    # Header, dimensions (none), data offset, data length: nothing after them.
    empty = float64_array_bytes(np.zeros(0))
    assert len(empty) == 4 + 3 * 4
    assert deserialize_message(empty, Float64MultiArray) == Float64MultiArray()


@pytest.mark.parametrize('data, words', [(b'\x00\x00\x00\x00' + bytes(64), '0x0000'),
                                         (b'\x00\x07\x00\x00' + bytes(64), '0x0007'),
                                         (b'\x00\x01', 'shorter')])
def test_an_unsupported_encapsulation_is_a_clear_error(data, words):
    # (0x0000: big-endian CDR; 0x0007: XCDR2, neither of which the nodes write.)
    with pytest.raises(CdrError, match=words):
        read_multi_dof_trajectory(data)
