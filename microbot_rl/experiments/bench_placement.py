"""Placement timings: ``python -m microbot_rl.cli.bench_placement --out results/bench/placement.csv``
(``make bench-placement``).

One row per map: the vessel, the placement (``sequential`` or ``packed``), the seed, the
requested and achieved RBC fraction, the RBC count, and the time of one
:func:`~microbot_rl.world.maps.make_scene` call (placement and the scene's grids, the kernels
compiled by a warm-up first). The measure is CPU time (``cpu_s``, :func:`time.process_time` of
this process): run with ``NUMBA_NUM_THREADS=1`` (the ``make`` target sets it, the table records
it) it is the time on one core, and it stays fair on a loaded machine, where the wall clock
(``wall_s``, kept beside it with the 1-minute load average before the row) counts the other
processes' turns too. The issue's target is ``cpu_s <= 60`` for packed R50 H500 at 25 %.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pandas as pd

from microbot_rl.io import atomic_write_csv
from microbot_rl.provenance import git_commit, machine
from microbot_rl.world.maps import make_scene
from microbot_rl.world.network import bifurcating_tree
from microbot_rl.world.rbc_packing import pack_rbc_arrays
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel


def maps() -> tuple[tuple[str, WorldSpec], ...]:
    """``(label, spec)`` of each timed map: the paper's R50 H500 test map placed sequentially,
    then packed maps at hematocrit the sequential placement cannot reach (R12 on a figure seed,
    where sequential addition jams on half the seeds; a 3-generation tree of
    ``conf/world/network.yaml``, its query grid at that file's 1 a)."""
    return (
        ("R50_H500_f10.4", WorldSpec(StraightVessel(50.0, 500.0), 0.104, 1)),
        ("R50_H500_f25", WorldSpec(StraightVessel(50.0, 500.0), 0.25, 1, placement="packed")),
        ("R25_H500_f25", WorldSpec(StraightVessel(25.0, 500.0), 0.25, 1, placement="packed")),
        ("R12_H500_f10", WorldSpec(StraightVessel(12.0, 500.0), 0.10, 3000, placement="packed")),
        ("tree3_f20", WorldSpec(bifurcating_tree(generations=3), 0.20, 1, grid_fine=1.0, placement="packed")),
    )


def run(labels: list[str] | None = None) -> pd.DataFrame:
    pack_rbc_arrays(StraightVessel(12.0, 30.0), 0.05, 0)  # compile the kernels
    make_scene(WorldSpec(StraightVessel(12.0, 30.0), 0.05, 0))
    rows = []
    for label, spec in maps():
        if labels and label not in labels:
            continue
        load = os.getloadavg()[0]
        wall, cpu = time.perf_counter(), time.process_time()
        scene = make_scene(spec)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        rows.append(
            {
                "map": label,
                "placement": spec.placement,
                "seed": spec.seed,
                "rbc_fraction": spec.rbc_fraction,
                "achieved": round(scene.rbc_fraction(), 5),
                "n_rbcs": scene.n_rbc,
                "cpu_s": round(cpu, 1),
                "wall_s": round(wall, 1),
                "load_1min_before": round(load, 2),
            }
        )
        print(rows[-1], flush=True)
    threads = os.environ.get("NUMBA_NUM_THREADS", "default")
    return pd.DataFrame(rows).assign(numba_threads=threads, machine=machine(), git_commit=git_commit())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench/placement.csv"))
    ap.add_argument("--maps", nargs="*", help="labels of the maps to time (default: all)")
    args = ap.parse_args()
    df = run(args.maps)
    atomic_write_csv(df, args.out)
    print(df.to_string(index=False))
