"""The learning-curve figure a training run writes beside its ``learning_curve.csv``."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.ticker import FuncFormatter, MaxNLocator

from microbot_rl.plotting import plt, save_figure


def plot_learning_curve(csv_path: str | Path, png_path: str | Path) -> None:
    """Success fraction and steps-over-optimal per validation world against training steps, and
    the curriculum's target-distance cap in a panel of its own (no twin axes to collide)."""
    df = pd.read_csv(csv_path)
    names = sorted({c.split("/")[0] for c in df.columns if c.endswith("/success")})
    curriculum = "curriculum_fraction" in df
    ncol = 3 if curriculum else 2
    widths = [1, 1, 0.6][:ncol]
    fig, axes = plt.subplots(1, ncol, figsize=(5.0 * sum(widths) + 1.5, 3.9), layout="constrained", width_ratios=widths)
    ax1, ax2 = axes[0], axes[1]
    steps = df["timesteps"]
    for n in names:
        ax1.plot(steps, df[f"{n}/success"], marker="o", ms=3, label=n)
        ax2.plot(steps, df[f"{n}/mean_steps"] / df[f"{n}/mean_optimal_steps"], marker="o", ms=3, label=n)
    ax1.set(
        xlabel="training steps",
        ylabel="success fraction",
        ylim=(0, 1.02),
        title="A  success on the validation maps (noise on)",
    )
    ax2.set(
        xlabel="training steps",
        ylabel="steps to arrival / straight-line optimum",
        title="B  speed to the target (1 = straight line)",
    )
    ax2.axhline(1.0, color="k", lw=0.8, ls="--")
    ax2.set_ylim(bottom=0)
    if curriculum:
        ax3 = axes[2]
        ax3.plot(steps, df["curriculum_fraction"], color="0.3")
        ax3.set(xlabel="training steps", ylabel="target distance cap D / S_m", ylim=(0, 1.05), title="C  curriculum")
    for ax in axes:
        ax.title.set_fontsize(10)
        ax.xaxis.set_major_locator(MaxNLocator(4 if ax is axes[-1] and curriculum else 8))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 1000:g}k" if v else "0"))
    ax1.legend(loc="lower right", fontsize=8, title="validation world", title_fontsize=8)
    save_figure(fig, png_path)
