"""Time to quality: when a run's learning curve first meets a success-and-efficiency bar.

A learning curve (``learning_curve.csv``, written by
:class:`~microbot_rl.nav.callbacks.LowLevelEvalCallback`) holds, per evaluation, the wall clock
``wall_s`` and for each validation world ``<world>/success``, ``<world>/mean_steps`` and
``<world>/mean_optimal_steps``. Issue 8's bar: R50 10 % success >= 0.95 at <= 1.3x the
optimal steps.
"""

from __future__ import annotations

import math

import pandas as pd

from microbot_rl.errors import ConfigError


def step_ratio(curve: pd.DataFrame, world: str) -> pd.Series:
    """Mean steps to arrival over the mean straight-line optimum, per evaluation."""
    return curve[f"{world}/mean_steps"] / curve[f"{world}/mean_optimal_steps"]


def time_to_quality(
    curve: pd.DataFrame,
    world: str = "R50_f10",
    min_success: float = 0.95,
    max_ratio: float = math.inf,
    wall_offset: float = 0.0,
) -> dict[str, float]:
    """The first evaluation of ``curve`` with ``world`` success >= ``min_success`` and step
    ratio <= ``max_ratio``.

    :param wall_offset: seconds of training before this curve's clock started (a warm start's
        ancestors), added to ``wall_s``
    :return: ``wall_s`` and ``timesteps`` of that evaluation (NaN when never reached), and the
        best step ratio among evaluations that met the success bar
    """
    if f"{world}/success" not in curve:
        worlds = sorted(c.split("/")[0] for c in curve.columns if c.endswith("/success"))
        raise ConfigError("world", world, f"one of the curve's worlds {worlds}")
    ratio = step_ratio(curve, world)
    good = curve[f"{world}/success"] >= min_success
    hit = good & (ratio <= max_ratio)
    first = curve[hit].iloc[0] if hit.any() else None
    return {
        "wall_s": float(first.wall_s + wall_offset) if first is not None else math.nan,
        "timesteps": float(first.timesteps) if first is not None else math.nan,
        "best_ratio_at_success": float(ratio[good].min()) if good.any() else math.nan,
    }


__all__ = ["step_ratio", "time_to_quality"]
