"""Control: the controller protocol, the learned and baseline low-level controllers, the flow
remapping, paths, the high-level path follower (Algorithm 1) and the lockstep rollout.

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
    "Path": "paths",
    "StraightPath": "paths",
    "CenterlinePath": "paths",
    "PatrolPath": "paths",
    "PolylinePath": "paths",
    "plan_route": "planning",
    "cost_to_go": "planning",
    "PathFollower": "follower",
}

__all__ = sorted([*_WHERE, "rollout"])


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
