"""
Regenerate the committed scenario bags and their golden summaries.

Usage: ``python bags/make_bags.py [--golden]`` (from the repository root, in the project's
venv; ``--golden`` rewrites the golden summaries of the committed bags only).

- ``omnidirectional/``: the closed loop (walk_planner, leg_ik, kinematic robot) driven by a
  scripted cmd_vel sequence; the bag keeps its inputs: cmd_vel (10 Hz), joint_states and
  imu/data (100 Hz).
- ``bad_input/``: synthetic inputs: NaN, infinite and huge commands, gaps longer than the
  cmd_vel timeout, joint states with wrong names or lengths, an IMU with a NaN quaternion.

Each folder gets ``<name>.mcap`` and ``golden.json`` (the walk planner's summary on replay).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import sys

from geometry_msgs.msg import Twist, Vector3
from mpc_walking.bag.mcap_bag import BagWriter, read_bag
from mpc_walking.harness.closed_loop import run_closed_loop
from mpc_walking.harness.replay import INPUTS, replay_through_planner, summary
from mpc_walking.ros import qos
from mpc_walking.ros.parameters import LEFT_LEG, RIGHT_LEG
from sensor_msgs.msg import Imu, JointState

HERE = Path(__file__).resolve().parent
OMNI_SCRIPT = (
    (0.0, 0.0, 0.0, 0.0), (1.0, 0.1, 0.0, 0.0), (4.0, 0.0, 0.0, 0.0), (5.0, 0.0, 0.05, 0.0),
    (8.0, 0.0, 0.0, 0.4), (11.0, -0.1, 0.0, 0.0), (14.0, 0.0, 0.0, 0.0),
)
OMNI_DURATION = 18.0
T0 = 1_000_000_000  # bag time origin [ns]


def _twist(x: float, y: float = 0.0, yaw: float = 0.0) -> Twist:
    return Twist(linear=Vector3(x=x, y=y), angular=Vector3(z=yaw))


def make_omnidirectional(path: Path) -> None:
    """Record the closed loop's inputs under the omnidirectional script."""
    full = path.with_suffix('.full.mcap')
    run_closed_loop(OMNI_DURATION, OMNI_SCRIPT, bag=full, servo_period=0.01)
    with BagWriter(path) as writer:
        for item in read_bag(full, list(INPUTS)):
            writer.write(item.topic, item.message, item.log_time_ns, INPUTS[item.topic][1])
    full.unlink()


def make_bad_input(path: Path) -> None:
    """Write the bad-input scenario (timeline in the comments)."""
    joints = list(LEFT_LEG + RIGHT_LEG)
    standing = [0.0, 0.0, -0.59, 1.27, 0.68, 0.0, 0.0, 0.0, 0.59, -1.27, -0.68, 0.0]
    with BagWriter(path) as writer:
        def at(seconds: float) -> int:
            return T0 + round(seconds * 1e9)
        for k in range(120):                          # 0-12 s, cmd_vel at 10 Hz
            t = 0.1 * k
            if 3.0 <= t < 5.0 or 8.0 <= t < 9.0:
                continue                              # gaps longer than the 0.5 s timeout
            command = _twist(0.15)
            if k % 7 == 3:
                command = _twist(math.nan)            # NaN
            elif k % 11 == 5:
                command = _twist(0.0, math.inf)       # infinite
            elif k % 13 == 6:
                command = _twist(50.0, -50.0, 1e9)    # absurd: clamped
            writer.write('cmd_vel', command, at(t), qos.COMMAND)
        for k in range(600):                          # joint states and IMU at 50 Hz
            t = 0.02 * k
            state = JointState(name=joints, position=standing)
            if k % 17 == 4:
                state = JointState(name=['nose', 'tail'], position=[0.0, 0.0])
            elif k % 19 == 8:
                state = JointState(name=joints, position=standing[:5])
            elif k % 23 == 9:
                state = JointState(name=joints, position=[math.nan] * len(joints))
            writer.write('joint_states', state, at(t), qos.SENSOR)
            imu = Imu()
            imu.orientation.w = math.nan if k % 29 == 10 else 1.0
            writer.write('imu/data', imu, at(t), qos.SENSOR)


def main() -> int:
    """Write both scenarios and their golden summaries (``--golden``: the summaries only)."""
    golden_only = '--golden' in sys.argv[1:]
    for name, make, parameters in (('omnidirectional', make_omnidirectional, {}),
                                   ('bad_input', make_bad_input, {})):
        folder = HERE / name
        folder.mkdir(exist_ok=True)
        bag = folder / f'{name}.mcap'
        if not golden_only:
            make(bag)
        golden = summary(replay_through_planner(bag, **parameters))
        (folder / 'golden.json').write_text(json.dumps(golden, indent=2) + '\n')
        print(f'{bag}: {bag.stat().st_size / 1024:.0f} KiB, {golden}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
