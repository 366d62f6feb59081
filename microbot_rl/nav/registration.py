"""Environment factories behind the registered Gymnasium ids (``microbot_rl.ENV_IDS``).

Their physics is the one the shipped policies are evaluated in (every table of ``results/``):
Brownian noise on. The authors' training world, without noise, is one keyword away:
``gymnasium.make("microbot_rl/VesselNav-v0", noise=False)`` (what ``microbot-train`` builds from
``conf/env/`` with ``physics.noise=false``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from microbot_rl.errors import ConfigError
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.task import ReachTarget
from microbot_rl.world.flow import UNIFORM_FLOW, FlowParams
from microbot_rl.world.maps import placed_map
from microbot_rl.world.network import VesselNetwork, network_vessel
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


def _physics(physics: RobotParams | None, noise: bool | None) -> RobotParams:
    """``physics`` (default :class:`RobotParams`: the SPEC's values, noise on) with ``noise``
    replacing its own when given."""
    physics = physics or RobotParams()
    return physics if noise is None else dataclasses.replace(physics, noise=bool(noise))


def freespace_env(
    physics: RobotParams | None = None,
    noise: bool | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int | None = 100,
    render_mode: str | None = None,
    history: int = 0,
    critic_sensor: VoxelSensor | None = None,
) -> MicrobotNavEnv:
    """Free space, targets up to 45 a (inf-norm) once the curriculum is complete.

    Behind ``gymnasium.make("microbot_rl/FreeSpaceNav-v0", **kwargs)``, which takes these
    keyword arguments, and ``max_episode_steps=N`` for the episode length (default 100: the
    registered ``TimeLimit``; the env itself is made with ``max_episode_steps=None``).

    :param physics: robot parameters (default :class:`RobotParams`: Brownian noise on, as the
        shipped policies are evaluated)
    :param noise: Brownian noise on or off whatever ``physics`` says (``False``: the authors'
        noise-free training world; None: as ``physics`` says)
    :param sensor: the voxel sensor (default 11^3 voxels of 2.5 a)
    :param task: target sampling and arrival rule (default: arrival within 3 a, inf-norm;
        targets 2-45 a away)
    :param max_episode_steps: control steps before the env truncates the episode; None: never
        (left to gymnasium's ``TimeLimit``)
    :param render_mode: None or ``"rgb_array"`` (:class:`MicrobotNavEnv`, Render)
    :param history: control steps of motion memory in the observation (0: none)
    :param critic_sensor: an asymmetric critic's own sensor (None: none)
    """
    return MicrobotNavEnv(
        [placed_map(WorldSpec(FreeSpace(100.0)))],
        physics=_physics(physics, noise),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 45.0),
        max_episode_steps=max_episode_steps,
        render_mode=render_mode,
        history=history,
        critic_sensor=critic_sensor,
    )


#: Keys of one map of a named mixture (``env.maps.<name>``).
MAP_KEYS = ("flow", "weight", "world")


def map_flows(maps: Sequence[WorldSpec] | Mapping[str, Mapping[str, Any]] | None, flow: FlowParams) -> list[FlowParams]:
    """The flow of each map of a mixture (:func:`mixture`): a named map's own ``flow`` (a
    :class:`FlowParams` or its keys, ``conf/world/flow/``), else ``flow`` (``env.flow``, the
    same for every map of a list).

    :raises ConfigError: naming ``env.maps.<name>.flow`` (or its key) where it is neither
    """
    specs, _ = mixture(maps)
    if not isinstance(maps, Mapping):
        return [flow] * len(specs)
    flows = []
    for name, entry in maps.items():
        own = entry.get("flow")
        if isinstance(own, Mapping):  # OmegaConf turns an instantiated dataclass back into its keys
            keys = {k: v for k, v in own.items() if k != "_target_"}
            unknown = sorted(set(keys) - {f.name for f in dataclasses.fields(FlowParams)})
            if unknown:
                raise ConfigError(f"env.maps.{name}.flow.{unknown[0]}", keys[unknown[0]], "a key of conf/world/flow/")
            own = FlowParams(**keys)
        if own is not None and not isinstance(own, FlowParams):
            raise ConfigError(f"env.maps.{name}.flow", own, "the map's flow, world.flow's keys (conf/world/flow/)")
        flows.append(flow if own is None else own)
    return flows


def mixture(
    maps: Sequence[WorldSpec] | Mapping[str, Mapping[str, Any]] | None,
    weights: Sequence[float] | None = None,
) -> tuple[tuple[WorldSpec, ...], list[float] | None]:
    """The world specs of a training mixture and their relative frequencies (None: uniform).

    ``maps`` is None (:data:`AUTHORS_MIXTURE`), a sequence of world specs with ``weights``
    beside it, or a mapping ``name -> {world: spec, weight: w, flow: f}`` (``conf/env/maps/*.yaml``;
    a missing weight is 1; ``flow``, the map's own :class:`FlowParams`, is read by
    :func:`map_flows`), in its order, where a config changes one map's weight by its name.

    :raises ConfigError: naming ``env.maps`` (or the entry's key) or ``env.weights``
    """
    if maps is None:
        return AUTHORS_MIXTURE, None if weights is None else list(weights)
    if not isinstance(maps, Mapping):
        return tuple(maps), None if weights is None else list(weights)
    if weights is not None:
        raise ConfigError("env.weights", list(weights), "null where env.maps is a mapping (each map has its weight)")
    specs, frequencies = [], []
    for name, entry in maps.items():
        if not isinstance(entry, Mapping) or "world" not in entry:
            raise ConfigError(f"env.maps.{name}", entry, "{world: a world spec, weight: a number >= 0}")
        for key in entry:
            if key not in MAP_KEYS:
                raise ConfigError(f"env.maps.{name}.{key}", entry[key], f"a key of {list(MAP_KEYS)}")
        weight = entry.get("weight", 1.0)
        if not isinstance(weight, int | float) or isinstance(weight, bool) or weight < 0:
            raise ConfigError(f"env.maps.{name}.weight", weight, "a number >= 0")
        specs.append(entry["world"])
        frequencies.append(float(weight))
    return tuple(specs), frequencies


def vessel_env(
    maps: Sequence[WorldSpec] | Mapping[str, Mapping[str, Any]] | None = None,
    weights: Sequence[float] | None = None,
    physics: RobotParams | None = None,
    noise: bool | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int | None = 100,
    scene_dir: str | None = None,
    rbc_motion: RBCMotionParams = STILL,
    render_mode: str | None = None,
    history: int = 0,
    flow: FlowParams = UNIFORM_FLOW,
    flow_scale: Sequence[float] = (1.0, 1.0),
    critic_sensor: VoxelSensor | None = None,
) -> MicrobotNavEnv:
    """Vessels with RBCs, one map per episode drawn from ``maps`` (world specs; default
    :data:`AUTHORS_MIXTURE`) with relative frequencies ``weights``, or from a named mixture
    ``{name: {world: spec, weight: w, flow: f}}`` (:func:`mixture`), each map in its flow.

    Behind ``gymnasium.make("microbot_rl/VesselNav-v0", **kwargs)``, which takes these
    keyword arguments, and ``max_episode_steps=N`` for the episode length (default 100: the
    registered ``TimeLimit``; the env itself is made with ``max_episode_steps=None``).

    :param maps: world specs of the maps (training seeds < 1000), a list or a mapping by name
        with each map's weight; None: the authors' mixture
    :param weights: relative frequency of each map of a list (None: uniform)
    :param physics: robot parameters (default :class:`RobotParams`: Brownian noise on, as the
        shipped policies are evaluated)
    :param noise: Brownian noise on or off whatever ``physics`` says (``False``: the authors'
        noise-free training world; None: as ``physics`` says)
    :param sensor: the voxel sensor (default 11^3 voxels of 2.5 a)
    :param task: target sampling and arrival rule (default: arrival within 3 a, inf-norm;
        targets 2-40 a away)
    :param max_episode_steps: control steps before the env truncates the episode; None: never
        (left to gymnasium's ``TimeLimit``)
    :param scene_dir: cache of placed maps (None: place them afresh)
    :param rbc_motion: whether and how the RBCs move (``world.rbc_motion``; default still)
    :param render_mode: None or ``"rgb_array"`` (:class:`MicrobotNavEnv`, Render)
    :param history: control steps of motion memory in the observation (0: none)
    :param flow: the flow of every map without its own (``env.flow``; default: the uniform
        ``physics.flow``)
    :param flow_scale: ``(low, high)``: each episode's flow is its map's times a factor uniform
        in it (``env.flow_scale``; ``(1, 1)``: as given)
    :param critic_sensor: an asymmetric critic's own sensor (``env.critic_sensor``; None: none)
    """
    specs, weights = mixture(maps, weights)
    if not specs:
        raise ConfigError("env.maps", [], "null (the authors' mixture) or at least one world spec")
    names = list(maps) if isinstance(maps, Mapping) else [f"[{i}]" for i in range(len(specs))]
    for name, spec in zip(names, specs, strict=True):
        if not isinstance(spec, WorldSpec):
            where = f"env.maps{name}" if name.startswith("[") else f"env.maps.{name}.world"
            raise TypeError(f"{where} must be a world spec, not {type(spec).__name__}")
    return MicrobotNavEnv(
        [placed_map(spec, None if scene_dir is None else str(scene_dir)) for spec in specs],
        weights,
        physics=_physics(physics, noise),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 40.0),
        max_episode_steps=max_episode_steps,
        rbc_motion=rbc_motion,
        render_mode=render_mode,
        history=history,
        flow=map_flows(maps, flow),
        flow_scale=flow_scale,
        critic_sensor=critic_sensor,
    )


#: The network of ``VesselNetworkNav-v0`` by default: a 2-generation tree from 25 a (7 edges),
#: small enough to place RBCs in and sense quickly.
SMALL_TREE: dict[str, Any] = {"generations": 2, "root_radius": 25.0, "min_radius": 12.0, "root_length": 60.0, "seed": 0}


def vessel_network_env(
    network: VesselNetwork | Mapping[str, Any] | None = None,
    rbc_fraction: float = 0.0,
    seed: int = 0,
    flow: FlowParams = UNIFORM_FLOW,
    physics: RobotParams | None = None,
    noise: bool | None = None,
    sensor: VoxelSensor | None = None,
    task: ReachTarget | None = None,
    max_episode_steps: int | None = 100,
    scene_dir: str | None = None,
    rbc_motion: RBCMotionParams = STILL,
    render_mode: str | None = None,
    history: int = 0,
) -> MicrobotNavEnv:
    """A vessel network with blood flow and RBCs: the observation, action and reward of
    ``VesselNav-v0`` (:class:`MicrobotNavEnv`), in one network map.

    Behind ``gymnasium.make("microbot_rl/VesselNetworkNav-v0", **kwargs)``, which takes these
    keyword arguments, and ``max_episode_steps=N`` for the episode length (default 100).

    **Observation** ``Dict``: ``observation`` the orientation ``p`` (unit vector), ``voxels``
    the bit-packed 11^3 sensor cube of 2.5 a, ``achieved_goal`` / ``desired_goal`` the robot's
    and the target's positions (a, lab frame), and ``history`` with ``history > 0``.

    **Action** ``Box(-1, 1, (2,))``: rotation rates about the steering frame in units of
    ``w_max``.

    **Reward** ``-1`` per control step (``t_c = 0.02 tau``) while the inf-norm distance to the
    target is at least the arrival threshold (3 a), else ``0``.

    **Episode End** never terminated; truncated after ``max_episode_steps`` control steps.
    Starts are uniform in the free lumen, targets free and along the lumen (the task's
    ``lookahead`` ahead on a random path through the junctions), the robot advected (and, in a
    Poiseuille flow, turned) by the local flow.

    :param network: a :class:`VesselNetwork`, or the ``world.network`` keys of
        ``conf/world/network.yaml`` (``file`` for a centreline file, else the generator's keys
        with its ``seed``); None: :data:`SMALL_TREE`
    :param rbc_fraction: RBC volume fraction of the lumen
    :param seed: the RBC placement's seed
    :param flow: the flow (``world.flow``): ``FlowParams("poiseuille", mean_speed)`` for the
        network's Hagen-Poiseuille flow, ``mean_speed`` in units of ``v_sp`` at the inlet
    :param physics: robot parameters (default: Brownian noise on)
    :param noise: Brownian noise on or off whatever ``physics`` says (None: as it says)
    :param sensor: the voxel sensor (default 11^3 voxels of 2.5 a)
    :param task: target sampling and arrival rule (default: within 3 a; targets 2-40 a away)
    :param max_episode_steps: control steps before truncation; None: never
    :param scene_dir: cache of placed maps (None: place afresh)
    :param rbc_motion: whether and how the RBCs move (default still)
    :param render_mode: None or ``"rgb_array"``
    :param history: control steps of motion memory in the observation (0: none)
    """
    if network is None:
        network = SMALL_TREE
    if isinstance(network, Mapping):
        network = network_vessel(**dict(network))
    if not isinstance(network, VesselNetwork):
        raise TypeError(f"world.network must be a VesselNetwork or its config keys, not {type(network).__name__}")
    spec = WorldSpec(network, rbc_fraction, seed, 1.0)
    return MicrobotNavEnv(
        [placed_map(spec, None if scene_dir is None else str(scene_dir))],
        physics=_physics(physics, noise),
        sensor=sensor,
        task=task or ReachTarget(3.0, 2.0, 40.0),
        max_episode_steps=max_episode_steps,
        rbc_motion=rbc_motion,
        render_mode=render_mode,
        history=history,
        flow=flow,
    )
