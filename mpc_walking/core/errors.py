"""
Typed errors raised by the core; each carries the data that explains it.

The walking loop itself never raises: it returns statuses. These errors are for configuration
and programming mistakes caught once, at construction.
"""

from __future__ import annotations


class MpcWalkingError(Exception):
    """Base class of every error raised by mpc_walking."""


class ConfigError(MpcWalkingError, ValueError):
    """
    A configuration field is out of its allowed range.

    :param field: name of the offending field.
    :param value: the rejected value.
    :param bound: human-readable statement of the allowed range.
    """

    def __init__(self, field: str, value: object, bound: str) -> None:
        self.field = field
        self.value = value
        self.bound = bound
        super().__init__(f'{field} = {value!r} is invalid: must be {bound}')


class ProblemShapeError(MpcWalkingError, ValueError):
    """
    A QP's matrices do not have consistent shapes.

    :param name: the offending array.
    :param shape: its shape.
    :param expected: the expected shape.
    """

    def __init__(self, name: str, shape: tuple[int, ...], expected: tuple[int, ...]) -> None:
        self.name = name
        self.shape = shape
        self.expected = expected
        super().__init__(f'{name} has shape {shape}, expected {expected}')
