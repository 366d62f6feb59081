"""Batched simulation: N robots stepped together through one scene.

The simulator owns the robots' state, the random stream and the scene (whose RBCs may move);
sensing is :class:`microbot_rl.world.voxel_sensor.VoxelSensor`, tasks live in the environments.
"""

from __future__ import annotations

import math

import numpy as np

from microbot_rl.errors import check_int
from microbot_rl.world.flow import UniformFlow, VelocityField
from microbot_rl.world.rbc_flow import RBCFlowMotion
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
    :param motion: optional motion of the RBCs (Monte Carlo or carried by the flow), one sweep per control step
    :param flow: the flow the robots are advected and turned by; None: the uniform
        ``params.flow``. A non-uniform field needs ``params.flow`` zero.
    """

    def __init__(
        self,
        scene: Scene,
        params: RobotParams | None = None,
        n_robots: int = 1,
        seed: int | None = None,
        motion: RBCMotion | RBCFlowMotion | None = None,
        flow: VelocityField | None = None,
    ) -> None:
        self.scene = scene
        self.params = params or RobotParams()
        self.n = check_int("Simulator: n_robots", n_robots, 1, argument=True)
        self.rng = np.random.default_rng(seed)
        self.motion = motion
        self.pos = np.zeros((self.n, 3))
        self.ori = np.tile([1.0, 0.0, 0.0], (self.n, 1))
        self.collided = np.zeros(self.n, dtype=np.bool_)
        if flow is not None and not flow.uniform and any(self.params.flow):
            raise ValueError(f"Simulator: physics.flow = {list(self.params.flow)} must be zero in a non-uniform flow field")
        self.flow = flow if flow is not None else UniformFlow(self.params.flow)
        self._sig_t = math.sqrt(2.0 * self.params.d_t * self.params.dt)
        self._sig_r = math.sqrt(2.0 * self.params.d_r * self.params.dt)

    def reset(self, pos: np.ndarray, ori: np.ndarray) -> None:
        """Place the robots; ``ori`` is normalised. NaN or infinite positions or orientations,
        zero orientations and starts inside an obstacle are refused (:class:`ValueError`)."""
        pos = _finite("Simulator.reset: position", np.array(pos, dtype=np.float64), (self.n, 3))
        ori = _finite("Simulator.reset: orientation", ori, (self.n, 3))
        norm = np.linalg.norm(ori, axis=1, keepdims=True)
        if np.any(norm == 0):
            i = int(np.flatnonzero(norm[:, 0] == 0)[0])
            raise ValueError(f"Simulator.reset: orientation of robot {i} is the zero vector")
        bad = self.scene.blocked(pos)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"Simulator.reset: start position {pos[i].tolist()} of robot {i} is blocked; a "
                "start must lie inside the lumen and outside every padded RBC"
            )
        self.pos, self.ori = pos, np.ascontiguousarray(ori / norm)
        self.collided[:] = False

    def step(self, actions: np.ndarray) -> np.ndarray:
        """Advance one control step ``t_c`` under ``actions`` ``(N, 2)`` in ``[-1, 1]`` (larger
        values are clipped; NaN or infinite ones are refused with :class:`ValueError`).

        :return: ``(N,)`` bool, whether a collision held the robot back during the step
        """
        act = _finite("Simulator.step: action", actions, (self.n, 2))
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
            self.flow.kind,
            self.flow.params,
            self._sig_t,
            self._sig_r,
            self.collided,
        )
        return self.collided.copy()


def _finite(what: str, values: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``values`` as a contiguous float64 array of ``shape`` (``values`` itself if it is one);
    NaN or inf raise ``ValueError`` (the kernel would carry a NaN orientation on, and clip a NaN
    action to a full turn)."""
    a = np.ascontiguousarray(values, dtype=np.float64).reshape(shape)
    ok = np.isfinite(a)
    if not ok.all():
        i = int(np.flatnonzero(~ok.all(axis=1))[0])
        raise ValueError(f"{what} of robot {i} is {a[i].tolist()}; it must be finite")
    return a
