"""The shipped URDF regenerates, unchanged, from the source model kept in the repository."""

from pathlib import Path
import shutil
import subprocess
import sys

URDF = Path(__file__).resolve().parents[1] / 'urdf'


def test_generator_reproduces_the_shipped_urdf(tmp_path):
    shutil.copy(URDF / 'generate_urdf.py', tmp_path)
    shutil.copytree(URDF / 'source', tmp_path / 'source')
    subprocess.run([sys.executable, str(tmp_path / 'generate_urdf.py')], check=True,
                   capture_output=True, timeout=60)
    assert (tmp_path / 'op3_like.urdf').read_text() == (URDF / 'op3_like.urdf').read_text()


def test_the_second_robot_regenerates_unchanged(tmp_path):
    shutil.copy(URDF / 'generate_tall_kid.py', tmp_path)
    subprocess.run([sys.executable, str(tmp_path / 'generate_tall_kid.py')], check=True,
                   capture_output=True, timeout=60)
    assert (tmp_path / 'tall_kid.urdf').read_text() == (URDF / 'tall_kid.urdf').read_text()
