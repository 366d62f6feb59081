"""Refuse a bad training config before any work starts: :func:`check_training_config`.

:func:`~microbot_rl.nav.training.train` calls it first. Every value of ``algo``, ``policy``,
``callbacks`` and ``curriculum`` and the top-level training keys is compared with the tables
below, and the cheap parts that validate themselves (``physics``, ``sensor``, ``env.task``) are
built once, so a bad value fails as a :class:`~microbot_rl.errors.ConfigError` that names its
dotted key and allowed range within milliseconds: not as a library assertion after the maps
were placed, and not as a run that trains silently with ``gamma = 1.5``.

The schemas are explicit tables (key -> :class:`Value`, or a nested table for a sub-node), not
Hydra structured configs (dataclasses in the ConfigStore). A structured config checks types
only, at compose time and only for configs composed through Hydra, and fails with OmegaConf's
``ValidationError``, which names no allowed range; ranges and one key set per algorithm (DDPG,
TD3 and SAC take different constructor arguments) would still be needed on top. The tables hold
both, the YAML files stay plain, and every ``train(cfg)`` is checked however ``cfg`` was built.
Nodes are closed: a key a table does not list (a typo, or a constructor argument that training
sets itself, such as ``seed``) is refused rather than passed on to SB3.

This module reads the config only: the evaluator is checked by its keys, never imported.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from microbot_rl.errors import ConfigError
from microbot_rl.nav.algorithms import ALGORITHMS, policy_class, uses_action_noise
from microbot_rl.nav.devices import DEVICES, is_device
from microbot_rl.nav.features import ARCHS
from microbot_rl.nav.noise import DecayingOUNoise


@dataclass(frozen=True)
class Value:
    """What one config value may be: ``ok(value)`` tells, ``allowed`` says it in words, and a
    ``required`` key may not be missing."""

    allowed: str
    ok: Callable[[Any], bool]
    required: bool = False


#: Key -> :class:`Value`, or a nested table: a required sub-node with keys of its own.
Table = Mapping[str, Any]


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def integer(
    low: int | None = None,
    high: int | None = None,
    *,
    also: int | None = None,
    required: bool = False,
) -> Value:
    """An integer in ``[low, high]`` (or the special value ``also``, e.g. SB3's ``-1``)."""
    text = f"an integer in [{'-inf' if low is None else low}, {'inf' if high is None else high}]"
    if also is not None:
        text = f"{also} or {text}"

    def ok(v: Any) -> bool:
        if not _is_int(v):
            return False
        return v == also or ((low is None or v >= low) and (high is None or v <= high))

    return Value(text, ok, required)


def real(
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    required: bool = False,
) -> Value:
    """A finite number in the interval."""
    lo = "(-inf" if low is None else f"{'[' if low_inclusive else '('}{low}"
    hi = "inf)" if high is None else f"{high}{']' if high_inclusive else ')'}"

    def ok(v: Any) -> bool:
        if not _is_number(v):
            return False
        above = low is None or v > low or (low_inclusive and v == low)
        below = high is None or v < high or (high_inclusive and v == high)
        return above and below

    return Value(f"a number in {lo}, {hi}", ok, required)


def one_of(*choices: str, required: bool = False) -> Value:
    return Value(f"one of {list(choices)}", lambda v: v in choices, required)


def boolean(required: bool = False) -> Value:
    return Value("true or false", lambda v: isinstance(v, bool), required)


def optional_str(what: str) -> Value:
    return Value(f"{what} or null", lambda v: v is None or isinstance(v, str))


def _train_freq(v: Any) -> bool:
    if isinstance(v, list) and len(v) == 2:
        return _is_int(v[0]) and v[0] >= 1 and v[1] in ("step", "episode")
    return _is_int(v) and v >= 1


def _ent_coef(v: Any) -> bool:
    if isinstance(v, str) and v.startswith("auto_"):
        try:
            return float(v[5:]) > 0
        except ValueError:
            return False
    return v == "auto" or (_is_number(v) and v > 0)


def _distance(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(map(_is_number, v)) and 0 <= v[0] <= v[1]


def _worlds(v: Any) -> bool:
    if not isinstance(v, Mapping) or not any(w is not None for w in v.values()):
        return False
    return all(w is None or (isinstance(w, Mapping) and "_target_" in w) for w in v.values())


#: HER relabelling (:class:`~microbot_rl.nav.replay.NStepHerReplayBuffer` arguments);
#: ``n_sampled_goal = 0`` switches it off, ``n_steps = 1`` gives one-step targets.
HER: Table = {
    "n_sampled_goal": integer(0),
    "n_steps": integer(1),
    "held_share": real(0.0, 1.0),
    "held_step": real(0.0, low_inclusive=False),
    "goal_selection_strategy": one_of("future", "final", "episode"),
    "copy_info_dict": boolean(),
    "handle_timeout_termination": boolean(),
}

#: Constructor arguments every algorithm shares; the rest (env, policy, seed, device, noise
#: object, buffer class, logging) training sets itself. ``optimize_memory_usage`` and
#: ``n_steps`` are left out: SB3's HER buffer supports neither (n-step targets are
#: ``algo.her.n_steps``).
_OFF_POLICY: Table = {
    "name": one_of(*ALGORITHMS),
    "learning_rate": real(0.0, low_inclusive=False),
    "buffer_size": integer(1),
    "learning_starts": integer(0),
    "batch_size": integer(1),
    "tau": real(0.0, 1.0, low_inclusive=False),
    "gamma": real(0.0, 1.0, high_inclusive=False),
    "train_freq": Value("an integer >= 1, or [n >= 1, step | episode]", _train_freq),
    "gradient_steps": integer(1, also=-1),
    "her": HER,
    "noise": Value("see check_noise", lambda v: True),  # depends on the algorithm
}

#: :class:`~microbot_rl.nav.noise.DecayingOUNoise` (``action_dim`` and ``seed`` come from
#: training); another ``_target_`` is checked only for having one.
OU_NOISE: Table = {
    "_target_": Value("an import path", lambda v: isinstance(v, str), required=True),
    "theta": real(0.0),
    "sigma_start": real(0.0),
    "sigma_end": real(0.0),
    "decay_steps": integer(1),
    "dt": real(0.0, low_inclusive=False),
}
OU_TARGET = f"{DecayingOUNoise.__module__}.{DecayingOUNoise.__qualname__}"

#: ``algo`` keys by ``algo.name``.
ALGO_KEYS: dict[str, Table] = {
    "ddpg": {**_OFF_POLICY},
    "td3": {
        **_OFF_POLICY,
        "policy_delay": integer(1),
        "target_policy_noise": real(0.0),
        "target_noise_clip": real(0.0),
        "stats_window_size": integer(1),
    },
    "sac": {
        **_OFF_POLICY,
        "ent_coef": Value("auto, auto_<initial value > 0> or a number > 0", _ent_coef),
        "target_update_interval": integer(1),
        "target_entropy": Value("auto or a number", lambda v: v == "auto" or _is_number(v)),
        "use_sde": boolean(),
        "sde_sample_freq": integer(1, also=-1),
        "use_sde_at_warmup": boolean(),
        "stats_window_size": integer(1),
    },
}

#: The features extractor and the actor/critic heads (:func:`~microbot_rl.nav.training.
#: policy_kwargs`).
POLICY: Table = {
    "arch": one_of(*ARCHS, required=True),
    "vector_dim": integer(1, required=True),
    "net_arch": Value(
        "a list of positive integers (hidden layer widths)",
        lambda v: isinstance(v, list) and all(_is_int(n) and n >= 1 for n in v),
        required=True,
    ),
    "share_features_extractor": boolean(required=True),
}

#: ``callbacks.eval.evaluator``: the keys of ``LowLevelEvaluator`` (which checks them again, but
#: only once the environments are built).
EVALUATOR: Table = {
    "_target_": Value("an import path", lambda v: isinstance(v, str), required=True),
    "n_episodes": integer(1),
    "distance": Value("[low, high] with 0 <= low <= high (a)", _distance),
    "max_steps": integer(1),
    "arrival_threshold": real(0.0, low_inclusive=False),
    "scene_dir": optional_str("a directory"),
    "seed": integer(0),
    "worlds": Value(
        "names -> world specs (nodes with a _target_) or null, one at least not null",
        _worlds,
        required=True,
    ),
}
LOWLEVEL_EVALUATOR = "microbot_rl.evaluation.lowlevel.LowLevelEvaluator"

CALLBACKS: Table = {
    "eval": {
        "eval_freq": integer(1, required=True),
        "evaluator": Value(  # its keys: EVALUATOR
            "a node with a _target_ (a policy evaluator)",
            lambda v: isinstance(v, Mapping) and isinstance(v.get("_target_"), str),
            required=True,
        ),
    },
    "checkpoint": {"save_freq": integer(1, required=True)},
}

CURRICULUM: Table = {
    "t_s": real(0.0, 1.0),
    "t_e": real(0.0, 1.0),
    "t_d": real(0.0, low_inclusive=False),
    "density_start": Value(
        "null (no density curriculum) or a number in [0, 0.25]",
        lambda v: v is None or (_is_number(v) and 0.0 <= v <= 0.25),
    ),
    "density_end": real(0.0, 0.25),
    "density_t_d": real(0.0, low_inclusive=False),
}

#: Top-level keys of ``conf/train.yaml`` (the top level is open: Hydra and the groups add more).
TRAINING: Table = {
    "total_timesteps": integer(1, required=True),
    "n_envs": integer(1, required=True),
    "threads": integer(1, required=True),
    "seed": integer(0, 2**32 - 1, required=True),
    "device": Value(DEVICES, is_device),
    "progress_bar": boolean(),
    "ship": boolean(),
    "resume": optional_str("a checkpoint directory"),
    "init_from": optional_str("a policy.safetensors or its policy directory"),
    "max_wall_clock_s": Value(
        "null or a number of seconds > 0",
        lambda v: v is None or (_is_number(v) and v > 0),
    ),
}


def check_node(prefix: str, node: Any, table: Table, *, closed: bool = True, label: str | None = None) -> None:
    """Check the mapping ``node`` (config path ``prefix``) against ``table``.

    :param closed: refuse keys ``table`` does not list
    :param label: how an unknown-key error names the node (default ``prefix``)
    :raises ConfigError: naming the first bad key
    """
    if not isinstance(node, Mapping):
        raise ConfigError(prefix, node, f"a config node with keys {sorted(table)}")
    if closed:
        for key, value in node.items():
            if key not in table:
                raise ConfigError(
                    f"{prefix}.{key}",
                    value,
                    f"no such key; {label or prefix} takes {', '.join(table)}",
                )
    for key, rule in table.items():
        field = f"{prefix}.{key}" if prefix else key
        if isinstance(rule, Mapping):
            check_node(field, node.get(key), rule)
        elif key not in node:
            if rule.required:
                raise ConfigError(field, None, f"{rule.allowed} (the key is required)")
        elif not rule.ok(node[key]):
            raise ConfigError(field, node[key], rule.allowed)


def check_noise(algo_name: str, noise: Any) -> None:
    """``algo.noise``: null, or a node with a ``_target_`` for DDPG and TD3; null for SAC."""
    if not uses_action_noise(algo_name):
        if noise is not None:
            raise ConfigError(
                "algo.noise",
                noise,
                f"null: {algo_name} explores through its stochastic policy (algo.noise=null)",
            )
        return
    if noise is None:
        return
    if not isinstance(noise, Mapping) or not isinstance(noise.get("_target_"), str):
        raise ConfigError("algo.noise", noise, "null or a node with a _target_ (action noise)")
    check_node("algo.noise", noise, OU_NOISE, closed=noise["_target_"] == OU_TARGET)


def _plain(node: Any) -> Any:
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


def check_training_config(cfg: DictConfig) -> None:
    """Refuse a bad ``train`` config before anything is built or written.

    :raises ConfigError: naming the dotted key of the first bad value and its allowed range
    """
    check_node("", {k: _plain(cfg.get(k)) for k in TRAINING if k in cfg}, TRAINING, closed=False)
    algo = _plain(cfg.get("algo"))
    if not isinstance(algo, Mapping):
        raise ConfigError("algo", algo, "a config node (conf/algo)")
    name = algo.get("name", "ddpg")
    if name not in ALGO_KEYS:
        raise ConfigError("algo.name", name, f"one of {sorted(ALGO_KEYS)}")
    check_node("algo", algo, ALGO_KEYS[name], label=f"algo with algo.name={name}")
    check_noise(name, algo.get("noise"))
    check_node("policy", _plain(cfg.get("policy")), POLICY)
    callbacks = _plain(cfg.get("callbacks"))
    check_node("callbacks", callbacks, CALLBACKS)
    evaluator = callbacks["eval"]["evaluator"]
    check_node(
        "callbacks.eval.evaluator",
        evaluator,
        EVALUATOR,
        closed=evaluator["_target_"] == LOWLEVEL_EVALUATOR,
    )
    check_node("curriculum", _plain(cfg.get("curriculum")), CURRICULUM)
    env = _plain(cfg.get("env"))
    check_node("env", env, {"max_episode_steps": integer(1)}, closed=False)
    # These validate themselves (physics.*, sensor.*, env.task.*, world.rbc_motion.*,
    # world.flow.*) and cost microseconds.
    motion = OmegaConf.select(cfg, "world.rbc_motion")
    flow = OmegaConf.select(cfg, "world.flow")
    for node in (cfg.get("physics"), cfg.get("sensor"), cfg.env.get("task"), motion, flow):
        if node is not None:
            _build(node)
    if motion is not None and flow is not None:
        instantiate(motion).check_flow(instantiate(flow))  # RBCs carried by the flow need one
    critic_sensor = cfg.env.get("critic_sensor")
    if critic_sensor is not None:
        _build(critic_sensor)
        policy_class(name, asymmetric=True)  # refuses an algorithm without one (SAC), naming env.critic_sensor
        if cfg.policy.share_features_extractor:
            raise ConfigError(
                "policy.share_features_extractor",
                True,
                "false with env.critic_sensor (the critic reads what the actor may not)",
            )


def _build(node: DictConfig) -> None:
    """Instantiate ``node``, raising its own :class:`ConfigError` rather than Hydra's wrapper."""
    try:
        instantiate(node)
    except InstantiationException as e:
        if isinstance(e.__cause__, ConfigError):
            raise e.__cause__ from None
        raise


__all__ = ["ALGO_KEYS", "POLICY", "Value", "check_node", "check_noise", "check_training_config"]
