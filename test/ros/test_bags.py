"""Bag-driven tests: the shipped scenarios replayed through the nodes, and the bag tools."""

import json
from pathlib import Path
import subprocess
import sys

from mpc_walking.bag.cli import replay_main
from mpc_walking.bag.mcap_bag import bag_topics, BagError, BagWriter, read_bag
from mpc_walking.core.legs.supervisor import COMMAND_RATE_FACTOR
from mpc_walking.harness.plan_checks import diagnostic_values
from mpc_walking.harness.replay import replay_through_planner, summary
from mpc_walking.ros.conversions import com_samples_from_msg, contact_schedule_from_msg
import numpy as np
import pytest

BAGS = Path(__file__).resolve().parents[2] / 'bags'
SCENARIOS = ('omnidirectional', 'bad_input')
TIMING_KEYS = {'setup_time_ms', 'solve_time_ms', 'cycle_time_ms', 'cycle_time_p99_ms',
               'deadline_misses'}


def _bag(name):
    return BAGS / name / f'{name}.mcap'


@pytest.fixture(scope='module')
def replays():
    return {name: replay_through_planner(_bag(name)) for name in SCENARIOS}


@pytest.mark.parametrize('name', SCENARIOS)
def test_shipped_bags_are_small_and_documented(name):
    assert _bag(name).stat().st_size < 2 * 1024 * 1024
    readme = (BAGS / name / 'README.md').read_text()
    for topic in bag_topics(_bag(name)):
        assert topic in readme
    assert 'make_bags.py' in readme


@pytest.mark.parametrize('name', SCENARIOS)
def test_independent_rosbags_reader_sees_the_same_values(name):
    from rosbags.highlevel import AnyReader

    ours = list(read_bag(_bag(name)))
    with AnyReader([_bag(name)]) as reader:
        theirs = [(c.topic, t, reader.deserialize(raw, c.msgtype))
                  for c, t, raw in reader.messages()]
    assert len(theirs) == len(ours)
    theirs.sort(key=lambda item: item[1])
    for mine, (topic, stamp, message) in zip(sorted(ours, key=lambda m: m.log_time_ns), theirs):
        assert (mine.topic.lstrip('/'), mine.log_time_ns) == (topic.lstrip('/'), stamp)
        if topic == 'cmd_vel':
            np.testing.assert_array_equal(
                [mine.message.linear.x, mine.message.linear.y, mine.message.angular.z],
                [message.linear.x, message.linear.y, message.angular.z])
        elif topic == 'joint_states':
            assert list(mine.message.name) == list(message.name)
            np.testing.assert_array_equal(mine.message.position, message.position)


@pytest.mark.parametrize('name', SCENARIOS)
def test_replay_figures_hold_within_what_a_harmless_planner_change_moves(replays, name):
    """The figures a planner change may move a little, with tolerances; the rest exactly."""
    golden = json.loads((BAGS / name / 'golden.json').read_text())
    measured = summary(replays[name])
    # Set by the inputs and the clock alone: one plan a sample, the faults in the bag.
    for key in ('plans', 'final_mode', 'rejected_commands', 'clamped_commands',
                'stale_measurements'):
        assert measured[key] == golden[key], key
    assert abs(measured['footsteps_placed'] - golden['footsteps_placed']) <= 2
    for key in ('final_left_foot', 'final_right_foot'):
        # Where the walk ended, within 3 cm of the recorded end, after the whole bag.
        assert measured[key][:2] == pytest.approx(golden[key][:2], abs=0.03), key


@pytest.mark.parametrize('name', SCENARIOS)
def test_replay_matches_the_golden_summary(replays, name):
    """
    The regression golden: the last accepted planner's figures, to 1e-6.

    An intended planner change moves them: check the test above and the invariants, then
    regenerate with ``python bags/make_bags.py --golden`` (docs/bags.md).
    """
    golden = json.loads((BAGS / name / 'golden.json').read_text())
    measured = summary(replays[name])
    for key, expected in golden.items():
        if isinstance(expected, (float, list)):
            # Final foot positions (the replay waits for the latest measurements: a cycle
            # sees the same ones on any machine).
            assert measured[key] == pytest.approx(expected, abs=1e-6), key
        else:
            assert measured[key] == expected, key


