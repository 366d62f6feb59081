"""Environment factories behind the registered Gymnasium ids (``microbot_rl.ENV_IDS``)."""

from __future__ import annotations

from collections.abc import Sequence

from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.task import ReachTarget
from microbot_rl.robot import RobotParams
from microbot_rl.vessel import FreeSpace, StraightVessel
from microbot_rl.voxel_sensor import VoxelSensor
from microbot_rl.world import make_scene

#: The authors' training mixture, as ``(radius, length, rbc_fraction, seed)``: free R50,
#: R50 5 %, R50 10 %, R25 10 %, R12 10 % (two maps of the dense ones). Seeds < 1000 train;
#: evaluations use seeds >= 1000.
AUTHORS_MIXTURE: tuple[tuple[float, float, float, int], ...] = (
    (50, 100, 0.0, 0),
    (50, 100, 0.05, 0),
    (50, 100, 0.10, 0),
    (50, 100, 0.10, 1),
    (25, 100, 0.10, 0),
    (25, 100, 0.10, 1),
    (12, 200, 0.10, 0),
)


def freespace_env(
    physics: RobotParams | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int = 100,
) -> MicrobotNavEnv:
    """Free space, targets up to 45 a (inf-norm) once the curriculum is complete."""
    return MicrobotNavEnv(
        [make_scene(FreeSpace(100.0))],
        physics=physics or RobotParams(noise=False),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 45.0),
        max_episode_steps=max_episode_steps,
    )


def vessel_env(
    maps: Sequence[Sequence[float]] | None = None,
    weights: Sequence[float] | None = None,
    physics: RobotParams | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int = 100,
    scene_dir: str | None = None,
) -> MicrobotNavEnv:
    """Straight vessels with RBCs, drawn from ``maps`` = ``(radius, length, fraction, seed)``
    rows (default :data:`AUTHORS_MIXTURE`)."""
    scenes = [
        make_scene(StraightVessel(r, h), f, int(seed), scene_dir=scene_dir)
        for r, h, f, seed in (AUTHORS_MIXTURE if maps is None else maps)
    ]
    return MicrobotNavEnv(
        scenes,
        weights,
        physics=physics or RobotParams(noise=False),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 40.0),
        max_episode_steps=max_episode_steps,
    )
