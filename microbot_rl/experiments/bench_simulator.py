"""Simulator throughput: ``microbot-bench --out results/bench/simulator.csv`` (``make bench``).

Rows ``component,world,batch,sensor_voxels,per_second``: robot control-steps per second for
physics alone and physics + sensing (noise off, as in training; robots at random poses) in two
worlds: ``R50_H100_f10``, the R50 H100 map at 10 % RBCs (the authors' densest R50 training map,
uniform flow), and ``tree3_f10_poiseuille``, a 3-generation bifurcating tree at 10 % RBCs with
its Hagen-Poiseuille flow (inlet mean speed ``v_sp / 2``); and RBC maps placed per second
(R50 H500 at 10.4 %, the paper's test map, ~720 RBCs). Best of three timed repeats after a
warm-up that compiles the kernels. ``rbc_flow_step``: control steps per CPU second
(``time.process_time``; run it with ``NUMBA_NUM_THREADS=1``) of RBCs carried by the flow
(``world.rbc_motion.mode = flow``, inlet mean speed ``v_sp / 2``), the scene's grids updated
incrementally, in R50 H500 at 10.4 % and the 3-generation tree at 10 %, after a warm-up of five
steps (the first converts the placed map's grid).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import pandas as pd

from microbot_rl.io import atomic_write_csv
from microbot_rl.provenance import machine
from microbot_rl.world.flow import FlowParams, VelocityField
from microbot_rl.world.network import bifurcating_tree
from microbot_rl.world.rbc_motion import RBCMotionParams
from microbot_rl.world.rbc_placement import place_rbcs
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.scene import Scene
from microbot_rl.world.simulator import Simulator
from microbot_rl.world.vessel import StraightVessel
from microbot_rl.world.voxel_sensor import VoxelSensor


def _best_rate(fn, work: float, seconds: float) -> float:
    fn()
    best = 0.0
    for _ in range(3):
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            fn()
            n += 1
        best = max(best, n * work / (time.perf_counter() - t0))
    return best


def _stepper(sim: Simulator, actions: np.ndarray, sensor: VoxelSensor | None = None):
    out = None if sensor is None else sensor.sense(sim.scene.arrays, sim.pos, sim.ori)

    def step() -> None:
        sim.step(actions)
        if sensor is not None:
            sensor.sense(sim.scene.arrays, sim.pos, sim.ori, out=out)

    return step


def _flow_steps_per_cpu_second(scene: Scene, flow: VelocityField, seconds: float) -> float:
    """Control steps of RBCs carried by ``flow`` per CPU second (best of three repeats)."""
    t_c = RobotParams().t_c
    moving, motion = RBCMotionParams(enabled=True, mode="flow").start(scene, t_c, flow)
    rng = np.random.default_rng(0)
    robot = moving.vessel.sample_inside(rng, 1, 5.0)
    for _ in range(5):
        motion.sweep(rng, robot)
    best = 0.0
    for _ in range(3):
        n, t0 = 0, time.process_time()
        while n < 3 or time.process_time() - t0 < seconds:
            motion.sweep(rng, robot)
            n += 1
        best = max(best, n / (time.process_time() - t0))
    return best


def _worlds() -> list[tuple[str, Scene, VelocityField | None]]:
    tube = place_rbcs(StraightVessel(50.0, 100.0), 0.10, seed=0)
    tree = place_rbcs(bifurcating_tree(generations=3), 0.10, seed=0)
    flow = FlowParams(kind="poiseuille", mean_speed=0.5).field(tree.vessel, (0.0, 0.0, 0.0), RobotParams().v_sp)
    return [("R50_H100_f10", tube, None), ("tree3_f10_poiseuille", tree, flow)]


def run(seconds: float = 1.0) -> pd.DataFrame:
    rows = []
    worlds = _worlds()
    for world, scene, flow in worlds:
        rng = np.random.default_rng(0)
        for batch in (1, 64):
            starts = scene.vessel.sample_inside(rng, 20 * batch, 2.0)
            starts = starts[~scene.blocked(starts)][:batch]
            sim = Simulator(scene, RobotParams(noise=False), n_robots=batch, seed=0, flow=flow)
            sim.reset(starts, rng.normal(size=(batch, 3)))
            actions = rng.uniform(-1, 1, (batch, 2))
            rows.append(("physics", world, batch, 0, _best_rate(_stepper(sim, actions), batch, seconds)))
            for size, width in ((11, 2.5), (30, 1.0)):
                fn = _stepper(sim, actions, VoxelSensor(size, width))
                rows.append(("physics+sensor", world, batch, size**3, _best_rate(fn, batch, seconds)))
    big = StraightVessel(50.0, 500.0)
    place_rate = _best_rate(lambda: place_rbcs(big, 0.104, seed=1), 1, seconds)
    rows.append(("rbc_placement_R50_H500_f10.4", "R50_H500_f10.4", 1, 0, place_rate))
    v_sp = RobotParams().v_sp
    poiseuille = FlowParams(kind="poiseuille", mean_speed=0.5)
    tube = place_rbcs(big, 0.104, seed=1)
    tree = next(scene for world, scene, _ in worlds if world.startswith("tree3"))
    for world, scene in (("R50_H500_f10.4_poiseuille", tube), ("tree3_f10_poiseuille", tree)):
        field = poiseuille.field(scene.vessel, (0.0, 0.0, 0.0), v_sp)
        rows.append(("rbc_flow_step", world, 1, 0, _flow_steps_per_cpu_second(scene, field, seconds)))
    return pd.DataFrame(rows, columns=["component", "world", "batch", "sensor_voxels", "per_second"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench/simulator.csv"))
    ap.add_argument("--seconds", type=float, default=1.0, help="length of one timed repeat")
    args = ap.parse_args()
    df = run(args.seconds)
    df["per_second"] = df["per_second"].round(1)
    df["machine"] = machine()
    atomic_write_csv(df, args.out)
    print(
        f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}"
    )
    print(df.to_string(index=False))
