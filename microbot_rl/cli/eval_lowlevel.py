"""``microbot-eval`` (``make eval-lowlevel``): low-level policies on test maps.

Noise on, all episodes of a map stepped in lockstep through one batched policy call.

- With no ``policy_dir``: every shipped policy on the test maps (seeds never used in training or
  validation) -> ``results/lowlevel/metrics.csv``
  (:func:`microbot_rl.evaluation.lowlevel.lowlevel_table`), with the route oracle's rows
  (``route_oracle``: it knows the map) on the same episodes as the reference, and the rows of
  controllers built on a shipped policy (``wrapped``: e.g. the critic-guided action choice).
  The ablation runs ship without weights (``results/ablation/<name>/``): their rows, and those
  of controllers wrapping them, are kept from the committed table (``out``), each kept policy
  named on stdout with how to train it; a policy with neither weights nor a committed row stops
  the command before anything runs (:func:`microbot_rl.evaluation.lowlevel.committed_rows`).
  Train one (``microbot-train experiment=ablation/<name> ship=true``) and its rows are
  recomputed.
- Your own map: ``microbot-eval policy_dir=<policy dir> world=straight world.vessel.radius=25
  world.rbc_fraction=0.1 world.seed=4100`` (any ``conf/world/`` group and its keys; several
  maps with ``world_seeds=[...]``) or ``map=<file.npz>`` (a map saved by
  ``microbot-make-scene``) -> ``out`` (default: ``lowlevel.csv`` in the run directory; never
  ``results/lowlevel/metrics.csv``) (:func:`microbot_rl.evaluation.lowlevel.own_map_table`).
"""

from __future__ import annotations

from pathlib import Path

import hydra
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.cli._checkout import exit_unless_checkout_files
from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.lowlevel import (
    SHIPPED_TABLE,
    committed_rows,
    in_case_order,
    lowlevel_table,
    own_map_out,
    own_map_table,
)
from microbot_rl.io import atomic_write_csv
from microbot_rl.locations import CONFIG_DIR
from microbot_rl.nav.devices import check_device
from microbot_rl.nav.policy import has_weights, load_policy, missing_weights


@hydra.main(config_path=str(CONFIG_DIR), config_name="eval_lowlevel", version_base="1.3")
def main(cfg: DictConfig) -> None:
    device = check_device("device", cfg.device)
    runs = (int(cfg.n_episodes), int(cfg.max_steps), float(cfg.arrival_threshold), int(cfg.seed))
    world = cfg.get("world")
    if cfg.policy_dir is None and world is None and cfg.map is None:
        exit_unless_checkout_files(cfg, ["policies"])
        out = Path(cfg.out or Path(cfg.paths.root) / SHIPPED_TABLE)
        absent = {name: missing_weights(path) for name, path in cfg.policies.items() if not has_weights(path)}
        policies = {name: load_policy(path, device) for name, path in cfg.policies.items() if name not in absent}
        policies["route_oracle"] = instantiate(cfg.route_oracle)
        for name, node in (cfg.get("wrapped") or {}).items():
            if node.policy not in cfg.policies:
                raise ConfigError(f"wrapped.{name}.policy", node.policy, f"one of {sorted(cfg.policies)}")
            if node.policy in absent:
                absent[name] = f"it wraps {node.policy}, and {absent[node.policy]}"
                continue
            # _partial_: a LoadedPolicy passed to instantiate itself would become a config node
            policies[name] = instantiate(node, _partial_=True)(policy=policies[node.policy])
        cases = instantiate(cfg.cases)
        kept = {name: why for name, why in absent.items() if any(c["policy"] == name for c in cases)}
        old_rows = committed_rows(out, kept, cases)  # before anything runs: refuses a row it cannot keep
        run_now = [c for c in cases if c["policy"] not in kept]
        new_rows = pd.DataFrame()
        if run_now:
            new_rows = lowlevel_table(policies, run_now, list(cfg.map_seeds), *runs, cfg.paths.scene_dir, n_jobs=cfg.n_jobs)
        table = in_case_order([new_rows, old_rows], cases)
    else:
        if cfg.policy_dir is None:
            raise ConfigError("policy_dir", None, "a policy directory for your own map")
        exit_unless_checkout_files(cfg, ["policy_dir"])
        out = own_map_out(cfg.out or Path(cfg.paths.output_dir) / "lowlevel.csv", cfg.paths.root)
        table = own_map_table(
            load_policy(cfg.policy_dir, device),
            Path(cfg.policy_dir).name,
            None if world is None else instantiate(world),
            cfg.map,
            cfg.world_seeds,
            list(cfg.distance),
            *runs,
            cfg.paths.scene_dir,
        )
    atomic_write_csv(table.round(4), out)
    print(table.to_string(index=False))
    print(f"table: {out}")


if __name__ == "__main__":
    main()
