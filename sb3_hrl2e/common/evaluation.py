"""Success rate of a hierarchical agent under a named evaluation protocol.

Three protocols, which give different numbers for the same agent:

- ``"hiro"`` (HIRO paper, Nachum et al. 2018, App. C): episodes of 500 steps that do not end on
  success; an episode counts if the ant is within 5 of the target at its *last* step.
- ``"hrl2e"`` (HRL2E paper, Sec. V-A; the default): episodes of the task's training horizon (1500
  for the mazes, 1000 for AntPush); an episode counts if the ant is within 5 of the target at *any*
  step (it ends there). The paper evaluates 20 episodes every 1e4 steps.
- ``"authors-replan"`` (the HRL2E authors' ``evaluate()``, github qin-you/HRL2E ``hiro.py`` at
  8bc8424, lines ~429-463): as ``"hrl2e"``, but the high level's target actor proposes a new goal
  at *every* step and the Gates re-pick the member at every step. This is not how the agent acts in
  training (a goal per c steps, Eq. 5 in between, one member per goal); it exists to compare the two.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Sequence

import gymnasium as gym
import numpy as np
import torch as th


class EvaluationProtocol(NamedTuple):
    """``max_episode_steps`` (None: the task's training horizon), ``success_at`` (``"last"`` or
    ``"any"`` step) and ``replan`` (a new goal and member at every step)."""

    max_episode_steps: Optional[int]
    success_at: str
    replan: bool


PROTOCOLS: dict[str, EvaluationProtocol] = {
    "hiro": EvaluationProtocol(max_episode_steps=500, success_at="last", replan=False),
    "hrl2e": EvaluationProtocol(max_episode_steps=None, success_at="any", replan=False),
    "authors-replan": EvaluationProtocol(max_episode_steps=None, success_at="any", replan=True),
}
DEFAULT_PROTOCOL = "hrl2e"


class EvaluationResult(NamedTuple):
    """``success_rate`` in [0, 1] under the protocol, ``mean_return``, the per-episode
    ``successes``, ``returns`` and ``lengths``, the ``protocol`` name, and per episode the
    ``closest_distances``: the smallest ``info["distance"]`` to the target over the episode, reset
    included (NaN for an env whose info has no ``distance``).

    On a task with a movable block (AntPush, AntFall: ``info["block_displacement"]``), per episode
    where the block is at its end: ``block_distances``, its centre's distance from its start,
    ``block_moved``, whether it left its cell (``info["block_left_cell"]``), and
    ``block_displacements``, its centre's (x, y) from its start (which way it went); all three
    empty on other tasks."""

    success_rate: float
    mean_return: float
    successes: list[bool]
    returns: list[float]
    lengths: list[int]
    protocol: str
    closest_distances: list[float]
    block_distances: list[float]
    block_moved: list[bool]
    block_displacements: list[tuple[float, float]]

    @property
    def mean_closest_distance(self) -> float:
        """Mean over the episodes of the closest distance to the target (NaN without distances)."""
        return float(np.mean(self.closest_distances)) if self.closest_distances else float("nan")

    @property
    def mean_block_distance(self) -> float:
        """Mean over the episodes of the block's distance from its start at the end (NaN without a block)."""
        return float(np.mean(self.block_distances)) if self.block_distances else float("nan")

    @property
    def block_moved_share(self) -> float:
        """The share of episodes whose block left its cell (NaN without a block)."""
        return float(np.mean(self.block_moved)) if self.block_moved else float("nan")


def block_at_end(infos: Sequence[dict]) -> tuple[list[float], list[bool], list[tuple[float, float]]]:
    """``(block_distances, block_moved, block_displacements)`` of :class:`EvaluationResult` from
    each episode's last ``info``: the norm of ``info["block_displacement"]``,
    ``info["block_left_cell"]`` and the displacement's (x, y); empty lists when the infos have no block."""
    if not all("block_displacement" in info for info in infos):
        return [], [], []
    return ([float(np.linalg.norm(info["block_displacement"])) for info in infos],
            [bool(info["block_left_cell"]) for info in infos],
            [(float(info["block_displacement"][0]), float(info["block_displacement"][1])) for info in infos])


def get_protocol(name: str) -> EvaluationProtocol:
    """The protocol called ``name``; ``ValueError`` naming the accepted ones otherwise."""
    if name not in PROTOCOLS:
        raise ValueError(f"unknown evaluation protocol {name!r}: expected one of {sorted(PROTOCOLS)}")
    return PROTOCOLS[name]


def protocol_env_kwargs(env_id: str, protocol: str) -> dict[str, Any]:
    """``gymnasium.make`` keyword arguments that set ``env_id`` up for ``protocol``: the horizon, and
    on our tasks (:data:`envs.ENV_IDS`) whether success ends the episode."""
    import envs

    spec = get_protocol(protocol)
    kwargs: dict[str, Any] = {}
    if spec.max_episode_steps is not None:
        kwargs["max_episode_steps"] = spec.max_episode_steps
    if env_id in envs.ENV_IDS.values():
        kwargs["terminate_on_success"] = spec.success_at == "any"
    return kwargs


