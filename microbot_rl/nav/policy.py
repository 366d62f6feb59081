"""Shipped policies as data: ``policy.safetensors`` (the weights, tensors only) and the
``config.yaml`` beside it (read as data), loaded with the sensor and physics they were trained
with; and SB3's model file (``model.zip``) written from them on request.

Nothing here unpickles: the network is rebuilt from the config's ``algo``, ``policy`` and
``sensor`` values, and a ``_target_`` in a policy directory's config is never called (where a
loader reads one, it must name the one class the loader builds itself). ``policy.pt`` and
``model.zip`` (pickles, which run code when opened) are never read: ``docs/policy_files.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from microbot_rl.errors import CheckpointError
from microbot_rl.nav.devices import check_device
from microbot_rl.provenance import REPO_ROOT, relative_to_repo
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.voxel_sensor import VoxelSensor

#: A policy's weights file (safetensors: tensors and string metadata, no code).
WEIGHTS = "policy.safetensors"
#: The training config beside it, read as data.
CONFIG = "config.yaml"
#: ``format`` in the weights' metadata.
FORMAT = "microbot_rl.policy/1"
#: Pickled files a policy directory may hold that are never opened here.
PICKLED = ("policy.pt", "model.zip")
#: The one class each config node a loader reads may name as its ``_target_`` (its module
#: path, then the one configs written before the package's rooms still record).
TARGETS = {
    "physics": ("microbot_rl.world.robot.RobotParams", "microbot_rl.robot.RobotParams"),
    "sensor": ("microbot_rl.world.voxel_sensor.VoxelSensor", "microbot_rl.voxel_sensor.VoxelSensor"),
    "algo.noise": ("microbot_rl.nav.noise.DecayingOUNoise",),
    "env.critic_sensor": ("microbot_rl.world.voxel_sensor.VoxelSensor",),
}


@dataclass(frozen=True)
class LoadedPolicy:
    """A trained policy with the sensor and physics it was trained with."""

    model: object  # an SB3 MultiInputPolicy (TD3's for DDPG/TD3, SAC's for SAC)
    sensor: VoxelSensor
    physics: RobotParams  # training physics (noise as trained; evaluations turn it on)
    history: int = 0  # control steps of motion memory its observation carries (the env's ``history``)
    critic_sensor: VoxelSensor | None = None  # an asymmetric critic's own sensor (its ``critic_voxels``)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.model.predict(observation, state, episode_start, deterministic)


def weights_file(path: str | Path) -> Path:
    """The weights file of a policy directory, or ``path`` itself if it names one."""
    path = Path(path)
    return path if path.suffix == ".safetensors" else path / WEIGHTS


def has_weights(policy_dir: str | Path) -> bool:
    """Whether a policy directory holds its weights (the ablation runs ship without)."""
    return weights_file(policy_dir).is_file()


def experiment_of(policy_dir: str | Path) -> str | None:
    """The ``experiment=`` choice that trains the policy of ``policy_dir`` (its config's
    ``name`` under ``conf/experiment/`` or ``conf/experiment/ablation/``), or None."""
    try:
        import yaml

        name = yaml.safe_load((Path(policy_dir) / CONFIG).read_text()).get("name")
    except Exception:
        return None
    for choice in (f"ablation/{name}", str(name)):
        if (REPO_ROOT / "conf" / "experiment" / f"{choice}.yaml").is_file():
            return choice
    return None


def missing_weights(policy_dir: str | Path) -> str:
    """Why a policy directory cannot be loaded without its weights, and how to get them."""
    weights = weights_file(policy_dir)
    message = f"policy weights {weights} do not exist"
    pickled = [n for n in PICKLED if (weights.parent / n).is_file()]
    if pickled:
        message += f"; {' and '.join(pickled)} beside them: pickled, never opened here (docs/policy_files.md)"
    experiment = experiment_of(weights.parent)
    if experiment is not None:
        where = relative_to_repo(weights.parent)
        message += (
            f"; train them with its experiment config: microbot-train experiment={experiment} ship=true ship_dir={where}"
        )
    return message


def _policy_files(path: str | Path) -> tuple[Path, Path]:
    """The weights and the ``config.yaml`` beside them, for a directory or a weights path."""
    path = Path(path)
    if path.suffix and path.suffix != ".safetensors" and not path.is_dir():
        raise CheckpointError(f"policy file {path}: only {WEIGHTS} is loaded, never a pickle such as policy.pt or model.zip")
    weights = weights_file(path)
    if not weights.is_file():
        raise CheckpointError(missing_weights(weights.parent))
    config = weights.parent / CONFIG
    if not config.is_file():
        raise CheckpointError(f"policy config {config} does not exist")
    return weights, config


def read_policy_config(path: str | Path) -> dict[str, Any]:
    """A policy's ``config.yaml`` as plain data (YAML's safe loader: no tags, no objects).

    :raises CheckpointError: naming the file if it is unreadable or not a mapping
    """
    import yaml

    path = Path(path)
    try:
        cfg = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise CheckpointError(f"policy config {path} is unreadable: {e}") from e
    if not isinstance(cfg, dict):
        raise CheckpointError(f"policy config {path} is not a mapping")
    return cfg


def config_node(cfg: Mapping[str, Any], key: str, path: str | Path) -> dict[str, Any]:
    """The node ``key`` (dotted) of a policy config ``cfg`` read from ``path``, as plain data
    without its ``_target_``: every ``_target_`` in it must be :data:`TARGETS`' class for that
    node (it is checked, never called), and no value may be an interpolation.

    :raises CheckpointError: naming the file and the key otherwise
    """
    node: Any = cfg
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise CheckpointError(f"policy config {path} has no {key}")
        node = node[part]
    return _plain(node, key, Path(path))


def _plain(node: Any, key: str, path: Path) -> Any:
    if isinstance(node, Mapping):
        target = node.get("_target_")
        if target is not None and target not in TARGETS.get(key, ()):
            allowed = f"only {TARGETS[key][0]} may be named there" if key in TARGETS else "no _target_ is allowed there"
            raise CheckpointError(
                f"policy config {path}: {key}._target_ = {target!r} is refused; a policy directory's "
                f"config is read as data, never instantiated ({allowed})"
            )
        return {str(k): _plain(v, f"{key}.{k}", path) for k, v in node.items() if k != "_target_"}
    if isinstance(node, list):
        return [_plain(v, f"{key}[{k}]", path) for k, v in enumerate(node)]
    if isinstance(node, str) and "${" in node:
        raise CheckpointError(f"policy config {path}: {key} = {node!r} is an interpolation; a policy config holds values")
    if node is not None and not isinstance(node, str | int | float | bool):
        raise CheckpointError(f"policy config {path}: {key} is a {type(node).__name__}, not a plain value")
    return node


def algo_name(cfg: Mapping[str, Any], path: str | Path) -> str:
    """``algo.name`` of a policy config (``ddpg`` if absent), checked."""
    from microbot_rl.nav.algorithms import ALGORITHMS

    name = config_node(cfg, "algo", path).get("name", "ddpg")
    if name not in ALGORITHMS:
        raise CheckpointError(f"policy config {path}: algo.name = {name!r}; allowed: one of {sorted(ALGORITHMS)}")
    return name


def policy_sensor(cfg: Mapping[str, Any], path: str | Path) -> VoxelSensor:
    """The sensor a policy was trained with, from its config's ``sensor`` values."""
    return _sensor(config_node(cfg, "sensor", path), "sensor", path)


