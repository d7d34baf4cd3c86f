"""Shared test set-up: markers of the ament linters."""


def pytest_configure(config):
    """Register the markers used by the ament_python template's linter tests."""
    for marker in ('flake8', 'linter', 'pep257', 'mypy'):
        config.addinivalue_line('markers', f'{marker}: style checks')
