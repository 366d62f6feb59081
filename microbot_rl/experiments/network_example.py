"""The shipped example network and its figure: ``make network-example``.

Writes :data:`~microbot_rl.world.network.EXAMPLE_NETWORK` (the JSON file of
:data:`~microbot_rl.world.network.EXAMPLE_TREE`) and ``results/networks/example.png``: the lumen
in three projections (its silhouette from the exact inside test) with the centrelines coloured by
radius, and a 3-D view of the centrelines with line widths by radius.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection

from microbot_rl.plotting import save_figure
from microbot_rl.provenance import REPO_ROOT
from microbot_rl.world.network import EXAMPLE_NETWORK, EXAMPLE_TREE, VesselNetwork, bifurcating_tree, save_json

FIGURE = REPO_ROOT / "results" / "networks" / "example.png"
#: Projections: (horizontal axis, vertical axis, the axis looked along).
VIEWS = ((0, 2, 1), (1, 2, 0), (0, 1, 2))
AXES = "xyz"


def silhouette(network: VesselNetwork, step: float = 2.0) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Per view of :data:`VIEWS`, whether the lumen covers each pixel of edge ``step`` (a);
    with the grid's low corner and its cell counts."""
    low, high = network.bounds()
    axes = [np.arange(lo + step / 2, hi, step) for lo, hi in zip(low, high, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    inside = ~network.outside(grid, 0.0, 0.0)
    return [inside.any(axis=look) for _, _, look in VIEWS], low, np.array([len(a) for a in axes])


def plot(network: VesselNetwork, path: Path) -> None:
    fig = plt.figure(figsize=(11, 9))
    cover, low, _ = silhouette(network)
    norm = plt.Normalize(network.edge_radius.min(), network.edge_radius.max())
    cmap = plt.get_cmap("viridis")
    ends = {int(k): "inlet" for k in network.inlets} | {int(k): "outlet" for k in network.outlets}
    high = network.bounds()[1]
    for panel, ((h, v, look), mask) in enumerate(zip(VIEWS, cover, strict=True)):
        ax = fig.add_subplot(2, 2, panel + 1)
        image = mask.T if h < v else mask
        ax.imshow(image, origin="lower", extent=(low[h], high[h], low[v], high[v]), cmap="Reds", vmin=0, vmax=2.5, alpha=0.8)
        segments = [network.centreline(e)[:, [h, v]] for e in range(len(network.edges))]
        ax.add_collection(LineCollection(segments, colors=cmap(norm(network.edge_radius)), linewidths=2))
        for node, kind in ends.items():
            x, y = network.nodes[node, [h, v]]
            ax.plot(x, y, "^" if kind == "inlet" else "o", color="k", ms=5)
        ax.set_xlabel(f"{AXES[h]} (a)")
        ax.set_ylabel(f"{AXES[v]} (a)")
        ax.set_title(f"lumen seen along {AXES[look]}")
        ax.set_aspect("equal")
    ax3 = fig.add_subplot(2, 2, 4, projection="3d")
    for e in range(len(network.edges)):
        line = network.centreline(e)
        ax3.plot(*line.T, color=cmap(norm(network.edge_radius[e])), lw=network.edge_radius[e] / 5)
    for node, kind in ends.items():
        ax3.scatter(*network.nodes[node], marker="^" if kind == "inlet" else "o", color="k", s=12)
    ax3.set_box_aspect(high - low)
    ax3.set_xlabel("x (a)")
    ax3.set_ylabel("y (a)")
    ax3.set_zlabel("z (a)")
    ax3.set_title("centrelines (width by radius)")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=fig.axes, shrink=0.6, label="edge radius (a)")
    fig.suptitle(
        f"example network {network.tag}: {len(network.edges)} edges, {len(network.pieces)} pieces, "
        f"radii {network.edge_radius.max():g}-{network.edge_radius.min():.1f} a (Murray), ▲ inlet, ● outlets"
    )
    save_figure(fig, path)


def main(argv: list[str] | None = None) -> None:
    """Write the example network file and its figure."""
    del argv
    network = bifurcating_tree(EXAMPLE_TREE)
    save_json(network, EXAMPLE_NETWORK)
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    plot(network, FIGURE)
    print(f"{EXAMPLE_NETWORK.relative_to(REPO_ROOT)} and {FIGURE.relative_to(REPO_ROOT)}")


if __name__ == "__main__":
    main(sys.argv[1:])
