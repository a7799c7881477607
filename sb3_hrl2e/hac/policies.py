"""The networks of HAC: a top level proposing absolute subgoals and a bottom level reaching them.

Every network is a ``VectorizedMLP``; each level has one actor and twin critics (2 members):

- top level: actor ``(S + G) -> (G)`` on (state, end goal), twin critics ``(S + G + G) -> 1``;
- bottom level: actor ``(S + G) -> (A)`` on (state, subgoal), twin critics ``(S + G + A) -> 1``.

Actors work in normalised units (``[-1, 1]``); a subgoal is ``centre + half_width * u`` over the
subgoal range (absolute f(s) coordinates, HAC Sec. 4), or, with ``subgoal_reach`` r, ``f(s) + r * u``
clipped to that range: a subgoal within reach of one attempt, still absolute once issued. Critic outputs lie in ``[-q_bound, 0]``:
``q_output="sigmoid"`` squashes them by ``-q_bound * sigmoid(x)`` (HAC Sec. 4 / Levy's
``critic.py``: Q bounded by ``-H``); ``q_output="linear"`` leaves the output unsquashed, so it
keeps its gradient where every target sits at the bound, and only the TD target is clipped.
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple, Optional, Sequence, Union

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule
from torch import nn

from sb3_hrl2e.common.policies import HierarchicalPolicy, default_optimizer_kwargs
from sb3_hrl2e.common.vectorized import VectorizedMLP, frozen_copy


Q_OUTPUTS = ("sigmoid", "linear")


def _some_uniform(u: th.Tensor, where: th.Tensor) -> th.Tensor:
    """``u`` (n, D) in [-1, 1] with the rows where ``where`` (n,) is True drawn uniformly instead."""
    return th.where(where[:, None], 2 * th.rand_like(u) - 1, u)


class HACState(NamedTuple):
    """What the hierarchy carries between steps, one row per environment (SB3's ``state``).

    subgoal (n, G): the current absolute subgoal; steps_left (n,): attempts left for it (H at
    issue); testing (n,): bool, the attempt is a subgoal test (bottom level acts without noise).
    """

    subgoal: np.ndarray
    steps_left: np.ndarray
    testing: np.ndarray


class HACPolicy(HierarchicalPolicy):
    """Top and bottom level of a two-level HAC agent.

    :param observation_space: observation space (Box of size O; the state is its first ``state_dim``
        entries, the rest, if any, is the episode's desired goal)
    :param action_space: primitive action space (Box of size A)
    :param lr_schedule: critics' learning rate schedule
    :param state_dim: size S of the state
    :param goal_indices: positions of f(s) in the state
    :param subgoal_low: lower corner of the subgoal range (absolute goal space), length G
    :param subgoal_high: upper corner of the subgoal range, length G
    :param end_goal: the fixed end goal (length G), or None to read it from ``obs[state_dim:]``
    :param c: H, the bottom level's attempts per subgoal
    :param goal_threshold: a subgoal is reached within this distance
    :param high_level_q_bound: top-level Q values lie in ``[-high_level_q_bound, 0]``
    :param low_level_q_bound: bottom-level Q values lie in ``[-low_level_q_bound, 0]``
    :param subgoal_test_rate: lambda, probability that a new subgoal is tested (training only)
    :param subgoal_reach: None: subgoals span the subgoal range; r: subgoals lie within r of f(s)
        in each dimension (the top level's action is relative to where it acts)
    :param q_output: ``"sigmoid"``: Q = ``-q_bound * sigmoid(x)`` (HAC's code); ``"linear"``: Q = x,
        the bound applied to the TD target only
    :param net_arch: hidden sizes of every network (HRL2E: 300-300)
    :param actor_learning_rate: initial learning rate of both actors
    :param optimizer_class: optimizer of every network
    :param optimizer_kwargs: extra optimizer arguments; for Adam the default is ``{"fused": True}``
        (``sb3_hrl2e.common.policies.default_optimizer_kwargs``)
    """

    #: what an agent saved for playing leaves out (:mod:`sb3_hrl2e.common.playing`): the critics
    #: and every target network (HAC acts with its two actors)
    NOT_PLAYED_WITH: ClassVar[tuple[str, ...]] = (
        "high_level_critic.", "low_level_critic.", "high_level_actor_target.", "high_level_critic_target.",
        "low_level_actor_target.", "low_level_critic_target.",
    )

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        state_dim: int,
        goal_indices: Sequence[int],
        subgoal_low: Sequence[float],
        subgoal_high: Sequence[float],
        end_goal: Optional[Sequence[float]] = None,
        c: int = 10,
        goal_threshold: float = 1.5,
        high_level_q_bound: float = 10.0,
        low_level_q_bound: float = 10.0,
        subgoal_test_rate: float = 0.3,
        subgoal_reach: Optional[float] = None,
        q_output: str = "sigmoid",
        net_arch: Sequence[int] = (300, 300),
        actor_learning_rate: float = 1e-4,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: Optional[dict[str, Any]] = None,
    ):
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=default_optimizer_kwargs(optimizer_class, optimizer_kwargs),
            squash_output=True,
        )
        self.state_dim = int(state_dim)
        self.goal_indices = [int(i) for i in goal_indices]
        self.subgoal_low = [float(x) for x in subgoal_low]
        self.subgoal_high = [float(x) for x in subgoal_high]
        self.end_goal = None if end_goal is None else [float(x) for x in end_goal]
        goal_dim = len(self.goal_indices)
        if len(self.subgoal_low) != goal_dim or len(self.subgoal_high) != goal_dim:
            raise ValueError(f"subgoal_low and subgoal_high must have length {goal_dim} (the goal size)")
        if self.end_goal is not None and len(self.end_goal) != goal_dim:
            raise ValueError(f"end_goal must have length {goal_dim}, got {len(self.end_goal)}")
        if self.end_goal is None and observation_space.shape[0] != self.state_dim + goal_dim:
            raise ValueError(
                f"without a fixed end_goal the observation must be concat(state, desired_goal) of size "
                f"{self.state_dim + goal_dim}, got {observation_space.shape[0]}"
            )
        self.c = int(c)
        self.goal_threshold = float(goal_threshold)
        self.high_level_q_bound = float(high_level_q_bound)
        self.low_level_q_bound = float(low_level_q_bound)
        self.subgoal_test_rate = float(subgoal_test_rate)
        if q_output not in Q_OUTPUTS:
            raise ValueError(f"q_output must be one of {Q_OUTPUTS}, got {q_output!r}")
        self.q_output = q_output
        self.subgoal_reach = None if subgoal_reach is None else float(subgoal_reach)
        self.net_arch = list(net_arch)
        self.actor_learning_rate = actor_learning_rate
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        s, g, a = self.state_dim, len(self.goal_indices), self.action_space.shape[0]
        low, high = th.as_tensor(self.subgoal_low), th.as_tensor(self.subgoal_high)
        self.register_buffer("subgoal_centre", (high + low) / 2)
        self.register_buffer("subgoal_half_width", (high - low) / 2)
        self.register_buffer("fixed_end_goal", th.as_tensor(self.end_goal if self.end_goal is not None else [0.0] * g))
        self.high_level_actor = VectorizedMLP(s + g, g, 1, self.net_arch, squash_output=True)
        self.high_level_critic = VectorizedMLP(s + g + g, 1, 2, self.net_arch)
        self.low_level_actor = VectorizedMLP(s + g, a, 1, self.net_arch, squash_output=True)
        self.low_level_critic = VectorizedMLP(s + g + a, 1, 2, self.net_arch)
        self.high_level_actor_target = frozen_copy(self.high_level_actor)
        self.high_level_critic_target = frozen_copy(self.high_level_critic)
        self.low_level_actor_target = frozen_copy(self.low_level_actor)
        self.low_level_critic_target = frozen_copy(self.low_level_critic)
        make, kw, critic_lr = self.optimizer_class, self.optimizer_kwargs, lr_schedule(1)
        self.high_level_actor.optimizer = make(self.high_level_actor.parameters(), lr=self.actor_learning_rate, **kw)
        self.high_level_critic.optimizer = make(self.high_level_critic.parameters(), lr=critic_lr, **kw)
        self.low_level_actor.optimizer = make(self.low_level_actor.parameters(), lr=self.actor_learning_rate, **kw)
        self.low_level_critic.optimizer = make(self.low_level_critic.parameters(), lr=critic_lr, **kw)

    @property
    def trained_networks(self) -> list[nn.Module]:
        """The networks with an optimizer, in a fixed order."""
        return [self.high_level_actor, self.high_level_critic, self.low_level_actor, self.low_level_critic]

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            state_dim=self.state_dim,
            goal_indices=self.goal_indices,
            subgoal_low=self.subgoal_low,
            subgoal_high=self.subgoal_high,
            end_goal=self.end_goal,
            c=self.c,
            goal_threshold=self.goal_threshold,
            high_level_q_bound=self.high_level_q_bound,
            low_level_q_bound=self.low_level_q_bound,
            subgoal_test_rate=self.subgoal_test_rate,
            q_output=self.q_output,
            subgoal_reach=self.subgoal_reach,
            net_arch=self.net_arch,
            actor_learning_rate=self.actor_learning_rate,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            lr_schedule=self._dummy_schedule,
        )
        return data

    # ----- conversions -----

    def end_goal_of(self, obs: th.Tensor) -> th.Tensor:
        """The top level's goal: the fixed end goal, or the desired goal ``obs[..., state_dim:]``; (n, G)."""
        if self.end_goal is not None:
            return self.fixed_end_goal.expand(obs.shape[0], -1)
        return obs[:, self.state_dim :]

    def scale_subgoal(self, u: th.Tensor, position: th.Tensor) -> th.Tensor:
        """Normalised subgoal (..., G) in [-1, 1] issued at f(s) = ``position`` (..., G) -> absolute subgoal."""
        if self.subgoal_reach is None:
            return self.subgoal_centre + self.subgoal_half_width * u
        low, high = self.subgoal_centre - self.subgoal_half_width, self.subgoal_centre + self.subgoal_half_width
        return th.minimum(th.maximum(position + self.subgoal_reach * u, low), high)

    def normalise_subgoal(self, subgoal: th.Tensor, position: th.Tensor) -> th.Tensor:
        """Absolute subgoal (..., G) issued at f(s) = ``position`` -> normalised (clipped to [-1, 1])."""
        if self.subgoal_reach is None:
            return ((subgoal - self.subgoal_centre) / self.subgoal_half_width).clamp(-1, 1)
        return ((subgoal - position) / self.subgoal_reach).clamp(-1, 1)

    # ----- network evaluations used by the losses -----

    def high_level_q(self, inputs: th.Tensor, target: bool = False, members: Optional[slice] = None) -> th.Tensor:
        """Twin top-level Q values in ``[-high_level_q_bound, 0]``: inputs ``(s, G, u)`` (B, D) -> (2, B)."""
        critic = self.high_level_critic_target if target else self.high_level_critic
        return self._bounded_output(critic(inputs, members).squeeze(-1), self.high_level_q_bound)

    def low_level_q(self, inputs: th.Tensor, target: bool = False, members: Optional[slice] = None) -> th.Tensor:
        """Twin bottom-level Q values in ``[-low_level_q_bound, 0]``: inputs ``(s, g, a)`` (B, D) -> (2, B)."""
        critic = self.low_level_critic_target if target else self.low_level_critic
        return self._bounded_output(critic(inputs, members).squeeze(-1), self.low_level_q_bound)

    def _bounded_output(self, x: th.Tensor, q_bound: float) -> th.Tensor:
        """The critic's raw output ``x`` as a Q value: ``-q_bound * sigmoid(x)`` or ``x`` (``q_output``)."""
        if self.q_output == "linear":
            return x  # the bound acts on the TD target only (HAC._bounded_target)
        # HAC Sec. 4 (and Levy's critic.py): Q bounded to [-H, 0] by a scaled sigmoid on the critic's output.
        return -q_bound * th.sigmoid(x)

    # ----- acting -----

    def step_hierarchy(
        self,
        obs: th.Tensor,
        state: Optional[HACState],
        episode_start: Optional[np.ndarray],
        goal_noise: float = 0.0,
        action_noise: float = 0.0,
        random_goal: bool = False,
        random_action: bool = False,
        subgoal_testing: bool = False,
        random_action_rate: float = 0.0,
    ) -> tuple[np.ndarray, HACState, th.Tensor]:
        """One step of the two-level controller (HAC Algorithm 2, lines 3-9) for n environments.

        A new subgoal comes from the top level at the start of an episode, after H attempts, and
        once the current subgoal is reached (Algorithm 2, line 9: the attempt ends when the goal
        is achieved); with ``subgoal_testing`` it is tested with probability lambda, and a tested
        attempt gets no action noise (Sec. 4.4).

        :param obs: (n, O) observations
        :param state: the previous ``HACState`` or None (start of an episode everywhere)
        :param episode_start: (n,) bool, True where an episode starts (forces a new subgoal)
        :param goal_noise: std of the Gaussian exploration noise on the normalised subgoal
        :param action_noise: std of the Gaussian exploration noise on the normalised action
        :param random_goal: draw new subgoals uniformly from the subgoal range (warm-up)
        :param random_action: draw actions uniformly (warm-up)
        :param subgoal_testing: draw the test flag of new subgoals (training)
        :param random_action_rate: probability that a new subgoal, and an action outside a subgoal
            test, is drawn uniformly instead of from the noisy policy (Levy's ``layer.py``,
            ``choose_action``: ``random_action_perc``)
        :return: normalised actions (n, A), the new ``HACState``, and (n,) bool where a new subgoal was issued
        """
        n, device = obs.shape[0], obs.device
        s = obs[:, : self.state_dim]
        position = s[:, self.goal_indices]
        if state is None:
            new = th.ones(n, dtype=th.bool, device=device)
            subgoal = th.zeros_like(position)
            steps_left = th.zeros(n, dtype=th.long, device=device)
            testing = th.zeros(n, dtype=th.bool, device=device)
        else:
            subgoal = th.as_tensor(state.subgoal, dtype=position.dtype, device=device)
            steps_left = th.as_tensor(state.steps_left, dtype=th.long, device=device)
            testing = th.as_tensor(state.testing, dtype=th.bool, device=device)
            reached = th.linalg.vector_norm(position - subgoal, dim=-1) <= self.goal_threshold
            new = (steps_left <= 0) | reached  # Algorithm 2, line 9: H attempts used or subgoal achieved
        if episode_start is not None:
            new = new | th.as_tensor(episode_start, dtype=th.bool, device=device).view(n)
        if bool(new.any()):
            if random_goal:
                u = 2 * th.rand(n, len(self.goal_indices), device=device) - 1
            else:
                u = self.high_level_actor(th.cat([s, self.end_goal_of(obs)], dim=-1))[0]
                u = (u + goal_noise * th.randn_like(u)).clamp(-1, 1)
                if random_action_rate > 0:
                    u = _some_uniform(u, th.rand(n, device=device) < random_action_rate)
            subgoal = th.where(new[:, None], self.scale_subgoal(u, position), subgoal)
            steps_left = th.where(new, th.full_like(steps_left, self.c), steps_left)
            # Sec. 4.4: a new subgoal is tested with probability lambda.
            test = th.rand(n, device=device) < self.subgoal_test_rate if subgoal_testing else th.zeros_like(new)
            testing = th.where(new, test, testing)
        if random_action:
            action = 2 * th.rand(n, self.action_space.shape[0], device=device) - 1
        else:
            action = self.low_level_actor(th.cat([s, subgoal], dim=-1))[0]
            noise = action_noise * th.randn_like(action) * (~testing)[:, None]  # tested: no noise (Sec. 4.4)
            action = (action + noise).clamp(-1, 1)
            if random_action_rate > 0:
                action = _some_uniform(action, (th.rand(n, device=device) < random_action_rate) & ~testing)
        new_state = HACState(subgoal.cpu().numpy(), (steps_left - 1).cpu().numpy(), testing.cpu().numpy())
        return action.cpu().numpy(), new_state, new

    def predict(
        self,
        observation: Union[np.ndarray, dict[str, np.ndarray]],
        state: Optional[tuple[np.ndarray, ...]] = None,
        episode_start: Optional[np.ndarray] = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Optional[tuple[np.ndarray, ...]]]:
        """Act with the hierarchy, carrying it in SB3's ``state`` like a recurrent policy.

        No noise (deterministic whatever ``deterministic`` says, like SB3's TD3). Pass the returned
        state back on the next call and ``episode_start`` at resets.

        :return: actions in the action space's units and the new ``HACState``
        """
        self.set_training_mode(False)
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        hierarchy = None if state is None else HACState(*state)
        with th.no_grad():
            actions, new_state, _ = self.step_hierarchy(obs_tensor, hierarchy, episode_start)
        actions = self.unscale_action(actions)
        if not vectorized_env:
            actions = actions.squeeze(axis=0)
        return actions, new_state

    def _predict(self, observation: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """The action of the first step of an episode (no hierarchy state); use ``predict`` to act."""
        actions, _, _ = self.step_hierarchy(observation, None, None)
        return th.as_tensor(actions, device=observation.device)
