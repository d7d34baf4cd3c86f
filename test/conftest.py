"""Shared test set-up: ament linter markers and an isolated ROS environment."""

import os
import tempfile

_ROS_HOME = tempfile.mkdtemp(prefix='mpc_walking_ros_home_')
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
# A domain of the tests' own: a ROS graph running beside them on this machine (a soak, a
# robot's nodes on the default domain 0) crossed into a node test (a second publisher on its
# topics, its clock jumping). Derived from the process id so two runs differ too.
os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)
os.environ['ROS_HOME'] = _ROS_HOME
os.environ['ROS_LOG_DIR'] = os.path.join(_ROS_HOME, 'log')
os.environ.setdefault('RCUTILS_LOGGING_BUFFERED_STREAM', '1')
# One BLAS thread: a threaded sum's order varies, and reruns must be bitwise identical.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
os.environ.setdefault('OMP_NUM_THREADS', '1')


def pytest_configure(config):
    """Register the markers used by the ament_python template's linter tests."""
    for marker in ('flake8', 'linter', 'pep257', 'mypy'):
        config.addinivalue_line('markers', f'{marker}: style checks')
