"""The env's ``rgb_array`` rendering (``RecordVideo`` on it) and Movies S1-S4 on tiny settings."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf, open_dict

import microbot_rl  # noqa: F401  (registers the env ids)
from microbot_rl.errors import ConfigError
from microbot_rl.experiments import movies
from microbot_rl.experiments.cases import parse_case
from microbot_rl.nav.registration import vessel_env
from microbot_rl.world.spec import WorldSpec
from microbot_rl.world.vessel import StraightVessel
from tests.helpers import ROOT, compose_cfg

GOLD = np.array([255, 215, 0])  # the target star


def small_vessel() -> list[WorldSpec]:
    return [WorldSpec(StraightVessel(12.0, 60.0), 0.08, 3000)]


def colour_pixels(frame: np.ndarray, colour: np.ndarray, tol: int = 40) -> np.ndarray:
    """Mask of the pixels within ``tol`` of ``colour`` on every channel."""
    return np.all(np.abs(frame.astype(int) - colour) <= tol, axis=-1)


def reddish(frame: np.ndarray) -> np.ndarray:
    """Mask of the pixels a translucent RBC disc leaves (red well above green and blue)."""
    f = frame.astype(int)
    return (f[..., 0] > f[..., 1] + 50) & (f[..., 0] > f[..., 2] + 50)


def test_record_video_writes_one_frame_per_step_of_a_short_episode(tmp_path: Path):
    steps = 6  # 7 frames: at 25 fps moviepy 1.0.3 would write 8 (env.metadata, render_fps)
    env = gym.make(
        "microbot_rl/VesselNav-v0",
        maps=small_vessel(),
        render_mode="rgb_array",
        scene_dir=str(tmp_path / "scenes"),
        max_episode_steps=steps,
    )
    assert env.metadata["render_fps"] > 0 and "rgb_array" in env.metadata["render_modes"]
    env = gym.wrappers.RecordVideo(env, str(tmp_path / "video"), episode_trigger=lambda e: e == 0, disable_logger=True)
    env.reset(seed=3000)
    start = env.unwrapped._sim.pos[0].copy()
    truncated = False
    while not truncated:
        _, _, terminated, truncated, _ = env.step(np.array([0.3, -0.2], np.float32))
        assert not terminated
    moved = np.linalg.norm(env.unwrapped._sim.pos[0] - start)
    env.close()
    (video,) = (tmp_path / "video").glob("*.mp4")
    frames = movies.read_movie(video)
    width, height = env.unwrapped.render_size
    assert frames.shape == (steps + 1, height, width, 3)  # the reset frame and one per step
    assert moved > 1.0  # the robot swam, and each frame shows another state
    assert all(np.abs(frames[k + 1].astype(int) - frames[k]).max() > 60 for k in range(steps))


def test_render_draws_robot_target_rbcs_and_sensor_into_an_rgb_frame(tmp_path: Path):
    env = vessel_env(small_vessel(), scene_dir=str(tmp_path / "scenes"), render_mode="rgb_array")
    env.reset(seed=3001)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (*env.render_size[::-1], 3)
    assert colour_pixels(frame, GOLD).sum() > 5  # the target
    assert reddish(frame).sum() > 50  # R12 at 8 %: RBCs lie around any robot
    sensor_blue = colour_pixels(frame, np.array([31, 119, 180]), tol=50)
    assert sensor_blue.sum() > 100  # the cube's wireframe and its blocked voxels
    env.step(np.zeros(2, np.float32))
    assert not np.array_equal(env.render(), frame)


def test_render_without_a_render_mode_warns_and_returns_none(tmp_path: Path):
    env = vessel_env(small_vessel(), scene_dir=str(tmp_path / "scenes"))
    env.reset(seed=3000)
    assert env.render_mode is None
    with pytest.warns(UserWarning, match="without a render mode"):
        assert env.render() is None
    with pytest.raises(ValueError, match="Render mode is None"):
        gym.wrappers.RecordVideo(env, str(tmp_path / "video"))
    with pytest.raises(ConfigError, match=r"env\.render_mode"):
        vessel_env(small_vessel(), scene_dir=str(tmp_path / "scenes"), render_mode="human")


# --- movies -------------------------------------------------------------------------------------

TINY = [
    "params.frames=6",
    "params.hold_s=0",
    "++cases.S4.size=[320,192]",
    "cases.S4.panels=[f5_learned]",
    "cases.S4.titles=[5 %]",
]


def movie_cfg(tmp_path: Path, *overrides: str):
    cfg = compose_cfg("reproduce", tmp_path, ["figure=movies", *TINY, *overrides])
    with open_dict(cfg):
        cfg.out_dir = str(tmp_path / "movies")
    return cfg


def movie_case(cfg, case: str = "S4") -> movies.MovieCase:
    return parse_case(case, OmegaConf.to_container(cfg.cases[case], resolve=True), movies.MovieCase)


def test_a_tiny_movie_is_a_valid_mp4_in_which_the_robot_moves(tmp_path: Path):
    cfg = movie_cfg(tmp_path)
    assert movies.compute_case("S4", movie_case(cfg), cfg)
    table = movies.aggregate(cfg)  # reads the movie back and checks frames and size
    (row,) = table.itertuples()
    assert (row.frames, row.width, row.height) == (6, 320, 192) and row.megabytes < 0.5
    assert row.maps.startswith("R50_H100_f0.05_seed3000") and row.rbcs_drawn > 10
    frames = movies.read_movie(Path(cfg.out_dir) / "S4.mp4")
    assert frames.shape == (6, 192, 320, 3)
    # Below the title (the clock) only the robot and its trail move: the camera stands still.
    panel = frames[:, 30:-15].astype(int)
    assert all(np.abs(panel[k + 1] - panel[k]).max() > 60 for k in range(5))
    robot = [np.argwhere(colour_pixels(f, np.array([31, 119, 180]))).mean(axis=0) for f in panel]
    assert np.linalg.norm(robot[-1] - robot[0]) > 5  # pixels: the robot went elsewhere
    assert reddish(frames[0]).sum() > 100  # the RBCs near the path
    movies.plot(cfg)
    assert (Path(cfg.out_dir) / "movies.png").stat().st_size > 10_000


@pytest.mark.parametrize("recorded", [True, False], ids=["rows_name_the_map", "older_rows"])
def test_a_movie_refuses_trajectories_made_on_another_map(tmp_path: Path, recorded: bool):
    """The rows name their map (``map_seed``); rows written before they did are replayed on
    the figure config's lowest map seed. Either way, rows from another map are refused."""
    rows = pd.read_csv(ROOT / "results" / "fig4" / "plot_data" / "trajectories.csv")
    data = tmp_path / "data" / "fig4" / "plot_data"
    data.mkdir(parents=True)
    figure_dir = tmp_path / "conf"
    figure_dir.mkdir()
    fig4 = OmegaConf.load(ROOT / "conf" / "figure" / "fig4.yaml")
    if recorded:
        rows = rows.assign(map_seed=3002)  # not the map Fig. 4's trajectories were made on
    else:
        rows = rows.drop(columns="map_seed", errors="ignore")
        fig4.params.map_seeds = [3002, 3003]
    rows.to_csv(data / "trajectories.csv", index=False)
    OmegaConf.save(fig4, figure_dir / "fig4.yaml")
    cfg = movie_cfg(tmp_path, f"params.figure_dir={figure_dir}", f"params.data_dir={tmp_path / 'data'}")
    assert not movies.compute_case("S4", movie_case(cfg), cfg)
    reason = (Path(cfg.out_dir) / "cases" / "S4.failed").read_text()
    assert "inside obstacles of the rebuilt map R50_H100_f0.05_seed3002" in reason
    assert not (Path(cfg.out_dir) / "S4.mp4").exists()


