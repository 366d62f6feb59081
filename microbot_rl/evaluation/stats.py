"""Numbers over maps: a mean and its 95 % confidence interval across maps.

The interval is Student's t (``scipy.stats.t``) over the per-map values: maps are the
independent replicates (robots on one map share its obstacles), so the spread between maps,
not between robots, is what the interval measures. With one map the interval is undefined (NaN).
"""

from __future__ import annotations

from collections.abc import Sequence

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


def summarise_over_maps(per_map: pd.DataFrame, by: Sequence[str], metrics: Sequence[str]) -> pd.DataFrame:
    """One row per group of ``by``: ``n_maps``, and for each metric its mean over maps with
    ``<metric>_ci_low`` and ``<metric>_ci_high``, clipped to the metric's range: ``[0, 1]``
    for fractions (``*_fraction``), ``[0, inf)`` for the others (speeds, times, distances)."""
    rows = []
    for key, g in per_map.groupby(list(by), sort=False, dropna=False):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,), strict=True))
        row["n_maps"] = len(g)
        for m in metrics:
            bounds = (0.0, 1.0) if m.endswith("_fraction") else (0.0, np.inf)
            row[m], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = mean_ci(g[m].to_numpy(), bounds=bounds)
        rows.append(row)
    return pd.DataFrame(rows)
