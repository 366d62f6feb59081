"""The shared path-case runner: seed bands, tables from any subset of cases, records that
describe the run that made them."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import open_dict

from microbot_rl.errors import ConfigError
from microbot_rl.experiments import fig3, runner
from microbot_rl.experiments.cases import parse_case, trajectories_frame
from microbot_rl.experiments.path_cases import prepare_axis_case, ratio_to_oracle
from microbot_rl.world.rbc_motion import STILL
from microbot_rl.world.robot import RobotParams
from microbot_rl.world.spec import SEED_BANDS, WorldSpec, check_map_seeds
from tests.helpers import ROOT, compose_cfg

TINY = ["++params.n_robots=2", "++params.path_steps=8", "++params.length=80", "++params.map_seeds=[3001]"]


def test_map_seeds_outside_their_band_fail_naming_the_key_and_the_band():
    assert check_map_seeds("cases.a.map_seeds", [3000, 6999]) == [3000, 6999]
    assert check_map_seeds("k", [2000], "validation") == [2000]
    with pytest.raises(ConfigError, match=r"cases\.a\.map_seeds = \[2000\].*\[3000, 6999\]"):
        check_map_seeds("cases.a.map_seeds", [3000, 2000])
    with pytest.raises(ConfigError, match=r"\[2000, 2999\]"):
        check_map_seeds("k", [SEED_BANDS["figure"][0]], "validation")
    with pytest.raises(ConfigError, match="one or more"):
        check_map_seeds("k", [])
    with pytest.raises(ConfigError, match=r"params\.seed_band = 'test'"):
        check_map_seeds("k", [3000], "test")


def test_ratio_to_oracle_divides_by_the_oracle_of_the_same_world_only():
    metrics = pd.DataFrame(
        {
            "case": ["a_oracle", "a", "curved", "curved_oracle", "free"],
            "controller": ["oracle", "learned", "direct", "oracle", "learned"],
            "R": [50.0, 50.0, np.nan, np.nan, np.nan],
            "R1": [np.nan, np.nan, 5.0, 5.0, np.nan],
            "speed": [0.8, 0.6, 0.1, 0.5, 1.0],
        }
    )
    ratio = ratio_to_oracle(metrics, ["R", "R1"], ["speed"]).set_index("case").speed_vs_oracle
    assert ratio["a"] == pytest.approx(0.6 / 0.8) and ratio["curved"] == pytest.approx(0.1 / 0.5)
    assert ratio[["a_oracle", "curved_oracle", "free"]].isna().all()  # no oracle for free space


# --- tables from any subset of cases (the cases are written as compute would, with
# trajectories whose answer is known: robot k moves along the path at SPEEDS[k] v_sp) ---

SPEEDS = (1.0, 0.9, 0.6)
STEPS = 60  # 120 a at v_sp: the 78-90 a paths are done at 1.0 and 0.9 v_sp, not at 0.6


def _write_case(out: Path, case: str, spec: fig3.Fig3Case, cfg, seeds: list[int]) -> None:
    """``cases/<case>.*`` as the compute stage writes them, without simulating."""
    physics = RobotParams(noise=True)
    spec = dataclasses.replace(spec, length=80.0)
    policy = {"path": "results/policies/vessels_robust", "hash": "0" * 16} if spec.controller == "learned" else None
    record = {
        "spec": dataclasses.asdict(spec),
        "physics": dataclasses.asdict(physics),
        "policy": policy,
        "worlds": [WorldSpec(spec.vessel(), spec.rbc_fraction, s).to_dict() for s in seeds],
        "n_robots": len(SPEEDS),
        "d_s": float(spec.d_s or cfg.params.d_s),
        "seed": 3000,
        "end_tolerance": 3.0,
        "rbc_motion": dataclasses.asdict(STILL),
    }
    samples = spec.waypoints(spec.vessel())
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    travelled = np.minimum(np.arange(STEPS + 1)[:, None] * np.array(SPEEDS) * physics.step_length, arc[-1])
    xyz = np.stack([np.interp(travelled, arc, samples[:, i]) for i in range(3)], axis=-1)  # (T + 1, N, 3)
    traj = pd.concat([trajectories_frame(xyz, physics, map_seed=seed) for seed in seeds], ignore_index=True)
    cases = out / "cases"
    cases.mkdir(parents=True, exist_ok=True)
    (cases / f"{case}.json").write_text(json.dumps(record))
    traj.to_csv(cases / f"{case}.traj.csv", index=False)
    (cases / f"{case}.done").write_text('["traj"]')


#: Columns of a row that no other case changes.
INDEPENDENT = ["kind", "controller", "recovery", "policy", "main", "rbc_motion", "R", "R1", "rbc_fraction", "n_robots", "d_s"]
INDEPENDENT += ["success_fraction", "speed_ratio", "mean_time"]


@pytest.mark.parametrize(
    "figure, names",
    [
        ("fig3_variants", ["R12_f10_recovery", "curved_R1_15_recovery", "R25_f10_finetune"]),
        ("fig3", ["free", "R25_f10_oracle", "R25_f10_direct"]),
    ],
)
def test_any_subset_of_cases_aggregates_to_the_rows_of_the_whole(tmp_path, figure, names):
    cfg = compose_cfg("reproduce", tmp_path, [f"figure={figure}"])
    with open_dict(cfg):
        cfg.main_metrics = str(ROOT / "results" / "fig3" / "metrics.csv") if figure == "fig3_variants" else None
    pool = tmp_path / "pool"
    for name in names:
        spec = parse_case(name, cfg.cases[name], fig3.Fig3Case)
        _write_case(pool, name, spec, cfg, [3001] if spec.rbc_fraction == 0 else [3001, 3002])
    tables = {}
    # every case alone (a straight vessel without the curved one, the oracle without the rows
    # it divides, no learned row to draw ...), the straight vessels together, and all of them
    subsets = [(n,) for n in names] + [tuple(names[::2])] + [tuple(names)]
    for subset in subsets:
        out = tmp_path / "-".join(subset)
        (out / "cases").mkdir(parents=True)
        for name in subset:
            for f in (pool / "cases").glob(f"{name}.*"):
                shutil.copy(f, out / "cases" / f.name)
        with open_dict(cfg):
            cfg.out_dir = str(out)
        tables[subset] = fig3.aggregate(cfg).set_index("case")
    whole = tables[tuple(names)]
    # two of three robots reach the end on every map, the fastest at v_sp
    assert np.allclose(whole.success_fraction, 2 / 3, atol=1e-4)
    for subset, table in tables.items():
        assert sorted(table.index) == sorted(subset)
        pd.testing.assert_frame_equal(table[INDEPENDENT], whole.loc[table.index, INDEPENDENT])
        for case in subset:  # a ratio to the oracle needs the oracle of the same vessel
            oracle = [c for c in subset if c.endswith("_oracle") and c.split("_")[0] == case.split("_")[0]]
            ratio = table.loc[case, "speed_ratio_vs_oracle"]
            if oracle and case not in oracle:
                assert ratio == pytest.approx(whole.loc[case, "speed_ratio_vs_oracle"])
            else:
                assert np.isnan(ratio)
        if figure == "fig3_variants":  # each row beside the figure's own row of its vessel
            assert table.main_case.notna().all()
            assert (table.main_case == whole.loc[table.index, "main_case"]).all()


# --- a record describes the run that made it ---


def test_moving_rbcs_are_recorded_however_they_were_switched_on(tmp_path):
    """``world/rbc_motion=brownian`` on the command line and ``rbc_motion: true`` in the case
    make the same run, and both record and tabulate moving RBCs."""
    runs = {
        "override": ["world/rbc_motion=brownian"],
        "case_key": ["++cases.R50_f10_direct.rbc_motion=true"],
    }
    out = {}
    for name, extra in runs.items():
        cfg = compose_cfg("reproduce", tmp_path, ["figure=fig3", "case=R50_f10_direct", *TINY, *extra])
        with open_dict(cfg):
            cfg.out_dir = str(tmp_path / name)
            cfg.paths.scene_dir = str(tmp_path / "scenes")
        spec = parse_case("R50_f10_direct", cfg.cases.R50_f10_direct, fig3.Fig3Case)
        _, inputs, record = prepare_axis_case("R50_f10_direct", spec, cfg)
        assert inputs.spec.rbc_motion and inputs.rbc_motion.enabled and record["spec"]["rbc_motion"], name
        for stage in ("compute", "aggregate") if name == "override" else ("compute",):
            with open_dict(cfg):
                cfg.stage = stage
            runner.run(cfg)
        out[name] = tmp_path / name
    records = [json.loads((d / "cases" / "R50_f10_direct.json").read_text()) for d in out.values()]
    for r in records:
        r.pop("provenance")
    assert records[0] == records[1] and records[0]["spec"]["rbc_motion"] and records[0]["rbc_motion"]["enabled"]
    trajectories = [(d / "cases" / "R50_f10_direct.traj.csv").read_bytes() for d in out.values()]
    assert trajectories[0] == trajectories[1]
    assert pd.read_csv(out["override"] / "metrics.csv").set_index("case").loc["R50_f10_direct", "rbc_motion"]
