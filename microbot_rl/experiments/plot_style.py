"""What every figure shares: the headless backend, line styles per controller, saving."""

from __future__ import annotations

from microbot_rl.plotting import plt, save_figure

#: One line style per controller, the same in every figure.
CONTROLLER_STYLE = {"learned": "-", "direct": "--", "oracle": ":"}

__all__ = ["CONTROLLER_STYLE", "plt", "save_figure"]
