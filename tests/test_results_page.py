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
