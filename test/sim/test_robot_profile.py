"""A robot from its URDF and one params file: derived, read as the nodes read it, simulated."""

from pathlib import Path

from mpc_walking.core.errors import ConfigError
from mpc_walking.ros import parameters
from mpc_walking.sim.robot_profile import load_robot, ROBOTS_DIR
from mpc_walking.sim.walking_loop import ControllerSetup
from mpc_walking.tools import configure_robot
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def test_no_robot_is_the_shipped_controller():
    robot = load_robot(None)
    assert robot.controller_setup() == ControllerSetup()
    assert robot.urdf.name == 'op3_like.urdf'


def test_the_derivation_gives_back_what_the_op3_ships():
    derived = configure_robot.derive(ROOT / 'urdf' / 'op3_like.urdf')
    for node, specs in (('walk_planner', parameters.WALK_PLANNER_PARAMETERS),
                        ('leg_ik', parameters.LEG_IK_PARAMETERS)):
        defaults = {spec.name: spec.default for spec in specs}
        for name, value in derived[node].items():
            assert defaults[name] == value, (node, name)
    sim = load_robot(None).sim
    assert derived['mujoco_sim'] == {'servo_kp': sim.servo_kp, 'servo_damping': sim.servo_damping,
                                     'armature': sim.armature, 'frictionloss': sim.frictionloss,
                                     'servo_torque_limit': sim.servo_torque_limit}


def test_the_second_robots_file_is_what_the_tool_writes(tmp_path):
    out = tmp_path / 'tall_kid.yaml'
    assert configure_robot.main([str(ROOT / 'urdf' / 'tall_kid.urdf'), '--out', str(out),
                                 '--urdf-name', 'package://mpc_walking/urdf/tall_kid.urdf',
                                 '--servo-stiffness', '40', '--servo-armature', '0.08']) == 0
    assert out.read_text() == (ROBOTS_DIR / 'tall_kid.yaml').read_text()


def test_the_second_robot_is_read_with_its_own_figures():
    robot = load_robot('tall_kid')
    assert robot.urdf == ROOT / 'urdf' / 'tall_kid.urdf'
    setup = robot.controller_setup()
    assert setup.left_leg.sole_frame == 'left_foot_sole'
    assert setup.legs.joint_order[0] == 'left_hip_yaw_joint'
    assert setup.mpc.com_height == 0.27 and setup.legs.com_height == 0.27
    assert setup.legs.servo is not None and setup.legs.servo.stiffness == 40.0
    assert robot.sim.servo_kp == 40.0 and robot.planner.node.base_frame == 'torso'
    # Unset parameters keep the nodes' defaults.
    assert setup.mpc.step_duration == ControllerSetup().mpc.step_duration


@pytest.mark.parametrize('section, name, value, match', [
    ('walk_planner', 'com_heigth', 0.3, 'a parameter the node declares'),
    ('walk_planner', 'com_height', 1, 'a float'),
    ('leg_ik', 'servo_stiffness', -3.0, 'within'),
    ('mujoco_sim', 'friction', 0.5, 'only'),
    ('leg_ik', 'left_leg_joints', ['a', 'b'], 'six joint names'),
])
def test_a_file_a_node_would_refuse_is_refused(tmp_path, section, name, value, match):
    document = yaml.safe_load((ROBOTS_DIR / 'tall_kid.yaml').read_text())
    document[section]['ros__parameters'][name] = value
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ConfigError, match=match):
        load_robot(path)


def test_an_unknown_robot_lists_the_known_ones():
    with pytest.raises(ConfigError, match='tall_kid'):
        load_robot('no_such_robot')


def test_a_urdf_the_ik_cannot_serve_is_refused_by_the_tool(tmp_path, capsys):
    urdf = (ROOT / 'urdf' / 'tall_kid.urdf').read_text()
    start = urdf.index('<joint name="left_knee_joint"')
    end = urdf.index('</joint>', start)
    bad = tmp_path / 'bad.urdf'
    bad.write_text(urdf[:start] + urdf[start:end].replace('type="revolute"', 'type="fixed"')
                   + urdf[end:])
    assert configure_robot.main([str(bad), '--out', str(tmp_path / 'x.yaml')]) == 1
    assert 'has 5 moving joints' in capsys.readouterr().err
    assert not (tmp_path / 'x.yaml').exists()


def test_the_second_robot_stands_and_walks_in_the_simulator():
    from mpc_walking.core.walk_types import VelocityCommand
    from mpc_walking.sim.metrics import evaluate
    from mpc_walking.sim.schedule import Schedule, Segment
    from mpc_walking.sim.walking_loop import WalkingLoop

    robot = load_robot('tall_kid')
    schedule = Schedule((Segment(0.0, VelocityCommand(0.0, 0.0, 0.0), 'stand'),
                         Segment(3.0, VelocityCommand(0.1, 0.0, 0.0), 'forward')), 8.0)
    loop = WalkingLoop(robot.controller_setup(), robot.sim, robot.urdf)
    assert loop.sim.links.root == 'torso'
    log = loop.run(schedule)
    result = evaluate(log, schedule)
    assert log.fell_at is None
    travelled = log.true_com[-1][0] - log.true_com[0][0]
    assert 0.2 < travelled < 0.7, travelled
    assert result.clipped_share < 0.01


def test_the_nodes_get_the_files_parameters_and_the_simulator_the_robots_legs():
    from mpc_walking.ros.parameters import build
    from mpc_walking.sim.config import SimConfig
    from mpc_walking.sim.mujoco_sim_node import MUJOCO_SIM_PARAMETERS, SimNodeSettings

    robot = load_robot('tall_kid')
    planner = robot.node_parameters('walk_planner')
    assert planner['robot_description_file'] == str(ROOT / 'urdf' / 'tall_kid.urdf')
    assert planner['com_height'] == 0.27
    values = {spec.name: spec.default for spec in MUJOCO_SIM_PARAMETERS}
    values.update(robot.node_parameters('mujoco_sim'))
    settings = build(SimNodeSettings, MUJOCO_SIM_PARAMETERS, values)
    assert settings.left_sole_frame == 'left_foot_sole'
    assert settings.initial_com_height == 0.27 and settings.initial_stance_width == 0.13
    assert build(SimConfig, MUJOCO_SIM_PARAMETERS, values).servo_kp == 40.0
