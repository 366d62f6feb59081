"""Numbers over maps: a mean and its 95 % confidence interval across maps.

The interval is Student's t (``scipy.stats.t``) over the per-map values: maps are the
independent replicates (robots on one map share its obstacles), so the spread between maps,
not between robots, is what the interval measures. With one map the interval is undefined (NaN).

A success fraction counts robots as well as maps: where every robot on every map arrives, the
maps do not spread at all and the t-interval collapses to ``[1, 1]``, a certainty that 100
robots cannot give. Its interval is therefore the wider of the t-interval across maps and the
exact (Clopper-Pearson) binomial interval of all the robots pooled (:func:`success_ci`): the
binomial interval is its floor, the t-interval takes over where the maps disagree.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy import stats


def mean_ci(
    values: Sequence[float], level: float = 0.95, bounds: tuple[float, float] | None = None
) -> tuple[float, float, float]:
    """``(mean, low, high)`` of the per-map ``values`` (NaNs dropped); the interval is clipped
    to ``bounds`` where the quantity has them (a fraction lies in ``[0, 1]``)."""
    v = np.asarray(values, dtype=np.float64)
    v = v[~np.isnan(v)]
    if len(v) == 0:
        return (np.nan, np.nan, np.nan)
    m = float(v.mean())
    if len(v) < 2:
        return (m, np.nan, np.nan)
    half = float(stats.t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v)))
    low, high = m - half, m + half
    if bounds is not None:
        low, high = max(low, bounds[0]), min(high, bounds[1])
    return (m, low, high)


def binomial_ci(successes: int, trials: int, level: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) interval of a success probability from ``successes`` of
    ``trials``: it covers the true value at least ``level`` of the time, for any ``trials``.
    All successes of ``n`` give ``[((1 - level) / 2) ** (1 / n), 1]``."""
    if trials <= 0 or not 0 <= successes <= trials:
        raise ValueError(f"successes must lie in [0, trials], trials > 0; got {successes} of {trials}")
    alpha = 1.0 - level
    low = 0.0 if successes == 0 else float(stats.beta.ppf(alpha / 2, successes, trials - successes + 1))
    high = 1.0 if successes == trials else float(stats.beta.ppf(1 - alpha / 2, successes + 1, trials - successes))
    return low, high


def success_ci(fractions: Sequence[float], trials: Sequence[int], level: float = 0.95) -> tuple[float, float, float]:
    """``(mean, low, high)`` of per-map success ``fractions``, each of ``trials`` robots (or
    episodes): the mean over maps, and the wider of its t-interval across maps (:func:`mean_ci`)
    and the binomial interval of all robots pooled (:func:`binomial_ci`). With one map the
    interval is NaN, as :func:`mean_ci`'s: the spread between maps is unknown."""
    f = np.asarray(fractions, dtype=np.float64)
    n = np.asarray(trials, dtype=np.int64)
    keep = ~np.isnan(f)
    f, n = f[keep], n[keep]
    m, low, high = mean_ci(f, level, bounds=(0.0, 1.0))
    if len(f) < 2:
        return (m, low, high)
    b_low, b_high = binomial_ci(int(np.rint(f @ n)), int(n.sum()), level)
    return (m, min(low, b_low), max(high, b_high))


def summarise_over_maps(
    per_map: pd.DataFrame,
    by: Sequence[str],
    metrics: Sequence[str],
    trials: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """One row per group of ``by``: ``n_maps``, and for each metric its mean over maps with
    ``<metric>_ci_low`` and ``<metric>_ci_high``, clipped to the metric's range: ``[0, 1]``
    for fractions (``*_fraction``), ``[0, inf)`` for the others (speeds, times, distances).

    :param trials: success fractions and, for each, the per-map column holding the robots
        (or episodes) it counts, e.g. ``{"success_fraction": "n_robots"}``: their intervals
        are :func:`success_ci`'s, never narrower than the binomial interval of all robots
    """
    trials = dict(trials or {})
    rows = []
    for key, g in per_map.groupby(list(by), sort=False, dropna=False):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,), strict=True))
        row["n_maps"] = len(g)
        for m in metrics:
            if m in trials:
                summary = success_ci(g[m].to_numpy(), g[trials[m]].to_numpy())
            else:
                summary = mean_ci(g[m].to_numpy(), bounds=(0.0, 1.0) if m.endswith("_fraction") else (0.0, np.inf))
            row[m], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = summary
        rows.append(row)
    return pd.DataFrame(rows)
