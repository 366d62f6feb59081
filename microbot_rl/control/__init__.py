"""Control: the controller protocol, the learned and baseline low-level controllers, the flow
remapping, the high-level path follower (Algorithm 1), routes through vessel networks, the
time-optimal reference (:mod:`microbot_rl.control.time_optimal`) and the lockstep rollout
(the paths it follows are geometry: :mod:`microbot_rl.world.paths`).

Names are importable from here lazily (``from microbot_rl.control import PathFollower``), so
importing one submodule never pulls in torch through another.
"""

from __future__ import annotations

import importlib

# The function, eagerly: a lazy name equal to its submodule's would be shadowed by the
# submodule attribute once that is imported. (rollout imports only the world.)
from microbot_rl.control.rollout import rollout as rollout

_WHERE = {
    "Controller": "controller",
    "LearnedController": "learned",
    "DirectSteering": "baselines",
    "OracleRoute": "baselines",
    "PointRouteOracle": "baselines",
    "steer_towards": "baselines",
    "FlowRemapped": "flow",
    "flow_heading": "flow",
    "Path": "microbot_rl.world.paths",  # geometry; importable from here as before
    "StraightPath": "microbot_rl.world.paths",  # geometry; importable from here as before
    "CenterlinePath": "microbot_rl.world.paths",  # geometry; importable from here as before
    "PatrolPath": "microbot_rl.world.paths",  # geometry; importable from here as before
    "PolylinePath": "microbot_rl.world.paths",  # geometry; importable from here as before
    "plan_route": "planning",
    "cost_to_go": "planning",
    "PathFollower": "follower",
    "TargetSite": "network_routes",
    "plan_network_route": "network_routes",
}

__all__ = sorted([*_WHERE, "rollout"])


def __getattr__(name: str):
    if name in _WHERE:
        where = _WHERE[name]
        module = where if where.startswith("microbot_rl.") else f"{__name__}.{where}"
        return getattr(importlib.import_module(module), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
