"""The commands' check for a checkout's files (shipped policies, configs) before any work."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import Any

from microbot_rl.errors import CheckoutFileMissing
from microbot_rl.locations import require_checkout_files


def exit_unless_checkout_files(cfg: Any, keys: Sequence[str] | None = None) -> None:
    """Stop the command with a message naming the keys and ``paths.root`` (no traceback) when a
    checkout's file it reads is missing (:func:`microbot_rl.locations.require_checkout_files`)."""
    try:
        require_checkout_files(cfg, keys)
    except CheckoutFileMissing as e:
        sys.exit(f"{os.path.basename(sys.argv[0])}: {e}")