def test_the_rebuilt_map_holds_no_saved_position_inside_an_obstacle(tmp_path: Path):
    cfg = movie_cfg(tmp_path)
    (panel,) = movies.build_panels("S4", movie_case(cfg), cfg)
    points = np.concatenate(panel.tracks)
    assert movies.inside_obstacles(panel.scene, points, 0.05) == 0.0
    shifted = panel.scene.centres[:50] + 0.5 * panel.scene.axes[:50]  # inside the first RBCs
    assert movies.inside_obstacles(panel.scene, shifted, 0.05) == 1.0


def test_an_oversized_movie_fails_and_leaves_the_previous_one(tmp_path: Path):
    cfg = movie_cfg(tmp_path, "params.frames=3")
    assert movies.compute_case("S4", movie_case(cfg), cfg)
    before = (Path(cfg.out_dir) / "S4.mp4").read_bytes()
    cfg = movie_cfg(tmp_path, "params.frames=3", "params.max_megabytes=0.001")
    assert not movies.compute_case("S4", movie_case(cfg), cfg)
    assert "over params.max_megabytes" in (Path(cfg.out_dir) / "cases" / "S4.failed").read_text()
    assert (Path(cfg.out_dir) / "S4.mp4").read_bytes() == before


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("cases.S4.titles=[a,b]", "cases.S4.titles"),
        ("cases.S4.panels=[f7_learned]", "cases.S4.panels"),
        ("cases.S4.source=fig9", "cases.S4.source"),
    ],
)
def test_a_bad_movie_case_names_its_key(tmp_path: Path, override: str, key: str):
    cfg = movie_cfg(tmp_path, override)
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        movies.build_panels("S4", movie_case(cfg), cfg)


@pytest.mark.parametrize(
    "override",
    [
        "params.frames=1",
        "params.quality=11",
        "params.fps=0",
        "++cases.S4.window=-5",
        "cases.S4.trail=0",
        "++cases.S4.robots=0",
        "++cases.S4.size=[8,8]",
    ],
)
def test_a_setting_out_of_range_fails_before_any_work_naming_its_key(tmp_path: Path, override: str):
    cfg = movie_cfg(tmp_path, override)
    key = override.removeprefix("++").split("=")[0]
    with pytest.raises(ConfigError, match=key.replace(".", r"\.") + " = "):
        movies.check_settings("S4", movie_case(cfg), cfg.params)
    assert not movies.compute_case("S4", movie_case(cfg), cfg)
    assert not (Path(cfg.out_dir) / "cases" / "S4.json").exists()  # failed before the record


def test_the_committed_movies_are_the_configured_ones_within_the_size_bound():
    conf = OmegaConf.load(ROOT / "conf" / "figure" / "movies.yaml")
    out = ROOT / "results" / "movies"
    metrics = pd.read_csv(out / "metrics.csv")
    assert sorted(metrics.movie) == sorted(conf.cases) == ["S1", "S2", "S3", "S4"]
    for r in metrics.itertuples():
        path = out / r.file
        assert path.stat().st_size <= conf.params.max_megabytes * 2**20, r.file
        assert movies.movie_shape(path) == (r.frames, r.height, r.width)
        assert r.seconds == r.frames / r.fps and r.robots >= 3
