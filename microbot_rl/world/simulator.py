"""Batched simulation: N robots stepped together through one scene.

The simulator owns the robots' state, the random stream and the scene (whose RBCs may move);
sensing is :class:`microbot_rl.world.voxel_sensor.VoxelSensor`, tasks live in the environments.
"""

from __future__ import annotations

import math

import numpy as np

from microbot_rl.errors import ConfigError, check_int
from microbot_rl.world.rbc_motion import RBCMotion
from microbot_rl.world.robot import RobotParams, advance
from microbot_rl.world.scene import Scene

_NO_NOISE = np.zeros((0, 0, 6))


class Simulator:
    """Steps a batch of robots in a scene.

    :param scene: the world (vessel and RBCs)
    :param params: robot physics
    :param n_robots: batch size N
    :param seed: seed of the ``numpy.random.Generator`` that draws all noise; the same seed and
        the same actions give the same trajectory bit for bit
    :param motion: optional Monte Carlo motion of the RBCs, one sweep per control step
    """

    def __init__(
        self,
        scene: Scene,
        params: RobotParams | None = None,
        n_robots: int = 1,
        seed: int | None = None,
        motion: RBCMotion | None = None,
    ) -> None:
        self.scene = scene
        self.params = params or RobotParams()
        self.n = check_int("sim.n_robots", n_robots, 1)
        self.rng = np.random.default_rng(seed)
        self.motion = motion
        self.pos = np.zeros((self.n, 3))
        self.ori = np.tile([1.0, 0.0, 0.0], (self.n, 1))
        self.collided = np.zeros(self.n, dtype=np.bool_)
        self._flow = np.asarray(self.params.flow, dtype=np.float64)
        self._sig_t = math.sqrt(2.0 * self.params.d_t * self.params.dt)
        self._sig_r = math.sqrt(2.0 * self.params.d_r * self.params.dt)

    def reset(self, pos: np.ndarray, ori: np.ndarray) -> None:
        """Place the robots; ``ori`` is normalised. Starts inside an obstacle are refused."""
        pos = np.array(pos, dtype=np.float64).reshape(self.n, 3)
        ori = np.array(ori, dtype=np.float64).reshape(self.n, 3)
        norm = np.linalg.norm(ori, axis=1, keepdims=True)
        if np.any(norm == 0):
            raise ConfigError("orientation", ori.tolist(), "non-zero vectors")
        bad = self.scene.blocked(pos)
        if bad.any():
            raise ConfigError(
                "start position",
                pos[bad][0].tolist(),
                "a point inside the lumen and outside every padded RBC (Scene.blocked is False)",
            )
        self.pos, self.ori = pos, np.ascontiguousarray(ori / norm)
        self.collided[:] = False

    def step(self, actions: np.ndarray) -> np.ndarray:
        """Advance one control step ``t_c`` under ``actions`` ``(N, 2)`` in ``[-1, 1]``.

        :return: ``(N,)`` bool, whether a collision held the robot back during the step
        """
        act = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.n, 2)
        p = self.params
        if self.motion is not None:
            self.motion.sweep(self.rng, self.pos)
        noise = self.rng.standard_normal((self.n, p.n_substeps, 6)) if p.noise else _NO_NOISE
        advance(
            self.scene.arrays,
            self.pos,
            self.ori,
            act,
            noise,
            p.v_sp,
            p.w_max,
            p.dt,
            p.n_substeps,
            self._flow,
            self._sig_t,
            self._sig_r,
            self.collided,
        )
        return self.collided.copy()
