"""The leg odometry on the simulated robot, against the ground truth."""

from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.odometry_trials import drift_over
from mpc_walking.sim.schedule import Schedule, Segment


def test_walking_and_turning_the_odometry_drifts_under_the_targets():
    schedule = Schedule((Segment(0.0, VelocityCommand(), 'stand'),
                         Segment(3.0, VelocityCommand(0.1, 0.0, 0.3), 'arc')), 11.0)
    drift, fell, slips = drift_over(schedule)
    assert not fell
    for use_imu_yaw in (True, False):
        walked, error, turned, yaw_error = drift[use_imu_yaw]
        assert walked > 0.6 and turned > 1.5
        # The targets: under 5 % of the distance, 3 % of the angle turned (with the
        # IMU's yaw). Without it the heading error is the stance feet's turning on the
        # floor: 2.7 % of the angle on the 0.15 m/s arc the limits allowed before, 4.2 %
        # at 0.1 m/s (docs/robustness.md).
        assert error < 0.05 * walked
        assert yaw_error < (0.03 if use_imu_yaw else 0.05) * turned
    # Without the IMU, the heading error is the stance feet's turning on the floor.
    assert abs(drift[False][3] - abs(sum(slips))) < 0.005
