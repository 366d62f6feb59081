"""Every option of every config group composes and instantiates; map seeds keep to their bands.

In the manner of lightning-hydra-template's config tests: ``train`` (``make_scene`` for the
``world`` group) is composed with each option of a group, and every ``_target_`` node that
builds nothing heavy is instantiated. Whole environments and the evaluator place maps, so
only their parts are built, and the environment itself only where its map is free space.

Seed bands (:class:`~microbot_rl.world.spec.WorldSpec`): training maps < 1000, validation maps
(the learning curve) 2000-2999, evaluation and figure maps 3000-6999. A map without RBCs is
the same for every seed, so its seed is not checked.
"""

from __future__ import annotations

import inspect
import itertools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from hydra.utils import get_object, instantiate
from omegaconf import DictConfig, ListConfig, OmegaConf

from microbot_rl.errors import ConfigError
from microbot_rl.nav.algorithms import algorithm_class, algorithm_kwargs, uses_action_noise
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.policy import WEIGHTS
from microbot_rl.nav.registration import AUTHORS_MIXTURE, mixture, vessel_env
from microbot_rl.provenance import resolve_repo_path
from microbot_rl.world.spec import SEED_BANDS, WorldSpec
from microbot_rl.world.vessel import StraightVessel
from tests.helpers import CONF, ROOT, compose_cfg

CONF_DIR = Path(CONF)
TRAIN_GROUPS = ("physics", "sensor", "env", "policy", "algo", "curriculum", "callbacks")
#: Targets that place maps when built: their parts are instantiated one by one instead.
HEAVY = {
    "microbot_rl.nav.registration.freespace_env",
    "microbot_rl.nav.registration.vessel_env",
    "microbot_rl.evaluation.lowlevel.LowLevelEvaluator",
}
WORLD_SPEC = "microbot_rl.world.spec.WorldSpec"
NETWORK_WORLD = "microbot_rl.world.network.network_world"  # a world spec of a generated network
#: The seed bands as ranges (world/spec.py ``SEED_BANDS``, bounds inclusive).
BANDS = {name: range(lo, hi + 1) for name, (lo, hi) in SEED_BANDS.items()}
TRAINING, VALIDATION, TEST = BANDS["training"], BANDS["validation"], BANDS["figure"]


def options(group: str) -> list[str]:
    """The options of a config group (its YAML files' stems)."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


EXPERIMENTS = options("experiment") + [f"ablation/{name}" for name in options("experiment/ablation")]


def instantiate_light(node: Any, where: str = "") -> list[str]:
    """Instantiate every ``_target_`` node under ``node`` outside :data:`HEAVY`, checking each
    object's type; returns the dotted keys built."""
    built: list[str] = []
    if isinstance(node, DictConfig):
        target = node.get("_target_")
        if target is not None and target not in HEAVY:
            obj = instantiate(node)
            cls = get_object(target)
            if isinstance(cls, type):
                assert isinstance(obj, cls), f"{where}: {type(obj).__name__}, not {target}"
            return [where]
        for key in node:
            built += instantiate_light(node[key], f"{where}.{key}".lstrip("."))
    elif isinstance(node, ListConfig):
        for i, item in enumerate(node):
            built += instantiate_light(item, f"{where}[{i}]")
    return built


