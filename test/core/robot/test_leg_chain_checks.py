"""URDFs whose legs the analytic IK cannot serve are refused, naming what is wrong."""

from pathlib import Path

from mpc_walking.core.robot.leg_chain import LegSpec, ModelError
from mpc_walking.core.robot.robot_model import RobotModel
import pytest

TALL_KID = (Path(__file__).resolve().parents[3] / 'urdf' / 'tall_kid.urdf').read_text()
ROLES = ('hip_yaw', 'hip_roll', 'hip_pitch', 'knee', 'ankle_pitch', 'ankle_roll')


def _leg(side):
    return LegSpec(tuple(f'{side}_{role}_joint' for role in ROLES), f'{side}_foot_sole')


def _joint_block(urdf, name):
    start = urdf.index(f'<joint name="{name}"')
    return start, urdf.index('</joint>', start)


def test_the_second_robot_loads_with_its_own_names_and_axes():
    model = RobotModel(TALL_KID, _leg('left'), _leg('right'))
    assert model.root_link == 'torso'
    assert all(model.geometry[side].signs.tolist() == [1.0] * 6 for side in model.geometry)


def test_a_leg_of_five_joints_is_refused_naming_its_chain():
    start, end = _joint_block(TALL_KID, 'left_ankle_roll_joint')
    block = TALL_KID[start:end].replace('type="revolute"', 'type="fixed"')
    urdf = TALL_KID[:start] + block + TALL_KID[end:]
    with pytest.raises(ModelError, match=r"'left_foot_sole' has 5 moving joints.*needs 6"):
        RobotModel(urdf, _leg('left'), _leg('right'))


def test_swapped_ankle_axes_are_refused_naming_the_joint():
    urdf = TALL_KID
    for name, axis, swapped in (('left_ankle_pitch_joint', '0 1 0', '1 0 0'),
                                ('left_ankle_roll_joint', '1 0 0', '0 1 0')):
        start, end = _joint_block(urdf, name)
        block = urdf[start:end].replace(f'<axis xyz="{axis}"/>', f'<axis xyz="{swapped}"/>')
        urdf = urdf[:start] + block + urdf[end:]
    with pytest.raises(ModelError, match=r"'left_ankle_pitch_joint', the ankle pitch.*about y"):
        RobotModel(urdf, _leg('left'), _leg('right'))


def test_joints_given_out_of_their_chain_order_are_refused_naming_the_joint():
    joints = list(_leg('left').joints)
    joints[4], joints[5] = joints[5], joints[4]
    with pytest.raises(ModelError, match=r"'left_ankle_roll_joint' is given as the ankle pitch"):
        RobotModel(TALL_KID, LegSpec(tuple(joints), 'left_foot_sole'),  # type: ignore[arg-type]
                   _leg('right'))
