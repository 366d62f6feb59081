"""``make bench-figures``: each target run once, timed, and a failure stops it with no table."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from microbot_rl.experiments import bench_figures


def makefile(tmp_path: Path) -> Path:
    (tmp_path / "Makefile").write_text(
        "quick:\n\ttouch quick.done\n"
        "busy:\n\tpython3 -c 'import time; t = time.process_time(); "
        "[0 for _ in iter(lambda: time.process_time() - t < 0.3, False)]'\n"
        "broken:\n\texit 3\n"
    )
    return tmp_path


def test_each_target_runs_and_its_wall_clock_and_cpu_time_are_recorded(tmp_path: Path):
    where = makefile(tmp_path)
    out = tmp_path / "figures.csv"
    bench_figures.main(["quick", "busy", "--out", str(out), "--directory", str(where)])
    assert (where / "quick.done").is_file()  # the target really ran
    table = pd.read_csv(out).set_index("target")
    assert list(table.index) == ["quick", "busy", "total"]
    assert table.loc["busy", "cpu_s"] >= 0.3 and table.loc["busy", "wall_s"] >= 0.3
    assert table.loc["total", "wall_s"] == pytest.approx(table.wall_s.iloc[:2].sum(), abs=0.11)
    assert table.loc["quick", "cores"] >= 1
    # a timing names its machine: the CPU model and the core count it ran on
    assert table.machine.nunique() == 1 and table.loc["quick", "machine"].endswith(f"{table.loc['quick', 'cores']} cores")


def test_a_failing_target_stops_the_benchmark_without_a_table(tmp_path: Path):
    where = makefile(tmp_path)
    out = tmp_path / "figures.csv"
    with pytest.raises(SystemExit) as e:
        bench_figures.main(["quick", "broken", "busy", "--out", str(out), "--directory", str(where)])
    assert e.value.code != 0
    assert not out.exists()


def test_the_default_targets_are_make_papers():
    text = (Path(bench_figures.__file__).parents[2] / "Makefile").read_text()
    paper = next(line for line in text.splitlines() if line.startswith("paper:"))
    deps = paper.split(":", 1)[1].split("##")[0].split()
    expanded = []
    for d in deps:  # `figures` is fig2 fig3 fig4
        expanded += ["fig2", "fig3", "fig4"] if d == "figures" else [d]
    assert tuple(expanded) == bench_figures.PAPER_TARGETS


def test_the_time_to_quality_figure_draws_each_policy_with_that_world(tmp_path: Path):
    import json

    from microbot_rl.experiments.bench_training import plot_time_to_quality

    for name, world in (("a", "R50_f10"), ("b", "R50_f10"), ("c", "free")):
        run = tmp_path / name
        run.mkdir()
        (run / "config.yaml").write_text("algo:\n  name: sac\n")
        (run / "summary.json").write_text(json.dumps({"wall_clock_s": 120.0, "training_wall_clock_s": 180.0}))
        pd.DataFrame(
            {
                "timesteps": [1, 2],
                "wall_s": [60.0, 120.0],
                f"{world}/success": [0.9, 0.97],
                f"{world}/mean_steps": [12.0, 11.0],
                f"{world}/mean_optimal_steps": [8.0, 8.0],
            }
        ).to_csv(run / "learning_curve.csv")
    out = tmp_path / "ttq.png"
    assert plot_time_to_quality(tmp_path, out) == ["a", "b"]  # c has no R50 curve
    assert out.stat().st_size > 10_000
