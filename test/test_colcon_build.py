"""colcon builds the package into the standard install layout that ros2 run resolves."""

import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _console_scripts():
    setup = (ROOT / 'setup.py').read_text()
    return re.findall(r"'(\w+) = mpc_walking\.", setup)


@pytest.fixture(scope='module')
def install_base(tmp_path_factory):
    colcon = shutil.which('colcon', path=str(Path(sys.executable).parent))
    assert colcon, 'colcon is a test dependency (colcon-common-extensions)'
    work = tmp_path_factory.mktemp('colcon')
    source = work / 'src' / 'mpc_walking'
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'out', 'build', 'install', 'log', '__pycache__', '*.egg-info'))
    env = dict(os.environ, COLCON_HOME=str(work / 'colcon_home'))
    result = subprocess.run(
        [colcon, 'build', '--base-paths', 'src', '--build-base', 'build', '--install-base',
         'install', '--event-handlers', 'console_direct-'],
        cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return work / 'install'


def test_installed_layout(install_base):
    prefix = install_base / 'mpc_walking'
    scripts = _console_scripts()
    # The nodes and the bag tools; demo, experiments and benches are tools, not executables.
    assert set(scripts) == {'walk_planner', 'leg_ik', 'bag_record', 'bag_replay', 'mujoco_sim',
                            'robot_description_publisher'}
    for name in scripts:
        assert os.access(prefix / 'lib' / 'mpc_walking' / name, os.X_OK), name
    assert (prefix / 'share/ament_index/resource_index/packages/mpc_walking').is_file()
    assert (prefix / 'share/mpc_walking/package.xml').is_file()
    for name in ('omnidirectional', 'bad_input'):
        assert (prefix / f'share/mpc_walking/bags/{name}/{name}.mcap').is_file()


def test_ament_index_finds_the_package(install_base):
    prefix = install_base / 'mpc_walking'
    env = dict(os.environ, AMENT_PREFIX_PATH=os.pathsep.join(
        [str(prefix), os.environ.get('AMENT_PREFIX_PATH', sys.prefix)]))
    code = ('from ament_index_python import get_package_prefix, get_package_share_directory;'
            "print(get_package_prefix('mpc_walking'));"
            "print(get_package_share_directory('mpc_walking'))")
    result = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                            text=True, check=True)
    found_prefix, share = result.stdout.split()
    assert Path(found_prefix) == prefix
    assert (Path(share) / 'package.xml').is_file()


def _installed_env(install_base, tmp_path):
    prefix = install_base / 'mpc_walking'
    site = next(prefix.glob('lib/python3*/site-packages'))
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), os.environ.get(
        'PYTHONPATH', '')]), AMENT_PREFIX_PATH=os.pathsep.join([str(prefix), sys.prefix]),
        ROS_DOMAIN_ID=str(90 + os.getpid() % 100), ROS_LOG_DIR=str(tmp_path),
        PYTHONUNBUFFERED='1')


def _start_then_interrupt(command, env, ready, timeout):
    """Start an executable, read its output until ``ready``, SIGINT it: (output, exit code)."""
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + timeout
        lines = []
        while time.monotonic() < deadline:
            line = process.stdout.readline()
            lines.append(line)
            if ready in line or process.poll() is not None:
                break
        process.send_signal(signal.SIGINT)
        return ''.join(lines), process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()


def test_console_script_starts_the_node_and_exits_cleanly_on_sigint(install_base, tmp_path):
    # As a user runs it: the robot description latched by the installed publisher, the
    # node with its shipped parameter file (which waits for the description).
    lib = install_base / 'mpc_walking' / 'lib' / 'mpc_walking'
    share = install_base / 'mpc_walking' / 'share' / 'mpc_walking'
    env = _installed_env(install_base, tmp_path)
    publisher = subprocess.Popen(
        [str(lib / 'robot_description_publisher'), '--ros-args', '-p',
         f'robot_description_file:={share / "urdf" / "op3_like.urdf"}'], env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        output, code = _start_then_interrupt(
            [str(lib / 'walk_planner'), '--ros-args', '--params-file',
             str(share / 'config' / 'walk_planner.yaml')],
            env, 'standing until cmd_vel', 30.0)
    finally:
        publisher.send_signal(signal.SIGINT)
        publisher.wait(timeout=10)
    assert 'robot description from' in output, output
    assert 'standing until cmd_vel' in output, output
    assert code == 0


def test_with_no_description_the_node_waits_and_says_so(install_base, tmp_path):
    script = install_base / 'mpc_walking' / 'lib' / 'mpc_walking' / 'walk_planner'
    params = install_base / 'mpc_walking' / 'share' / 'mpc_walking' / 'config'
    output, code = _start_then_interrupt(
        [str(script), '--ros-args', '--params-file', str(params / 'walk_planner.yaml')],
        _installed_env(install_base, tmp_path), 'waiting for the robot description', 20.0)
    assert 'waiting for the robot description on /robot_description' in output, output
    assert 'op3_like.urdf' not in output
    assert code == 0


def test_invalid_parameters_stop_the_node_with_a_clear_error(install_base, tmp_path):
    script = install_base / 'mpc_walking' / 'lib' / 'mpc_walking' / 'walk_planner'
    for override, words in (('zmp_weight:=-1.0', 'zmp_weight'),
                            ('mean_velocity_window:=0.25', 'mean_velocity_window')):
        result = subprocess.run([str(script), '--ros-args', '-p', override],
                                env=_installed_env(install_base, tmp_path), capture_output=True,
                                text=True, timeout=30)
        assert result.returncode == 2, result.stdout + result.stderr
        assert 'cannot start' in result.stderr + result.stdout
        assert words in result.stderr + result.stdout


def test_the_simulator_starts_as_a_ros_executable(install_base, tmp_path):
    script = install_base / 'mpc_walking' / 'lib' / 'mpc_walking' / 'mujoco_sim'
    output, code = _start_then_interrupt(
        [str(script), '--ros-args', '-p', 'lockstep:=false', '-p', 'real_time_factor:=1.0'],
        _installed_env(install_base, tmp_path), 'mujoco_sim:', 30.0)
    assert 'servos' in output, output
    assert code == 0
