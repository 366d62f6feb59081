"""Figure-runtime benchmark: ``microbot-bench-figures`` (``make bench-figures``).

Runs each figure's make target (``make fig2``, ``make fig3`` ...: compute, aggregate and plot,
as a user runs them) one after the other from the repository root, and writes
``results/bench/figures.csv``: per target its wall clock, the CPU time of everything it ran,
the cores and the load before it started, and the commit. The figures it rewrites are the
figures themselves, so this is also how the committed ones are made when their runtime is
quoted. A target that fails stops the benchmark with its exit status (no row for it).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from microbot_rl.io import atomic_write_csv
from microbot_rl.provenance import REPO_ROOT, git_commit, machine

#: ``make paper``'s targets, in its order.
PAPER_TARGETS = ("fig2", "fig3", "fig4", "figure-variants", "fig5", "figS4", "figS5", "figS6", "movies")


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def time_target(target: str, make: str = "make", cwd: Path = REPO_ROOT) -> dict:
    """Run ``make <target>`` and measure it.

    :raises subprocess.CalledProcessError: if the target fails
    """
    load = os.getloadavg()[0]
    cpu0, t0 = _children_cpu_s(), time.perf_counter()
    subprocess.run([make, "--no-print-directory", target], cwd=cwd, check=True)
    wall = time.perf_counter() - t0
    cpu = _children_cpu_s() - cpu0
    return {
        "target": target,
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "cpu_per_wall": round(cpu / max(wall, 1e-9), 2),
        "cores": os.cpu_count(),
        "load_1min_before": round(load, 2),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", default=list(PAPER_TARGETS))
    ap.add_argument("--out", type=Path, default=Path("results/bench/figures.csv"))
    ap.add_argument("--make", default="make", help="the make program")
    ap.add_argument("--directory", type=Path, default=REPO_ROOT, help="where the Makefile is")
    args = ap.parse_args(argv)
    if not (args.directory / "Makefile").is_file():
        ap.error(
            f"--directory {args.directory}: no Makefile there; the figure targets are a checkout's "
            "(make fig2 ...): pass --directory <checkout>"
        )
    commit = git_commit()  # before the targets rewrite the committed figures
    rows = []
    for target in args.targets:
        try:
            rows.append(time_target(target, args.make, args.directory))
        except subprocess.CalledProcessError as e:
            print(f"make {target} failed (exit {e.returncode}); no row written for it", file=sys.stderr)
            raise SystemExit(e.returncode) from None
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows).assign(machine=machine(), git_commit=commit, date=time.strftime("%Y-%m-%d"))
    total = {"target": "total", "wall_s": round(table.wall_s.sum(), 1), "cpu_s": round(table.cpu_s.sum(), 1)}
    total["cpu_per_wall"] = round(total["cpu_s"] / max(total["wall_s"], 1e-9), 2)
    # The total's load is the load before the first target: before the whole run.
    table = pd.concat([table, pd.DataFrame([{**table.iloc[0].to_dict(), **total}])], ignore_index=True)
    atomic_write_csv(table, args.out)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