def policy_physics(cfg: Mapping[str, Any], path: str | Path) -> RobotParams:
    """The physics a policy was trained with, from its config's ``physics`` values."""
    node = config_node(cfg, "physics", path)
    try:
        return RobotParams(**node)
    except (TypeError, ValueError) as e:
        raise CheckpointError(f"policy config {path}: physics = {node!r} is not a RobotParams ({e})") from e


def _sensor(node: Mapping[str, Any], key: str, path: str | Path) -> VoxelSensor:
    try:
        return VoxelSensor(int(node["size"]), float(node["voxel_width"]))
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"policy config {path}: {key} = {node!r} is not a voxel sensor ({e})") from e


def policy_critic_sensor(cfg: Mapping[str, Any], path: str | Path) -> VoxelSensor | None:
    """An asymmetric critic's own sensor (its config's ``env.critic_sensor``), or None."""
    env = cfg.get("env") or {}
    if not isinstance(env, Mapping) or env.get("critic_sensor") is None:
        return None
    return _sensor(config_node(cfg, "env.critic_sensor", path), "env.critic_sensor", path)


def critic_sensor_size(cfg: Mapping[str, Any]) -> int:
    """Voxels per edge of an asymmetric critic's cube in a training config (0: none)."""
    env = cfg.get("env") or {}
    node = env.get("critic_sensor") if isinstance(env, Mapping) else None
    return 0 if node is None else int(node["size"])


