"""Walk trajectories survive the plan messages exactly; malformed ones are refused."""

from builtin_interfaces.msg import Time
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import GaitMode, VelocityCommand
from mpc_walking.ros.conversions import (
    com_trajectory_msg,
    footsteps_msg,
    PlanMessageError,
    trajectory_from_msgs,
)
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

CONFIG = MpcConfig()


def _stamp(t):
    nanoseconds = round(t * 1e9)
    return Time(sec=nanoseconds // 10**9, nanosec=nanoseconds % 10**9)


def _round_trip(plan):
    stamp = _stamp(plan.time)
    return (com_trajectory_msg(plan.trajectory, stamp, 'odom'),
            footsteps_msg(plan.trajectory, stamp, 'odom'))


def test_every_mode_round_trips():
    planner = WalkPlanner(CONFIG, *standing_feet(CONFIG))
    commands = [VelocityCommand()] * 2 + [VelocityCommand(0.1, 0.1, -0.3)] * 25
    modes = set()
    for command in commands:
        plan = planner.step(command)
        sent = plan.trajectory
        got = trajectory_from_msgs(*_round_trip(plan))
        modes.add(got.mode(got.start))
        assert got.mode(got.start) is plan.mode
        assert got.start == pytest.approx(sent.start, abs=1e-9)
        np.testing.assert_allclose(got.com_position, sent.com_position, atol=1e-12)
        np.testing.assert_allclose(got.zmp, sent.zmp, atol=1e-12)
        assert got.zmp_lag == pytest.approx(sent.zmp_lag, rel=1e-9) or not sent.steps
        assert len(got.steps) == len(sent.steps)
        for a, b in zip(got.steps, sent.steps):
            assert a.side is b.side
            assert (a.lift_off, a.touchdown) == pytest.approx((b.lift_off, b.touchdown),
                                                              abs=1e-8)
            for fa, fb in ((a.start, b.start), (a.target, b.target)):
                assert (fa.x, fa.y, fa.yaw) == pytest.approx((fb.x, fb.y, fb.yaw), abs=1e-12)
        if sent.weight_shift_end is None:
            assert got.weight_shift_end is None
        else:
            assert got.weight_shift_end == pytest.approx(sent.weight_shift_end, abs=1e-8)
    assert modes == set(GaitMode)


def test_a_swing_in_the_air_has_its_lift_off_in_the_past():
    planner = WalkPlanner(CONFIG, *standing_feet(CONFIG))
    plans = [planner.step(VelocityCommand(0.2)) for _ in range(14)]
    in_air = [p for p in plans if p.trajectory.swing_at(p.time) is not None]
    assert in_air
    _, feet = _round_trip(in_air[-1])
    assert feet.points[0].time_from_start.sec < 0


def test_malformed_footsteps_are_refused():
    planner = WalkPlanner(CONFIG, *standing_feet(CONFIG))
    for _ in range(10):
        plan = planner.step(VelocityCommand(0.2))
    com, feet = _round_trip(plan)
    odd = footsteps_msg(plan.trajectory, com.header.stamp, 'odom')
    odd.points.pop()
    unknown = footsteps_msg(plan.trajectory, com.header.stamp, 'odom')
    unknown.joint_names = ['left_foot', 'nose']
    backwards = footsteps_msg(plan.trajectory, com.header.stamp, 'odom')
    backwards.points[1].time_from_start = backwards.points[0].time_from_start
    other_cycle = footsteps_msg(plan.trajectory, _stamp(plan.time + 0.1), 'odom')
    nan = footsteps_msg(plan.trajectory, com.header.stamp, 'odom')
    nan.points[2].transforms[0].translation.x = float('nan')
    for bad in (odd, unknown, backwards, other_cycle, nan):
        with pytest.raises(PlanMessageError):
            trajectory_from_msgs(com, bad)
    assert trajectory_from_msgs(com, feet).steps
