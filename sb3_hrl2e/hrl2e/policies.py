"""The networks of HRL2E: a high-level TD3, a ``LowLevelEnsemble`` of K TD3 members, and ``Gates``.

Every network is a ``VectorizedMLP`` (stacked weights), so each level's forward/backward is one
batched matmul per layer whatever K is:

- high level: actor ``(O) -> (G)`` (1 member), twin critics ``(O + G) -> 1`` (2 members);
- low level: K actors ``(S + G) -> (A)``, twin critics ``(S + G + A) -> 1`` as 2K members ordered
  ``[Q1 of members 0..K-1, Q2 of members 0..K-1]``;
- Gates: K scoring networks ``G_k(x) -> 1`` (Eq. 13), ``x = (s, g)`` or ``(f(s), g)``.

Actors work in normalised units (``[-1, 1]``); goals are fed to the low level in goal-space units
(the HIRO convention); the high level's action is the normalised goal ``g / bound``.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Sequence, Union

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import Schedule

from sb3_hrl2e.common.goals import goal_transition
from sb3_hrl2e.common.vectorized import VectorizedMLP, frozen_copy

GATE_INPUTS = ("state", "position")


class HierarchyState(NamedTuple):
    """What the hierarchy carries between steps, one row per environment (SB3's ``state``).

    goal (n, G): the current goal in goal-space units; position (n, G): f(s) at the previous step;
    member (n,): the low-level member executing the goal; steps_left (n,): steps left in the segment.
    """

    goal: np.ndarray
    position: np.ndarray
    member: np.ndarray
    steps_left: np.ndarray


class HRL2EPolicy(BasePolicy):
    """High level, low-level ensemble and Gates of HRL2E (and of HIRO, its K = 1 case).

    :param observation_space: high-level observation space (Box of size O; the low-level state is
        its first ``state_dim`` entries)
    :param action_space: low-level action space (Box of size A)
    :param lr_schedule: critics' learning rate schedule (the actors' and gates' are set by the algorithm)
    :param state_dim: size S of the low-level state
    :param goal_indices: positions of f(s) (torso x, y) in the state
    :param goal_bound: half-width of the goal range, per goal dimension (``+-10`` on the HIRO tasks)
    :param c: steps per high-level action
    :param n_low_level_policies: K
    :param gate_input: ``"state"`` (paper: G_k(s, g)) or ``"position"`` (authors' code: G_k(f(s), g))
    :param net_arch: hidden sizes of every network (paper: 300-300)
    :param actor_learning_rate: initial learning rate of both levels' actors
    :param gate_learning_rate: initial learning rate of the Gates
    :param optimizer_class: optimizer of every network
    :param optimizer_kwargs: extra optimizer arguments; for Adam the default is ``{"fused": True}``
        (one fused kernel per step: about 10x faster than PyTorch's default per-tensor loop on CPU,
        same update)
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        state_dim: int,
        goal_indices: Sequence[int],
        goal_bound: Sequence[float],
        c: int = 10,
        n_low_level_policies: int = 3,
        gate_input: str = "state",
        net_arch: Sequence[int] = (300, 300),
        actor_learning_rate: float = 1e-4,
        gate_learning_rate: float = 1e-3,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: Optional[dict[str, Any]] = None,
    ):
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=True,
        )
        if gate_input not in GATE_INPUTS:
            raise ValueError(f"gate_input must be one of {GATE_INPUTS}, got {gate_input!r}")
        self.state_dim = int(state_dim)
        self.goal_indices = [int(i) for i in goal_indices]
        self.goal_bound = [float(b) for b in goal_bound]
        self.c = int(c)
        self.n_low_level_policies = int(n_low_level_policies)
        self.gate_input = gate_input
        self.net_arch = list(net_arch)
        self.actor_learning_rate = actor_learning_rate
        self.gate_learning_rate = gate_learning_rate
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        obs_dim = self.observation_space.shape[0]
        act_dim = self.action_space.shape[0]
        goal_dim = len(self.goal_indices)
        k = self.n_low_level_policies
        self.register_buffer("goal_scale", th.as_tensor(self.goal_bound, dtype=th.float32))
        critic_lr = lr_schedule(1)

        self.high_level_actor = VectorizedMLP(obs_dim, goal_dim, 1, self.net_arch, squash_output=True)
        self.high_level_critic = VectorizedMLP(obs_dim + goal_dim, 1, 2, self.net_arch)
        self.low_level_actor = VectorizedMLP(self.state_dim + goal_dim, act_dim, k, self.net_arch, squash_output=True)
        self.low_level_critic = VectorizedMLP(self.state_dim + goal_dim + act_dim, 1, 2 * k, self.net_arch)
        self.high_level_actor_target = frozen_copy(self.high_level_actor)
        self.high_level_critic_target = frozen_copy(self.high_level_critic)
        self.low_level_actor_target = frozen_copy(self.low_level_actor)
        self.low_level_critic_target = frozen_copy(self.low_level_critic)

        make = self.optimizer_class
        kw = self.optimizer_kwargs
        self.high_level_actor.optimizer = make(self.high_level_actor.parameters(), lr=self.actor_learning_rate, **kw)
        self.high_level_critic.optimizer = make(self.high_level_critic.parameters(), lr=critic_lr, **kw)
        self.low_level_actor.optimizer = make(self.low_level_actor.parameters(), lr=self.actor_learning_rate, **kw)
        self.low_level_critic.optimizer = make(self.low_level_critic.parameters(), lr=critic_lr, **kw)

        self.gates: Optional[VectorizedMLP] = None
        if self.use_gates:
            gate_dim = (self.state_dim if self.gate_input == "state" else goal_dim) + goal_dim
            self.gates = VectorizedMLP(gate_dim, 1, k, self.net_arch)
            self.gates.optimizer = make(self.gates.parameters(), lr=self.gate_learning_rate, **kw)

    def set_training_mode(self, mode: bool) -> None:
        """Switch the trained networks to train/eval mode; target networks always stay in eval mode."""
        for net in (self.high_level_actor, self.high_level_critic, self.low_level_actor, self.low_level_critic, self.gates):
            if net is not None:
                net.train(mode)
        self.training = mode

    @property
    def use_gates(self) -> bool:
        """Gates exist only when there is a choice to make (K > 1); HIRO has none."""
        return self.n_low_level_policies > 1

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            state_dim=self.state_dim,
            goal_indices=self.goal_indices,
            goal_bound=self.goal_bound,
            c=self.c,
            n_low_level_policies=self.n_low_level_policies,
            gate_input=self.gate_input,
            net_arch=self.net_arch,
            actor_learning_rate=self.actor_learning_rate,
            gate_learning_rate=self.gate_learning_rate,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            lr_schedule=self._dummy_schedule,
        )
        return data

    # ----- network evaluations used by the losses -----

    def high_level_q(self, obs: th.Tensor, goal: th.Tensor, target: bool = False) -> th.Tensor:
        """Twin high-level Q values: obs (B, O), normalised goal (B, G) -> (2, B)."""
        critic = self.high_level_critic_target if target else self.high_level_critic
        return critic(th.cat([obs, goal], dim=-1)).squeeze(-1)

    def low_level_q(self, inputs: th.Tensor, target: bool = False) -> th.Tensor:
        """Twin Q values of every member: inputs ``(s, g, a)`` shared (B, D) or per member (K, B, D)
        -> (2, K, B), axis 0 = twin, axis 1 = member."""
        critic = self.low_level_critic_target if target else self.low_level_critic
        if inputs.dim() == 3:
            inputs = inputs.repeat(2, 1, 1)  # member k's batch feeds both of its twins
        return critic(inputs).view(2, self.n_low_level_policies, -1)

    def gate_features(self, state: th.Tensor, goal: th.Tensor) -> th.Tensor:
        """Gate input: ``(s, g)`` (paper) or ``(f(s), g)`` (authors' code); (..., D)."""
        base = state if self.gate_input == "state" else state[..., self.goal_indices]
        return th.cat([base, goal], dim=-1)

    def select_member(self, state: th.Tensor, goal: th.Tensor) -> th.Tensor:
        """Eq. 13: scheduling vector m = (G_1(s, g), .., G_K(s, g)); pick argmax. (n,) member indices."""
        if self.gates is None:
            return th.zeros(state.shape[0], dtype=th.long, device=state.device)
        scores = self.gates(self.gate_features(state, goal)).squeeze(-1)  # (K, n)
        return scores.argmax(dim=0)

    # ----- acting -----

    def step_hierarchy(
        self,
        obs: th.Tensor,
        state: Optional[HierarchyState],
        episode_start: Optional[np.ndarray],
        goal_noise: float = 0.0,
        action_noise: float = 0.0,
        random_goal: bool = False,
        random_goal_distribution: str = "uniform",
        random_action: bool = False,
        member_epsilon: float = 0.0,
    ) -> tuple[np.ndarray, HierarchyState]:
        """One step of the two-level controller (Algorithm 1, lines 2-16) for n environments.

        A new goal comes from the high level at the start of an episode and every c steps (then,
        and only then, the Gates choose the member that executes it); between, the goal follows
        the goal transition (Eq. 5).

        :param obs: (n, O) high-level observations
        :param state: the previous ``HierarchyState`` or None (start of an episode everywhere)
        :param episode_start: (n,) bool, True where an episode starts (forces a new goal)
        :param goal_noise: std of the Gaussian exploration noise on the normalised goal
        :param action_noise: std of the Gaussian exploration noise on the normalised action
        :param random_goal: draw new goals at random (warm-up)
        :param random_goal_distribution: ``"uniform"`` over the goal range, or ``"normal"``:
            ``N(0, 1)`` per normalised dimension, clipped to [-1, 1] (the authors' warm-up goals)
        :param random_action: draw actions uniformly (warm-up)
        :param member_epsilon: probability of a uniformly random member instead of the Gates' argmax
        :return: normalised actions (n, A) and the new ``HierarchyState``
        """
        obs = obs.float()
        n, device = obs.shape[0], obs.device
        k = self.n_low_level_policies
        s = obs[:, : self.state_dim]
        position = s[:, self.goal_indices]
        if state is None:
            new = th.ones(n, dtype=th.bool, device=device)
            goal = th.zeros_like(position)
            member = th.zeros(n, dtype=th.long, device=device)
            steps_left = th.zeros(n, dtype=th.long, device=device)
        else:
            previous = th.as_tensor(state.position, dtype=position.dtype, device=device)
            goal = goal_transition(previous, th.as_tensor(state.goal, dtype=position.dtype, device=device), position)  # Eq. 5
            member = th.as_tensor(state.member, dtype=th.long, device=device)
            steps_left = th.as_tensor(state.steps_left, dtype=th.long, device=device)
            new = steps_left <= 0
        if episode_start is not None:
            new = new | th.as_tensor(episode_start, dtype=th.bool, device=device).view(n)
        if bool(new.any()):
            if random_goal and random_goal_distribution == "normal":
                new_goal = th.randn(n, len(self.goal_indices), device=device).clamp(-1, 1)
            elif random_goal:
                new_goal = 2 * th.rand(n, len(self.goal_indices), device=device) - 1
            else:
                new_goal = self.high_level_actor(obs)[0]
                new_goal = (new_goal + goal_noise * th.randn_like(new_goal)).clamp(-1, 1)
            new_goal = new_goal * self.goal_scale
            new_member = self.select_member(s, new_goal)
            if member_epsilon > 0:
                explore = th.rand(n, device=device) < member_epsilon
                new_member = th.where(explore, th.randint(0, k, (n,), device=device), new_member)
            goal = th.where(new[:, None], new_goal, goal)
            member = th.where(new, new_member, member)
            steps_left = th.where(new, th.full_like(steps_left, self.c), steps_left)
        if random_action:
            action = 2 * th.rand(n, self.action_space.shape[0], device=device) - 1
        else:
            every = self.low_level_actor(th.cat([s, goal], dim=-1))  # (K, n, A)
            action = every[member, th.arange(n, device=device)]
            action = (action + action_noise * th.randn_like(action)).clamp(-1, 1)
        new_state = HierarchyState(
            goal.cpu().numpy(), position.cpu().numpy(), member.cpu().numpy(), (steps_left - 1).cpu().numpy()
        )
        return action.cpu().numpy(), new_state

    def replan_action(self, obs: th.Tensor) -> th.Tensor:
        """The HRL2E authors' evaluation policy (``evaluate()`` in their ``hiro.py`` at 8bc8424): a new
        goal from the high level's *target* actor at every step, the Gates' argmax member for it,
        and that member's action; no goal transition, no hierarchy state.

        :param obs: (n, O) high-level observations
        :return: normalised actions (n, A)
        """
        obs = obs.float()
        s = obs[:, : self.state_dim]
        goal = self.high_level_actor_target(obs)[0] * self.goal_scale
        member = self.select_member(s, goal)  # Eq. 13
        every = self.low_level_actor(th.cat([s, goal], dim=-1))  # (K, n, A)
        return every[member, th.arange(obs.shape[0], device=obs.device)]

    def predict(
        self,
        observation: Union[np.ndarray, dict[str, np.ndarray]],
        state: Optional[tuple[np.ndarray, ...]] = None,
        episode_start: Optional[np.ndarray] = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, Optional[tuple[np.ndarray, ...]]]:
        """Act with the hierarchy, carrying it in SB3's ``state`` like a recurrent policy.

        High-level actor, Gates' argmax, the chosen member's actor; no noise (like SB3's TD3, the
        policy is deterministic whatever ``deterministic`` says; exploration noise is a training
        matter). Pass the returned state back on the next call and ``episode_start`` at resets.

        :return: actions in the action space's units and the new hierarchy state
        """
        self.set_training_mode(False)
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        hierarchy = None if state is None else HierarchyState(*state)
        with th.no_grad():
            actions, new_state = self.step_hierarchy(obs_tensor, hierarchy, episode_start)
        actions = self.unscale_action(actions)
        if not vectorized_env:
            actions = actions.squeeze(axis=0)
        return actions, new_state

    def _predict(self, observation: th.Tensor, deterministic: bool = False) -> th.Tensor:
        """The action of the first step of an episode (no hierarchy state); use ``predict`` to act."""
        actions, _ = self.step_hierarchy(observation, None, None)
        return th.as_tensor(actions, device=observation.device)