def make_evaluation_env(env: str, protocol: str = DEFAULT_PROTOCOL, **make_kwargs: Any) -> gym.Env:
    """The goal-conditioned env ``protocol`` evaluates on (``make_kwargs``, e.g. ``render_mode``,
    go to ``gymnasium.make`` and win over the protocol's)."""
    import envs
    from sb3_hrl2e.common.wrappers import make_goal_conditioned_env

    env_id = envs.resolve_env_id(env)
    return make_goal_conditioned_env(env_id, **{**protocol_env_kwargs(env_id, protocol), **make_kwargs})


def replan_predict(model: Any, obs: np.ndarray) -> np.ndarray:
    """The authors' per-step action (``HRL2EPolicy.replan_action``) in the action space's units."""
    policy = model.policy
    if not hasattr(policy, "replan_action"):
        raise ValueError(f"the 'authors-replan' protocol needs an HRL2E or HIRO agent, got {type(model).__name__}")
    policy.set_training_mode(False)
    obs_tensor, _ = policy.obs_to_tensor(obs)
    with th.no_grad():
        action = policy.replan_action(obs_tensor).cpu().numpy()
    return policy.unscale_action(action)


def evaluate_success(
    model: Any,
    env: gym.Env,
    n_episodes: int = 20,
    seed: int = 0,
    deterministic: bool = True,
    protocol: str = DEFAULT_PROTOCOL,
    progress: Optional[Any] = None,
) -> EvaluationResult:
    """Play ``n_episodes`` episodes (seeds ``seed, seed + 1, ...``) and score them under ``protocol``.

    The episode horizon is ``env``'s own: build it with :func:`make_evaluation_env` (same
    ``protocol``) to get the protocol's. With ``success_at="any"`` an episode stops at its first
    success; with ``"last"`` it runs to its end and counts ``info["is_success"]`` there.

    :param model: anything with SB3's ``predict(obs, state, episode_start, deterministic)``
        (and an ``HRL2EPolicy`` for ``"authors-replan"``)
    :param env: a (non-vectorized) gymnasium env with the model's observation space
    :param progress: told ``update()`` after each episode (a :func:`sb3_hrl2e.common.progress.progress` display)
    """
    results = []
    for episode in range(n_episodes):
        results.append(evaluate_success_batched(model, [env], seed + episode, deterministic, protocol))
        if progress is not None:
            progress.update()
    fields = ("successes", "returns", "lengths", "closest_distances", "block_distances", "block_moved", "block_displacements")
    successes, returns, lengths, closest, block_distances, block_moved, block_displacements = (
        [value for r in results for value in getattr(r, field)] for field in fields)
    return EvaluationResult(float(np.mean(successes)), float(np.mean(returns)), successes, returns, lengths, protocol, closest,
                            block_distances, block_moved, block_displacements)


def evaluate_success_batched(
    model: Any,
    envs: Sequence[gym.Env],
    seed: int = 0,
    deterministic: bool = True,
    protocol: str = DEFAULT_PROTOCOL,
) -> EvaluationResult:
    """One episode on each of ``envs`` (seeds ``seed, seed + 1, ...``) played together: one batched
    ``predict`` per step for all of them (the hierarchy state has a row per episode), each env
    stepped until its own episode ends, scored under ``protocol`` as :func:`evaluate_success` says
    (which plays its episodes through this function one at a time). The episodes of
    :func:`evaluate_success` with ``n_episodes=len(envs)``, for a fraction of the policy's cost, up
    to rounding: a batched ``predict`` rounds differently in the last bits of the actions, which on
    the ant tasks' contacts can turn an episode into another walk (``agents/hiro.zip``, seeds
    10000-10099: 90 successes played together, 82 one at a time), so the same seeds give the same
    scores only in distribution.

    :param envs: independent (non-vectorized) envs, all built for ``protocol``
    """
    spec = get_protocol(protocol)
    n = len(envs)
    resets = [env.reset(seed=seed + i) for i, env in enumerate(envs)]
    obs = np.stack([o for o, _ in resets])
    closest = [float(info.get("distance", np.nan)) for _, info in resets]
    last = [info for _, info in resets]
    returns, lengths, successes = [0.0] * n, [0] * n, [False] * n
    active, state, start = np.ones(n, dtype=bool), None, np.ones(n, dtype=bool)
    while active.any():
        if spec.replan:
            actions = replan_predict(model, obs)
        else:
            actions, state = model.predict(obs, state=state, episode_start=start, deterministic=deterministic)
        start = np.zeros(n, dtype=bool)
        for i in np.flatnonzero(active):
            obs[i], reward, terminated, truncated, info = envs[i].step(actions[i])
            returns[i] += float(reward)
            lengths[i] += 1
            successes[i] = bool(info.get("is_success", False))
            closest[i] = float(np.fmin(closest[i], info.get("distance", np.nan)))
            last[i] = info
            if terminated or truncated or (successes[i] and spec.success_at == "any"):
                active[i] = False
    return EvaluationResult(float(np.mean(successes)), float(np.mean(returns)), successes, returns, lengths, protocol, closest,
                            *block_at_end(last))
