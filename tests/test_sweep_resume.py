"""A figure sweep killed part-way reruns only the cases it had not finished (``reuse``)."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from tests.test_experiments import ROOT, TINY_FIGURES, run_cli

CASES = ["f0_direct", "f5_direct", "f10_direct"]


def sweep_args(out, scenes, sweep, *extra):
    return [
        "microbot_rl.cli.reproduce",
        "-m",
        "figure=fig4",
        "stage=compute",
        f"case={','.join(CASES)}",
        f"out_dir={out}",
        f"paths.scene_dir={scenes}",
        f"hydra.sweep.dir={sweep}",
        *TINY_FIGURES,
        *extra,
    ]


def aggregate(out):
    run_cli("microbot_rl.cli.reproduce", "figure=fig4", "stage=aggregate", f"out_dir={out}", *TINY_FIGURES)
    return (out / "metrics.csv").read_bytes()


@pytest.mark.slow
def test_a_killed_sweep_reruns_only_its_missing_cases(tmp_path):
    scenes = tmp_path / "scenes"
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    run_cli(*sweep_args(whole, scenes, tmp_path / "s0"))
    # The same sweep (Hydra's basic launcher: one case after another), killed with SIGKILL as
    # soon as its first case has finished.
    proc = subprocess.Popen(
        [sys.executable, "-m", *sweep_args(broken, scenes, tmp_path / "s1")],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    first = broken / "cases" / f"{CASES[0]}.done"
    deadline = time.monotonic() + 300
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = sorted(p.stem for p in (broken / "cases").glob("*.done"))
    assert CASES[0] in finished and len(finished) < len(CASES), finished
    stamps = {p.name: p.stat().st_mtime_ns for p in (broken / "cases").glob(f"{CASES[0]}.*")}
    rerun = run_cli(*sweep_args(broken, scenes, tmp_path / "s2"))
    reused = [c for c in CASES if f"case {c}: reused" in rerun.stdout]
    assert reused == finished  # only the finished cases were kept, every other one ran
    assert {p.name: p.stat().st_mtime_ns for p in (broken / "cases").glob(f"{CASES[0]}.*")} == stamps
    assert aggregate(broken) == aggregate(whole)


def test_a_case_is_reused_only_while_its_inputs_code_and_files_are_unchanged(tmp_path, monkeypatch):
    import pandas as pd

    from microbot_rl.experiments import cases

    runs = []

    def prepare(n_robots: int):
        def compute():
            runs.append(n_robots)
            return {"traj": pd.DataFrame({"x": list(range(n_robots))})}

        return lambda: ({"spec": {"n_robots": n_robots}, "provenance": {"date": time.time()}}, compute)

    assert cases.run_case(tmp_path, "c", prepare(2))
    assert cases.run_case(tmp_path, "c", prepare(2)) and runs == [2]  # same inputs, new provenance: kept
    assert cases.run_case(tmp_path, "c", prepare(3)) and runs == [2, 3]  # an input changed
    assert cases.run_case(tmp_path, "c", prepare(3), reuse=False) and runs == [2, 3, 3]
    (tmp_path / "cases" / "c.traj.csv").write_text("x\n0\n")  # no longer the file it wrote
    assert cases.run_case(tmp_path, "c", prepare(3)) and runs == [2, 3, 3, 3]
    monkeypatch.setattr(cases, "source_hash", lambda: "another code version")
    assert cases.run_case(tmp_path, "c", prepare(3)) and runs == [2, 3, 3, 3, 3]
    (tmp_path / "cases" / "c.failed").write_text("x")
    assert cases.run_case(tmp_path, "c", prepare(3)) and len(runs) == 6  # a failure marker: recomputed
    assert not (tmp_path / "cases" / "c.failed").exists()
    done = json.loads((tmp_path / "cases" / "c.done").read_text())
    assert done["tables"] == ["traj"] and set(done["files"]) == {"c.json", "c.traj.csv"}


def test_a_case_record_names_paths_inside_the_repository_relative_to_its_root(tmp_path):
    """A figure's params may hold resolved paths (``${paths.root}/...``): its record, which
    sits beside committed results, names no machine path, and is still reused."""
    import pandas as pd

    from microbot_rl.experiments import cases

    inside, outside = str(ROOT / "results" / "policies"), "/elsewhere/data"
    record = {"params": {"policy_root": inside, "dirs": [inside, outside], "n": 2}, "provenance": {}}
    runs = []

    def prepare():
        return dict(record), lambda: runs.append(1) or {"traj": pd.DataFrame({"x": [0]})}

    assert cases.run_case(tmp_path, "c", prepare)
    saved = json.loads((tmp_path / "cases" / "c.json").read_text())["params"]
    assert saved == {"policy_root": "results/policies", "dirs": ["results/policies", outside], "n": 2}
    assert cases.run_case(tmp_path, "c", prepare) and runs == [1]  # the relative record is reused