@pytest.mark.parametrize('name', SCENARIOS)
def test_replayed_plans_keep_every_invariant(replays, name):
    result = summary(replays[name])
    assert result['max_zmp_violation_m'] <= 1e-6
    assert result['max_lipm_residual_m'] <= 1e-9
    # bad_input's joints hold the standing pose while the plan walks: without the state
    # feedback's innovation gate that persistent disagreement pulled the plan 0.44 m
    # sideways into steps wider than max_step_width (6 softened plans).
    assert result['fallback_plans'] == 0
    assert result['min_separation_margin_m'] >= -1e-6
    for msg in replays[name].outputs['walk/com_trajectory']:
        com = com_samples_from_msg(msg)
        assert np.all(np.isfinite(com.data))


@pytest.mark.parametrize('name', SCENARIOS)
def test_replayed_joint_commands_are_at_rate_within_limits_and_finite(name):
    from mpc_walking.ros.node_settings import RobotSettings
    from mpc_walking.ros.robot_description import robot_model

    replay = replay_through_planner(_bag(name), duration=8.0, with_leg_ik=True)
    commands = replay.outputs['joint_trajectory']
    assert len(commands) >= 8.0 * 200 * 0.95
    model = robot_model(RobotSettings()).model
    names = list(commands[0].joint_names)
    ids = [model.joints[model.getJointId(n)] for n in names]
    lower = np.array([model.lowerPositionLimit[j.idx_q] for j in ids])
    upper = np.array([model.upperPositionLimit[j.idx_q] for j in ids])
    speed = np.array([model.velocityLimit[j.idx_v] for j in ids])
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in commands])
    np.testing.assert_allclose(np.diff(stamps), 0.005, atol=1e-6)
    q = np.array([m.points[0].positions for m in commands])
    assert np.all(np.isfinite(q))
    assert np.all(q >= lower) and np.all(q <= upper)
    # The targets move within the joint speed limits; the commands lead them (servo
    # compensation) by a bounded amount.
    velocities = np.array([m.points[0].velocities for m in commands])
    assert np.all(np.abs(velocities) <= speed + 1e-9)
    assert np.all(np.abs(np.diff(q, axis=0)) <= COMMAND_RATE_FACTOR * speed * 0.005 + 1e-9)
    assert np.ptp(q, axis=0).max() > 0.1  # it walked


def test_bad_input_faults_are_counted(replays):
    result = summary(replays['bad_input'])
    assert result['rejected_commands'] >= 10
    assert result['clamped_commands'] >= 3
    stale = [diagnostic_values(d)['command_stale'] for d in
             replays['bad_input'].outputs['/diagnostics']]
    assert 'true' in stale and 'false' in stale


def test_bad_joint_states_are_counted_with_state_feedback():
    replay = replay_through_planner(_bag('bad_input'), duration=6.0, state_feedback=True)
    values = diagnostic_values(replay.outputs['/diagnostics'][-1])
    assert int(values['stale_measurements']) > 0
    for msg in replay.outputs['walk/com_trajectory']:
        assert np.all(np.isfinite(com_samples_from_msg(msg).data))


