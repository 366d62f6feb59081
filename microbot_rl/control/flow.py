"""Reusing a still-fluid controller in an external flow, without retraining.

The paper's Eq. S4 is not public; the derivation: in a uniform flow ``v_f`` the robot's ground
velocity is ``v_sp p + v_f``. A policy trained in still fluid turns ``p`` toward its target and
then swims straight at it; to keep that behaviour, show it a virtual target along the heading
``p*`` whose ground velocity points at the true target (:func:`flow_heading`), at the true
distance. The robot then crosses the flow on the straight line to the target at the ground
speed :func:`ground_speed`, the fastest any heading gives along that line; the still-fluid
policy's turning and hovering are unchanged, only the straight part is re-aimed. The
remapping knows nothing of obstacles: near an RBC the virtual target can lie behind it.

In a flow that varies in space (Poiseuille flow in a tube or a network) the same remap is
made with the flow ``v_f`` at each robot's position, as if it held all the way to the target:
exact for the uniform flow, a local approximation elsewhere.
"""

from __future__ import annotations

import numpy as np

from microbot_rl.control.controller import Controller
from microbot_rl.world.flow import VelocityField
from microbot_rl.world.robot import RobotParams


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def ground_speed(direction: np.ndarray, flow: np.ndarray, v_sp: float) -> np.ndarray:
    """Ground speed ``g`` along the unit ``direction`` when the heading is :func:`flow_heading`
    (shape ``direction.shape[:-1]``); ``0`` where the flow outruns the robot in that direction.

    Write the ground velocity as ``g d`` (``d`` the unit direction, ``g > 0``). Then
    ``v_sp p = g d - v_f`` and ``|p| = 1`` give ``g^2 - 2 g (d . v_f) + |v_f|^2 - v_sp^2 = 0``,
    ``g = d . v_f + sqrt((d . v_f)^2 - |v_f|^2 + v_sp^2)``: the larger root, the fastest way
    along ``d``.
    """
    d = _unit(np.asarray(direction, dtype=np.float64))
    flow = np.asarray(flow, dtype=np.float64)
    dv = np.sum(d * flow, axis=-1)
    disc = dv**2 - np.sum(flow * flow, axis=-1) + v_sp**2
    g = dv + np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc >= 0) & (g > 0), g, 0.0)


def flow_heading(direction: np.ndarray, flow: np.ndarray, v_sp: float) -> np.ndarray:
    """Unit heading ``p = (g d - v_f) / v_sp`` that makes the ground velocity ``v_sp p + v_f``
    point along ``direction`` at the speed ``g`` of :func:`ground_speed`. Where no ``g > 0``
    exists (the flow outruns the robot in that direction) the heading is straight against the
    flow. ``flow`` is one vector ``(3,)`` or one per direction (``direction.shape``)."""
    d = _unit(np.asarray(direction, dtype=np.float64))
    flow = np.asarray(flow, dtype=np.float64)
    g = ground_speed(d, flow, v_sp)[..., None]
    if flow.ndim == 1:
        against = -flow / max(np.linalg.norm(flow), 1e-12)
    else:
        against = -_unit(flow)
    heading = np.where(g > 0, (g * d - flow) / v_sp, against)
    return _unit(heading)


class FlowRemapped:
    """Any controller made to work in a flow without retraining: it is shown a virtual target,
    at the true distance along :func:`flow_heading`, so that heading for it in still fluid
    makes the robot's ground velocity point at the true target.

    :param controller: the still-fluid controller
    :param physics: the robot; its ``flow`` is the uniform flow ``v_f`` (a/tau)
    :param field: the flow the robots are in (``world.flow``); None or a uniform one: the
        uniform ``physics.flow``; else its velocity at each robot's position, each step
    """

    def __init__(self, controller: Controller, physics: RobotParams, field: VelocityField | None = None) -> None:
        self.controller = controller
        self.needs_voxels = controller.needs_voxels
        self.flow = np.asarray(physics.flow, dtype=np.float64)
        self.field = None if field is None or field.uniform else field
        self.v_sp = physics.v_sp

    def reset(self, pos: np.ndarray) -> None:
        self.controller.reset(pos)

    def act(self, pos, ori, voxels, targets):
        rel = targets - pos
        dist = np.linalg.norm(rel, axis=1, keepdims=True)
        flow = self.flow if self.field is None else self.field.velocity(pos)
        virtual = pos + flow_heading(rel, flow, self.v_sp) * dist
        return self.controller.act(pos, ori, voxels, virtual)
