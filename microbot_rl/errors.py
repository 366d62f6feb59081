"""Errors that name what was wrong and what is allowed."""

from __future__ import annotations

import math


class ConfigError(ValueError):
    """A configuration value is out of its allowed range.

    :param field: dotted config path of the offending value, e.g. ``physics.v_sp``
    :param value: the value given
    :param allowed: the allowed range in words, e.g. ``"> 0"`` or ``"[0, 0.3)"``
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is out of range; allowed: {allowed}")


class PlacementError(RuntimeError):
    """Red blood cells could not be placed at the requested volume fraction."""


class CheckpointError(RuntimeError):
    """A checkpoint or saved scene is missing or unreadable."""


def check_range(
    field: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> float:
    """Return ``value`` if it lies in the interval, else raise :class:`ConfigError`.

    NaN is always rejected.
    """
    lo_b = "[" if low_inclusive else "("
    hi_b = "]" if high_inclusive else ")"
    allowed = f"{lo_b}{'-inf' if low is None else low}, {'inf' if high is None else high}{hi_b}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(field, value, f"a number in {allowed}") from None
    if math.isnan(v):
        raise ConfigError(field, value, allowed)
    if low is not None and (v < low or (v == low and not low_inclusive)):
        raise ConfigError(field, value, allowed)
    if high is not None and (v > high or (v == high and not high_inclusive)):
        raise ConfigError(field, value, allowed)
    return v


def check_int(field: str, value: int, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as int if it is an integer in ``[low, high]``, else raise."""
    allowed = f"an integer in [{'-inf' if low is None else low}, {'inf' if high is None else high}]"
    if isinstance(value, bool) or not float(value).is_integer():
        raise ConfigError(field, value, allowed)
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        raise ConfigError(field, value, allowed)
    return v
