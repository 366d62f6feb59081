"""The results page and the README's summary are what the tables say, and nothing else."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

from microbot_rl.cli import results as results_cli
from microbot_rl.experiments.results_page import END, HEADLINES, START, measured, readme_summary, results_page, with_summary

ROOT = Path(__file__).resolve().parents[1]


def test_the_committed_page_and_readme_block_equal_their_regeneration():
    page = (ROOT / "docs" / "results.md").read_text()
    assert page == results_page(ROOT / "results"), "docs/results.md is stale: run `make results`"
    readme = (ROOT / "README.md").read_text()
    assert with_summary(readme, readme_summary(ROOT / "results")) == readme, "README's summary is stale: run `make results`"


def test_a_changed_table_changes_the_page_and_the_check_fails(tmp_path: Path):
    for name in ("results", "docs"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("policies", "movies", "*.png", "*.pdf"))
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    with pytest.raises(SystemExit) as ok:
        results_cli.main(["--root", str(tmp_path), "--check"])
    assert ok.value.code == 0
    table = pd.read_csv(tmp_path / "results/fig3/metrics.csv")
    row = table.case == "R50_f10"
    table.loc[row, ["success_fraction", "success_fraction_ci_low", "success_fraction_ci_high"]] = [0.4321, 0.1234, 0.5678]
    table.to_csv(tmp_path / "results/fig3/metrics.csv", index=False)
    with pytest.raises(SystemExit) as stale:
        results_cli.main(["--root", str(tmp_path), "--check"])
    assert stale.value.code == 1
    results_cli.main(["--root", str(tmp_path)])
    assert "| success, R50 10 % | ~all | 0.43 [0.12, 0.57] |" in (tmp_path / "docs/results.md").read_text()
    assert "| success, R50 10 % | ~all | 0.43 [0.12, 0.57] |" in (tmp_path / "README.md").read_text()


def test_every_headline_finds_one_row_and_the_readme_keeps_at_most_six():
    for h in HEADLINES:
        ours, over = measured(h, ROOT / "results")
        assert ours and over, h
    summary = readme_summary(ROOT / "results")
    assert summary.startswith(START) and summary.endswith(END)
    assert sum(line.startswith("| Fig.") for line in summary.splitlines()) <= 6
    with pytest.raises(ValueError, match="results:start"):
        with_summary("no markers here", summary)


def test_the_page_heads_the_low_level_rows_of_the_figure_policy():
    from omegaconf import OmegaConf

    from microbot_rl.experiments.results_page import FIGURE_POLICY

    policy_dir = OmegaConf.load(ROOT / "conf" / "reproduce.yaml")._get_node("policy_dir")._value()
    assert policy_dir.rsplit("/", 1)[-1] == FIGURE_POLICY


def _interval(row: pd.Series, metric: str, digits: int) -> str:
    return f"{row[metric]:.{digits}f} [{row[f'{metric}_ci_low']:.{digits}f}, {row[f'{metric}_ci_high']:.{digits}f}]"


def test_the_critic_sections_show_the_tables_numbers_and_the_target_follows_the_table(tmp_path: Path):
    page = results_page(ROOT / "results")
    held = pd.read_csv(ROOT / "results/held/metrics.csv").iloc[0]
    cells = [_interval(held, m, 2) for m in ("held_fraction", "V_held", "G_held", "optimism_held")]
    assert f"| {held.case} | `{held.policy}` | {' | '.join(cells)} |" in page
    fig5 = pd.read_csv(ROOT / "results/fig5_candidates/metrics.csv")
    shown = fig5[(fig5.orientation == "sampled") & (fig5.estimate == "shortest_path") & (fig5.kind == "vessel")]
    policy = shown.policy.iloc[-1]
    all_states, behind = (shown[(shown.policy == policy) & (shown.states == s)].iloc[0] for s in ("all", "behind_rbcs"))
    assert f"| `{policy}` | vessel | {_interval(all_states, 'spearman', 3)} | {_interval(behind, 'spearman', 3)} |" in page
    meets = shown[(shown.states == "behind_rbcs") & (shown.spearman >= 0.7)]
    assert ("no candidate meets it yet" in page) == meets.empty

    # One candidate lifted over the target behind RBCs is named; a missing table names its make target.
    shutil.copytree(
        ROOT / "results", tmp_path, dirs_exist_ok=True, ignore=shutil.ignore_patterns("policies", "movies", "*.png")
    )
    lifted = (fig5.policy == policy) & (fig5.kind == "vessel") & (fig5.states == "behind_rbcs")
    fig5.loc[lifted & (fig5.orientation == "sampled") & (fig5.estimate == "shortest_path"), "spearman"] = 0.95
    fig5.to_csv(tmp_path / "fig5_candidates/metrics.csv", index=False)
    (tmp_path / "held/metrics.csv").unlink()
    page = results_page(tmp_path)
    assert f"among the states behind RBCs: met by `{policy}` (vessel)." in page
    assert "once `make held` has written `results/held/metrics.csv`" in page
