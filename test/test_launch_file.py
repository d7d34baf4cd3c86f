"""The launch file compiles and names only executables and files that the package installs."""

import ast
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'launch' / 'walking.launch.py'


def _strings(tree):
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str)]


def test_launch_file_compiles_and_defines_generate_launch_description():
    tree = ast.parse(LAUNCH.read_text())
    compile(tree, str(LAUNCH), 'exec')
    names = [f.name for f in tree.body if isinstance(f, ast.FunctionDef)]
    assert 'generate_launch_description' in names


def test_launch_file_names_installed_executables_and_files():
    tree = ast.parse(LAUNCH.read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and getattr(n.func, 'id', '') == 'Node']
    executables = {kw.value.value for c in calls for kw in c.keywords if kw.arg == 'executable'}
    scripts = set(re.findall(r"'(\w+) = mpc_walking\.", (ROOT / 'setup.py').read_text()))
    # robot_state_publisher where installed, else the package's own description publisher.
    ours = executables - {'robot_state_publisher'}
    assert ours == {'walk_planner', 'leg_ik', 'robot_description_publisher'}
    assert ours <= scripts
    strings = _strings(tree)
    for relative in (('config', 'walk_planner.yaml'), ('config', 'leg_ik.yaml'),
                     ('urdf', 'op3_like.urdf')):
        assert relative[1] in strings
        assert (ROOT.joinpath(*relative)).is_file()
    for argument in ('use_sim_time', 'planner_params_file', 'leg_ik_params_file',
                     'robot_description_file'):
        assert argument in strings
