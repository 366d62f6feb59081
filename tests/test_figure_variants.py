"""The variants of Figs. 3 and 4 (``make figure-variants``): the figure's own cases with one
thing changed, on its maps and settings, tabled beside its rows."""

import dataclasses
import json

import pandas as pd
import pytest
from omegaconf import OmegaConf

from microbot_rl.experiments.cases import parse_case
from microbot_rl.experiments.fig3 import Fig3Case
from microbot_rl.experiments.fig4 import Fig4Case
from tests.helpers import compose_cfg
from tests.test_experiments import TINY_FIGURES, run_cli


def cases(cfg, schema) -> dict:
    return {n: parse_case(n, OmegaConf.to_container(cfg.cases[n], resolve=True), schema) for n in cfg.cases}


@pytest.mark.parametrize("figure, schema", [("fig3", Fig3Case), ("fig4", Fig4Case)])
def test_each_variant_is_a_figure_case_with_one_thing_changed(figure, schema, tmp_path):
    main = compose_cfg("reproduce", tmp_path, [f"figure={figure}"])
    variants = compose_cfg("reproduce", tmp_path, [f"figure={figure}_variants"])
    assert variants.params == main.params and variants.out_dir.endswith(f"{figure}_variants")
    own = cases(main, schema).values()
    found = cases(variants, schema)
    assert found and not set(found) & set(main.cases)
    for name, spec in found.items():
        assert spec.recovery or spec.policy, name
        plain = dataclasses.replace(spec, recovery=False, policy=None)
        assert plain in own, f"{name} varies no case of {figure}"


def test_a_variants_table_puts_each_row_beside_the_figure_s_own(tmp_path, smoke_policy_dir):
    common = [f"policy_dir={smoke_policy_dir}", f"paths.scene_dir={tmp_path / 'scenes'}", *TINY_FIGURES]
    run_cli(
        "microbot_rl.cli.reproduce", "figure=fig4", "stage=all", "case=f5_learned", f"out_dir={tmp_path / 'fig4'}", *common
    )
    run_cli(
        "microbot_rl.cli.reproduce",
        "figure=fig4_variants",
        "stage=all",
        "case=f5_recovery",
        f"out_dir={tmp_path / 'fig4_variants'}",
        f"main_metrics={tmp_path / 'fig4' / 'metrics.csv'}",
        *common,
    )
    main = pd.read_csv(tmp_path / "fig4" / "metrics.csv").set_index("case")
    row = pd.read_csv(tmp_path / "fig4_variants" / "metrics.csv").set_index("case")
    row = row.loc["f5_recovery"]
    assert row.recovery and row.main_case == "f5_learned"
    for col in ("elevation_speed_ratio", "mean_deviation_a"):
        assert row[f"{col}_main"] == pytest.approx(main.loc["f5_learned", col], abs=1e-4)
    records = [
        json.loads((tmp_path / d / "cases" / f"{c}.json").read_text())
        for d, c in (("fig4", "f5_learned"), ("fig4_variants", "f5_recovery"))
    ]
    assert records[0]["worlds"] == records[1]["worlds"]  # the same maps
    assert (tmp_path / "fig4_variants" / "fig4_variants.png").is_file()
