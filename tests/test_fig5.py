"""Fig. 5: the learned value against the shortest-path estimate, on small settings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf, open_dict
from scipy import stats

from microbot_rl.errors import ConfigError
from microbot_rl.evaluation.value import (
    PathLengthField,
    detour_cost,
    discount_factor,
    estimated_value,
    state_values,
    value_correlations,
    value_of_steps,
)
from microbot_rl.experiments import fig5
from microbot_rl.experiments.runner import run
from microbot_rl.nav.env import MicrobotNavEnv
from microbot_rl.nav.policy import load_policy
from microbot_rl.world.scene import Scene
from microbot_rl.world.vessel import FreeSpace
from tests.helpers import ROOT, compose_cfg

POLICY = ROOT / "results" / "policies" / "vessels_robust"
#: One RBC of scale 2 at x = -8 facing the target at the origin along x: its padded disc
#: (radius 4 s + 1 = 9 a) stands between the target and every point on the -x axis behind it.
ONE_RBC = Scene(FreeSpace(40.0), [[-8.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], [2.0])
TINY = [
    "++params.n_states=40",
    "++params.n_orientations=2",
    "++params.n_bootstrap=100",
    "++params.grid.resolution=1.0",
    "++params.tsne.perplexity=5",
    "++params.tsne.max_iter=250",
    "++cases.R50_f10.map_seeds=[3000,3001]",
]


@pytest.fixture(scope="module")
def one_rbc_field() -> PathLengthField:
    return PathLengthField.build(ONE_RBC, np.zeros(3), 20.0, resolution=0.5)


@pytest.fixture(scope="module")
def policy():
    return load_policy(POLICY, device="cpu")


def test_v_est_is_one_at_the_target_and_falls_by_gamma_per_control_step():
    gamma, step = 0.99, 2.0
    lengths = np.array([0.0, 2.0, 4.0, 10.0, 30.0, np.inf])
    v = estimated_value(lengths, gamma, step)
    assert v[0] == 1.0 and v[-1] == 0.0
    assert np.all(np.diff(v) < 0)
    np.testing.assert_allclose(v[:5], gamma ** (lengths[:5] / step))
    # The reward -1 a step until arrival: arriving after n steps is worth -(1 - gamma^n)/(1 - g).
    n = np.arange(0, 50)
    returns = np.array([-sum(gamma**k for k in range(i)) for i in n])
    np.testing.assert_allclose(value_of_steps(gamma**n, gamma), returns, atol=1e-9)


def test_path_length_is_zero_at_the_target_and_never_shorter_than_the_straight_line(
    one_rbc_field,
):
    field = one_rbc_field
    assert field(np.zeros((1, 3)))[0] == 0.0
    rng = np.random.default_rng(0)
    pts = rng.uniform(-18, 18, (400, 3))
    pts = pts[~ONE_RBC.blocked(pts)]
    l_s = field(pts)
    assert np.all(np.isfinite(l_s))
    assert np.all(l_s >= np.linalg.norm(pts, axis=1) - 1e-9)
    # Where the straight line is free, the 26-connected grid path is at most 12.8 % longer
    # (the worst direction), plus the snapping to the voxel (<= sqrt(3)/2 * 0.5 a) counted on
    # the way there and in the voxel's own distance.
    free = pts[:, 0] > 0  # the RBC is on the -x side: these see the target
    snap = np.sqrt(3) / 2 * 0.5
    bound = 1.128 * (np.linalg.norm(pts[free], axis=1) + snap) + snap
    assert np.all(l_s[free] <= bound)


def test_path_behind_an_rbc_goes_around_it(one_rbc_field):
    behind, beside = np.array([[-13.0, 0.0, 0.0]]), np.array([[13.0, 0.0, 0.0]])
    l_behind, l_beside = one_rbc_field(behind)[0], one_rbc_field(beside)[0]
    assert l_beside == pytest.approx(13.0)  # along a grid axis, exact
    # It must pass the padded rim, 9 a off the axis: at least the straight segments from the
    # robot to the rim and from the rim to the target.
    rim = np.hypot(9.0, 13.0 - 8.0) + np.hypot(9.0, 8.0)
    assert l_behind > rim > 1.5 * 13.0
    without = PathLengthField.build(Scene(FreeSpace(40.0)), np.zeros(3), 20.0, 0.5)
    assert without(behind)[0] == pytest.approx(13.0)


def test_correlations_of_a_monotone_curve_and_of_noise():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, 300)
    y = np.exp(5 * x)  # monotone, far from linear
    c = value_correlations(y, x, n_resamples=200, seed=0)
    assert c["n_states"] == 300
    assert c["spearman"] == pytest.approx(1.0)
    assert c["pearson"] == pytest.approx(stats.pearsonr(y, x).statistic)
    assert c["pearson"] < 0.95
    noisy = x + rng.normal(0, 0.3, 300)
    c = value_correlations(noisy, x, n_resamples=500, seed=0)
    assert c["spearman"] == pytest.approx(stats.spearmanr(noisy, x).statistic)
    assert c["spearman_ci_low"] < c["spearman"] < c["spearman_ci_high"]
    assert c["pearson_ci_low"] < c["pearson"] < c["pearson_ci_high"]
    assert value_correlations(-y, x)["spearman"] == pytest.approx(-1.0)


@pytest.mark.parametrize("detour_weight, ratio", [(0.5, 1.0), (0.0, 0.0), (1.0, 2.0)])
def test_detour_cost_recovers_how_a_detour_is_charged(detour_weight, ratio):
    rng = np.random.default_rng(2)
    l_free = rng.uniform(0, 27, 500)
    detour = np.where(rng.random(500) < 0.3, rng.uniform(0, 12, 500), 0.0)
    v = 1.0 - 0.5 * l_free - detour_weight * detour + rng.normal(0, 0.05, 500)
    cost = detour_cost(v, l_free, detour, n_resamples=200)
    assert cost["slope_free"] == pytest.approx(-0.5, abs=0.01)
    assert cost["detour_ratio"] == pytest.approx(ratio, abs=0.02)
    assert cost["detour_ratio_ci_low"] < cost["detour_ratio"] < cost["detour_ratio_ci_high"]
    assert cost["n_detour"] == int(np.sum(detour > 0))


def test_state_value_is_the_critic_at_the_actor_s_action_on_the_env_s_observation(policy):
    """V and the hidden layer come from the observation the env itself builds."""
    env = MicrobotNavEnv([ONE_RBC], sensor=policy.sensor)
    obs, _ = env.reset(seed=5)
    sim = env._sim
    v, hidden = state_values(policy, ONE_RBC, sim.pos, sim.ori, env._target[0])
    model = policy.model
    batch = {k: x[None] for k, x in obs.items()}
    obs_t, _ = model.obs_to_tensor(batch)
    with torch.no_grad():
        q = model.critic.q1_forward(obs_t, model.actor(obs_t))[0, 0].item()
    assert v[0] == pytest.approx(q, rel=1e-5, abs=1e-5)
    assert hidden.shape == (1, model.critic.q_networks[0][-1].in_features)
    assert np.all(hidden >= 0)  # a ReLU's output
    assert discount_factor(POLICY) == 0.99


def test_toy_environment_rejects_overlapping_rbcs_and_misplaced_configurations():
    toy = OmegaConf.load(ROOT / "conf" / "figure" / "fig5.yaml").params.toy
    scene = fig5.toy_scene(toy)
    assert scene.n_rbc == len(toy.rbcs)
    overlapping = toy.copy()
    overlapping.rbcs[1].centre = list(toy.rbcs[0].centre)
    with pytest.raises(ConfigError, match=r"params\.toy\.rbcs\[1\]"):
        fig5.toy_scene(overlapping)
    inside = toy.copy()
    inside.configurations[2].position = list(toy.rbcs[0].centre)
    with pytest.raises(ConfigError, match=r"params\.toy\.configurations\[2\]\.position"):
        fig5._check_configurations(inside, scene, 27.0)


def test_a_sample_radius_beyond_the_network_s_reach_fails_before_any_work(tmp_path):
    cfg = compose_cfg("reproduce", tmp_path, ["figure=fig5", "++params.sample_radius=40"])
    with open_dict(cfg):
        cfg.out_dir = str(tmp_path / "fig5")
    spec = fig5.Fig5Case(kind="toy")
    assert not fig5.compute_case("toy", spec, cfg)
    reason = (tmp_path / "fig5" / "cases" / "toy.failed").read_text()
    assert "params.sample_radius = 40" in reason and "27.5" in reason
    assert not (tmp_path / "fig5" / "cases" / "toy.json").exists()


def test_fig5_runs_on_small_settings_and_redraws_from_its_plot_data(tmp_path, monkeypatch):
    out = tmp_path / "fig5"
    cfg = compose_cfg("reproduce", tmp_path, ["figure=fig5", "stage=all", *TINY])
    with open_dict(cfg):
        cfg.out_dir = str(out)
    run(cfg)
    metrics = pd.read_csv(out / "metrics.csv")
    assert {"n_states", "spearman", "pearson"} <= set(metrics.columns)
    toy = metrics[(metrics.case == "toy") & (metrics.orientation == "sampled") & (metrics.estimate == "shortest_path")].iloc[0]
    assert toy.n_states == 40 and toy.n_maps == 1
    vessel = metrics[metrics.case == "R50_f10"]
    assert set(vessel.n_maps) == {2} and set(vessel.n_states) == {80}
    assert metrics[["spearman", "pearson"]].abs().le(1).all().all()
    states = pd.read_csv(out / "plot_data" / "states.csv")
    assert len(states) == 40 and np.all(np.isfinite(states.l_s))
    assert np.all(states.l_s >= states.euclidean - 1e-3)
    assert np.all(states.V_best >= states.V - 1e-3)  # the best heading includes the sampled one
    # The correlation in the table is the one of the plotted states.
    assert toy.spearman == pytest.approx(stats.spearmanr(states.V, states.V_est).statistic, abs=1e-3)
    configs = pd.read_csv(out / "configurations.csv")
    assert list(configs.configuration) == [1, 2, 3, 4, 5]
    assert {"V", "V_est", "l_s"} <= set(configs.columns)
    by = configs.set_index("label")
    assert by.l_s["blocked by one RBC"] > 1.5 * by.euclidean["blocked by one RBC"]
    assert by.l_s["far and free"] == pytest.approx(by.euclidean["far and free"], rel=0.13)
    assert (out / "detour_cost.csv").is_file()
    assert (out / "fig5.png").is_file() and (out / "fig5.pdf").is_file()
    # Drawing again reads the plot data only: nothing is evaluated or embedded.
    monkeypatch.setattr(fig5, "state_values", lambda *a, **k: pytest.fail("plot evaluated V"))
    monkeypatch.setattr(fig5, "TSNE", lambda *a, **k: pytest.fail("plot ran t-SNE"))
    first = (out / "fig5.png").read_bytes()
    (out / "fig5.png").unlink()
    with open_dict(cfg):
        cfg.stage = "plot"
    run(cfg)
    assert (out / "fig5.png").read_bytes() == first


def test_committed_results_hold_the_issue_s_columns():
    path = ROOT / "results" / "fig5" / "metrics.csv"
    if not path.is_file():
        pytest.skip("results/fig5 is not committed yet")
    metrics = pd.read_csv(path)
    assert {"n_states", "spearman", "pearson"} <= set(metrics.columns)
    assert metrics[metrics.case == "toy"].n_states.min() >= 2000
    assert Path(ROOT / "results" / "fig5" / "fig5.png").is_file()
