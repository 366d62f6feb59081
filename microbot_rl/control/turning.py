"""Reusing a controller trained at one turning radius for another, without retraining.

The turning radius of the robot is ``R = v_sp / w_max`` (paper Fig. S4; the paper's Eq. S3 is
not public, so here is the derivation). Write Eq. 6 for a robot with ``(v, w)`` and for the
robot the policy was trained as, ``(v1, w1)``, ``R1 = v1 / w1``::

    dr/dt = v p + v_f + xi_r,       dp/dt = (I - p p) . xi_p + w (u1 q1 + u2 q2)

and change variables to ``r = s r'``, ``t = sigma t'`` with ``s = R / R1`` and
``sigma = w1 / w``. The steering frame ``q1, q2`` depends on ``p`` only, so it is the same in
both pictures, and::

    dp/dt' = (I - p p) . xi_p' + w1 (u1 q1 + u2 q2)
    dr'/dt' = (sigma / s) (v p + v_f) + xi_r' = v1 p + v_f' + xi_r'

with ``v_f' = v_f (sigma / s)`` (the same fraction of the speed: ``|v_f'| / v1 = |v_f| / v``),
``D_r' = sigma D_r`` and ``D_t' = D_t sigma / s^2``. So the robot at radius ``R`` *is* the
trained robot, seen in coordinates shrunk by ``s`` and a clock slowed by ``sigma``. The
trained policy's inputs are the orientation ``p`` (unchanged) and the target relative to the
robot, which shrinks to ``(r_target - r) / s``; its outputs ``u`` are fractions of the maximum
rotation rate and carry over unchanged. The transformation is therefore::

    u_R(p, r_target - r) = u_R1(p, (r_target - r) / s),      s = R / R1

(:class:`TurningRescaled`: the policy is shown a virtual target at ``1 / s`` of the true offset).
Its control interval in the trained picture is ``t_c' = t_c / sigma``: with ``v`` fixed and
``w = v / R`` (the robot turns more slowly) the policy decides ``s`` times as often per turn
as in training (``w t_c`` = 2 rad at R = 1, 1 rad at R = 2, 0.5 rad at R = 4) and the
rotational noise is ``s`` times stronger relative to the turn, the translational ``s`` times
weaker. With ``w`` fixed and ``v = w R`` (a faster robot) ``sigma = 1``: the control interval
and the rotational noise are exactly the trained ones and only ``D_t`` shrinks by ``s^2``.
:func:`trained_frame_physics` gives the primed parameters; the trajectories agree exactly,
noise included, when the primed robot draws the same random numbers (tested).

What it cannot cover: obstacles do not scale. The voxel sensor sees RBCs and walls at their
true size, while in the trained picture they would have to be ``s`` times smaller and the robot's
own radius (the collision padding) ``1 / s``; no rescaling of the sensor input gives the policy
a world it was trained on. The rescaling is exact in free space (an empty cube) only. Nor does
an arrival threshold scale with it: the test threshold of 2 a is ``2 / s`` in the trained
picture, tighter than the 3 a the policy was trained to reach.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from microbot_rl.control.controller import Controller
from microbot_rl.world.robot import RobotParams


def turning_scale(trained: RobotParams, physics: RobotParams) -> float:
    """``s = R / R1``: the robot's turning radius over the one the controller was trained at."""
    return physics.turning_radius / trained.turning_radius


def trained_frame_physics(trained: RobotParams, physics: RobotParams) -> RobotParams:
    """The robot ``physics`` in the trained controller's picture (lengths ``/ s``, times
    ``/ sigma``): speed and rotation rate are ``trained``'s, and the control interval, the
    sub-step, the diffusivities and the flow are transformed as the module docstring derives."""
    s = turning_scale(trained, physics)
    sigma = trained.w_max / physics.w_max
    return dataclasses.replace(
        physics,
        v_sp=trained.v_sp,
        w_max=trained.w_max,
        t_c=physics.t_c / sigma,
        dt=physics.dt / sigma,
        d_t=physics.d_t * sigma / s**2,
        d_r=physics.d_r * sigma,
        flow=tuple(np.asarray(physics.flow) * sigma / s),
    )


class TurningRescaled:
    """A controller trained at turning radius ``R1`` (``trained``) driving a robot of radius
    ``R`` (``physics``): it is shown the target at ``1 / s`` of its true offset, ``s = R / R1``;
    its actions pass through unchanged (module docstring). Exact in free space only."""

    def __init__(self, controller: Controller, trained: RobotParams, physics: RobotParams) -> None:
        self.controller = controller
        self.needs_voxels = controller.needs_voxels
        self.scale = turning_scale(trained, physics)

    def reset(self, pos: np.ndarray) -> None:
        self.controller.reset(pos)

    def act(self, pos, ori, voxels, targets):
        virtual = pos + (targets - pos) / self.scale
        return self.controller.act(pos, ori, voxels, virtual)
