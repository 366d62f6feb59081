"""Fig. 5's measure for candidate policies: the figure's own numbers over all states, the states
behind RBCs in rows of their own, and the committed rows of a policy without weights kept."""

from __future__ import annotations

import shutil

import pandas as pd
import pytest
from omegaconf import open_dict
from scipy import stats

from microbot_rl.errors import CheckpointError
from microbot_rl.experiments import fig5, fig5_candidates
from tests.helpers import ROOT, compose_cfg

POLICY = ROOT / "results" / "policies" / "vessels_robust"
SMALL = [
    "++params.n_states=200",
    "++params.n_orientations=2",
    "++params.n_bootstrap=100",
    "++params.grid.resolution=1.0",
    "++params.tsne.perplexity=5",
    "++params.tsne.max_iter=250",
]


def test_candidate_rows_are_fig5_s_over_all_states_and_their_own_behind_rbcs(tmp_path):
    cfg = compose_cfg("reproduce", tmp_path, ["figure=fig5", *SMALL])
    with open_dict(cfg):
        cfg.out_dir = str(tmp_path / "fig5")
    assert fig5.compute_case("toy", fig5.Fig5Case(kind="toy"), cfg)
    own = fig5.aggregate(cfg)

    unshipped = tmp_path / "unshipped"  # an ablation run: its config, no weights
    unshipped.mkdir()
    shutil.copy(POLICY / "config.yaml", unshipped)
    cases = [
        "~cases",
        f"+cases.robust_toy={{kind:toy,policy:{POLICY}}}",
        f"+cases.unshipped_toy={{kind:toy,policy:{unshipped}}}",
    ]
    cand = compose_cfg("reproduce", tmp_path, ["figure=fig5_candidates", *SMALL[:4], *cases])
    out = tmp_path / "fig5_candidates"
    with open_dict(cand):
        cand.out_dir = str(out)
    assert cand.params.tsne is None
    for name in cand.cases:
        spec = fig5.Fig5Case(**cand.cases[name])
        assert fig5_candidates.compute_case(name, spec, cand)
    assert not (out / "cases" / "unshipped_toy.json").exists()  # nothing to run it with
    with pytest.raises(CheckpointError, match="unshipped_toy"):
        fig5_candidates.aggregate(cand)  # neither weights nor a committed row

    committed = pd.DataFrame([{"case": "unshipped_toy", "policy": "unshipped", "kind": "toy", "states": "all"}])
    committed.to_csv(out / "metrics.csv", index=False)
    table = fig5_candidates.aggregate(cand)
    assert table.case.unique().tolist() == ["robust_toy", "unshipped_toy"]
    kept = table[table.case == "unshipped_toy"]
    assert len(kept) == 1 and kept.policy.iloc[0] == "unshipped"

    robust = table[table.case == "robust_toy"]
    assert set(robust.policy) == {"vessels_robust"} and len(robust) == 8
    key = ["orientation", "estimate"]
    numbers = ["n_states", "spearman", "spearman_ci_low", "spearman_ci_high", "pearson", "pearson_ci_low", "pearson_ci_high"]
    over_all = robust[robust.states == "all"].set_index(key)[numbers]
    pd.testing.assert_frame_equal(over_all, own.set_index(key)[numbers], check_dtype=False)
    # behind RBCs: the states whose detour exceeds detour_min, correlated on their own
    states = pd.read_csv(out / "cases" / "robust_toy.states.csv")
    behind = states[states.detour > cand.params.detour_min]
    assert 10 <= len(behind) < len(states)
    row = robust[(robust.states == "behind_rbcs") & (robust.orientation == "sampled") & (robust.estimate == "shortest_path")]
    assert row.n_states.iloc[0] == len(behind)
    assert row.spearman.iloc[0] == pytest.approx(stats.spearmanr(behind.V, behind.V_est).statistic, abs=1e-4)
    fig5_candidates.plot(cand)
    assert (out / "fig5_candidates.png").is_file()
