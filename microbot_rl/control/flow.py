"""Reusing a still-fluid controller in a uniform external flow, without retraining."""

from __future__ import annotations

import numpy as np

from microbot_rl.control.controller import Controller
from microbot_rl.world.robot import RobotParams


def flow_heading(direction: np.ndarray, flow: np.ndarray, v_sp: float) -> np.ndarray:
    """Unit heading ``p`` that makes the ground velocity ``v_sp p + v_f`` point along
    ``direction``.

    Write the ground velocity as ``g d`` (``d`` the unit direction, ``g > 0``). Then
    ``v_sp p = g d - v_f`` and ``|p| = 1`` give ``g^2 - 2 g (d . v_f) + |v_f|^2 - v_sp^2 = 0``,
    ``g = d . v_f + sqrt((d . v_f)^2 - |v_f|^2 + v_sp^2)``. Where no ``g > 0`` exists (the flow
    outruns the robot in that direction) the heading is straight against the flow.
    """
    d = direction / np.maximum(np.linalg.norm(direction, axis=-1, keepdims=True), 1e-12)
    dv = np.sum(d * flow, axis=-1, keepdims=True)
    disc = dv**2 - np.sum(flow * flow, axis=-1, keepdims=True) + v_sp**2
    g = dv + np.sqrt(np.maximum(disc, 0.0))
    heading = (g * d - flow) / v_sp
    against = -flow / max(np.linalg.norm(flow), 1e-12)
    ok = (disc >= 0) & (g > 0)
    heading = np.where(ok, heading, against)
    return heading / np.maximum(np.linalg.norm(heading, axis=-1, keepdims=True), 1e-12)


class FlowRemapped:
    """Any controller made to work in a uniform flow ``v_f`` without retraining: it is shown a
    virtual target, at the true distance along :func:`flow_heading`, so that heading for it in
    still fluid makes the robot's ground velocity point at the true target."""

    def __init__(self, controller: Controller, physics: RobotParams) -> None:
        self.controller = controller
        self.needs_voxels = controller.needs_voxels
        self.flow = np.asarray(physics.flow, dtype=np.float64)
        self.v_sp = physics.v_sp

    def act(self, pos, ori, voxels, targets):
        rel = targets - pos
        dist = np.linalg.norm(rel, axis=1, keepdims=True)
        virtual = pos + flow_heading(rel, self.flow, self.v_sp) * dist
        return self.controller.act(pos, ori, voxels, virtual)
