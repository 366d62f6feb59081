"""The torch devices a config may name: a leaf that the config checks and the loaders share."""

from __future__ import annotations

import re

from microbot_rl.errors import ConfigError

#: Torch devices a config may name; ``auto`` is the GPU when one is present, else the CPU.
DEVICES = "cpu, auto, mps, cuda or cuda:<index>"
_DEVICE = re.compile(r"cpu|auto|mps|cuda(:\d+)?")


def is_device(value: object) -> bool:
    """Whether ``value`` names a device of :data:`DEVICES`."""
    return isinstance(value, str) and _DEVICE.fullmatch(value) is not None


def check_device(field: str, value: object) -> str:
    """``value`` if it names a device of :data:`DEVICES`.

    :raises ConfigError: naming ``field`` (the dotted config key) otherwise
    """
    if not is_device(value):
        raise ConfigError(field, value, DEVICES)
    return str(value)


__all__ = ["DEVICES", "check_device", "is_device"]
