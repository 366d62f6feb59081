"""Errors that name what was wrong and what is allowed."""

from __future__ import annotations

import math
from typing import NoReturn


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


class CheckoutFileMissing(CheckpointError):
    """Files that ship in a checkout of the repository (the policies in ``results/policies/``,
    the configs in ``conf/``) are not under ``paths.root``, where the config looks for them.

    :param missing: ``(config key, path)`` of each missing file
    :param root: ``paths.root`` as resolved
    """

    def __init__(self, missing: list[tuple[str, str]], root: str) -> None:
        self.missing = missing
        self.root = root
        named = "; ".join(f"{key} = {path}" for key, path in missing[:2])
        if len(missing) > 2:
            named += f" and {len(missing) - 2} more ({', '.join(key for key, _ in missing[2:])})"
        super().__init__(
            f"{named}: not found. These files ship in a checkout of the microbot_rl repository and are "
            f"read under paths.root = {root} (the current directory unless set): run the command from "
            "the repository root, add paths.root=<your checkout> (outputs then go under it too), or set "
            f"{missing[0][0]} to your own file."
        )


class NetworkError(ValueError):
    """A vessel network (from a config or a file, which the message names) is not a valid graph
    of centrelines, or its file is missing or unreadable."""


def _reject(field: str, value: object, allowed: str, argument: bool) -> NoReturn:
    if argument:
        raise ValueError(f"{field} = {value!r} is out of range; allowed: {allowed}")
    raise ConfigError(field, value, allowed)


def check_range(
    field: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    argument: bool = False,
) -> float:
    """Return ``value`` if it lies in the interval, else raise :class:`ConfigError`.

    NaN is always rejected. With ``argument=True``, ``field`` names a function argument that
    no config sets (e.g. ``"Simulator: n_robots"``) and a plain :class:`ValueError` is raised.
    """
    lo_b = "[" if low_inclusive else "("
    hi_b = "]" if high_inclusive else ")"
    allowed = f"{lo_b}{'-inf' if low is None else low}, {'inf' if high is None else high}{hi_b}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        _reject(field, value, f"a number in {allowed}", argument)
    if math.isnan(v):
        _reject(field, value, allowed, argument)
    if low is not None and (v < low or (v == low and not low_inclusive)):
        _reject(field, value, allowed, argument)
    if high is not None and (v > high or (v == high and not high_inclusive)):
        _reject(field, value, allowed, argument)
    return v


def check_int(
    field: str,
    value: int,
    low: int | None = None,
    high: int | None = None,
    *,
    argument: bool = False,
) -> int:
    """Return ``value`` as int if it is an integer in ``[low, high]``, else raise (as
    :func:`check_range`)."""
    allowed = f"an integer in [{'-inf' if low is None else low}, {'inf' if high is None else high}]"
    try:
        whole = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError):
        whole = False
    if not whole:
        _reject(field, value, allowed, argument)
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        _reject(field, value, allowed, argument)
    return v