def test_replaying_twice_gives_identical_outputs(tmp_path):
    # Each replay in a fresh process. Everything discrete (stamps, modes, counts, joint
    # names, the number of messages) must match exactly; the plans' numbers to 1e-6 (m,
    # m/s, m/s^2): proxsuite 0.8.0's cold solves differ by ~1e-13 between processes, and
    # the receding horizon carries that up to the solver's 1e-8 tolerance (see README).
    outputs = []
    for k in range(2):
        out = tmp_path / f'replay_{k}.mcap'
        subprocess.run([sys.executable, '-m', 'mpc_walking.harness.replay',
                        str(_bag('omnidirectional')), str(out)], check=True, timeout=300,
                       capture_output=True, cwd=BAGS.parent)
        outputs.append(list(read_bag(out)))
    first, second = outputs
    assert len(first) == len(second) > 600
    for a, b in zip(first, second):
        assert (a.topic, a.log_time_ns) == (b.topic, b.log_time_ns)
        if a.topic == '/diagnostics':
            va, vb = diagnostic_values(a.message), diagnostic_values(b.message)
            assert {k: v for k, v in va.items() if k not in TIMING_KEYS} == \
                {k: v for k, v in vb.items() if k not in TIMING_KEYS}
        elif a.topic == '/walk/com_trajectory':
            ca, cb = com_samples_from_msg(a.message), com_samples_from_msg(b.message)
            assert ca.start == cb.start and np.array_equal(ca.data[:, 0], cb.data[:, 0])
            np.testing.assert_allclose(ca.data, cb.data, rtol=0, atol=1e-6)
        else:
            fa = contact_schedule_from_msg(a.message)
            fb = contact_schedule_from_msg(b.message)
            assert len(fa.steps) == len(fb.steps)
            assert fa.weight_shift_end == fb.weight_shift_end
            for sa, sb in zip(fa.steps, fb.steps):
                assert (sa.side, sa.lift_off, sa.touchdown) == (sb.side, sb.lift_off,
                                                                sb.touchdown)
                for foot_a, foot_b in ((sa.start, sb.start), (sa.target, sb.target)):
                    np.testing.assert_allclose([foot_a.x, foot_a.y, foot_a.yaw],
                                               [foot_b.x, foot_b.y, foot_b.yaw],
                                               rtol=0, atol=1e-6)
            for foot_a, foot_b in zip(fa.feet, fb.feet):
                np.testing.assert_allclose([foot_a.x, foot_a.y, foot_a.yaw],
                                           [foot_b.x, foot_b.y, foot_b.yaw], rtol=0, atol=1e-6)


def test_bag_tools_give_clear_errors(tmp_path, capsys):
    assert replay_main([str(tmp_path / 'missing.mcap')]) == 2
    assert 'no such file' in capsys.readouterr().err
    truncated = tmp_path / 'truncated.mcap'
    data = _bag('bad_input').read_bytes()
    truncated.write_bytes(data[:len(data) // 2])
    assert replay_main([str(truncated)]) == 2
    assert 'truncated' in capsys.readouterr().err
    assert replay_main([str(_bag('bad_input')), '--topics', 'not_a_topic']) == 2
    assert 'not in the bag' in capsys.readouterr().err
    with pytest.raises(BagError, match='unknown message type'):
        from mpc_walking.bag.mcap_bag import message_class
        message_class('no_such_msgs/msg/Thing')


def test_written_bag_round_trips_with_qos_metadata(tmp_path):
    from geometry_msgs.msg import Twist
    from mcap.reader import make_reader

    path = tmp_path / 'round.mcap'
    with BagWriter(path) as writer:
        for k in range(3):
            msg = Twist()
            msg.linear.x = 0.1 * k
            writer.write('cmd_vel', msg, 1000 + k)
    assert [m.message.linear.x for m in read_bag(path)] == [0.0, 0.1, 0.2]
    # Absolute names as rosbag2 stores them; either form selects a topic.
    assert len(list(read_bag(path, ['/cmd_vel']))) == len(list(read_bag(path, ['cmd_vel']))) == 3
    summary_record = make_reader(path.open('rb')).get_summary()
    (channel,) = summary_record.channels.values()
    assert channel.topic == '/cmd_vel'
    assert 'reliability: 1' in channel.metadata['offered_qos_profiles']
    assert summary_record.schemas[channel.schema_id].encoding == 'ros2msg'


def test_replay_clock_keeps_ticking_between_messages(tmp_path):
    from geometry_msgs.msg import Twist
    from mpc_walking.tools.fault_battery import replayed_clock

    path = tmp_path / 'sparse.mcap'
    with BagWriter(path) as writer:
        writer.write('cmd_vel', Twist(), 5 * 10**9)
        writer.write('cmd_vel', Twist(), 5 * 10**9 + 400 * 10**6)   # 0.4 s later
    published, stamps = replayed_clock(path, domain_id=97, topics=['/cmd_vel'])
    assert published == 2
    # leg_ik at 200 Hz on sim time needs a clock at least that fast between bag messages.
    # (Wall-clock pacing: the median gap, robust to a loaded machine's stalls.)
    assert len(stamps) >= 0.4 * 100
    assert stamps[0] >= 5.0 and abs(stamps[-1] - 5.4) < 1e-9
    assert np.all(np.diff(stamps) >= 0.0) and np.median(np.diff(stamps)) <= 0.005