@pytest.mark.parametrize(("group", "option"), [(g, o) for g in TRAIN_GROUPS for o in options(g)], ids=str)
def test_each_train_group_option_composes_and_instantiates(group: str, option: str, tmp_path: Path):
    cfg = compose_cfg("train", tmp_path, [f"{group}={option}"])
    built = instantiate_light(cfg)
    assert {"physics", "sensor", "env.task"} <= set(built)
    if group == "physics":
        assert instantiate(cfg.physics).step_length > 0
    elif group == "sensor":
        sensor = instantiate(cfg.sensor)
        assert sensor.shape == (cfg.sensor.size,) * 3
    elif group == "env" and option == "freespace":
        check_env(instantiate(cfg.env))
    elif group == "policy":
        from microbot_rl.nav.agent import policy_kwargs
        from microbot_rl.nav.features import VoxelTargetExtractor
        from microbot_rl.nav.observation import observation_space

        kwargs = policy_kwargs(cfg)
        extractor = VoxelTargetExtractor(observation_space(instantiate(cfg.sensor)), **kwargs["features_extractor_kwargs"])
        assert extractor.features_dim > cfg.policy.vector_dim
    elif group == "algo":
        algo = OmegaConf.to_container(cfg.algo, resolve=True)
        accepted = inspect.signature(algorithm_class(algo["name"])).parameters
        unknown = set(algorithm_kwargs(algo)) - set(accepted)
        assert not unknown, f"algo={option}: {algo['name']} takes no {sorted(unknown)}"
        # noise is configured exactly where the algorithm explores with action noise
        assert (algo.get("noise") is not None) == uses_action_noise(algo["name"])
        if algo.get("noise") is not None:
            assert "algo.noise" in built
    elif group == "curriculum":
        from microbot_rl.nav.callbacks import CurriculumCallback

        CurriculumCallback(**cfg.curriculum)
    elif group == "callbacks":
        worlds = cfg.callbacks.eval.evaluator.worlds
        assert {f"callbacks.eval.evaluator.worlds.{k}" for k in worlds} <= set(built)


def check_env(env: MicrobotNavEnv) -> None:
    """One reset and one step give observations in the space and a -1/0 reward."""
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and reward in (-1.0, 0.0)
    env.close()


@pytest.mark.parametrize("option", options("world"))
def test_each_world_option_composes_into_a_world_spec(option: str, tmp_path: Path):
    cfg = compose_cfg("make_scene", tmp_path, [f"world={option}"])
    spec = instantiate(cfg.world)
    assert isinstance(spec, WorldSpec)
    assert WorldSpec.from_dict(spec.to_dict()) == spec and spec.name.endswith(spec.digest)
    assert cfg.out_dir == str(tmp_path / "scenes")


# --- the training mixture ----------------------------------------------------------------------

SHIPPED = ROOT / "results" / "policies"


def mixture_of(env: DictConfig) -> list[tuple[dict, float]]:
    """``(world spec, weight)`` of each map of an ``env`` config, in order (uniform: 1)."""
    maps = env.get("maps")
    specs, weights = mixture(None if maps is None else instantiate(maps), env.get("weights"))
    return [(w.to_dict(), float(x)) for w, x in zip(specs, weights or [1.0] * len(specs), strict=True)]


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_each_experiment_composes(experiment: str, tmp_path: Path):
    cfg = compose_cfg("train", tmp_path, [f"experiment={experiment}"])
    # name picks ship_dir: two experiments sharing one would overwrite each other's policy;
    # an ablation run ships beside its committed provenance (results/ablation/, no weights)
    home, name = experiment.split("/") if "/" in experiment else ("policies", experiment)
    assert cfg.name == name
    assert cfg.ship_dir == f"{cfg.paths.root}/results/{home}/{name}"
    if cfg.init_from:  # a warm start begins from shipped weights, or from an ablation run's
        parent = resolve_repo_path(cfg.init_from)
        assert parent.name == WEIGHTS, cfg.init_from
        assert parent.is_file() or parent.parent.parent.name == "ablation", cfg.init_from
        assert (parent.parent / "config.yaml").is_file(), cfg.init_from
    instantiate_light(cfg)  # world specs, noise, physics: cheap, and fails on a bad key
    shipped = SHIPPED / experiment / "config.yaml"
    if shipped.is_file():  # the mixture by name: the maps, order and weights its policy trained on
        assert mixture_of(cfg.env) == mixture_of(OmegaConf.load(shipped).env)
    if experiment == "smoke":
        check_env(instantiate(cfg.env))


