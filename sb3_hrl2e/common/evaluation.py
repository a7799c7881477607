"""Success rate of a hierarchical agent, carrying its hierarchy state through each episode."""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np


class EvaluationResult(NamedTuple):
    """``success_rate`` in [0, 1] (``info["is_success"]`` at the episode's last step), ``mean_return``,
    and the per-episode ``successes`` and ``returns``."""

    success_rate: float
    mean_return: float
    successes: list[bool]
    returns: list[float]


def evaluate_success(model: Any, env: gym.Env, n_episodes: int = 20, seed: int = 0, deterministic: bool = True) -> EvaluationResult:
    """Play ``n_episodes`` episodes (seeds ``seed, seed + 1, ...``) with ``model.predict``.

    :param model: anything with SB3's ``predict(obs, state, episode_start, deterministic)``
    :param env: a (non-vectorized) gymnasium env with the model's observation space
    """
    successes, returns = [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=seed + episode)
        state, start, done, total, info = None, np.ones(1, dtype=bool), False, 0.0, {}
        while not done:
            action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=deterministic)
            start = np.zeros(1, dtype=bool)
            obs, reward, terminated, truncated, info = env.step(action[0])
            total += float(reward)
            done = terminated or truncated
        successes.append(bool(info.get("is_success", False)))
        returns.append(total)
    return EvaluationResult(float(np.mean(successes)), float(np.mean(returns)), successes, returns)
