"""The core and the ROS layer type-check cleanly under mypy --strict."""

from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.mypy
def test_mypy_core_and_ros():
    result = subprocess.run([sys.executable, '-m', 'mypy', '--no-incremental'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
