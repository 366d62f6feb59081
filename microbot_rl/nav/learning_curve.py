"""The learning-curve figure a training run writes beside its ``learning_curve.csv``."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from microbot_rl.plotting import plt, save_figure


def plot_learning_curve(csv_path: str | Path, png_path: str | Path) -> None:
    """Success fraction and steps-over-optimal against training steps."""
    df = pd.read_csv(csv_path)
    names = sorted({c.split("/")[0] for c in df.columns if c.endswith("/success")})
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4), layout="constrained")
    for n in names:
        ax1.plot(df["timesteps"], df[f"{n}/success"], marker="o", label=n)
        ax2.plot(df["timesteps"], df[f"{n}/mean_steps"] / df[f"{n}/mean_optimal_steps"],
                 marker="o", label=n)  # fmt: skip
    ax1.set(xlabel="training steps", ylabel="success fraction (validation maps, noise on)",
            ylim=(0, 1.02), title="success")  # fmt: skip
    ax2.set(xlabel="training steps", ylabel="steps to arrival / straight-line optimum",
            title="speed to the target")  # fmt: skip
    ax2.axhline(1.0, color="k", lw=0.8, ls="--")
    if "curriculum_fraction" in df:
        axc = ax1.twinx()
        axc.plot(df["timesteps"], df["curriculum_fraction"], color="grey", ls=":")
        axc.set(ylabel="curriculum D / S_m (dotted)", ylim=(0, 1.05))
    ax1.legend(loc="lower right", fontsize=8)
    save_figure(fig, png_path)
