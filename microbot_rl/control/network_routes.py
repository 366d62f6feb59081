"""Routes through a vessel network: from an entry node to a target site in any branch.

The graph is the network's (nodes, edges), each edge weighted by its centreline length
(``VesselNetwork.edge_length``, a); the route is networkx's Dijkstra shortest path. A target
site is a point on an edge's centreline, given by the edge index and the arc fraction ``s`` in
``[0, 1]`` from ``edges[e, 0]`` to ``edges[e, 1]``. The route runs to whichever end node of the
target edge gives the shorter total, then along that edge to the site. It is returned as a
:class:`~microbot_rl.world.paths.PolylinePath` through the centreline vertices (the junctions
included), so :class:`~microbot_rl.control.follower.PathFollower` (Algorithm 1) follows it
unchanged.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import networkx as nx
import numpy as np

from microbot_rl.world.network import VesselNetwork
from microbot_rl.world.paths import PolylinePath


@dataclass(frozen=True)
class TargetSite:
    """A point on edge ``edge``'s centreline at the arc fraction ``s`` (0: ``edges[edge, 0]``,
    1: ``edges[edge, 1]``)."""

    edge: int
    s: float


@dataclass(frozen=True)
class NetworkRoute:
    """A planned route: the path to follow, the edges it passes (in order, the target's last)
    and its length (a)."""

    path: PolylinePath
    edges: tuple[int, ...]
    nodes: tuple[int, ...]
    length: float


def network_graph(network: VesselNetwork) -> nx.Graph:
    """The network as an undirected networkx graph: nodes are node ids, each edge carries
    ``edge`` (its index) and ``length`` (its centreline length, a). Of two parallel edges the
    shorter is kept."""
    graph = nx.Graph()
    graph.add_nodes_from(range(len(network.nodes)))
    for e, (i, j) in enumerate(network.edges):
        length = float(network.edge_length[e])
        if not graph.has_edge(i, j) or graph[i][j]["length"] > length:
            graph.add_edge(int(i), int(j), edge=e, length=length)
    return graph


def _arc(vertices: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(vertices, axis=0), axis=1))])


def _cut(vertices: np.ndarray, s: float) -> np.ndarray:
    """The vertices of a polyline from its start to the arc fraction ``s``, its end point included."""
    arc = _arc(vertices)
    q = s * arc[-1]
    k = int(np.searchsorted(arc, q, side="right"))
    if k >= len(vertices):
        return vertices.copy()
    w = (q - arc[k - 1]) / (arc[k] - arc[k - 1])
    return np.vstack([vertices[:k], vertices[k - 1] + w * (vertices[k] - vertices[k - 1])])


def site_point(network: VesselNetwork, site: TargetSite) -> np.ndarray:
    """The lab-frame point ``(3,)`` of a target site (a)."""
    return _cut(network.centreline(site.edge), site.s)[-1]


def plan_network_route(network: VesselNetwork, site: TargetSite, entry: int | None = None) -> NetworkRoute:
    """The shortest route by centreline length from the node ``entry`` (default: the first
    inlet) to ``site``.

    :raises ValueError: for an edge, fraction or entry node out of range
    """
    n_edges, n_nodes = len(network.edges), len(network.nodes)
    if not 0 <= site.edge < n_edges:
        raise ValueError(f"target site edge {site.edge} is not one of the {n_edges} edges")
    if not 0.0 <= site.s <= 1.0:
        raise ValueError(f"target site s = {site.s} is outside [0, 1]")
    entry = int(network.inlets[0]) if entry is None else int(entry)
    if not 0 <= entry < n_nodes:
        raise ValueError(f"entry node {entry} is not one of the {n_nodes} nodes")
    graph = network_graph(network)
    lengths, routes = nx.single_source_dijkstra(graph, entry, weight="length")
    i, j = (int(n) for n in network.edges[site.edge])
    verts = network.centreline(site.edge)
    total = float(network.edge_length[site.edge])
    # Reach the site from its edge's start node (then s of the edge) or its end node (1 - s).
    options = [
        (lengths[i] + site.s * total, i, _cut(verts, site.s)),
        (lengths[j] + (1 - site.s) * total, j, _cut(verts[::-1], 1 - site.s)),
    ]
    length, end, last = min(options, key=lambda o: o[0])
    nodes = tuple(int(n) for n in routes[end])
    points, edges = [network.nodes[entry][None]], []
    for a, b in itertools.pairwise(nodes):
        e = graph[a][b]["edge"]
        edges.append(e)
        cl = network.centreline(e)
        points.append((cl if network.edges[e, 0] == a else cl[::-1])[1:])
    edges.append(site.edge)
    points.append(last[1:])
    return NetworkRoute(PolylinePath(np.vstack(points)), tuple(edges), nodes, float(length))
