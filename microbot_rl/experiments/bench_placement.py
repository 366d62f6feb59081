"""Placement timings: ``python -m microbot_rl.cli.bench_placement --out results/bench/placement.csv``
(``make bench-placement``).

One row per map: the vessel, the placement (``sequential`` or ``packed``), the requested and
achieved RBC fraction, the RBC count, the packing's sweeps, and the wall-clock and CPU seconds
of one :func:`~microbot_rl.world.maps.make_scene` call (placement and the scene's grids, the
kernels compiled by a warm-up first). Run it with ``NUMBA_NUM_THREADS=1`` for one core; the
1-minute load average before each row says how busy the machine was.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import pandas as pd

from microbot_rl.io import atomic_write_csv
from microbot_rl.world.maps import make_scene
from microbot_rl.world.rbc_packing import pack_rbc_arrays
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import CurvedVessel, StraightVessel

#: ``(label, spec)`` of each timed map: the paper's R50 H500 test map, then packed maps at
#: hematocrit the sequential placement cannot reach.
MAPS = (
    ("R50_H500_f10.4", WorldSpec(StraightVessel(50.0, 500.0), 0.104, 1)),
    ("R50_H500_f25", WorldSpec(StraightVessel(50.0, 500.0), 0.25, 1, placement="packed")),
    ("R25_H500_f25", WorldSpec(StraightVessel(25.0, 500.0), 0.25, 1, placement="packed")),
    ("R12_H500_f10", WorldSpec(StraightVessel(12.0, 500.0), 0.10, 3000, placement="packed")),
    ("curved_A15_H500_f20", WorldSpec(CurvedVessel(amplitude=15.0), 0.20, 1, placement="packed")),
)


def run(labels: list[str] | None = None) -> pd.DataFrame:
    pack_rbc_arrays(StraightVessel(12.0, 30.0), 0.05, 0)  # compile the kernels
    make_scene(WorldSpec(StraightVessel(12.0, 30.0), 0.05, 0))
    rows = []
    for label, spec in MAPS:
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
                "wall_s": round(wall, 1),
                "cpu_s": round(cpu, 1),
                "load_1min_before": round(load, 2),
            }
        )
        print(rows[-1], flush=True)
    return pd.DataFrame(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/bench/placement.csv"))
    ap.add_argument("--maps", nargs="*", help="labels of MAPS to time (default: all)")
    args = ap.parse_args()
    df = run(args.maps)
    atomic_write_csv(df, args.out)
    threads = os.environ.get("NUMBA_NUM_THREADS", "default")
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, NUMBA_NUM_THREADS={threads}")
    print(df.to_string(index=False))
