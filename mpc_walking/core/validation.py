"""Field checks shared by the configuration dataclasses; each raises ConfigError."""

from __future__ import annotations

import math

from mpc_walking.core.errors import ConfigError

_RATIO_TOLERANCE = 1e-9


def require_finite(name: str, value: float) -> None:
    """
    Raise unless ``value`` is a finite number.

    :param name: field name, for the error.
    :param value: the value.
    :raises ConfigError: when it is not.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(name, value, 'a finite number')


def require_positive(name: str, value: float) -> None:
    """
    Raise unless ``value`` is finite and > 0.

    :param name: field name, for the error.
    :param value: the value.
    :raises ConfigError: when it is not.
    """
    require_finite(name, value)
    if value <= 0.0:
        raise ConfigError(name, value, '> 0')


def require_non_negative(name: str, value: float) -> None:
    """
    Raise unless ``value`` is finite and >= 0.

    :param name: field name, for the error.
    :param value: the value.
    :raises ConfigError: when it is not.
    """
    require_finite(name, value)
    if value < 0.0:
        raise ConfigError(name, value, '>= 0')


def require_integer_ratio(name: str, value: float, unit: float, unit_name: str) -> int:
    """
    Return ``value / unit``, raising unless it is an integer.

    :param name: field name, for the error.
    :param value: the value.
    :param unit: the unit it must be a multiple of.
    :param unit_name: the unit's field name, for the error.
    :return: the integer ratio.
    :raises ConfigError: when the ratio is not an integer.
    """
    ratio = value / unit
    count = round(ratio)
    if abs(ratio - count) > _RATIO_TOLERANCE * max(1.0, ratio):
        raise ConfigError(name, value, f'an integer multiple of {unit_name} = {unit}')
    return count
