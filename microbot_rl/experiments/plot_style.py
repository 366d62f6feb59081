"""What every figure shares: the headless backend, line styles per controller, colours per
vessel, red blood cells drawn in projection under trajectories, saving."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.collections import EllipseCollection

from microbot_rl.plotting import plt, save_figure
from microbot_rl.world.rbc import padded_extent

#: One line style per controller, the same in every figure (learned with moving RBCs: dash-dot).
CONTROLLER_STYLE = {"learned": "-", "direct": "--", "oracle": ":"}
MOVING_STYLE = "-."
#: Colour of the red blood cells and of the vessel wall under trajectories.
RBC_COLOUR, WALL_COLOUR = "#c0504d", "0.25"
#: Columns of a table of RBCs (plot data): centre, unit axis, scale.
RBC_COLUMNS = ["x", "y", "z", "nx", "ny", "nz", "s"]


def line_style(controller: str, moving: bool = False) -> str:
    """The line style of a controller's curve (dash-dot for the learned one among moving RBCs)."""
    return MOVING_STYLE if moving else CONTROLLER_STYLE.get(controller, "-.")


def colours(names: Sequence[str], cmap: str = "tab10") -> dict[str, tuple]:
    """Distinct colours for ``names`` in their order (one per vessel, or per RBC fraction)."""
    palette = plt.get_cmap(cmap)
    return {n: palette(i % palette.N) for i, n in enumerate(names)}


def rbc_table(centres: np.ndarray, axes: np.ndarray, scales: np.ndarray) -> pd.DataFrame:
    """The RBCs of a scene as rows of :data:`RBC_COLUMNS` (for plot data)."""
    return pd.DataFrame(np.column_stack([centres, axes, scales]), columns=RBC_COLUMNS)


def draw_rbc_outlines(ax, rbcs: pd.DataFrame, horizontal: str = "x", vertical: str = "z", **style) -> EllipseCollection:
    """The RBCs' outlines projected on the ``(horizontal, vertical)`` plane of a 2-D axes: an
    RBC (disc of radius ``4 s``, rim thickness ``2.6 s``) seen along the third axis is an
    ellipse ``4 s`` wide across its axis' projection and ``4 s |n_view| + 1.3 s |n_plane|``
    along it."""
    view = ({"x", "y", "z"} - {horizontal, vertical}).pop()
    n_h, n_v, n_w = (rbcs[f"n{k}"].to_numpy() for k in (horizontal, vertical, view))
    radius, half_height = padded_extent(rbcs["s"].to_numpy(), 0.0)
    along = 2 * (radius * np.abs(n_w) + half_height * np.hypot(n_h, n_v))
    kw = {"facecolors": RBC_COLOUR, "edgecolors": "none", "alpha": 0.35, "zorder": 0} | style
    coll = EllipseCollection(
        along,
        2 * radius,
        np.degrees(np.arctan2(n_v, n_h)),
        units="xy",
        offsets=rbcs[[horizontal, vertical]].to_numpy(),
        offset_transform=ax.transData,
        **kw,
    )
    ax.add_collection(coll)
    return coll


def draw_tube(ax, radius: float, z: Sequence[float], centre: tuple[float, float] = (0.0, 0.0), **style) -> None:
    """A straight vessel's wall on a 3-D axes: circles at heights ``z`` and four axial lines."""
    kw = {"color": WALL_COLOUR, "lw": 0.6, "alpha": 0.6} | style
    phi = np.linspace(0, 2 * np.pi, 73)
    cx, cy = centre
    for h in z:
        ax.plot(cx + radius * np.cos(phi), cy + radius * np.sin(phi), np.full_like(phi, h), **kw)
    for p in np.linspace(0, 2 * np.pi, 4, endpoint=False):
        ax.plot([cx + radius * np.cos(p)] * 2, [cy + radius * np.sin(p)] * 2, [min(z), max(z)], **kw)


def label_3d(ax, title: str) -> None:
    """Axis labels with units and a title on a 3-D axes, with room left for the labels."""
    ax.set_xlabel("x (a)", labelpad=-2)
    ax.set_ylabel("y (a)", labelpad=-2)
    ax.set_zlabel("z (a)", labelpad=-2)
    ax.tick_params(labelsize=7, pad=0)
    ax.locator_params(nbins=4)
    ax.set_title(title, fontsize=9)
    ax.set_box_aspect(None, zoom=0.85)


def variant_name(row) -> str:
    """How a row of a variants table is named in its figure."""
    if row.recovery:
        return "recovery rule (sensed route)"
    return f"policy {str(row.policy).rstrip('/').split('/')[-1]}"


def plot_variants(table: pd.DataFrame, world_name, columns: Sequence[str], ylabels: Sequence[str], title: str, path) -> None:
    """A variants figure: per world, each variant's mean over maps with its 95 % interval, beside
    the figure's own learned row (``<column>_main``, black)."""
    table = table.assign(
        world=[world_name(r) for r in table.itertuples()], variant=[variant_name(r) for r in table.itertuples()]
    )
    worlds = list(dict.fromkeys(table.world))
    variants = list(dict.fromkeys(table.variant))
    x = {w: i for i, w in enumerate(worlds)}
    colour = colours(variants)
    fig, axes = plt.subplots(1, len(columns), figsize=(5.2 * len(columns), 3.8), layout="constrained", squeeze=False)
    width = 0.6 / (len(variants) + 1)
    for ax, col, ylabel in zip(axes[0], columns, ylabels, strict=True):
        own = "figure's own (learned, plain Algorithm 1)"
        series = [(own, f"{col}_main", "k", table.drop_duplicates("world"))]
        series += [(v, col, colour[v], table[table.variant == v]) for v in variants]
        for k, (label, c, colr, rows) in enumerate(series):
            if c not in rows:
                continue
            xs = np.array([x[w] for w in rows.world]) + (k - len(variants) / 2) * width
            mean = rows[c].to_numpy()
            err = np.abs(np.vstack([rows[f"{c}_ci_low"], rows[f"{c}_ci_high"]]) - mean)
            ax.errorbar(xs, mean, yerr=np.nan_to_num(err), fmt="o", ms=4, capsize=2, color=colr, label=label)
        ax.set_xticks(range(len(worlds)), worlds, rotation=20, ha="right", fontsize=8)
        ax.set(ylabel=ylabel)
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", lw=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(f"{title} (mean over maps, 95 % t-interval)", fontsize=10)
    save_figure(fig, path)


__all__ = [
    "CONTROLLER_STYLE",
    "MOVING_STYLE",
    "RBC_COLOUR",
    "RBC_COLUMNS",
    "WALL_COLOUR",
    "colours",
    "draw_rbc_outlines",
    "draw_tube",
    "label_3d",
    "line_style",
    "plot_variants",
    "plt",
    "rbc_table",
    "save_figure",
    "variant_name",
]
