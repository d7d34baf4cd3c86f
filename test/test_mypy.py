"""The whole package type-checks cleanly under mypy --strict (the project's configuration)."""

from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.mypy
def test_mypy_whole_package():
    result = subprocess.run([sys.executable, '-m', 'mypy', '--no-incremental'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
