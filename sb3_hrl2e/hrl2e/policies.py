"""The networks of HRL2E as the boxes of the paper's Fig. 1: a high-level TD3 (``HighLevelTD3``),
a ``LowLevelEnsemble`` of K TD3 members, and ``Gates`` (K scoring networks), held by ``HRL2EPolicy``.

Every network is a ``VectorizedMLP`` (stacked weights), so each box's forward/backward is one
batched matmul per layer whatever K is:

- high level: actor ``(O) -> (G)`` (1 member), twin critics ``(O + G) -> 1`` (2 members);
- low level: K actors ``(S + G) -> (A)``, twin critics ``(S + G + A) -> 1`` as 2K members ordered
  ``[Q1 of members 0..K-1, Q2 of members 0..K-1]``;
- Gates: K scoring networks ``G_k(x) -> 1`` (Eq. 13), ``x = (s, g)`` or ``(f(s), g)``.

Each module computes its own equations (targets, losses, selection); the algorithm
(``sb3_hrl2e.HRL2E``) samples the batches and decides what is updated when, as SB3's TD3 does.
Actors work in normalised units (``[-1, 1]``); goals are fed to the low level in goal-space units
(the HIRO convention); the high level's action is the normalised goal ``g / bound``.
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple, Optional, Sequence, Union

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule
from torch import nn

from sb3_hrl2e.common.buffers import GateSamples
from sb3_hrl2e.common.goals import goal_transition
from sb3_hrl2e.common.policies import HierarchicalPolicy, default_optimizer_kwargs
from sb3_hrl2e.common.vectorized import VectorizedMLP, frozen_copy, without_parameter_grads

GATE_INPUTS = ("state", "position")
ENSEMBLE_TARGETS = ("member_action", "own_action")
ENSEMBLE_UPDATES = ("simultaneous", "sequential")
CRITIC_INPUT_UNITS = ("normalized", "env")
TARGET_NOISE_DRAWS = ("per_sample", "per_batch")


def smoothed(actions: th.Tensor, noise_std: float, noise_clip: float, draw: str = "per_sample") -> th.Tensor:
    """TD3's target policy smoothing (Eq. 1): ``actions + clip(N(0, std), -clip, clip)``, kept in [-1, 1].

    ``draw="per_sample"`` (TD3): one noise vector per row. ``"per_batch"`` (the HRL2E authors'
    ``ensemble.py`` ~line 101 and ``hiro.py`` ~line 382 at 8bc8424): one noise vector of shape (A,)
    for the whole mini-batch of each network, i.e. per leading slice ``actions[..., :, :]``.
    """
    shape = actions.shape if draw == "per_sample" else (*actions.shape[:-2], 1, actions.shape[-1])
    noise = (th.randn(shape, dtype=actions.dtype, device=actions.device) * noise_std).clamp(-noise_clip, noise_clip)
    return (actions + noise).clamp(-1, 1)


def critic_scale(bound: Sequence[float], units: str) -> Optional[th.Tensor]:
    """What a critic's action (or goal) input is multiplied by: None for normalised inputs in
    [-1, 1], the bound for env units (the HRL2E authors' ``network.py`` ``CriticLow`` sees raw
    actions in [-30, 30] and ``CriticHigh`` raw goals in [-10, 10])."""
    if units not in CRITIC_INPUT_UNITS:
        raise ValueError(f"critic_input_units must be one of {CRITIC_INPUT_UNITS}, got {units!r}")
    return None if units == "normalized" else th.as_tensor(np.asarray(bound, dtype=np.float32))


class HighLevelTD3(nn.Module):
    """The high level pi^h with its twin critics Q^h_1, Q^h_2 and their targets (Algorithm 1, line 23).

    :param obs_dim: O, the high-level observation size
    :param goal_dim: G, the goal size (the high level's action, normalised to [-1, 1])
    :param net_arch: hidden sizes
    :param goal_scale: (G,) factor on the normalised goal in the critics' input (None: the critics
        see normalised goals; the goal bound: env units, as the authors' ``CriticHigh``)
    :param noise_draw: ``"per_sample"`` or ``"per_batch"`` target smoothing noise (see :func:`smoothed`)
    """

    def __init__(self, obs_dim: int, goal_dim: int, net_arch: Sequence[int], goal_scale: Optional[th.Tensor] = None,
                 noise_draw: str = "per_sample"):
        super().__init__()
        self.actor = VectorizedMLP(obs_dim, goal_dim, 1, net_arch, squash_output=True)
        self.critic = VectorizedMLP(obs_dim + goal_dim, 1, 2, net_arch)
        self.actor_target = frozen_copy(self.actor)
        self.critic_target = frozen_copy(self.critic)
        self.register_buffer("critic_goal_scale", goal_scale, persistent=False)
        self.noise_draw = noise_draw

    def critic_inputs(self, obs: th.Tensor, goal: th.Tensor) -> th.Tensor:
        """The critics' input ``(s, g)``, the normalised goal in the critics' units."""
        return th.cat([obs, goal if self.critic_goal_scale is None else goal * self.critic_goal_scale], dim=-1)

    def act(self, obs: th.Tensor, target: bool = False) -> th.Tensor:
        """Normalised goals pi^h(s): obs (B, O) -> (B, G)."""
        return (self.actor_target if target else self.actor)(obs)[0]

    def q(self, obs: th.Tensor, goal: th.Tensor, target: bool = False) -> th.Tensor:
        """Twin Q values: obs (B, O), normalised goal (B, G) -> (2, B)."""
        return (self.critic_target if target else self.critic)(self.critic_inputs(obs, goal)).squeeze(-1)

    def target(self, next_obs: th.Tensor, rewards: th.Tensor, dones: th.Tensor, gamma: float,
               noise_std: float, noise_clip: float) -> th.Tensor:
        """Eq. 1: ``r + gamma (1 - done) min_i Q'_i(s', pi'(s') + clip(noise))``; (B,) from (B, O), (B,), (B,)."""
        next_goals = smoothed(self.act(next_obs, target=True), noise_std, noise_clip, self.noise_draw)
        return rewards + (1 - dones) * gamma * self.q(next_obs, next_goals, target=True).min(dim=0).values

    def critic_loss(self, obs: th.Tensor, goals: th.Tensor, target: th.Tensor) -> th.Tensor:
        """Eq. 2 for both twins, summed: goals (B, G) are the (corrected) high-level actions, target (B,)."""
        return ((self.q(obs, goals) - target) ** 2).mean(dim=-1).sum()

    def actor_loss(self, obs: th.Tensor) -> th.Tensor:
        """Eq. 3: ``-mean Q_1(s, pi(s))``, backpropagated through a frozen critic."""
        with without_parameter_grads(self.critic) as critic:
            return -critic(self.critic_inputs(obs, self.act(obs)), members=slice(0, 1)).mean()


class LowLevelEnsemble(nn.Module):
    """K low-level TD3 members pi_k(s, g) with twin critics Q^k_1, Q^k_2 and their targets, stacked
    (Sec. IV-B). Member k's inputs are ``(s, g)``; a batch is shared (B, D) or per member (K, B, D).

    :param obs_dim: S + G, the low-level input size
    :param action_dim: A
    :param n_members: K
    :param net_arch: hidden sizes
    :param action_scale: (A,) factor on the normalised action in the critics' input (None: the
        critics see normalised actions; the action bound: env units, as the authors' ``CriticLow``)
    :param noise_draw: ``"per_sample"`` or ``"per_batch"`` target smoothing noise (see :func:`smoothed`)
    """

    def __init__(self, obs_dim: int, action_dim: int, n_members: int, net_arch: Sequence[int],
                 action_scale: Optional[th.Tensor] = None, noise_draw: str = "per_sample"):
        super().__init__()
        self.n_members = n_members
        self.actor = VectorizedMLP(obs_dim, action_dim, n_members, net_arch, squash_output=True)
        self.critic = VectorizedMLP(obs_dim + action_dim, 1, 2 * n_members, net_arch)
        self.actor_target = frozen_copy(self.actor)
        self.critic_target = frozen_copy(self.critic)
        self.register_buffer("critic_action_scale", action_scale, persistent=False)
        self.noise_draw = noise_draw

    def critic_inputs(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """The critics' input ``(s, g, a)``, the normalised action in the critics' units."""
        return th.cat([obs, actions if self.critic_action_scale is None else actions * self.critic_action_scale], dim=-1)

    def act(self, obs: th.Tensor, members: Optional[slice] = None, target: bool = False) -> th.Tensor:
        """Every member's (or ``members``') normalised action: obs (B, S + G) or (K, B, S + G) -> (K', B, A)."""
        return (self.actor_target if target else self.actor)(obs, members)

    def act_with(self, obs: th.Tensor, member: th.Tensor) -> th.Tensor:
        """The action of ``member[i]`` on ``obs[i]``: obs (n, S + G), member (n,) -> (n, A)."""
        return self.act(obs)[member, th.arange(obs.shape[0], device=obs.device)]

    def q(self, inputs: th.Tensor, target: bool = False) -> th.Tensor:
        """Twin Q values of every member: inputs ``(s, g, a)`` shared (B, D) or per member (K, B, D)
        -> (2, K, B), axis 0 = twin, axis 1 = member."""
        critic = self.critic_target if target else self.critic
        if inputs.dim() == 3:
            inputs = inputs.repeat(2, 1, 1)  # member k's batch feeds both of its twins
        return critic(inputs).view(2, self.n_members, -1)

    def target(self, next_obs: th.Tensor, rewards: th.Tensor, dones: th.Tensor, gamma: float, noise_std: float,
               noise_clip: float, reading: str = "member_action") -> tuple[th.Tensor, th.Tensor]:
        """Eq. 12: ``r + gamma (1 - done) (1/K) sum_k min_i Q'^k_i(s', g', a')``, and the spread (std
        over members) of the members' target min-Q.

        ``reading="member_action"`` (authors' code): for member j's batch, ``a'`` is member j's
        target action (with smoothing noise) and all K critics are averaged on it. ``"own_action"``:
        each critic k is evaluated on its own target actor's action.

        :param next_obs: ``(s', g')`` per member (K, B, D) or shared (B, D)
        :param rewards: (K, B) or (B,)
        :param dones: (K, B) or (B,)
        :return: targets shaped like ``rewards``, and the spread (scalar)
        """
        k = self.n_members
        if reading == "member_action":
            next_actions = smoothed(self.act(next_obs, target=True), noise_std, noise_clip, self.noise_draw)  # (K, B, A): member j's action on its batch
            per_member_obs = next_obs.expand(k, -1, -1) if next_obs.dim() == 2 else next_obs
            batch = per_member_obs.shape[1]
            inputs = self.critic_inputs(per_member_obs, next_actions).reshape(k * batch, -1)
            min_q = self.q(inputs, target=True).view(2, k, k, batch).min(dim=0).values  # (K critics, K batches, B)
            target_q = min_q.mean(dim=0)  # Eq. 12: mean over the K members -> (K batches, B)
        else:
            flat_obs = next_obs.reshape(-1, next_obs.shape[-1])  # (N, D) every member's batch
            next_actions = smoothed(self.act(flat_obs, target=True), noise_std, noise_clip, self.noise_draw)  # (K, N, A): actor k on every batch
            min_q = self.q(self.critic_inputs(flat_obs.expand(k, -1, -1), next_actions), target=True).min(dim=0).values  # (K, N)
            target_q = min_q.mean(dim=0).view(next_obs.shape[:-1])  # Eq. 12: mean over the K members
        return rewards + (1 - dones) * gamma * target_q, min_q.std(dim=0, correction=0).mean()

    def member_target(self, member: int, next_obs: th.Tensor, rewards: th.Tensor, dones: th.Tensor, gamma: float,
                      noise_std: float, noise_clip: float, critic_target: Optional[nn.Module] = None) -> tuple[th.Tensor, th.Tensor]:
        """Eq. 12 (``"member_action"`` reading) for one member's batch alone: member ``member``'s target
        action, all K target critics (``critic_target``, default the ensemble's own). next_obs (B, D),
        rewards and dones (B,) -> target (B,) and the spread over members of the target min-Q."""
        next_actions = smoothed(self.act(next_obs, members=slice(member, member + 1), target=True), noise_std, noise_clip,
                                self.noise_draw)[0]  # (B, A)
        critic = self.critic_target if critic_target is None else critic_target
        min_q = critic(self.critic_inputs(next_obs, next_actions)).view(2, self.n_members, -1).min(dim=0).values  # (K, B)
        return rewards + (1 - dones) * gamma * min_q.mean(dim=0), min_q.std(dim=0, correction=0).mean()

    def critic_loss(self, obs: th.Tensor, actions: th.Tensor, target: th.Tensor) -> th.Tensor:
        """Eq. 2 per member and twin, summed over members (so each member gets its own loss's gradient):
        obs (K, B, S + G) or (B, S + G), actions like obs with A, target (K, B) or (B,)."""
        return ((self.q(self.critic_inputs(obs, actions)) - target) ** 2).mean(dim=-1).sum()

    def actor_loss(self, obs: th.Tensor) -> th.Tensor:
        """Eq. 3 for every member, summed over members, through frozen critics: obs (K, B, D) or (B, D)."""
        k = self.n_members
        per_member_obs = obs.expand(k, -1, -1) if obs.dim() == 2 else obs
        with without_parameter_grads(self.critic) as critic:
            q1 = critic(self.critic_inputs(per_member_obs, self.act(per_member_obs)), members=slice(0, k))  # (K, B, 1)
        return -q1.mean(dim=(1, 2)).sum()


class Gates(nn.Module):
    """Gates (Sec. IV-C): K scoring networks G_k, one per low-level member, predicting the member's
    score (Eq. 14) for a goal at a state; the scheduling vector (Eq. 13) picks the member.

    :param state_dim: S
    :param goal_indices: positions of f(s) in the state
    :param n_members: K
    :param net_arch: hidden sizes
    :param gate_input: ``"state"`` (paper: G_k(s, g)) or ``"position"`` (authors' code: G_k(f(s), g))
    """

    def __init__(self, state_dim: int, goal_indices: Sequence[int], n_members: int, net_arch: Sequence[int],
                 gate_input: str = "state"):
        super().__init__()
        if gate_input not in GATE_INPUTS:
            raise ValueError(f"gate_input must be one of {GATE_INPUTS}, got {gate_input!r}")
        self.goal_indices = list(goal_indices)
        self.gate_input = gate_input
        self.n_members = n_members
        base_dim = state_dim if gate_input == "state" else len(self.goal_indices)
        self.input_dim = base_dim + len(self.goal_indices)
        self.scorers = VectorizedMLP(self.input_dim, 1, n_members, net_arch)

    def features(self, state: th.Tensor, goal: th.Tensor) -> th.Tensor:
        """Gate input: ``(s, g)`` (paper) or ``(f(s), g)`` (authors' code); (..., D)."""
        base = state if self.gate_input == "state" else state[..., self.goal_indices]
        return th.cat([base, goal], dim=-1)

    def forward(self, features: th.Tensor) -> th.Tensor:
        """Eq. 13: the scheduling vector m = (G_1(x), .., G_K(x)): features (n, D) -> (K, n)."""
        return self.scorers(features).squeeze(-1)

    def select(self, state: th.Tensor, goal: th.Tensor, epsilon: float = 0.0) -> th.Tensor:
        """Eq. 13's argmax member for each (s, g), or a uniformly random one with probability
        ``epsilon`` (1 during the Gates' warm-up): state (n, S), goal (n, G) -> (n,) member indices."""
        member = self(self.features(state, goal)).argmax(dim=0)
        if epsilon > 0:
            explore = th.rand(member.shape[0], device=member.device) < epsilon
            member = th.where(explore, th.randint(0, self.n_members, member.shape, device=member.device), member)
        return member

    def loss(self, samples: GateSamples) -> tuple[th.Tensor, int]:
        """Eq. 15: each gate regresses its own member's scores on N' samples of its own database;
        summed over the gates that have data. Returns the loss and that number of gates."""
        per_gate = ((samples.scores - self.scorers(samples.inputs)) ** 2).mean(dim=(1, 2))  # Eq. 15, (K,)
        return (per_gate * samples.valid).sum(), int(samples.valid.sum())


class HierarchyState(NamedTuple):
    """What the hierarchy carries between steps, one row per environment (SB3's ``state``).

    goal (n, G): the current goal in goal-space units; position (n, G): f(s) at the previous step;
    member (n,): the low-level member executing the goal; steps_left (n,): steps left in the segment.
    """

    goal: np.ndarray
    position: np.ndarray
    member: np.ndarray
    steps_left: np.ndarray


class HRL2EPolicy(HierarchicalPolicy):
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
    :param critic_input_units: ``"normalized"``: both levels' critics see the action (goal) in
        [-1, 1]; ``"env"``: multiplied by the action's half-range (goal bound), the units of the
        authors' ``CriticLow`` / ``CriticHigh``. The networks are the same either way.
    :param target_noise_draw: ``"per_sample"`` (TD3) or ``"per_batch"`` (authors' code) target
        smoothing noise, both levels
    :param net_arch: hidden sizes of every network (paper: 300-300)
    :param actor_learning_rate: initial learning rate of both levels' actors
    :param gate_learning_rate: initial learning rate of the Gates
    :param optimizer_class: optimizer of every network
    :param optimizer_kwargs: extra optimizer arguments; for Adam the default is ``{"fused": True}``
        (``sb3_hrl2e.common.policies.default_optimizer_kwargs``)
    """

    #: what an agent saved for playing leaves out (:mod:`sb3_hrl2e.common.playing`): the critics and
    #: their targets, and the low level's target actors (``replan_action`` acts with the high level's)
    NOT_PLAYED_WITH: ClassVar[tuple[str, ...]] = (
        "high_level.critic.", "high_level.critic_target.", "low_level.critic.", "low_level.critic_target.", "low_level.actor_target.",
    )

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
        critic_input_units: str = "normalized",
        target_noise_draw: str = "per_sample",
        net_arch: Sequence[int] = (300, 300),
        actor_learning_rate: float = 1e-4,
        gate_learning_rate: float = 1e-3,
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
        if gate_input not in GATE_INPUTS:
            raise ValueError(f"gate_input must be one of {GATE_INPUTS}, got {gate_input!r}")
        if target_noise_draw not in TARGET_NOISE_DRAWS:
            raise ValueError(f"target_noise_draw must be one of {TARGET_NOISE_DRAWS}, got {target_noise_draw!r}")
        self.critic_input_units = critic_input_units
        self.target_noise_draw = target_noise_draw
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
        goal_dim = len(self.goal_indices)
        self.register_buffer("goal_scale", th.as_tensor(self.goal_bound, dtype=th.float32))
        action_half_range = (self.action_space.high - self.action_space.low) / 2
        self.high_level = HighLevelTD3(
            self.observation_space.shape[0], goal_dim, self.net_arch,
            critic_scale(self.goal_bound, self.critic_input_units), self.target_noise_draw,
        )
        self.low_level = LowLevelEnsemble(
            self.state_dim + goal_dim, self.action_space.shape[0], self.n_low_level_policies, self.net_arch,
            critic_scale(action_half_range, self.critic_input_units), self.target_noise_draw,
        )
        self.gates: Optional[Gates] = None
        if self.use_gates:
            self.gates = Gates(self.state_dim, self.goal_indices, self.n_low_level_policies, self.net_arch, self.gate_input)

        make, kw, critic_lr = self.optimizer_class, self.optimizer_kwargs, lr_schedule(1)
        for level in (self.high_level, self.low_level):
            level.actor.optimizer = make(level.actor.parameters(), lr=self.actor_learning_rate, **kw)
            level.critic.optimizer = make(level.critic.parameters(), lr=critic_lr, **kw)
        if self.gates is not None:
            self.gates.optimizer = make(self.gates.parameters(), lr=self.gate_learning_rate, **kw)

    @property
    def trained_networks(self) -> list[nn.Module]:
        """The networks with an optimizer (actors, critics, Gates), in a fixed order."""
        nets = [self.high_level.actor, self.high_level.critic, self.low_level.actor, self.low_level.critic]
        return nets + ([self.gates] if self.gates is not None else [])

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
            critic_input_units=self.critic_input_units,
            target_noise_draw=self.target_noise_draw,
            net_arch=self.net_arch,
            actor_learning_rate=self.actor_learning_rate,
            gate_learning_rate=self.gate_learning_rate,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            lr_schedule=self._dummy_schedule,
        )
        return data

    def select_member(self, state: th.Tensor, goal: th.Tensor, epsilon: float = 0.0) -> th.Tensor:
        """Eq. 13 through the Gates (member 0 without them): (n,) member indices."""
        if self.gates is None:
            return th.zeros(state.shape[0], dtype=th.long, device=state.device)
        return self.gates.select(state, goal, epsilon)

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
                new_goal = self.high_level.act(obs)
                new_goal = (new_goal + goal_noise * th.randn_like(new_goal)).clamp(-1, 1)
            new_goal = new_goal * self.goal_scale
            new_member = self.select_member(s, new_goal, member_epsilon)  # Eq. 13
            goal = th.where(new[:, None], new_goal, goal)
            member = th.where(new, new_member, member)
            steps_left = th.where(new, th.full_like(steps_left, self.c), steps_left)
        if random_action:
            action = 2 * th.rand(n, self.action_space.shape[0], device=device) - 1
        else:
            action = self.low_level.act_with(th.cat([s, goal], dim=-1), member)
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
        goal = self.high_level.act(obs, target=True) * self.goal_scale
        return self.low_level.act_with(th.cat([s, goal], dim=-1), self.select_member(s, goal))  # Eq. 13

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
