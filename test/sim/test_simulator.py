"""The simulated robot: sensor conventions, joint order by name, latency, pushes, seeds."""

import math

from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Side
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.mujoco_sim_node import standing_pose
from mpc_walking.sim.simulator import Simulator
from mpc_walking.sim.walking_loop import DEFAULT_URDF, LEFT_LEG, RIGHT_LEG
import numpy as np
import pytest


@pytest.fixture(scope='module')
def pose():
    return standing_pose(str(DEFAULT_URDF), 0.22)


def _standing(pose, **config):
    sim = Simulator(DEFAULT_URDF, SimConfig(**config))
    sim.reset(pose)
    return sim


def test_imu_at_rest_measures_gravity_up_in_its_own_frame(pose):
    sim = _standing(pose)
    reading = sim.sensors()
    # Specific force: the floor pushes up, so +g along the IMU's z while standing upright.
    assert reading.linear_acceleration[2] == pytest.approx(9.81, abs=0.3)
    assert np.linalg.norm(reading.linear_acceleration[:2]) < 1.5
    assert np.linalg.norm(reading.angular_velocity) < 0.1
    x, y, z, w = reading.orientation
    assert abs(w) > 0.99 and abs(z) < 1e-3
    # Tilt the whole robot about y: the specific force leans the other way in the IMU frame.
    sim.data.qpos[3:7] = [math.cos(0.1), 0.0, math.sin(0.1), 0.0]   # 0.2 rad pitch, wxyz
    sim.data.qvel[:] = 0.0
    sim.step(0.001)
    tilted = sim.sensors()
    assert tilted.linear_acceleration[0] < -1.0      # gravity's share along -x of the body
    assert tilted.orientation[1] == pytest.approx(math.sin(0.1), abs=0.01)


def test_joints_are_addressed_by_name_whatever_the_order(pose):
    sim = _standing(pose)
    names = list(reversed(LEFT_LEG))          # any order
    start = sim.sensors()
    index = {n: i for i, n in enumerate(start.joint_names)}
    targets = np.array([start.positions[index[n]] for n in names])
    targets[names.index('l_hip_yaw')] += 0.2
    sim.command(names, targets)
    sim.step(0.3)
    after = sim.sensors()
    assert after.positions[index['l_hip_yaw']] == pytest.approx(
        start.positions[index['l_hip_yaw']] + 0.2, abs=0.03)
    others = [i for n, i in index.items() if n != 'l_hip_yaw']
    assert np.abs(after.positions[others] - start.positions[others]).max() < 0.05
    with pytest.raises(ValueError):
        sim.command(['l_knee'], np.array([math.nan]))


def test_ground_truth_com_is_the_models_and_the_floor_carries_the_weight(pose):
    sim = _standing(pose)
    truth = sim.ground_truth()
    model = RobotModel(str(DEFAULT_URDF), LegSpec(LEFT_LEG, 'l_sole'),
                       LegSpec(RIGHT_LEG, 'r_sole'))
    reading = sim.sensors()
    q = model.set_joint_positions(model.neutral, list(reading.joint_names), reading.positions)
    x, y, z, w = truth.base_orientation
    from mpc_walking.core.geometry import quaternion_rotation
    q = model.configuration(truth.base_position, quaternion_rotation(np.array([x, y, z, w])),
                            {}, q)
    np.testing.assert_allclose(model.com(q), truth.com, atol=1e-9)
    soles = model.sole_poses(q)
    np.testing.assert_allclose(soles[Side.LEFT][0], truth.soles['left'], atol=1e-9)
    weight = model.total_mass * 9.81
    total = truth.feet['left'].normal_force + truth.feet['right'].normal_force
    assert total == pytest.approx(weight, rel=0.02)
    assert truth.feet['left'].cop[1] > 0.0 > truth.feet['right'].cop[1]


def test_commands_wait_for_the_latency(pose):
    sim = _standing(pose, command_latency=0.05)
    reading = sim.sensors()
    knee = reading.joint_names.index('l_knee')
    target = reading.positions.copy()
    target[knee] += 0.3
    sim.command(reading.joint_names, target)
    sim.step(0.04)
    assert abs(sim.sensors().positions[knee] - reading.positions[knee]) < 0.01
    sim.step(0.4)
    assert sim.sensors().positions[knee] - reading.positions[knee] > 0.15


def test_a_push_moves_the_torso_and_ends(pose):
    sim = _standing(pose)
    sim.push(np.array([0.0, 20.0, 0.0]), 0.05)
    sim.step(0.03)
    assert sim.data.xfrc_applied[sim.model.body('body_link').id, 1] == 20.0
    sim.step(0.02)
    assert sim.ground_truth().base_linear_velocity[1] > 0.1
    sim.step(0.01)
    assert np.all(sim.data.xfrc_applied == 0.0)


def test_runs_are_deterministic_for_a_seed(pose):
    readings = []
    for _ in range(2):
        sim = _standing(pose, gyro_noise=0.02, gyro_bias=0.01, accel_noise=0.1, seed=7)
        sim.step(0.2)
        readings.append(sim.sensors())
    np.testing.assert_array_equal(readings[0].angular_velocity, readings[1].angular_velocity)
    np.testing.assert_array_equal(readings[0].positions, readings[1].positions)
    other = _standing(pose, gyro_noise=0.02, seed=8)
    other.step(0.2)
    assert not np.array_equal(other.sensors().angular_velocity, readings[0].angular_velocity)


def test_gyro_bias_drifts_the_imu_heading(pose):
    sim = _standing(pose, gyro_bias=0.01)
    sim.step(1.0)
    x, y, z, w = sim.sensors().orientation
    assert 2.0 * math.atan2(z, w) == pytest.approx(0.01 * 1.0, abs=1e-3)


def test_a_robot_on_the_floor_has_fallen(pose):
    sim = _standing(pose)
    assert not sim.fallen()
    sim.data.qpos[3:7] = [math.cos(0.6), math.sin(0.6), 0.0, 0.0]   # rolled 69 deg
    sim.step(0.001)
    assert sim.fallen()


def test_a_push_through_the_com_turns_nothing_a_push_at_the_torso_does(pose):
    import mujoco

    spins = []
    for at_com in (True, False):
        sim = Simulator(DEFAULT_URDF, SimConfig())
        sim.reset(pose, settle=0.0)
        sim.model.opt.gravity[:] = 0.0
        sim.data.qpos[2] += 1.0   # in the air: only the push acts
        mujoco.mj_forward(sim.model, sim.data)
        sim.push(np.array([0.0, 20.0, 0.0]), 0.05, at_com=at_com)
        sim.step(0.05)
        mujoco.mj_subtreeVel(sim.model, sim.data)
        spins.append(float(np.linalg.norm(sim.data.subtree_angmom[1])))
    assert spins[1] > 0.01 and spins[0] < 0.02 * spins[1], spins
