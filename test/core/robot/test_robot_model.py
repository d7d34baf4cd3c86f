"""Closed-form leg IK against Pinocchio forward kinematics; unreachable and bad input."""

from dataclasses import replace
from pathlib import Path

from mpc_walking.core.geometry import tilt_rotation
from mpc_walking.core.legs.sampler import FootTarget
from mpc_walking.core.legs.whole_body import standing_targets, SwingPlacement, WholeBodyIk
from mpc_walking.core.robot.leg_chain import IkStatus, LegSpec, ModelError
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Side
from mpc_walking.tools.soak import resident_memory
import numpy as np
import pytest

URDF = str(Path(__file__).resolve().parents[3] / 'urdf' / 'op3_like.urdf')
LEFT = LegSpec(('l_hip_yaw', 'l_hip_roll', 'l_hip_pitch', 'l_knee', 'l_ank_pitch',
                'l_ank_roll'), 'l_sole')
RIGHT = LegSpec(('r_hip_yaw', 'r_hip_roll', 'r_hip_pitch', 'r_knee', 'r_ank_pitch',
                 'r_ank_roll'), 'r_sole')


@pytest.fixture(scope='module')
def model():
    return RobotModel(URDF, LEFT, RIGHT)


def test_model_matches_the_reference_figures(model):
    assert model.total_mass == pytest.approx(3.147, abs=1e-3)
    left = model.geometry[Side.LEFT]
    assert (left.thigh, left.shank) == pytest.approx((0.11015, 0.110))
    soles = model.sole_poses(model.neutral)
    assert soles[Side.LEFT][0][1] - soles[Side.RIGHT][0][1] == pytest.approx(0.095)
    assert -soles[Side.LEFT][0][2] == pytest.approx(0.2792, abs=1e-4)


def test_ik_reproduces_forward_kinematics_on_1000_random_poses(model):
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(1000):
        legs = {}
        for side, knee_sign in ((Side.LEFT, 1.0), (Side.RIGHT, -1.0)):
            g = model.geometry[side]
            q = rng.uniform(g.lower, g.upper)
            q[3] = knee_sign * rng.uniform(0.1, 2.2)   # bent knee: the IK's branch
            legs[side] = q
        target = model.sole_poses(model.configuration(np.zeros(3), np.eye(3), legs))
        for side in (Side.LEFT, Side.RIGHT):
            solution, status = model.leg_ik(side, *target[side])
            assert status is IkStatus.OK
            reached = model.sole_poses(model.configuration(np.zeros(3), np.eye(3),
                                                           {side: solution}))[side]
            worst = max(worst, np.abs(reached[0] - target[side][0]).max(),
                        np.abs(reached[1] - target[side][1]).max())
    assert worst < 1e-9


def test_unreachable_target_gives_the_nearest_pose_within_limits(model):
    g = model.geometry[Side.LEFT]
    far = g.hip + np.array([0.0, 0.0, -1.0])
    solution, status = model.leg_ik(Side.LEFT, far, np.eye(3))
    assert status is IkStatus.UNREACHABLE
    assert np.all(np.isfinite(solution))
    assert np.all(solution >= g.lower) and np.all(solution <= g.upper)
    position, rotation = model.sole_poses(model.configuration(np.zeros(3), np.eye(3),
                                                              {Side.LEFT: solution}))[Side.LEFT]
    ankle = position - rotation @ g.sole_from_ankle
    # Leg fully stretched towards the target.
    assert np.linalg.norm(g.hip - ankle) == pytest.approx(g.thigh + g.shank, abs=1e-6)


def test_joint_limits_are_enforced(model):
    g = model.geometry[Side.LEFT]
    rotated = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 deg yaw
    solution, status = model.leg_ik(Side.LEFT, g.hip + np.array([0.0, 0.0, -0.22]), rotated)
    assert status is IkStatus.JOINT_LIMIT
    assert np.all(solution >= g.lower) and np.all(solution <= g.upper)


def test_non_finite_target_never_yields_nan(model):
    solution, status = model.leg_ik(Side.LEFT, np.array([np.nan, 0.0, -0.2]), np.eye(3))
    assert status is IkStatus.INVALID_INPUT
    assert np.all(np.isfinite(solution))


def test_pelvis_is_placed_under_the_planned_com(model):
    solver = WholeBodyIk(model, com_iterations=3)
    targets = standing_targets(0.24, 0.1)
    for _ in range(3):
        solution = solver.solve(targets)
    assert solution.com_error < 1e-6
    assert all(status is IkStatus.OK for status in solution.status.values())


