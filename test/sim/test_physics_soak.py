"""The physics soak's watch: faults, the command held around them, unsafe commands, resuming."""

import math

from mpc_walking.sim import physics_soak
from mpc_walking.sim.physics_soak import HOLD, HOLD_AFTER, PhysicsSoak, refused_plans, SoakWatch
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint


def _soak() -> PhysicsSoak:
    return PhysicsSoak(600.0, 3, env={})   # (no process started)


def test_every_fault_comes_within_the_run_with_the_command_held_around_it():
    soak = _soak()
    assert not soak.processes
    names = [name for name, _at in soak.faults]
    assert {'planner restart', 'leg_ik restart', 'plan outage', 'push'} <= set(names)
    for _name, at in soak.faults:
        assert 0.0 < at < soak.duration - HOLD_AFTER
        assert soak.command_at(at) == HOLD and soak.command_at(at + HOLD_AFTER - 0.1) == HOLD
    free = soak.faults[0][1] - physics_soak.HOLD_BEFORE - 1.0
    assert soak.command_at(free) == soak.schedule.command_at(free)


def _command(soak: PhysicsSoak, change: dict[str, float]) -> JointTrajectory:
    msg = JointTrajectory()
    msg.joint_names = list(soak._joints)
    positions = [0.5 * (low + high) for low, high in zip(soak._lower, soak._upper)]
    for name, value in change.items():
        positions[msg.joint_names.index(name)] = value
    msg.points = [JointTrajectoryPoint(positions=positions)]
    return msg


def test_a_command_nan_or_beyond_a_joint_limit_is_counted_unsafe():
    soak = _soak()
    soak.on_command(_command(soak, {}))
    assert (soak.watch.commands, soak.watch.unsafe_commands) == (1, 0)
    knee = soak._joints.index('l_knee')
    soak.on_command(_command(soak, {'l_knee': soak._upper[knee] + 0.01}))
    soak.on_command(_command(soak, {'r_hip_roll': math.nan}))
    assert (soak.watch.commands, soak.watch.unsafe_commands) == (3, 2)


def test_the_time_not_walking_after_a_fault_is_the_last_slow_moment_of_the_hold():
    watch = SoakWatch()
    watch.fault_ends['leg_ik restart'] = 10.0
    for i in range(1200):   # 100 Hz: walking, stopped 10.0-11.5 s, walking again
        t = 8.0 + i / 100.0
        watch.record_speed(t, 0.0 if 10.0 <= t < 11.5 else HOLD.forward)
    stood = watch.not_walking('leg_ik restart')
    # The speed over the last 0.5 s stays below half the held speed 0.25 s past the stop.
    assert stood is not None and 1.6 < stood < 1.8
    assert watch.not_walking('plan outage') is None


def test_a_robot_that_never_slows_down_walked_on_at_once():
    watch = SoakWatch()
    watch.fault_ends['plan outage'] = 5.0
    for i in range(500):
        watch.record_speed(4.0 + i / 100.0, 0.1)
    assert watch.not_walking('plan outage') == 0.0


def test_refused_plans_are_leg_ik_refusals_by_kind_from_its_diagnostics():
    assert refused_plans({}) == '0/0/0'
    assert refused_plans({'plans_accepted': '90', 'plans_not_continuous': '3',
                          'plans_not_at_stance': '2', 'plans_closing_stance': '4'}) == '3/2/4'


def test_a_restart_ends_when_the_new_process_is_heard_from_not_the_old_ones_last_message():
    watch = SoakWatch()
    watch.restarted('planner restart', 100.0)
    watch.heard_from('planner restart', 99.95)    # queued from the stopped process
    watch.heard_from('planner restart', 100.0)
    assert watch.back_after('planner restart') is None
    assert watch.not_walking('planner restart') is None
    watch.heard_from('planner restart', 102.4)
    watch.heard_from('planner restart', 102.5)    # only the first one counts
    assert watch.back_after('planner restart') == 102.4 - 100.0
    for i in range(600):   # walking again 0.3 s after the new planner's first plan
        t = 100.0 + i / 100.0
        watch.record_speed(t, HOLD.forward if t >= 102.7 else 0.0)
    stood = watch.not_walking('planner restart')
    assert stood is not None and 0.3 < stood < 0.6
