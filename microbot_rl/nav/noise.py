"""Exploration noise: Ornstein-Uhlenbeck with the authors' ``dt = 1`` and a decaying sigma."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import ActionNoise

from microbot_rl.errors import check_int, check_range


class DecayingOUNoise(ActionNoise):
    """``x <- x + theta (mu - x) dt + sigma sqrt(dt) N(0, 1)`` per action dimension, with
    ``sigma`` decaying linearly from ``sigma_start`` to ``sigma_end`` over ``decay_steps`` calls.

    SB3's :class:`~stable_baselines3.common.noise.OrnsteinUhlenbeckActionNoise` defaults to
    ``dt = 1e-2``; the authors used ``dt = 1`` (stationary std ``sigma / sqrt(2 theta - theta^2)``,
    about ``1.9 sigma``).
    """

    def __init__(
        self,
        action_dim: int = 2,
        theta: float = 0.15,
        sigma_start: float = 0.5,
        sigma_end: float = 0.1,
        decay_steps: int = 1_000_000,
        dt: float = 1.0,
        seed: int | None = None,
    ) -> None:
        super().__init__()
        self.theta = check_range("algo.noise.theta", theta, 0.0)
        self.sigma_start = check_range("algo.noise.sigma_start", sigma_start, 0.0)
        self.sigma_end = check_range("algo.noise.sigma_end", sigma_end, 0.0)
        self.decay_steps = check_int("algo.noise.decay_steps", decay_steps, 1)
        self.dt = check_range("algo.noise.dt", dt, 0.0, low_inclusive=False)
        self.calls = 0
        self._rng = np.random.default_rng(seed)
        self._x = np.zeros(action_dim)

    @property
    def sigma(self) -> float:
        frac = min(1.0, self.calls / self.decay_steps)
        return self.sigma_start + (self.sigma_end - self.sigma_start) * frac

    def __call__(self) -> np.ndarray:
        self._x = (
            self._x - self.theta * self._x * self.dt + self.sigma * np.sqrt(self.dt) * self._rng.standard_normal(self._x.shape)
        )
        self.calls += 1
        return self._x.astype(np.float32)

    def reset(self) -> None:
        self._x = np.zeros_like(self._x)