def test_a_leg_of_another_structure_is_refused():
    with pytest.raises(ModelError, match='6 joints'):
        RobotModel(URDF, LegSpec(LEFT.joints[:5], 'l_sole'), RIGHT)  # type: ignore[arg-type]
    with pytest.raises(ModelError, match='no frame'):
        RobotModel(URDF, LegSpec(LEFT.joints, 'l_toe'), RIGHT)


def test_a_leg_placed_through_the_actual_tilt_lands_where_planned(model):
    solver = WholeBodyIk(model, com_iterations=3)
    # The left foot in the air ahead; the torso commanded pitched back by 0.1 rad (the
    # hip strategy) while it is in fact pitched 0.1 rad forward.
    targets = replace(standing_targets(0.24, 0.1), left=FootTarget(0.04, 0.05, 0.02, 0.0),
                      swing=Side.LEFT)
    commanded, actual = tilt_rotation(0.0, -0.1), tilt_rotation(0.0, 0.1)
    names = model.legs[Side.LEFT].joints + model.legs[Side.RIGHT].joints
    offset = np.array([0.04, 0.1, 0.02])   # left minus right sole, world [m]
    for through, tilt in ((None, commanded), (SwingPlacement(Side.LEFT, actual, actual),
                                              actual)):
        for _ in range(3):
            solution = solver.solve(targets, commanded, through)
        assert all(status is IkStatus.OK for status in solution.status.values())
        soles = model.soles_in_base(names, np.concatenate(
            [solution.legs[Side.LEFT], solution.legs[Side.RIGHT]]))
        # From the right sole, through the tilt the leg was placed with: the planned step,
        # and a level sole.
        np.testing.assert_allclose(tilt @ (soles[Side.LEFT][0] - soles[Side.RIGHT][0]),
                                   offset, atol=1e-6)
        np.testing.assert_allclose(tilt @ soles[Side.LEFT][1], np.eye(3), atol=1e-6)


def test_a_leg_in_the_air_is_placed_over_the_stance_sole_and_levelled_in_the_world(model):
    # The torso upright over its stance sole, which is tipped 0.2 rad onto its toe: the
    # torso is pitched 0.2 rad in the world. The foot in the air goes where the stance
    # sole puts it, but flat on the floor, not tipped with the stance sole.
    solver = WholeBodyIk(model, com_iterations=3)
    targets = replace(standing_targets(0.24, 0.1), left=FootTarget(0.04, 0.05, 0.02, 0.0),
                      swing=Side.LEFT)
    over, world = tilt_rotation(0.0, 0.0), tilt_rotation(0.0, 0.2)
    for _ in range(3):
        solution = solver.solve(targets, None, SwingPlacement(Side.LEFT, over, world))
    names = model.legs[Side.LEFT].joints + model.legs[Side.RIGHT].joints
    soles = model.soles_in_base(names, np.concatenate(
        [solution.legs[Side.LEFT], solution.legs[Side.RIGHT]]))
    np.testing.assert_allclose(soles[Side.LEFT][0] - soles[Side.RIGHT][0], [0.04, 0.1, 0.02],
                               atol=1e-6)
    np.testing.assert_allclose(world @ soles[Side.LEFT][1], np.eye(3), atol=1e-6)
    assert not np.allclose(soles[Side.LEFT][1], np.eye(3), atol=0.1)


def test_a_tilted_base_keeps_its_rotation_and_allocates_nothing_per_call(model):
    quarter_turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    rotation = tilt_rotation(0.05, -0.03) @ quarter_turn
    q = model.configuration(np.zeros(3), rotation, {})
    x, y, z, w = q[3:7]
    assert np.isclose(np.linalg.norm(q[3:7]), 1.0)
    # The quaternion's rotation is the one given.
    rebuilt = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    assert np.allclose(rebuilt, rotation, atol=1e-12)
    # pin.Quaternion(R) leaked about 80 bytes a call (3.8 MiB per 50000 here), which at the
    # servo rate grew leg_ik by 9 MiB every 5 minutes.
    if not Path('/proc/self/status').exists():
        pytest.skip('resident memory is read from /proc')
    for _ in range(5000):
        model.configuration(np.zeros(3), rotation, {}, q)
    before = resident_memory()
    for _ in range(50000):
        model.configuration(np.zeros(3), rotation, {}, q)
    assert resident_memory() - before < 1.0