def policy_kwargs(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """SB3's ``policy_kwargs`` of a training config (its ``sensor``, ``policy`` and
    ``env.critic_sensor`` nodes)."""
    from microbot_rl.nav.features import VoxelTargetExtractor

    sensor, policy = cfg["sensor"], cfg["policy"]
    return {
        "features_extractor_class": VoxelTargetExtractor,
        "features_extractor_kwargs": {
            "sensor_size": int(sensor["size"]),
            "arch": policy["arch"],
            "vector_dim": int(policy["vector_dim"]),
            "critic_sensor_size": critic_sensor_size(cfg),
        },
        "net_arch": list(policy["net_arch"]),
        "share_features_extractor": bool(policy["share_features_extractor"]),
    }


def policy_history(cfg: Mapping[str, Any], path: str | Path) -> int:
    """Control steps of motion memory a policy reads (its config's ``env.history``; 0: none)."""
    env = cfg.get("env") or {}
    history = env.get("history", 0) if isinstance(env, Mapping) else 0
    if isinstance(history, bool) or not isinstance(history, int) or history < 0:
        raise CheckpointError(f"policy config {path}: env.history = {history!r} is not a whole number >= 0")
    return history


def build_policy(cfg: Mapping[str, Any], path: str | Path):
    """A fresh SB3 policy of the architecture a policy config ``cfg`` (read from ``path``)
    describes, as its algorithm builds it (DDPG: one critic; SAC: ``use_sde`` from ``algo``)."""
    from gymnasium import spaces
    from stable_baselines3.common.policies import BasePolicy

    from microbot_rl.nav.algorithms import policy_class
    from microbot_rl.nav.observation import observation_space

    name, sensor = algo_name(cfg, path), policy_sensor(cfg, path)
    critic_sensor = policy_critic_sensor(cfg, path)
    data: dict[str, Any] = {key: config_node(cfg, key, path) for key in ("sensor", "policy")}
    if critic_sensor is not None:
        data["env"] = {"critic_sensor": {"size": critic_sensor.size}}
    try:
        kwargs = policy_kwargs(data)
        if name == "ddpg":
            kwargs["n_critics"] = 1
        if name == "sac":
            kwargs["use_sde"] = bool(config_node(cfg, "algo", path).get("use_sde", False))
        action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        space = observation_space(sensor, history=policy_history(cfg, path), critic_sensor=critic_sensor)
        cls = policy_class(name, asymmetric=critic_sensor is not None)
        return cls(space, action_space, BasePolicy._dummy_schedule, **kwargs)
    except CheckpointError:
        raise
    except Exception as e:
        raise CheckpointError(f"policy config {path}: no network can be built from it ({type(e).__name__}: {e})") from e


def save_weights(policy, path: str | Path, algo: str) -> None:
    """Write an SB3 policy's weights (its whole state dict) as safetensors."""
    from safetensors.torch import save_model

    save_model(policy, str(path), metadata={"format": FORMAT, "algo": algo})


def check_weights(path: str | Path, algo: str) -> Path:
    """``path`` if it is a safetensors file of this format and of algorithm ``algo`` (its
    header and metadata; no tensor is read).

    :raises CheckpointError: naming the file if it is missing, corrupt, or of another format
        or algorithm
    """
    from safetensors import safe_open

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(missing_weights(path.parent))
    try:
        with safe_open(str(path), "pt") as f:
            meta = f.metadata() or {}
    except Exception as e:
        raise CheckpointError(f"policy weights {path} are corrupt (not a safetensors file: {e})") from e
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"policy weights {path}: format {meta.get('format')!r}, expected {FORMAT!r}")
    if meta.get("algo") != algo:
        raise CheckpointError(
            f"policy weights {path} are {meta.get('algo')!r} weights, but its config says algo.name = {algo!r}"
        )
    return path


def load_weights(policy, path: str | Path, algo: str) -> None:
    """Load ``policy.safetensors`` into an SB3 policy of algorithm ``algo`` (every tensor
    must fit: none missing, none left over).

    :raises CheckpointError: naming the file if it is missing, corrupt, of another format or
        algorithm, or does not fit the network
    """
    from safetensors.torch import load_model

    path = check_weights(path, algo)
    try:
        load_model(policy, str(path), strict=True, device=str(policy.device))
    except Exception as e:
        raise CheckpointError(f"policy weights {path} do not fit the network of its config ({e})") from e


def load_policy(path: str | Path, device: str = "auto") -> LoadedPolicy:
    """Load ``policy.safetensors`` and the ``config.yaml`` beside it (a shipped or run
    directory, or the weights file), without unpickling anything.

    :param device: torch device (:data:`~microbot_rl.nav.devices.DEVICES`; ``auto``: the GPU when present)
    :raises ConfigError: for a bad ``device``
    :raises CheckpointError: naming the file if either is missing, unreadable or refused
    """
    from stable_baselines3.common.utils import get_device

    device = check_device("device", device)
    weights, config = _policy_files(path)
    cfg = read_policy_config(config)
    sensor, physics = policy_sensor(cfg, config), policy_physics(cfg, config)
    model = build_policy(cfg, config).to(get_device(device))
    load_weights(model, weights, algo_name(cfg, config))
    model.set_training_mode(False)
    return LoadedPolicy(model, sensor, physics, policy_history(cfg, config), policy_critic_sensor(cfg, config))


__all__ = [
    "CONFIG",
    "FORMAT",
    "WEIGHTS",
    "LoadedPolicy",
    "build_policy",
    "check_weights",
    "has_weights",
    "load_policy",
    "load_weights",
    "missing_weights",
    "read_policy_config",
    "save_weights",
]
