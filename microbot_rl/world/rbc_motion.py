"""Monte Carlo motion of placed red blood cells, never overlapping each other, walls or robots."""

from __future__ import annotations

import numpy as np

from microbot_rl.errors import check_int, check_range
from microbot_rl.world.rbc import cells_contain
from microbot_rl.world.rbc_placement import OccupancyGrid
from microbot_rl.world.scene import Scene


class RBCMotion:
    """Monte Carlo moves of the cells of a scene (the authors' optional moving RBCs).

    Each move displaces one cell by a Gaussian step and tilts its axis; it is accepted only if
    the cell still overlaps no other cell, stays in the lumen and keeps every robot centre out
    of its padded shape.

    :param scene: the scene to move (modified in place; its grid is rebuilt after each sweep)
    :param step: standard deviation of a trial displacement per axis (a)
    :param tilt: standard deviation of a trial axis tilt (rad)
    :param moves_per_step: trial moves per control step
    """

    def __init__(
        self,
        scene: Scene,
        step: float = 0.2,
        tilt: float = 0.05,
        moves_per_step: int = 16,
        voxel: float = 0.4,
    ) -> None:
        self.scene = scene
        self.step = check_range("RBCMotion: step", step, 0.0, argument=True)
        self.tilt = check_range("RBCMotion: tilt", tilt, 0.0, argument=True)
        self.moves_per_step = check_int(
            "RBCMotion: moves_per_step", moves_per_step, 0, argument=True
        )
        self.grid = OccupancyGrid(scene.vessel, voxel)
        for c, a, s in zip(scene.centres, scene.axes, scene.scales, strict=True):
            self.grid.mark(c, a, s)

    def sweep(self, rng: np.random.Generator, robot_positions: np.ndarray) -> int:
        """Try ``moves_per_step`` moves; returns how many were accepted."""
        sc = self.scene
        if sc.n_rbc == 0 or self.moves_per_step == 0:
            return 0
        robots = np.asarray(robot_positions, float).reshape(-1, 3)
        moved: list[int] = []
        old: list[np.ndarray] = []
        for j in rng.integers(0, sc.n_rbc, self.moves_per_step):
            c0, a0, s = sc.centres[j].copy(), sc.axes[j].copy(), sc.scales[j]
            c1 = c0 + rng.normal(0.0, self.step, 3)
            a1 = a0 + rng.normal(0.0, self.tilt, 3)
            a1 /= np.linalg.norm(a1)
            self.grid.clear(c0, a0, s)
            ok = self.grid.fits(c1, a1, s) and not cells_contain(c1, a1, s, robots).any()
            if ok:
                self.grid.mark(c1, a1, s)
                sc.centres[j], sc.axes[j] = c1, a1
                moved.append(int(j))
                old.append(c0)
            else:
                self.grid.mark(c0, a0, s)
        if moved:
            sc.cells_moved(np.array(moved), np.array(old))
        return len(moved)
