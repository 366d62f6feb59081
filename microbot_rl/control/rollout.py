"""The lockstep loop every evaluation and experiment runs: sense, act, step, record."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from microbot_rl.control.controller import Controller
from microbot_rl.world.flow import UNIFORM_FLOW, FlowParams
from microbot_rl.world.rbc_motion import STILL, RBCMotionParams
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.voxel_sensor import VoxelSensor


def rollout(
    controller: Controller,
    scene: Scene,
    starts: np.ndarray,
    orientations: np.ndarray,
    physics: RobotParams,
    sensor: VoxelSensor,
    targets: Callable[[np.ndarray], np.ndarray],
    max_steps: int,
    seed: int = 0,
    done: Callable[[np.ndarray], np.ndarray] | None = None,
    record_targets: list | None = None,
    record_orientations: list | None = None,
    record_actions: list | None = None,
    rbc_motion: RBCMotionParams = STILL,
    flow: FlowParams = UNIFORM_FLOW,
) -> np.ndarray:
    """Step ``len(starts)`` robots together for up to ``max_steps`` control steps.

    :param targets: maps positions ``(N, 3)`` to the current targets ``(N, 3)`` each step (a
        constant for point targets, a :class:`~microbot_rl.control.follower.PathFollower` for paths)
    :param done: maps positions to a per-robot bool; the loop ends once all are done
    :param record_targets: if a list, each step's targets are appended to it
    :param record_orientations: if a list, each step's orientations ``(N, 3)`` (before the
        step, as the policy saw them) are appended to it
    :param record_actions: if a list, each step's actions ``(N, 2)``, as the controller returned
        them, are appended to it (a policy with memory reads them back: its history)
    :param rbc_motion: whether and how the RBCs move (``world.rbc_motion``); moving ones move a
        fresh copy of ``scene``, which stays the placed map
    :param flow: the flow the robots (and RBCs carried by the flow) are in (``world.flow``;
        default: the uniform ``physics.flow``)
    :return: positions ``(T + 1, N, 3)``, ``T <= max_steps``
    """
    field = flow.field(scene.vessel, physics.flow, physics.v_sp)
    moving_scene, motion = rbc_motion.start(scene, physics.t_c, field)
    sim = Simulator(moving_scene, physics, n_robots=len(starts), seed=seed, motion=motion, flow=field)
    sim.reset(starts, orientations)
    controller.reset(sim.pos)
    traj = [sim.pos.copy()]
    for _ in range(max_steps):
        tgt = targets(sim.pos)
        if record_targets is not None:
            record_targets.append(tgt.copy())
        if record_orientations is not None:
            record_orientations.append(sim.ori.copy())
        voxels = sensor.sense(sim.scene.arrays, sim.pos, sim.ori) if controller.needs_voxels else None
        actions = controller.act(sim.pos, sim.ori, voxels, tgt)
        if record_actions is not None:
            record_actions.append(np.array(actions, copy=True))
        sim.step(actions)
        traj.append(sim.pos.copy())
        if done is not None and np.all(done(sim.pos)):
            break
    return np.array(traj)