def test_a_named_mixture_builds_the_env_of_its_lists():
    worlds = [WorldSpec(StraightVessel(r, 60.0)) for r in (12.0, 25.0, 50.0)]
    named = vessel_env({f"R{w.vessel.radius:g}": {"world": w, "weight": x} for w, x in zip(worlds, (2, 0.5, 1), strict=True)})
    listed = vessel_env(worlds, [2, 0.5, 1])
    assert [s.spec for s in named.scenes] == [s.spec for s in listed.scenes] == worlds
    assert np.array_equal(named.weights, listed.weights) and named.weights[0] == pytest.approx(2 / 3.5)
    with pytest.raises(ConfigError, match=r"env\.weights"):  # one place for a weight, not two
        vessel_env({"R12": {"world": worlds[0]}}, [1.0])
    with pytest.raises(ConfigError, match=r"env\.maps\.R12\.weight = -1"):
        mixture({"R12": {"world": worlds[0], "weight": -1}})
    with pytest.raises(ConfigError, match=r"env\.maps\.R12\.wieght"):
        mixture({"R12": {"world": worlds[0], "wieght": 1}})


def test_eval_lowlevel_composes(tmp_path: Path):
    cfg = compose_cfg("eval_lowlevel", tmp_path)
    shipped = pd.read_csv(ROOT / "results" / "lowlevel" / "metrics.csv")
    for name, path in cfg.policies.items():
        if Path(path).parent.name == "ablation":  # no weights: its committed rows are kept
            assert (Path(path) / "config.yaml").is_file() and (shipped.policy == name).any(), name
        else:
            assert (Path(path) / WEIGHTS).is_file(), name
    cases = instantiate(cfg.cases)
    # every shipped policy, the route oracle as the reference on the same episodes, and the
    # controllers built on a shipped policy
    assert {c["policy"] for c in cases} == {*cfg.policies, "route_oracle", *cfg.wrapped}
    assert instantiate(cfg.route_oracle).needs_voxels is False
    assert all(node.policy in cfg.policies for node in cfg.wrapped.values())
    assert all(isinstance(c["world"], WorldSpec) for c in cases)


# --- seeds -------------------------------------------------------------------------------------


def world_specs(node: Any, where: str = "") -> Iterator[tuple[str, dict]]:
    """``(dotted key, node)`` of every world spec in a resolved config (plain containers)."""
    if isinstance(node, dict):
        if node.get("_target_") in (WORLD_SPEC, NETWORK_WORLD):
            yield where, node
            return
        for key, value in node.items():
            yield from world_specs(value, f"{where}.{key}".lstrip("."))
    elif isinstance(node, list):
        for i, item in enumerate(node):
            yield from world_specs(item, f"{where}[{i}]")


def placement_seed(spec: dict) -> int | None:
    """The seed that places the spec's RBCs (WorldSpec's default 0 if unset); ``None`` for a
    map without RBCs, which every seed places the same."""
    return None if float(spec.get("rbc_fraction", 0.0)) == 0.0 else int(spec.get("seed", 0))


def out_of_band(seeds: list[tuple[str, int | None]], band: range) -> list[str]:
    """``"<key>: seed <s>"`` for each checked seed outside ``band``."""
    return [f"{where}: seed {s}" for where, s in seeds if s is not None and s not in band]


def test_authors_mixture_uses_training_seeds():
    bad = [s.name for s in AUTHORS_MIXTURE if s.rbc_fraction > 0 and s.seed not in TRAINING]
    assert not bad, bad


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_experiment_maps_keep_to_their_seed_bands(experiment: str, tmp_path: Path):
    cfg = compose_cfg("train", tmp_path, [f"experiment={experiment}"])
    specs = list(world_specs(OmegaConf.to_container(cfg, resolve=True)))
    training = [(w, placement_seed(s)) for w, s in specs if w.startswith("env.")]
    validation = [(w, placement_seed(s)) for w, s in specs if w.startswith("callbacks.eval.evaluator.worlds.")]
    assert len(training) + len(validation) == len(specs), "a world spec in neither role"
    # a generated network's tree seed shapes the map whatever its RBCs
    trees = [(w, s["network"]) for w, s in specs if s["_target_"] == NETWORK_WORLD and s["network"].get("file") is None]
    training += [(f"{w}.network", int(n.get("seed", 0))) for w, n in trees if w.startswith("env.")]
    assert validation, "no validation maps"
    bad = out_of_band(training, TRAINING) + out_of_band(validation, VALIDATION)
    assert not bad, f"experiment={experiment}: " + "; ".join(bad)


