"""Training-speed benchmark: ``microbot-bench-training`` (``make bench-training``).

Writes ``results/bench/training.csv``: DDPG+HER gradient steps per second on the free-space
task (the default CPU network, 11^3 sensor) against batch size, torch threads and the glibc
allocator setting, each configuration in a fresh process; and env steps per second. Rows
with ``side_by_side`` run two such processes at once: with numba's default thread pool (one
worker per core), with one numba thread, and pinned to a core each.

Writes ``results/bench/time_to_quality.csv`` (and the figure ``time_to_quality.png``) from the
learning curves of the shipped policies and of the ablation runs (``results/policies/`` and
``results/ablation/``, whose runs keep their curves without their weights; validation maps),
in the order of their names: for each policy, the wall clock (its warm-start ancestors' included) at
which R50 10 % success first reaches 0.95 at <= 1.3x the optimal steps, the same without the
step bound, and the env steps and gradient updates per second the run achieved.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import pandas as pd

from microbot_rl.evaluation.training_speed import step_ratio, time_to_quality
from microbot_rl.io import atomic_write_csv
from microbot_rl.locations import CONFIG_DIR
from microbot_rl.provenance import machine

GLIBC = "glibc.malloc.mmap_threshold=4294967296:glibc.malloc.trim_threshold=4294967296"


def measure(batch_size: int, threads: int, steps: int, core: int | None = None) -> dict:
    import gymnasium as gym
    import torch
    from hydra import compose, initialize_config_dir
    from stable_baselines3.common.env_util import make_vec_env

    import microbot_rl  # noqa: F401  (registers the envs)
    from microbot_rl.nav.agent import build_model

    if core is not None:  # every thread of this process on one core
        for task in os.listdir("/proc/self/task"):
            os.sched_setaffinity(int(task), {core})
    torch.set_num_threads(threads)
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose("train", overrides=[f"algo.batch_size={batch_size}", "algo.learning_starts=1000"])
    env = make_vec_env(lambda: gym.make("microbot_rl/FreeSpaceNav-v0"), n_envs=1, seed=0)
    model = build_model(cfg, env)
    model.learn(1100)  # fills the buffer past learning_starts
    model.train(gradient_steps=20, batch_size=batch_size)  # warm-up
    t0 = time.perf_counter()
    model.train(gradient_steps=steps, batch_size=batch_size)
    grad = steps / (time.perf_counter() - t0)
    e = gym.make("microbot_rl/FreeSpaceNav-v0")
    e.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(2000):
        *_, trunc, _ = e.step(e.action_space.sample())
        if trunc:
            e.reset()
    return {"gradient_steps_per_s": round(grad, 1), "env_steps_per_s": round(2000 / (time.perf_counter() - t0), 1)}


#: Where the runs of the time-to-quality table keep their learning curves.
RUNS = (Path("results/policies"), Path("results/ablation"))


def shipped_curves(policies: Path | Sequence[Path], world: str) -> Iterator[tuple]:
    """``(run dir, summary, learning curve, algo config, ancestors' training s)`` of each run
    under ``policies`` (one directory or several) whose learning curve scores ``world``, in
    the order of the runs' names."""
    from omegaconf import OmegaConf

    roots = [policies] if isinstance(policies, Path) else list(policies)
    for summary_file in sorted((f for root in roots for f in root.glob("*/summary.json")), key=lambda f: f.parent.name):
        run = summary_file.parent
        curve = pd.read_csv(run / "learning_curve.csv")
        if f"{world}/success" not in curve:
            continue
        summary = json.loads(summary_file.read_text())
        ancestors = float(summary.get("training_wall_clock_s") or summary["wall_clock_s"])
        ancestors -= float(summary["wall_clock_s"])
        yield run, summary, curve, OmegaConf.load(run / "config.yaml").algo, ancestors


def quality_table(policies: Path | Sequence[Path], world: str = "R50_f10", max_ratio: float = 1.3) -> pd.DataFrame:
    """One row per shipped policy under ``policies`` whose learning curve scores ``world``."""
    rows = []
    for run, summary, curve, algo, ancestors in shipped_curves(policies, world):
        strict = time_to_quality(curve, world, 0.95, max_ratio, wall_offset=ancestors)
        loose = time_to_quality(curve, world, 0.95, wall_offset=ancestors)
        parent = summary.get("parent") or {}
        while parent.get("kind") == "resume":  # the warm start a resumed run descends from
            parent = parent.get("parent") or {}
        rows.append(
            {
                "policy": run.name,
                "algo": summary.get("algo", algo.get("name", "ddpg")),
                "warm_start_from": Path(parent["path"]).parent.name if parent.get("path") else "",
                "timesteps": int(summary["total_timesteps"]),
                "training_wall_clock_min": round((ancestors + summary["wall_clock_s"]) / 60, 1),
                "env_steps_per_s": summary["steps_per_s"],
                "updates_per_s": round(summary["steps_per_s"] * algo["gradient_steps"] / algo["train_freq"], 1),
                f"min_to_success0.95_ratio{max_ratio}": round(strict["wall_s"] / 60, 1),
                "min_to_success0.95": round(loose["wall_s"] / 60, 1),
                "best_ratio_at_success0.95": round(loose["best_ratio_at_success"], 2),
                "final_success": float(curve[f"{world}/success"].iloc[-1]),
                "final_ratio": round(float(step_ratio(curve, world).iloc[-1]), 2),
            }
        )
    return pd.DataFrame(rows)


def plot_time_to_quality(
    policies: Path | Sequence[Path], out: Path, world: str = "R50_f10", max_ratio: float = 1.3
) -> list[str]:
    """The time-to-quality figure: each shipped policy's validation success and step ratio on
    ``world`` against its training wall clock (warm-start ancestors included, so a chain link
    starts where its parent's clock stopped), with the bars (success 0.95, ``max_ratio``).
    Returns the policies drawn."""
    from microbot_rl.plotting import plt, save_figure

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    drawn = []
    colours = plt.get_cmap("tab20").colors  # more runs than the default cycle's 10 colours
    markers = {"ddpg": ".", "td3": "^", "sac": "s"}
    for k, (run, _, curve, algo, ancestors) in enumerate(shipped_curves(policies, world)):
        minutes = (curve.wall_s + ancestors) / 60
        name = algo.get("name", "ddpg")
        style = {
            "marker": markers.get(name, "."),
            "ms": 4,
            "color": colours[k % len(colours)],
            "label": f"{run.name} ({name.upper()})",
        }
        a.plot(minutes, curve[f"{world}/success"], **style)
        b.plot(minutes, step_ratio(curve, world), **style)
        drawn.append(run.name)
    a.axhline(0.95, color="k", ls="--", lw=0.8, label="bar: 0.95")
    b.axhline(max_ratio, color="k", ls="--", lw=0.8, label=f"bar: {max_ratio}x")
    a.set(
        title=f"A  {world} success (validation maps, noise on)",
        xlabel="training wall clock, ancestors included (min)",
        ylabel="success fraction",
        ylim=(0.5, 1.01),
    )
    b.set(
        title="B  steps to arrival / straight-line optimum",
        ylabel="steps / optimal",
        xlabel="training wall clock, ancestors included (min)",
        ylim=(1.0, None),
    )
    a.legend(fontsize=7, loc="lower right")
    b.legend(fontsize=7, loc="upper right")
    save_figure(fig, out)
    plt.close(fig)
    return drawn


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench/training.csv"))
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--one", nargs=2, type=int, help=argparse.SUPPRESS)
    ap.add_argument("--core", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--policies", type=Path, nargs="+", default=list(RUNS), help="directories of run directories")
    ap.add_argument(
        "--quality-only",
        action="store_true",
        help="only the time-to-quality table (no gradient-step timing)",
    )
    args = ap.parse_args()
    if args.one:
        print(json.dumps(measure(args.one[0], args.one[1], args.steps, args.core)))
        return
    empty = [str(p) for p in args.policies if not any(Path(p).glob("*/summary.json"))]
    if empty:
        ap.error(
            f"--policies {' '.join(empty)}: no shipped policies (*/summary.json) there; they ship in a checkout of "
            "the repository: run from its root or pass --policies <checkout>/results/policies <checkout>/results/ablation"
        )
    quality = quality_table(args.policies)
    atomic_write_csv(quality, args.out.with_name("time_to_quality.csv"))
    plot_time_to_quality(args.policies, args.out.with_name("time_to_quality.png"))
    print(quality.to_string(index=False))
    if args.quality_only:
        return
    rows = []
    grid = [(b, 1, g) for b, g in itertools.product((64, 128, 256), (False, True))]
    grid += [(128, 2, False), (128, 2, True)]
    for batch, threads, glibc in grid:
        env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
        env["NUMBA_NUM_THREADS"] = "1"
        if glibc:
            env["GLIBC_TUNABLES"] = GLIBC
        out = (
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "microbot_rl.cli.bench_training",
                    "--steps",
                    str(args.steps),
                    "--one",
                    str(batch),
                    str(threads),
                ],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            .stdout.strip()
            .splitlines()[-1]
        )
        rows.append({"batch_size": batch, "torch_threads": threads, "glibc_tunables": glibc, **json.loads(out)})
        print(rows[-1])
    # Two runs side by side (the README's advice on 2 cores): with numba's default of one
    # worker thread per core in each, with one, and each run pinned to a core of its own.
    for numba_threads, pinned in ((2, False), (1, False), (2, True)):
        jobs = [
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "microbot_rl.cli.bench_training",
                    "--steps",
                    str(args.steps),
                    "--one",
                    "128",
                    "1",
                    *(["--core", str(k)] if pinned else []),
                ],
                env={**os.environ, "NUMBA_NUM_THREADS": str(numba_threads)},
                stdout=subprocess.PIPE,
                text=True,
            )
            for k in range(2)
        ]
        for k, job in enumerate(jobs):
            out = job.communicate()[0].strip().splitlines()[-1]
            rows.append(
                {
                    "batch_size": 128,
                    "torch_threads": 1,
                    "glibc_tunables": False,
                    "side_by_side": True,
                    "numba_threads": numba_threads,
                    "pinned_core": k if pinned else None,
                    **json.loads(out),
                }
            )
            print(rows[-1])
    table = pd.DataFrame(rows).assign(machine=machine())
    table["side_by_side"] = table["side_by_side"].astype("boolean").fillna(False)
    atomic_write_csv(table, args.out)
