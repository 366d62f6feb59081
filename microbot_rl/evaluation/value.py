"""What the critic learned: the state value V(s) and its shortest-path estimate (paper Fig. 5).

- :func:`state_values`: ``V(s) = Q(s, mu(s))`` of a trained policy's critic and the critic's
  last hidden layer, for states ``(r, p)`` observed exactly as the env observes them
  (:meth:`VoxelSensor.sense` then :func:`~microbot_rl.nav.observation.build_observation`).
  A policy with memory (``env.history = k > 0``) also reads the robot's recent motion:
  :func:`trajectory_history` replays a rollout's positions and actions through the env's own
  :class:`~microbot_rl.nav.observation.MotionHistory`; a state with no past (sampled, not
  reached) reads what the env's robot reads at an episode's start, nothing remembered
  (:func:`start_history`: zeros).
- :class:`PathLengthField`: ``l_s``, the Dijkstra shortest free-path length to the target on
  the voxelised free space with the robot's clearance (:mod:`microbot_rl.control.planning`,
  the oracle's grid and :func:`~microbot_rl.control.planning.cost_to_go`).
- :func:`estimated_value`: ``V_est = gamma ** (l_s / (v_sp t_c))`` (paper Eq. 5).
- :func:`value_correlations`: Spearman and Pearson correlations with bootstrap intervals
  (``scipy.stats``); :func:`detour_cost`: what each a of detour around the RBCs costs the
  learned value, against each a of free path.

With this project's reward (-1 a step until arrival, 0 after, no termination) a robot that
arrives after ``n`` steps has ``V = -(1 - gamma^n) / (1 - gamma)``: an increasing affine map of
``gamma^n``, so ``V`` and ``V_est`` are compared by correlations (Pearson is invariant under
affine maps, Spearman under monotone ones), and :func:`value_of_steps` draws the reference
curve ``V = (V_est - 1) / (1 - gamma)`` a robot on the shortest path at full speed would have.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from scipy import stats

from microbot_rl.control.planning import PlanningGrid, cost_to_go
from microbot_rl.errors import CheckpointError
from microbot_rl.nav.observation import HISTORY_STEP, MotionHistory, build_observation, history_length
from microbot_rl.nav.policy import LoadedPolicy
from microbot_rl.world.scene import Scene

#: States per forward pass: bounds the memory of a batch (voxels, conv activations).
BATCH = 4096


def discount_factor(policy_dir: str | Path) -> float:
    """The ``gamma`` a shipped policy was trained with (``algo.gamma`` of its ``config.yaml``)."""
    from omegaconf import OmegaConf

    path = Path(policy_dir) / "config.yaml"
    gamma = OmegaConf.load(path).get("algo", {}).get("gamma") if path.is_file() else None
    if gamma is None:
        raise CheckpointError(f"{path} gives no algo.gamma (the discount factor of Eq. 4)")
    return float(gamma)


def policy_memory(policy: LoadedPolicy) -> int:
    """Control steps of motion a policy remembers (``k`` of its ``history`` key; 0: none)."""
    return history_length(policy.model.observation_space)


def start_history(policy: LoadedPolicy, pos: np.ndarray, ori: np.ndarray) -> np.ndarray | None:
    """The ``history`` key of robots with no past, as the env's robot reads it on an episode's
    first step (a fresh :class:`MotionHistory`: all zeros), ``(N, 5 k)``; None for a policy
    without memory."""
    k = policy_memory(policy)
    if k == 0:
        return None
    history = MotionHistory(k, policy.physics.step_length)
    history.reset(np.asarray(pos, dtype=np.float64).reshape(-1, 3))
    return history.features(np.asarray(ori, dtype=np.float64).reshape(-1, 3))


def trajectory_history(policy: LoadedPolicy, traj: np.ndarray, actions: np.ndarray, ori: np.ndarray) -> np.ndarray | None:
    """The ``history`` key a policy with memory read at each step of a rollout before it acted,
    ``(T, N, 5 k)``; None for a policy without memory.

    Replays the rollout through a :class:`MotionHistory` exactly as the env and
    :class:`~microbot_rl.control.learned.LearnedController` build it: fresh at step 0, then
    before step ``t`` the displacement ``traj[t] - traj[t - 1]`` (in free steps ``v_sp t_c`` of
    the policy's training physics) and the action that made it, clipped to ``[-1, 1]``, read
    in the steering frame of the orientation at step ``t``.

    :param traj: positions ``(T + 1, N, 3)`` (a), as :func:`~microbot_rl.control.rollout.rollout`
        returns them
    :param actions: the actions ``(T, N, 2)`` applied at each step (its ``record_actions``)
    :param ori: the orientations ``(T, N, 3)`` the policy saw at each step (its
        ``record_orientations``)
    """
    k = policy_memory(policy)
    if k == 0:
        return None
    traj, actions, ori = (np.asarray(x, dtype=np.float64) for x in (traj, actions, ori))
    n_steps, n = traj.shape[0] - 1, traj.shape[1]
    if actions.shape != (n_steps, n, 2) or ori.shape != (n_steps, n, 3):
        raise ValueError(
            f"trajectory_history: positions {traj.shape}, actions {actions.shape} and orientations {ori.shape}"
            " are not one rollout's (T + 1, N, 3), (T, N, 2) and (T, N, 3)"
        )
    history = MotionHistory(k, policy.physics.step_length)
    history.reset(traj[0])
    out = np.empty((n_steps, n, HISTORY_STEP * k), dtype=np.float32)
    for t in range(n_steps):
        if t > 0:
            history.record(traj[t], np.clip(actions[t - 1], -1.0, 1.0))
        out[t] = history.features(ori[t])
    return out


def state_values(
    policy: LoadedPolicy,
    scene: Scene,
    pos: np.ndarray,
    ori: np.ndarray,
    target: np.ndarray,
    history: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``(V, hidden)`` of the states ``(pos, ori)`` with the target ``target``.

    ``V = Q(s, mu(s))`` with ``mu`` the deterministic actor and ``Q`` the first critic (DDPG
    has one; TD3's actor follows the first of its two). ``hidden`` ``(N, width)`` is that
    critic's last hidden layer (the output of the ReLU before its final linear layer, fed with
    the features of ``s`` and ``mu(s)``): ``V`` is a linear readout of it, so it is the
    representation to embed when asking what the value is computed from. An asymmetric
    critic reads its own cube of each state too (``policy.critic_sensor``).

    :param history: for a policy with memory, each state's ``history`` key ``(N, 5 k)`` (a
        rollout's: :func:`trajectory_history`); None: states with no past, which read what an
        episode's first step reads (:func:`start_history`). A policy without memory takes none.
    """
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    ori = np.asarray(ori, dtype=np.float64).reshape(-1, 3)
    targets = np.broadcast_to(np.asarray(target, dtype=np.float64), pos.shape)
    k = policy_memory(policy)
    if history is None:
        history = start_history(policy, pos, ori)
    elif k == 0 or np.shape(history) != (len(pos), HISTORY_STEP * k):
        raise ValueError(
            f"state_values: a history of shape {np.shape(history)} for {len(pos)} states of a policy that "
            f"remembers {k} steps (expected {'none' if k == 0 else (len(pos), HISTORY_STEP * k)})"
        )
    model = policy.model
    critic = model.critic
    q_net = critic.q_networks[0]
    values, hidden = [], []
    for lo in range(0, len(pos), BATCH):
        sl = slice(lo, lo + BATCH)
        voxels = policy.sensor.sense(scene.arrays, pos[sl], ori[sl])
        cube = None if policy.critic_sensor is None else policy.critic_sensor.sense(scene.arrays, pos[sl], ori[sl])
        obs = build_observation(pos[sl], ori[sl], voxels, targets[sl], critic_voxels=cube)
        if history is not None:
            obs["history"] = np.asarray(history[sl], dtype=np.float32)
        # The action space is [-1, 1]^2, so predict's actions are the critic's scaled inputs.
        actions, _ = model.predict(obs, deterministic=True)
        obs_t, _ = model.obs_to_tensor(obs)
        with torch.no_grad():
            features = critic.extract_features(obs_t, critic.features_extractor)
            actions_t = torch.as_tensor(actions, dtype=features.dtype, device=features.device)
            h = q_net[:-1](torch.cat([features, actions_t], dim=1))
            values.append(q_net[-1](h)[:, 0].cpu().numpy())
            hidden.append(h.cpu().numpy())
    return np.concatenate(values).astype(np.float64), np.concatenate(hidden)


@dataclass(frozen=True)
class PathLengthField:
    """``l_s`` (a): the shortest free-path length from every voxel of a box to ``target``.

    The grid is :class:`~microbot_rl.control.planning.PlanningGrid` (a voxel is blocked where
    the robot's centre would touch an RBC or the wall, or lies within ``hard_margin`` of such
    a voxel), shifted so that ``target`` is a voxel centre; the lengths are
    :func:`~microbot_rl.control.planning.cost_to_go` without the clearance cost (pure
    geometry: Dijkstra on the 26-connected grid, which lengthens a free straight line by up
    to 13 % depending on its direction, 9 % averaged over directions).
    """

    grid: PlanningGrid
    lengths: np.ndarray  # (nx, ny, nz), inf where blocked or unreachable
    target: np.ndarray

    @classmethod
    def build(
        cls,
        scene: Scene,
        target: np.ndarray,
        half_width: float,
        resolution: float = 0.5,
        hard_margin: float = 0.5,
    ) -> PathLengthField:
        """The field over the cube ``target +- half_width``."""
        target = np.asarray(target, dtype=np.float64)
        steps = np.ceil(half_width / resolution)
        low = target - steps * resolution
        grid = PlanningGrid.build(scene, low, target + steps * resolution, resolution, hard_margin=hard_margin)
        return cls(grid, cost_to_go(grid, target, clearance_free=True), target)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """``l_s`` of ``points`` ``(N, 3)``: the distance to the nearest free voxel plus that
        voxel's length to go, so ``l_s >= |point - target|`` (triangle inequality) and
        ``l_s(target) = 0``; inf where no free voxel lies within 6 a or none reaches it."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        idx = self.grid.index(points)
        snapped = self.grid.blocked[tuple(idx.T)] | ~np.isfinite(self.lengths[tuple(idx.T)])
        for i in np.flatnonzero(snapped):
            free = self.grid.nearest_free(points[i])
            idx[i] = free if free is not None else -1
        out = np.full(len(points), np.inf)
        ok = np.all(idx >= 0, axis=1)
        centres = self.grid.point(idx[ok])
        out[ok] = np.linalg.norm(points[ok] - centres, axis=1) + self.lengths[tuple(idx[ok].T)]
        return out


def estimated_value(path_length: np.ndarray, gamma: float, step_length: float) -> np.ndarray:
    """``V_est = gamma ** (l_s / (v_sp t_c))`` (paper Eq. 5): 1 at the target, 0 if unreachable.

    :param step_length: ``v_sp t_c`` (a), the distance covered in one control step
    """
    return np.power(gamma, np.asarray(path_length, dtype=np.float64) / step_length)


def value_of_steps(v_est: np.ndarray, gamma: float) -> np.ndarray:
    """The value ``-(1 - gamma^n) / (1 - gamma)`` of arriving after ``n`` steps, where
    ``v_est = gamma^n``: the reference curve for the learned ``V`` against ``V_est``."""
    return (np.asarray(v_est, dtype=np.float64) - 1.0) / (1.0 - gamma)


def _pearson(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    return stats.pearsonr(x, y, axis=axis).statistic


def _spearman(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    return _pearson(stats.rankdata(x, axis=axis), stats.rankdata(y, axis=axis), axis)


def value_correlations(
    v: np.ndarray, v_est: np.ndarray, n_resamples: int = 0, seed: int = 0, level: float = 0.95
) -> dict[str, float]:
    """``n_states`` and the ``spearman`` and ``pearson`` correlations of the paired samples;
    with ``n_resamples > 0`` also their percentile bootstrap intervals over the samples
    (``<name>_ci_low``, ``<name>_ci_high``; ``scipy.stats.bootstrap``, paired)."""
    v = np.asarray(v, dtype=np.float64)
    v_est = np.asarray(v_est, dtype=np.float64)
    out: dict[str, float] = {"n_states": len(v)}
    for name, statistic in (("spearman", _spearman), ("pearson", _pearson)):
        out[name] = float(statistic(v, v_est))
        if n_resamples <= 0:
            continue
        ci = stats.bootstrap(
            (v, v_est),
            statistic,
            paired=True,
            vectorized=True,
            n_resamples=n_resamples,
            confidence_level=level,
            method="percentile",
            rng=np.random.default_rng(seed),
        ).confidence_interval
        out[f"{name}_ci_low"], out[f"{name}_ci_high"] = float(ci.low), float(ci.high)
    return out


def _detour_fit(v: np.ndarray, l_free: np.ndarray, detour: np.ndarray) -> np.ndarray:
    design = np.column_stack([np.ones_like(l_free), l_free, detour])
    _, slope_free, slope_detour = np.linalg.lstsq(design, v, rcond=None)[0]
    return np.array([slope_free, slope_detour, slope_detour / slope_free])


def detour_cost(
    v: np.ndarray,
    l_free: np.ndarray,
    detour: np.ndarray,
    n_resamples: int = 0,
    seed: int = 0,
    level: float = 0.95,
) -> dict[str, float]:
    """How the learned value charges the detour the RBCs force.

    Least squares ``V = c + slope_free l_free + slope_detour detour`` (``l_free``: the path
    length without RBCs, ``detour = l_s - l_free``); ``detour_ratio = slope_detour /
    slope_free`` is 1 if each a of detour costs the critic as much as an a of free path
    (it values the shortest path), 0 if it ignores the RBCs. With ``n_resamples > 0`` also
    percentile bootstrap intervals over the states (``<name>_ci_low``, ``<name>_ci_high``).
    """
    data = tuple(np.asarray(x, dtype=np.float64) for x in (v, l_free, detour))
    names = ("slope_free", "slope_detour", "detour_ratio")
    # A state "has a detour" beyond the rounding of the two grids' snapping (1e-6 a).
    n_detour = int(np.sum(data[2] > 1e-6))
    out: dict[str, float] = {"n_states": len(data[0]), "n_detour": n_detour}
    out.update(zip(names, map(float, _detour_fit(*data)), strict=True))
    if n_resamples > 0:
        ci = stats.bootstrap(
            data,
            _detour_fit,
            paired=True,
            vectorized=False,
            n_resamples=n_resamples,
            confidence_level=level,
            method="percentile",
            rng=np.random.default_rng(seed),
        ).confidence_interval
        for i, name in enumerate(names):
            out[f"{name}_ci_low"], out[f"{name}_ci_high"] = float(ci.low[i]), float(ci.high[i])
    return out


def sample_free_states(
    scene: Scene,
    centre: np.ndarray,
    radius: float,
    n: int,
    rng: np.random.Generator,
    wall_margin: float = 1.0,
) -> np.ndarray:
    """``n`` robot positions uniform in the ball ``|r - centre| <= radius`` that are free (no
    RBC, at least ``wall_margin`` inside the lumen)."""
    centre = np.asarray(centre, dtype=np.float64)
    out = np.empty((0, 3))
    for _ in range(1000):
        if len(out) >= n:
            return out[:n]
        cand = centre + rng.uniform(-radius, radius, size=(4 * n + 64, 3))
        cand = cand[np.linalg.norm(cand - centre, axis=1) <= radius]
        cand = cand[~scene.blocked(cand) & ~scene.vessel.outside(cand, wall_margin, wall_margin)]
        out = np.concatenate([out, cand])
    raise RuntimeError(f"fewer than {n} free points in the ball of {radius} a at {centre}")