def test_eval_lowlevel_maps_are_test_maps(tmp_path: Path):
    cfg = compose_cfg("eval_lowlevel", tmp_path)
    seeds = [(f"map_seeds[{i}]", int(s)) for i, s in enumerate(cfg.map_seeds)]
    # map_seeds replace each case's own seed; one set on a spec must still be a test seed
    explicit = world_specs(OmegaConf.to_container(cfg, resolve=True))
    seeds += [(w, placement_seed(s)) for w, s in explicit if "seed" in s]
    assert len(seeds) >= len(cfg.map_seeds) > 0
    bad = out_of_band(seeds, TEST)
    assert not bad, "; ".join(bad)


def test_eval_validation_selects_on_validation_maps_only(tmp_path: Path):
    cfg = compose_cfg("eval_validation", tmp_path)
    assert cfg.out.endswith("results/lowlevel/validation.csv") and not cfg.wrapped
    seeds = [(f"map_seeds[{i}]", int(s)) for i, s in enumerate(cfg.map_seeds)]
    assert not out_of_band(seeds, VALIDATION) and len(seeds) >= 4
    cases = instantiate(cfg.cases)
    assert {c["policy"] for c in cases} <= set(cfg.policies)
    assert {c["world_name"] for c in cases} == {"R50_f10", "R25_f10", "R12_f10", "curved15_f10", "R50_f10_noiseless"}
    # the noise-free rows are named apart and run without Brownian noise, every other with it
    assert all(c.get("noise", True) == (c["world_name"] != "R50_f10_noiseless") for c in cases)


def figure_seeds(node: Any, where: str = "") -> Iterator[tuple[str, int]]:
    """Map seeds of a figure config: ``scene_seed`` and ``map_seeds`` anywhere, and ``seed``
    inside world specs (other ``seed`` keys seed robots and noise, not maps)."""
    if isinstance(node, dict):
        for key, value in node.items():
            at = f"{where}.{key}".lstrip(".")
            if key == "scene_seed":
                yield at, int(value)
            elif key == "map_seeds":
                yield from ((f"{at}[{i}]", int(s)) for i, s in enumerate(value))
            elif key == "seed" and node.get("_target_") == WORLD_SPEC:
                yield at, int(value)
            else:
                yield from figure_seeds(value, at)
    elif isinstance(node, list):
        for i, item in enumerate(node):
            yield from figure_seeds(item, f"{where}[{i}]")


FIGURES = sorted((CONF_DIR / "figure").glob("*.yaml"))


def seeds_of_figure(path: Path) -> list[tuple[str, int]]:
    """The map seeds of one figure config (its YAML as written)."""
    return list(figure_seeds(OmegaConf.to_container(OmegaConf.load(path))))


def test_figure_seed_scan_reads_the_map_seeds():
    for fig in ("fig3", "fig4"):  # fig2 is free space only
        assert seeds_of_figure(CONF_DIR / "figure" / f"{fig}.yaml"), fig


@pytest.mark.parametrize("figure", FIGURES, ids=lambda p: p.stem)
def test_figure_maps_are_test_maps(figure: Path):
    """Figure maps are test maps; a study that declares ``params.seed_band`` (the look-ahead
    and recovery choices, on validation maps) is held to that band, which must be validation."""
    declared = OmegaConf.load(figure).get("params", {}).get("seed_band")
    assert declared in (None, "validation"), f"{figure.stem}: seed_band {declared}"
    band = TEST if declared is None else VALIDATION
    bad = out_of_band(seeds_of_figure(figure), band)
    assert not bad, f"{figure.stem}: " + "; ".join(bad)


def test_seed_bands_are_apart_and_in_order():
    """Training, validation and figure maps never share a seed, in that order."""
    bands = [BANDS[name] for name in ("training", "validation", "figure")]
    assert all(a.stop <= b.start for a, b in itertools.pairwise(bands))
    assert all(len(b) > 0 for b in bands)
