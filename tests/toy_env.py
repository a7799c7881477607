"""A deterministic point mass for fast, exact tests of the hierarchy's bookkeeping."""

import gymnasium as gym
import numpy as np


class PointEnv(gym.Env):
    """A point in the plane: obs ``(x, y, t / 100)``, action in [-1, 1]^2 moves it by ``0.5 * a``.

    Starts uniformly within ``start_noise`` of the origin.

    Reward ``-||(x, y) - target||``; success within 0.5 of the target ends the episode. The
    unwrapped env exposes ``goal_indices`` and ``subgoal_bound`` like the HIRO tasks, and its
    ``spec`` gives ``max_episode_steps`` like a registered env.
    """

    goal_indices = (0, 1)
    subgoal_bound = 2.0

    def __init__(self, target=(3.0, 0.0), max_episode_steps=50, start_noise=0.1):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.target = np.asarray(target, dtype=np.float32)
        self.max_episode_steps = max_episode_steps
        self.spec = gym.envs.registration.EnvSpec("PointEnv-v0", max_episode_steps=max_episode_steps)
        self.start_noise = start_noise

    def _obs(self):
        return np.array([*self.position, self.t / 100.0], dtype=np.float32)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.position = self.np_random.uniform(-self.start_noise, self.start_noise, 2).astype(np.float32)
        self.t = 0
        return self._obs(), {}

    def step(self, action):
        self.position = self.position + 0.5 * np.clip(action, -1, 1).astype(np.float32)
        self.t += 1
        distance = float(np.linalg.norm(self.position - self.target))
        success = distance <= 0.5
        truncated = self.t >= self.max_episode_steps and not success
        return self._obs(), -distance, success, truncated, {"is_success": success}


def deterministic_actions(model, n_steps=200, seed=5):
    """The model's deterministic actions over ``n_steps`` of PointEnv episodes from a fixed seed,
    carrying the hierarchy state and resetting it at episode starts."""
    env = PointEnv()
    obs, _ = env.reset(seed=seed)
    state, start, actions = None, np.ones(1, dtype=bool), []
    for _ in range(n_steps):
        action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=True)
        actions.append(action[0])
        obs, _, terminated, truncated, _ = env.step(action[0])
        start = np.array([terminated or truncated])
        if start[0]:
            obs, _ = env.reset()
    return np.array(actions)


def assert_same_networks_and_optimizers(model, loaded):
    """Every network weight and every saved optimizer's Adam moments are equal in both models."""
    import torch as th

    for (name, a), (_, b) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items()):
        th.testing.assert_close(a, b, msg=name)
    for name in loaded._get_torch_save_params()[0][1:]:
        net = ".".join(name.split(".")[1:-1])  # policy.<net>.optimizer
        opt_a = model.policy.get_submodule(net).optimizer.state_dict()
        opt_b = loaded.policy.get_submodule(net).optimizer.state_dict()
        assert len(opt_a["state"]) > 0, name
        for sa, sb in zip(opt_a["state"].values(), opt_b["state"].values()):
            th.testing.assert_close(sa["exp_avg"], sb["exp_avg"])
