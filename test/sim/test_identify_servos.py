"""The servo identification recovers the simulated servos' figures from joint_states alone."""

from mpc_walking.sim.robot_profile import load_robot
from mpc_walking.tools.identify_servos import fit_servo, record_in_simulator
import numpy as np
import pytest


@pytest.mark.parametrize('robot, changes', [('tall_kid', {}),
                                            (None, {'command_latency': 0.01,
                                                    'servo_gain_scale': 1.3})])
def test_the_fit_gives_back_the_simulated_servo(robot, changes):
    profile = load_robot(robot)
    truth = profile.sim.with_changes(**changes)
    fit = fit_servo(record_in_simulator(profile, changes))
    assert fit.stiffness == pytest.approx(truth.servo_kp * truth.servo_gain_scale, rel=0.05)
    assert fit.damping == pytest.approx(truth.servo_damping, rel=0.05)
    assert fit.armature == pytest.approx(truth.armature, rel=0.1)
    assert abs(fit.delay - truth.command_latency) <= 0.005


def test_a_record_too_short_to_differentiate_is_refused():
    profile = load_robot(None)
    record = record_in_simulator(profile)[0]
    from dataclasses import replace

    short = replace(record, time=record.time[:10], position=record.position[:10],
                    load=record.load[:10])
    with pytest.raises(ValueError, match='28 samples'):
        fit_servo([short], np.array([0.0]))
