"""The free-space lattice runs Figs. S4 and S5 share: the 26 targets of Fig. 2C, repeated.

``repeats`` copies of the lattice run side by side in one rollout from the origin facing +x;
each robot draws its own Brownian noise, so the repeats are independent replicates and a
number is the mean over repeats with its 95 % t-interval (:mod:`microbot_rl.evaluation.stats`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from microbot_rl.control.controller import Controller
from microbot_rl.control.rollout import rollout
from microbot_rl.errors import check_int, check_range
from microbot_rl.evaluation.stats import summarise_over_maps
from microbot_rl.experiments.cases import LATTICE
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace
from microbot_rl.world.voxel_sensor import VoxelSensor


def check_params(p) -> tuple[int, int, float]:
    """``params.repeats`` (>= 2, for an interval), ``params.steps`` (>= 1) and
    ``params.arrival_threshold`` (a, > 0)."""
    return (
        check_int("params.repeats", p.repeats, 2),
        check_int("params.steps", p.steps, 1),
        check_range("params.arrival_threshold", p.arrival_threshold, 0.0, low_inclusive=False),
    )


def run_lattice(
    controller: Controller,
    physics: RobotParams,
    sensor: VoxelSensor,
    repeats: int,
    steps: int,
    seed: int,
    stop_within: float | None = None,
) -> tuple[np.ndarray, pd.DataFrame]:
    """Trajectories ``(T + 1, 26 repeats, 3)`` and a table a row per robot: ``robot``,
    ``repeat``, ``target_x/y/z``, ``straight_line_steps`` (distance over the step length).

    :param stop_within: if given, end the rollout (``T < steps``) once every robot has come
        within this inf-norm distance (a) of its target, the arrival rule of
        :func:`~microbot_rl.evaluation.metrics.first_arrival`
    """
    targets = np.tile(LATTICE, (repeats, 1))
    n = len(targets)
    reached = np.zeros(n, dtype=bool)

    def all_arrived(pos: np.ndarray) -> np.ndarray:
        reached[np.max(np.abs(pos - targets), axis=1) < stop_within] = True
        return reached

    traj = rollout(
        controller,
        Scene(FreeSpace()),
        np.zeros((n, 3)),
        np.tile([1.0, 0.0, 0.0], (n, 1)),
        physics,
        sensor,
        lambda pos: targets,
        steps,
        seed=seed,
        done=None if stop_within is None else all_arrived,
    )
    table = pd.DataFrame(
        {
            "robot": np.arange(n),
            "repeat": np.repeat(np.arange(repeats), len(LATTICE)),
            "target_x": targets[:, 0],
            "target_y": targets[:, 1],
            "target_z": targets[:, 2],
            "straight_line_steps": np.linalg.norm(targets, axis=1) / physics.step_length,
        }
    )
    return traj, table


def over_repeats(robots: pd.DataFrame, by: Sequence[str], metrics: dict[str, str]) -> pd.DataFrame:
    """Per group of ``by``: each metric ``name: column`` first per repeat (the mean over the
    repeat's robots; of a bool column, the fraction), then its mean over repeats with a 95 %
    interval (``<name>_ci_low/high``; a ``*_fraction`` clipped to [0, 1] and never narrower than
    the binomial interval of all the robots, :func:`~microbot_rl.evaluation.stats.success_ci`),
    and ``n_repeats``."""
    groups = robots.groupby([*by, "repeat"], sort=False)
    per_repeat = groups.agg(**{name: (col, "mean") for name, col in metrics.items()}).assign(n_robots=groups.size())
    fractions = {name: "n_robots" for name in metrics if name.endswith("_fraction")}
    table = summarise_over_maps(per_repeat.reset_index(), by, list(metrics), trials=fractions)
    return table.rename(columns={"n_maps": "n_repeats"})


def lattice_plot_data(traj: pd.DataFrame) -> pd.DataFrame:
    """The first repeat's 26 trajectories, every second step (the plot's input)."""
    first = traj[(traj.robot < len(LATTICE)) & (traj.step % 2 == 0)]
    return first[["case", "robot", "x", "y", "z"]]


def draw_lattice(ax, traj: pd.DataFrame, title: str) -> None:
    """Trajectories of one case in 3D, with the lattice targets."""
    for _, r in traj.groupby("robot"):
        ax.plot(r.x, r.y, r.z, lw=0.5)
    ax.scatter(*LATTICE.T, marker="^", s=8, color="k")
    ax.set(xlabel="x (a)", ylabel="y (a)", zlabel="z (a)")
    ax.set_box_aspect(None, zoom=0.85)  # room for the z label beside the next panel
    ax.set_title(title, fontsize=9)
