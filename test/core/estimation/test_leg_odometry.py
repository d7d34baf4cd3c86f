"""Leg odometry: the support soles chained from step to step."""

import math

from mpc_walking.core.estimation.leg_odometry import LegOdometry
from mpc_walking.core.estimation.state_estimator import Contact, StateEstimate
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.walk_types import Side
import numpy as np
import pytest


def _estimate(support, soles, torso, torso_yaw, imu_offset=0.3):
    """Return the estimate a robot with these soles and torso (world x, y, yaw) gives."""
    sole, other = soles[support], soles[support.other]
    yaw = sole[2]
    relative = rotate_planar(-yaw, np.asarray(other[:2]) - sole[:2])
    base = rotate_planar(-yaw, np.asarray(torso) - sole[:2])
    return StateEstimate(
        contact=Contact.BOTH, support=support, com=np.array([*base, 0.22]),
        com_velocity=np.zeros(3), other_sole=np.array([*relative, 0.0]),
        other_yaw=other[2] - yaw, support_normal=np.array([0.0, 0.0, 1.0]),
        # The IMU's world is turned from the odometry's by imu_offset.
        support_yaw=yaw + imu_offset, base=np.array([*base, 0.25]), base_yaw=torso_yaw - yaw)


@pytest.mark.parametrize('use_imu_yaw', [True, False])
def test_steps_forward_and_a_turn_are_chained(use_imu_yaw):
    odometry = LegOdometry(use_imu_yaw)
    soles = {Side.LEFT: (0.0, 0.05, 0.0), Side.RIGHT: (0.0, -0.05, 0.0)}
    pose = odometry.update(0.0, _estimate(Side.RIGHT, soles, (0.0, 0.0), 0.0))
    np.testing.assert_allclose(pose.position[:2], 0.0, atol=1e-12)
    # Left foot steps 0.1 m and turns 0.2 rad; the weight goes onto it.
    soles[Side.LEFT] = (0.1, 0.05, 0.2)
    odometry.update(0.5, _estimate(Side.RIGHT, soles, (0.05, 0.0), 0.1))
    pose = odometry.update(0.6, _estimate(Side.LEFT, soles, (0.08, 0.02), 0.15))
    np.testing.assert_allclose(pose.position[:2], [0.08, 0.02], atol=1e-12)
    assert pose.yaw == pytest.approx(0.15)
    # The right foot follows: both soles moved, the torso read from the new one.
    soles[Side.RIGHT] = (0.2 + 0.1 * math.sin(0.2), -0.05, 0.2)
    pose = odometry.update(1.1, _estimate(Side.RIGHT, soles, (0.18, 0.03), 0.2))
    np.testing.assert_allclose(pose.position[:2], [0.18, 0.03], atol=1e-12)
    assert pose.yaw == pytest.approx(0.2)
    assert pose.turned == pytest.approx(0.2)
    assert pose.distance == pytest.approx(np.hypot(0.08, 0.02) + np.hypot(0.1, 0.01))
    assert pose.position_variance > 0.0 and pose.yaw_variance > 0.0
