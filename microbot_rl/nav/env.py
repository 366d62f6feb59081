"""Gymnasium goal env: one robot steering to a target, in a mixture of vessel maps."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from microbot_rl.errors import ConfigError, check_int
from microbot_rl.nav.observation import MotionHistory, build_observation, observation_space
from microbot_rl.nav.render import FrameCanvas, render_state
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.flow import UNIFORM_FLOW, FlowParams
from microbot_rl.world.rbc import random_axes
from microbot_rl.world.rbc_motion import STILL, RBCMotionParams
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.voxel_sensor import VoxelSensor


class MicrobotNavEnv(gym.Env):
    """Steer a self-propelled Brownian microrobot to a target among red blood cells.

    Each episode draws a map from ``scenes`` (with ``weights``), a free start with a uniformly
    random orientation, and a free target whose inf-norm distance from the start is uniform up
    to the task's (curriculum-controlled) cap.

    **Action Space** ``Box(-1, 1, (2,))``: ``u1, u2``, rotation rates in units of ``w_max``
    about the robot's steering frame (``q1 = e_z x p``: in-plane; ``q2 = p x q1``: out-of-plane).

    **Observation Space** ``Dict``:

    - ``observation``: orientation ``p``, unit vector, lab frame;
    - ``voxels``: the sensor cube (default 11^3 voxels of 2.5 a, aligned with ``p, q1, q2``),
      bit-packed uint8 (see :mod:`microbot_rl.nav.observation`);
    - ``achieved_goal``: robot position (a, lab frame);
    - ``desired_goal``: target position (a, lab frame);
    - ``history`` (with ``history = k > 0``): the last ``k`` displacements (in free steps
      ``v_sp t_c``, current steering frame) and actions, most recent first
      (:class:`~microbot_rl.nav.observation.MotionHistory`);
    - ``critic_voxels`` (with a ``critic_sensor``): the critic's own, larger cube, bit-packed
      (an asymmetric critic's privileged input; the actor never reads it).

    **Reward** ``-1`` per control step (``t_c = 0.02 tau``) while the inf-norm distance to the
    target is ``>= arrival_threshold`` (3 a in training), ``0`` when within it. Computed by the
    vectorised :meth:`compute_reward` from the goals alone, so HER may relabel them.

    **Starting State** position uniform in the free lumen (1 a from walls), orientation uniform
    on the sphere; target as above.

    **Episode End** never terminated (not even on arrival: HER keeps the stored ``done`` of a
    relabelled transition, so a success-dependent termination would be wrong for relabelled
    goals; the robot learns to hover at the target); truncated after ``max_episode_steps``
    control steps. ``info["is_success"]`` says whether the robot is within the threshold.

    **Render** with ``render_mode="rgb_array"``, :meth:`render` returns one frame, an
    ``(H, W, 3)`` ``uint8`` image (:attr:`render_size` ``= (W, H)``) of the box about the robot
    and its target: the robot (a dot with a tick along ``p``), the target (a star), the RBCs in
    the box (their rims), the vessel wall, and the sensor cube (the wireframe of the voxels
    the policy reads, along ``p, q1, q2``, with the blocked voxels as points). It is drawn by
    :mod:`microbot_rl.nav.render`, the code that draws the movies S1-S4, so
    ``gymnasium.wrappers.RecordVideo`` records episodes (it plays them at
    ``metadata["render_fps"]``; one frame is one control step, ``t_c = 0.02 tau``). Without a
    render mode :meth:`render` warns and returns None, as Gymnasium's own envs do.

    :param scenes: maps to draw episodes from
    :param weights: relative frequency of each map (uniform if None)
    :param physics: robot parameters; noise off for training, on for evaluation
    :param sensor: the voxel sensor
    :param task: target sampling and arrival rule
    :param max_episode_steps: control steps before the env truncates the episode; None: never
        (a wrapper does: ``gymnasium.make`` adds a ``TimeLimit``)
    :param rbc_motion: whether and how the RBCs move (``world.rbc_motion``; default still);
        each episode moves a fresh copy of its placed map
    :param render_mode: None or ``"rgb_array"`` (see Render)
    :param history: control steps of motion memory in the observation (0: none, the paper's)
    :param critic_sensor: an asymmetric critic's own sensor (``env.critic_sensor``; None: the
        critic reads what the actor reads, the paper's)
    :param flow: the flow the robot is in (``world.flow``; default: the uniform ``physics.flow``),
        one for every map or one per map; a Poiseuille flow is solved once per map
    :param flow_scale: ``(low, high)``: each episode scales its map's flow by a factor uniform
        in it (``env.flow_scale``; the network at that times its inlet flow), ``(1, 1)``: as given
    """

    # 16 fps, a power of two: RecordVideo's moviepy places frames at k / fps, exact only then;
    # at 20, 24, 25 or 30 fps it writes one frame more or fewer than captured for many lengths.
    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 16}
    #: ``(width, height)`` of a rendered frame in pixels.
    render_size: tuple[int, int] = (480, 480)

    def __init__(
        self,
        scenes: Sequence[Scene],
        weights: Sequence[float] | None = None,
        physics: RobotParams | None = None,
        sensor: VoxelSensor | None = None,
        task: ReachTarget | None = None,
        max_episode_steps: int | None = 150,
        rbc_motion: RBCMotionParams = STILL,
        render_mode: str | None = None,
        history: int = 0,
        flow: FlowParams | Sequence[FlowParams] = UNIFORM_FLOW,
        flow_scale: Sequence[float] = (1.0, 1.0),
        critic_sensor: VoxelSensor | None = None,
    ) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError("env.render_mode", render_mode, f"null or one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self._canvas: FrameCanvas | None = None
        if len(scenes) == 0:
            raise ValueError("MicrobotNavEnv needs at least one scene")
        self.scenes = list(scenes)
        w = np.ones(len(scenes)) if weights is None else np.asarray(weights, dtype=np.float64)
        if w.shape != (len(scenes),) or np.any(w < 0) or w.sum() <= 0:
            raise ConfigError("env.weights", list(w), f"{len(scenes)} non-negative numbers, not all 0")
        self.weights = w / w.sum()
        self._fractions = np.array([s.spec.rbc_fraction if s.spec is not None else s.rbc_fraction() for s in self.scenes])
        self._draw = self.weights
        self.physics = physics or RobotParams(noise=False)
        self.sensor = sensor or VoxelSensor()
        self.task = task or ReachTarget()
        self.rbc_motion = rbc_motion
        self.max_episode_steps = max_episode_steps
        if max_episode_steps is not None:
            self.max_episode_steps = check_int("env.max_episode_steps", max_episode_steps, 1)
        if critic_sensor is not None and not isinstance(critic_sensor, VoxelSensor):
            raise ConfigError("env.critic_sensor", critic_sensor, "null or a sensor's keys (conf/sensor/)")
        self.critic_sensor = critic_sensor
        self.observation_space = observation_space(self.sensor, history=history, critic_sensor=critic_sensor)
        self._history = MotionHistory(history, self.physics.step_length) if history else None
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.flows = [flow] * len(self.scenes) if isinstance(flow, FlowParams) else list(flow)
        if len(self.flows) != len(self.scenes) or not all(isinstance(f, FlowParams) for f in self.flows):
            raise TypeError(f"MicrobotNavEnv: flow must be one FlowParams or one per map ({len(self.scenes)})")
        if len(flow_scale) != 2 or not 0.0 <= float(flow_scale[0]) <= float(flow_scale[1]):
            raise ConfigError("env.flow_scale", list(flow_scale), "[low, high], 0 <= low <= high")
        self.flow_scale = (float(flow_scale[0]), float(flow_scale[1]))
        self._fields = [
            f.field(s.vessel, self.physics.flow, self.physics.v_sp) for f, s in zip(self.flows, self.scenes, strict=True)
        ]
        self._sims = [Simulator(s, self.physics, n_robots=1, flow=f) for s, f in zip(self.scenes, self._fields, strict=True)]
        self._sim = self._sims[0]
        self._target = np.zeros((1, 3))
        self._steps = 0

    @property
    def scene(self) -> Scene:
        """The scene of the current episode (its RBCs where they are now)."""
        return self._sim.scene

    def set_curriculum(self, fraction: float) -> None:
        """Called by :class:`~microbot_rl.nav.callbacks.CurriculumCallback`."""
        self.task.set_curriculum(fraction)

    def set_density_cap(self, cap: float) -> None:
        """Density curriculum hook (:class:`~microbot_rl.nav.callbacks.CurriculumCallback`):
        from now on draw only maps whose RBC fraction (as requested by their spec) is at most
        ``cap``, with their configured relative weights; the sparsest maps if none is."""
        eligible = self._fractions <= cap + 1e-9
        if not np.any(eligible & (self.weights > 0)):
            eligible = self._fractions == self._fractions[self.weights > 0].min()
        w = np.where(eligible, self.weights, 0.0)
        self._draw = w / w.sum()

    def compute_reward(self, achieved_goal, desired_goal, info) -> np.ndarray:
        return self.task.compute_reward(achieved_goal, desired_goal)

    def _obs(self) -> dict[str, np.ndarray]:
        sim = self._sim
        voxels = self.sensor.sense(sim.scene.arrays, sim.pos, sim.ori)
        critic = None if self.critic_sensor is None else self.critic_sensor.sense(sim.scene.arrays, sim.pos, sim.ori)
        obs = build_observation(sim.pos, sim.ori, voxels, self._target, self._history, critic)
        return {k: v[0] for k, v in obs.items()}

    def _info(self, collided: bool = False) -> dict[str, Any]:
        d = float(self.task.distance(self._sim.pos[0], self._target[0]))
        return {
            "is_success": d < self.task.arrival_threshold,
            "distance": d,
            "collided": collided,
            "scene": self._scene_index,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        self._scene_index = int(rng.choice(len(self.scenes), p=self._draw))
        self._sim = self._sims[self._scene_index]
        self._sim.rng = rng
        if self.flow_scale != (1.0, 1.0):
            self._sim.flow = self._fields[self._scene_index].scaled(rng.uniform(*self.flow_scale))
        placed = self.scenes[self._scene_index]
        self._sim.scene, self._sim.motion = self.rbc_motion.start(placed, self.physics.t_c, self._sim.flow)
        scene = self._sim.scene
        start = None
        while start is None:
            cand = scene.vessel.sample_inside(rng, 16, 1.0)
            free = cand[~scene.blocked(cand)]
            start = free[0] if len(free) else None
        self._target = self.task.sample_target(rng, scene, start)[None]
        self._sim.reset(start[None], random_axes(rng, 1))
        if self._history is not None:
            self._history.reset(self._sim.pos)
        self._steps = 0
        return self._obs(), self._info()

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)[None]
        collided = bool(self._sim.step(action)[0])
        if self._history is not None:
            self._history.record(self._sim.pos, np.clip(action, -1.0, 1.0))
        self._steps += 1
        obs = self._obs()
        reward = float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], {}))
        truncated = self.max_episode_steps is not None and self._steps >= self.max_episode_steps
        return obs, reward, False, truncated, self._info(collided)

    def render(self) -> np.ndarray | None:
        """The current state as an ``(H, W, 3)`` ``uint8`` frame (see Render)."""
        if self.render_mode is None:
            gym.logger.warn(
                'MicrobotNavEnv.render() was called without a render mode: make the env with render_mode="rgb_array"'
            )
            return None
        if self._canvas is None:
            self._canvas = FrameCanvas(*self.render_size)
        sim = self._sim
        d = float(self.task.distance(sim.pos[0], self._target[0]))
        title = f"step {self._steps}, target {d:.1f} a away"
        return render_state(self._canvas, sim.scene, sim.pos[0], sim.ori[0], self._target[0], self.sensor, title)
