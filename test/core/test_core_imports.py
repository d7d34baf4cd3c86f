"""The core and the offline tools import without rclpy, ROS message packages or MuJoCo."""

import subprocess
import sys

CHECK = """
import importlib, pkgutil, sys

class Forbid:
    def find_spec(self, name, path=None, target=None):
        root = name.split('.')[0]
        if root in ('rclpy', 'rosidl_runtime_py', 'mujoco') or root.endswith('_msgs'):
            raise ImportError(f'the core imported {name}')
        return None

sys.meta_path.insert(0, Forbid())
import mpc_walking.core
for module in pkgutil.walk_packages(mpc_walking.core.__path__, 'mpc_walking.core.'):
    importlib.import_module(module.name)
import mpc_walking.tools.analysis, mpc_walking.tools.experiments, mpc_walking.tools.mpc_bench
print('modules', len([m for m in sys.modules if m.startswith('mpc_walking')]))
"""


def test_core_imports_without_rclpy():
    result = subprocess.run([sys.executable, '-c', CHECK], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert int(result.stdout.split()[-1]) >= 10


NODES_WITHOUT_MUJOCO = """
import sys

class Forbid:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == 'mujoco' or name.startswith('mpc_walking.sim'):
            raise ImportError(f'a walking node imported {name}')
        return None

sys.meta_path.insert(0, Forbid())
import mpc_walking.ros.walk_planner_node, mpc_walking.ros.leg_ik_node
print('ok')
"""


def test_walking_nodes_never_import_the_simulator():
    result = subprocess.run([sys.executable, '-c', NODES_WITHOUT_MUJOCO], capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == 'ok'


LAYERS = {
    # package: the core packages it must not import (they sit above it)
    'robot': ('legs', 'estimation', 'planning'),
    'estimation': ('legs',),
    'planning': ('legs', 'estimation', 'robot'),
}


def _imported(module_file):
    import ast

    tree = ast.parse(module_file.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)


def test_the_robot_model_sits_below_the_legs_and_the_estimation():
    from pathlib import Path

    core = Path(__file__).resolve().parents[2] / 'mpc_walking' / 'core'
    for package, above in LAYERS.items():
        files = list((core / package).glob('*.py'))
        assert files, package
        for module_file in files:
            for name in _imported(module_file):
                for forbidden in above:
                    assert not name.startswith(f'mpc_walking.core.{forbidden}'), (
                        f'core/{package}/{module_file.name} imports {name}')
