"""Evaluate the shipped low-level policies: ``python -m microbot_rl.eval_lowlevel``.

Noise on, maps with seeds never used in training, all episodes of a case stepped in lockstep
through one batched policy call. Writes ``results/lowlevel/metrics.csv``:
``policy,world,n_episodes,success_fraction,mean_steps,mean_optimal_steps``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import hydra
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig

from microbot_rl.io import atomic_write_csv
from microbot_rl.nav.evaluate import evaluate_lowlevel
from microbot_rl.nav.policy import load_policy


def run(cfg: DictConfig) -> pd.DataFrame:
    rows = []
    policies = {name: load_policy(path) for name, path in cfg.policies.items()}
    for case in cfg.cases:
        pol = policies[case.policy]
        r = evaluate_lowlevel(
            pol, instantiate(case.scene), pol.sensor,
            dataclasses.replace(pol.physics, noise=True), int(case.n_episodes),
            tuple(case.distance), int(cfg.max_steps), float(cfg.arrival_threshold),
            seed=int(cfg.seed),
        )  # fmt: skip
        rows.append({"policy": case.policy, "world": case.world, **dataclasses.asdict(r)})
        print(rows[-1])
    cols = ["policy", "world", "n_episodes", "success_fraction", "mean_steps",
            "mean_optimal_steps"]  # fmt: skip
    return pd.DataFrame(rows)[cols]


@hydra.main(config_path="../conf", config_name="eval_lowlevel", version_base="1.3")
def main(cfg: DictConfig) -> None:
    df = run(cfg)
    atomic_write_csv(df.round(4), Path(cfg.out))
    print(df.to_string(index=False))


if __name__ == "__main__":
    main()
