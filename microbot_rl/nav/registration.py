"""Environment factories behind the registered Gymnasium ids (``microbot_rl.ENV_IDS``)."""

from __future__ import annotations

from collections.abc import Sequence

from microbot_rl.errors import ConfigError
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.maps import placed_map
from microbot_rl.world.rbc_motion import STILL, RBCMotionParams
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import FreeSpace, StraightVessel
from microbot_rl.world.voxel_sensor import VoxelSensor

#: The authors' training mixture: free R50, R50 5 %, R50 10 %, R25 10 %, R12 10 % (two maps of
#: the dense ones). Training maps have seeds < 1000.
AUTHORS_MIXTURE: tuple[WorldSpec, ...] = tuple(
    WorldSpec(StraightVessel(r, h), f, seed)
    for r, h, f, seed in (
        (50, 100, 0.0, 0),
        (50, 100, 0.05, 0),
        (50, 100, 0.10, 0),
        (50, 100, 0.10, 1),
        (25, 100, 0.10, 0),
        (25, 100, 0.10, 1),
        (12, 200, 0.10, 0),
    )
)


def freespace_env(
    physics: RobotParams | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int | None = 100,
    render_mode: str | None = None,
    history: int = 0,
) -> MicrobotNavEnv:
    """Free space, targets up to 45 a (inf-norm) once the curriculum is complete.

    Behind ``gymnasium.make("microbot_rl/FreeSpaceNav-v0", **kwargs)``, which takes these
    keyword arguments, and ``max_episode_steps=N`` for the episode length (default 100: the
    registered ``TimeLimit``; the env itself is made with ``max_episode_steps=None``).

    :param physics: robot parameters (default: noise off, as the authors trained)
    :param sensor: the voxel sensor (default 11^3 voxels of 2.5 a)
    :param task: target sampling and arrival rule (default: arrival within 3 a, inf-norm;
        targets 2-45 a away)
    :param max_episode_steps: control steps before the env truncates the episode; None: never
        (left to gymnasium's ``TimeLimit``)
    :param render_mode: None or ``"rgb_array"`` (:class:`MicrobotNavEnv`, Render)
    :param history: control steps of motion memory in the observation (0: none)
    """
    return MicrobotNavEnv(
        [placed_map(WorldSpec(FreeSpace(100.0)))],
        physics=physics or RobotParams(noise=False),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 45.0),
        max_episode_steps=max_episode_steps,
        render_mode=render_mode,
        history=history,
    )


def vessel_env(
    maps: Sequence[WorldSpec] | None = None,
    weights: Sequence[float] | None = None,
    physics: RobotParams | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int | None = 100,
    scene_dir: str | None = None,
    rbc_motion: RBCMotionParams = STILL,
    render_mode: str | None = None,
    history: int = 0,
) -> MicrobotNavEnv:
    """Vessels with RBCs, one map per episode drawn from ``maps`` (world specs; default
    :data:`AUTHORS_MIXTURE`) with relative frequencies ``weights``.

    Behind ``gymnasium.make("microbot_rl/VesselNav-v0", **kwargs)``, which takes these
    keyword arguments, and ``max_episode_steps=N`` for the episode length (default 100: the
    registered ``TimeLimit``; the env itself is made with ``max_episode_steps=None``).

    :param maps: world specs of the maps (training seeds < 1000); None: the authors' mixture
    :param weights: relative frequency of each map (None: uniform)
    :param physics: robot parameters (default: noise off, as the authors trained)
    :param sensor: the voxel sensor (default 11^3 voxels of 2.5 a)
    :param task: target sampling and arrival rule (default: arrival within 3 a, inf-norm;
        targets 2-40 a away)
    :param max_episode_steps: control steps before the env truncates the episode; None: never
        (left to gymnasium's ``TimeLimit``)
    :param scene_dir: cache of placed maps (None: place them afresh)
    :param rbc_motion: whether and how the RBCs move (``world.rbc_motion``; default still)
    :param render_mode: None or ``"rgb_array"`` (:class:`MicrobotNavEnv`, Render)
    :param history: control steps of motion memory in the observation (0: none)
    """
    specs = AUTHORS_MIXTURE if maps is None else tuple(maps)
    if not specs:
        raise ConfigError("env.maps", [], "null (the authors' mixture) or at least one world spec")
    for i, spec in enumerate(specs):
        if not isinstance(spec, WorldSpec):
            raise TypeError(f"env.maps[{i}] must be a world spec, not {type(spec).__name__}")
    return MicrobotNavEnv(
        [placed_map(spec, None if scene_dir is None else str(scene_dir)) for spec in specs],
        weights,
        physics=physics or RobotParams(noise=False),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 40.0),
        max_episode_steps=max_episode_steps,
        rbc_motion=rbc_motion,
        render_mode=render_mode,
        history=history,
    )
