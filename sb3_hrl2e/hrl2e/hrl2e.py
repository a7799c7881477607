"""HRL2E: Hierarchical Reinforcement Learning with Low-level Ensemble (Qin, Wang, Chen, IJCNN 2022)."""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar, Optional, TypeVar, Union

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.common.utils import update_learning_rate

from sb3_hrl2e.common.base import (
    HierarchicalAlgorithm,
    as_schedule,
    check_fractions,
    check_learning_rates,
    check_non_negative_integers,
    check_non_negative_numbers,
    check_positive_integers,
)
from sb3_hrl2e.common.buffers import GateDatabase, HighLevelReplayBuffer
from sb3_hrl2e.common.correction import off_policy_correction
from sb3_hrl2e.common.goals import gate_score, goal_transition, intrinsic_reward
from sb3_hrl2e.common.numerics import NonFiniteError
from sb3_hrl2e.common.vectorized import without_parameter_grads
from sb3_hrl2e.hrl2e.policies import GATE_INPUTS, HierarchyState, HRL2EPolicy

SelfHRL2E = TypeVar("SelfHRL2E", bound="HRL2E")

ENSEMBLE_TARGETS = ("member_action", "own_action")


class HRL2E(HierarchicalAlgorithm):
    """HRL2E: a high-level TD3 proposing relative goals every ``c`` steps, and a ``LowLevelEnsemble``
    of K TD3 members reaching them, one member per goal chosen by ``Gates``.

    Paper: "HRL2E: Hierarchical Reinforcement Learning with Low-level Ensemble", Qin, Wang, Chen,
    IJCNN 2022 (equations and sections below are the paper's); the authors' code is
    https://github.com/qin-you/HRL2E (cited at commit 8bc8424, the last with K = 3 and Gates);
    HIRO: Nachum et al. 2018, https://arxiv.org/abs/1805.08296.

    One environment step (``_sample_action`` + ``_store_transition``) is Algorithm 1, lines 2-18;
    one ``train()`` call is lines 20-28 for the low level and the Gates (every step) and, every c
    calls, the high level.

    Choices where the paper is ambiguous (each with its alternative as an option):

    - Eq. 12, ``ensemble_target="member_action"`` (authors' code): the target of member j uses
      member j's target actor (with clipped smoothing noise) for the next action, and averages over
      all K members' target ``min(Q1, Q2)`` evaluated on that action. ``"own_action"``: each critic k
      is evaluated on its own target actor's action. With independent mini-batches both cost K x K
      target evaluations; with ``shared_minibatch=True`` and ``"own_action"`` the target is shared
      by all members and costs K.
    - Independent mini-batches per member (paper, authors' code) unless ``shared_minibatch=True``.
    - Eq. 14 is used with the sign of the text ("negative Euclidean distance"): a score is
      ``-||g_t - (f(s_{t+c}) - f(s_t))||``, higher is better, and Eq. 13 picks the argmax.
    - The low-level transition stored at a segment boundary has next goal ``h(s, g, s')`` (Eq. 5),
      not the new high-level goal: each goal is its own c-step task (Eq. 9).
    - Low-level ``done`` is the environment's termination; ``low_level_done_threshold=1.5`` adds
      the authors' "goal reached when ||g'|| <= 1.5".
    - TD3's delayed policy update (``policy_delay=2``) on both levels; the authors' code used 1.
    - Exploration noise is Gaussian and the noisy goal/action is clamped to its range (HIRO/HRL2E
      code); Algorithm 1's ``clip(N(0, sigma), -d, d)`` on the goal noise is not applied.

    Noise is expressed relative to each space's half-range (actions and goals are normalised to
    [-1, 1]); the defaults are these absolute values divided by the bound (exploration std 1 on
    both levels: HIRO code, research/efficient-hrl ``configs/base_uvf.gin`` and
    ``context/configs/hiro_xy.gin``; smoothing 0.2 clipped at 0.5: TD3's defaults, as in the
    authors' ``train_param_hiro.csv``):
    low-level exploration std 1 on the +-30 actuators -> 1/30, target smoothing std 0.2 and clip 0.5
    -> 0.2/30 and 0.5/30; high-level exploration std 1 on the +-10 goal range -> 0.1, smoothing
    0.2 and clip 0.5 -> 0.02 and 0.05.

    :param env: the task: a short name (``"AntMaze"``, ``"AntPush"``), a gymnasium id, a gymnasium
        env (wrapped in ``GoalConditionedAntWrapper`` if it isn't), or a VecEnv with one such env
    :param policy: ``"MlpPolicy"`` or an ``HRL2EPolicy`` subclass
    :param n_low_level_policies: K, the size of the low-level ensemble (paper: 3)
    :param c: steps per high-level action (paper: 10)
    :param learning_rate: critics' learning rate, both levels (paper: 1e-3); float or schedule
    :param actor_learning_rate: actors' learning rate, both levels (paper: 1e-4)
    :param gate_learning_rate: Gates' learning rate (paper: 1e-3)
    :param buffer_size: capacity of the low-level buffer, of the high-level buffer and of each gate database
    :param learning_starts: steps of uniformly random goals and actions before learning
    :param batch_size: mini-batch size N of each member and of the high level (paper: 100)
    :param gate_batch_size: mini-batch size N' of each gate (Eq. 15)
    :param tau: soft update factor (Eq. 4)
    :param gamma: discount of both levels
    :param policy_delay: critic updates per actor/target update (TD3), on each level
    :param high_level_reward_scale: factor on the Eq. 6 reward sum (authors' code: 0.1)
    :param high_level_exploration_noise: std of the goal exploration noise (normalised units)
    :param low_level_exploration_noise: std of the action exploration noise (normalised units)
    :param high_level_target_policy_noise: std of the high level's target smoothing noise
    :param high_level_target_noise_clip: clip of the high level's target smoothing noise
    :param low_level_target_policy_noise: std of the low level's target smoothing noise
    :param low_level_target_noise_clip: clip of the low level's target smoothing noise
    :param n_correction_candidates: candidates of the off-policy correction (Eq. 10/11)
    :param correction_policy_index: the fixed member u of Eq. 11
    :param gate_input: ``"state"`` (paper, G_k(s, g)) or ``"position"`` (authors' code, G_k(f(s), g))
    :param gate_learning_starts: steps of random member choice before the Gates' argmax (authors: 1e4)
    :param gate_epsilon: after the warm-up, probability of a random member instead of the argmax
    :param ensemble_target: reading of Eq. 12, ``"member_action"`` or ``"own_action"`` (see above)
    :param shared_minibatch: one mini-batch for all members instead of one each
    :param low_level_done_threshold: end the low-level episode when ``||g'|| <=`` this (None: never)
    :param policy_kwargs: extra arguments of the policy (``net_arch``, ``optimizer_class``, ...)
    :param stats_window_size: episodes averaged in the rollout logs
    :param tensorboard_log: TensorBoard log folder
    :param verbose: 0 silent, 1 training info, 2 debug
    :param seed: random seed
    :param device: torch device (``"auto"``, ``"cpu"``, ``"cuda"``)
    :param _init_setup_model: build the networks now (False when loading)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": HRL2EPolicy}
    replay_buffer_format = "HRL2E"  # HIRO's buffers are HRL2E buffers with K = 1
    replay_buffer_attributes = {"low_level": "replay_buffer", "high_level": "high_level_replay_buffer", "gates": "gate_replay_buffer"}
    replay_buffer_settings = ("n_low_level_policies", "c")
    policy: HRL2EPolicy
    replay_buffer: ReplayBuffer

    def __init__(
        self,
        env: Union[GymEnv, str, None],
        policy: Union[str, type[HRL2EPolicy]] = "MlpPolicy",
        n_low_level_policies: int = 3,
        c: int = 10,
        learning_rate: Union[float, Schedule] = 1e-3,
        actor_learning_rate: Union[float, Schedule] = 1e-4,
        gate_learning_rate: Union[float, Schedule] = 1e-3,
        buffer_size: int = 200_000,
        learning_starts: int = 5_000,
        batch_size: int = 100,
        gate_batch_size: int = 100,
        tau: float = 0.005,
        gamma: float = 0.99,
        policy_delay: int = 2,
        high_level_reward_scale: float = 0.1,
        high_level_exploration_noise: float = 0.1,
        low_level_exploration_noise: float = 1.0 / 30,
        high_level_target_policy_noise: float = 0.02,
        high_level_target_noise_clip: float = 0.05,
        low_level_target_policy_noise: float = 0.2 / 30,
        low_level_target_noise_clip: float = 0.5 / 30,
        n_correction_candidates: int = 10,
        correction_policy_index: int = 0,
        gate_input: str = "state",
        gate_learning_starts: int = 10_000,
        gate_epsilon: float = 0.0,
        ensemble_target: str = "member_action",
        shared_minibatch: bool = False,
        low_level_done_threshold: Optional[float] = None,
        policy_kwargs: Optional[dict[str, Any]] = None,
        stats_window_size: int = 100,
        tensorboard_log: Optional[str] = None,
        verbose: int = 0,
        seed: Optional[int] = None,
        device: Union[th.device, str] = "auto",
        _init_setup_model: bool = True,
    ):
        self._check_arguments(
            n_low_level_policies=n_low_level_policies,
            c=c,
            gate_learning_rate=gate_learning_rate,
            gate_batch_size=gate_batch_size,
            high_level_reward_scale=high_level_reward_scale,
            correction_policy_index=correction_policy_index,
            ensemble_target=ensemble_target,
            n_correction_candidates=n_correction_candidates,
            gate_input=gate_input,
            gate_learning_starts=gate_learning_starts,
            gate_epsilon=gate_epsilon,
            low_level_done_threshold=low_level_done_threshold,
        )
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            actor_learning_rate=actor_learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            policy_delay=policy_delay,
            high_level_exploration_noise=high_level_exploration_noise,
            low_level_exploration_noise=low_level_exploration_noise,
            high_level_target_policy_noise=high_level_target_policy_noise,
            high_level_target_noise_clip=high_level_target_noise_clip,
            low_level_target_policy_noise=low_level_target_policy_noise,
            low_level_target_noise_clip=low_level_target_noise_clip,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            seed=seed,
            device=device,
        )
        self.n_low_level_policies = n_low_level_policies
        self.c = c
        self.gate_learning_rate = gate_learning_rate
        self.gate_batch_size = gate_batch_size
        self.high_level_reward_scale = high_level_reward_scale
        self.n_correction_candidates = n_correction_candidates
        self.correction_policy_index = correction_policy_index
        self.gate_input = gate_input
        self.gate_learning_starts = gate_learning_starts
        self.gate_epsilon = gate_epsilon
        self.ensemble_target = ensemble_target
        self.shared_minibatch = shared_minibatch
        self.low_level_done_threshold = low_level_done_threshold
        if _init_setup_model:
            self._setup_model()

    @staticmethod
    def _check_arguments(
        n_low_level_policies: int,
        c: int,
        gate_learning_rate: Union[float, Schedule],
        gate_batch_size: int,
        high_level_reward_scale: float,
        correction_policy_index: int,
        ensemble_target: str,
        n_correction_candidates: int,
        gate_input: str,
        gate_learning_starts: int,
        gate_epsilon: float,
        low_level_done_threshold: Optional[float],
    ) -> None:
        """Reject bad HRL2E hyperparameters before anything is built, naming what is accepted
        (the shared TD3 settings are checked by ``HierarchicalAlgorithm``)."""
        check_positive_integers(n_low_level_policies=n_low_level_policies, c=c, gate_batch_size=gate_batch_size)
        check_non_negative_integers(correction_policy_index=correction_policy_index, gate_learning_starts=gate_learning_starts)
        if correction_policy_index >= n_low_level_policies:
            raise ValueError(
                f"correction_policy_index must be in [0, n_low_level_policies - 1] = [0, {n_low_level_policies - 1}], "
                f"got {correction_policy_index}"
            )
        if ensemble_target not in ENSEMBLE_TARGETS:
            raise ValueError(f"ensemble_target must be one of {ENSEMBLE_TARGETS}, got {ensemble_target!r}")
        if gate_input not in GATE_INPUTS:
            raise ValueError(f"gate_input must be one of {GATE_INPUTS}, got {gate_input!r}")
        if not isinstance(n_correction_candidates, (int, np.integer)) or n_correction_candidates < 2:
            raise ValueError(f"n_correction_candidates must be an integer >= 2, got {n_correction_candidates!r}")
        check_learning_rates(gate_learning_rate=gate_learning_rate)
        check_fractions(gate_epsilon=gate_epsilon)
        check_non_negative_numbers(high_level_reward_scale=high_level_reward_scale)
        if low_level_done_threshold is not None:
            check_non_negative_numbers(low_level_done_threshold=low_level_done_threshold)

    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.actor_lr_schedule = as_schedule(self.actor_learning_rate)
        self.gate_lr_schedule = as_schedule(self.gate_learning_rate)
        self.set_random_seed(self.seed)
        self.policy = self.policy_class(
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            state_dim=self.state_dim,
            goal_indices=self.goal_indices,
            goal_bound=self.goal_bound,
            c=self.c,
            n_low_level_policies=self.n_low_level_policies,
            gate_input=self.gate_input,
            actor_learning_rate=self.actor_lr_schedule(1),
            gate_learning_rate=self.gate_lr_schedule(1),
            **self.policy_kwargs,
        ).to(self.device)
        goal_dim = len(self.goal_indices)
        act_dim = self.action_space.shape[0]
        low_obs = gym.spaces.Box(-np.inf, np.inf, (self.state_dim + goal_dim,), np.float32)
        self.replay_buffer = ReplayBuffer(
            self.buffer_size, low_obs, self.action_space, self.device, n_envs=1, handle_timeout_termination=True
        )
        self.high_level_replay_buffer = HighLevelReplayBuffer(
            self.buffer_size, self.observation_space.shape[0], goal_dim, self.state_dim, act_dim, self.c, self.device
        )
        self.gate_replay_buffer = GateDatabase(
            self.buffer_size, self.n_low_level_policies, self.policy.gates.layers[0].in_features if self.policy.gates else 1, self.device
        )
        self._convert_train_freq()
        self._hierarchy_state: Optional[HierarchyState] = None
        self._new_segment()
        self._n_high_level_updates = 0
        self._member_counts = np.zeros(self.n_low_level_policies, dtype=np.int64)
        self._intrinsic_returns: deque[float] = deque(maxlen=self._stats_window_size)

    # ----- Algorithm 1, lines 2-18: acting and storing -----

    def _new_segment(self) -> None:
        """Start an empty segment buffer: states (c+1, S), actions (c, A), reward sum, length."""
        self._segment_states = np.zeros((self.c + 1, self.state_dim), dtype=np.float32)
        self._segment_actions = np.zeros((self.c, self.action_space.shape[0]), dtype=np.float32)
        self._segment_reward = 0.0
        self._segment_intrinsic_return = 0.0
        self._segment_length = 0

    def _sample_action(self, learning_starts: int, action_noise: Any = None, n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        warmup = self.num_timesteps < learning_starts
        obs = th.as_tensor(self._last_obs, device=self.device)
        starts = self._hierarchy_state is None or self._hierarchy_state.steps_left[0] <= 0
        with th.no_grad():
            buffer_action, self._hierarchy_state = self.policy.step_hierarchy(
                obs,
                self._hierarchy_state,
                None,
                goal_noise=self.high_level_exploration_noise,
                action_noise=self.low_level_exploration_noise,
                random_goal=warmup,
                random_action=warmup,
                member_epsilon=1.0 if self.num_timesteps < self.gate_learning_starts else self.gate_epsilon,
            )
        if starts:
            self._begin_segment(self._last_obs[0])
        return self.policy.unscale_action(buffer_action), buffer_action

    def _begin_segment(self, obs: np.ndarray) -> None:
        """Remember what the new high-level transition starts from (Algorithm 1, line 3)."""
        self._new_segment()
        self._segment_obs = obs.copy()
        self._segment_goal = self._hierarchy_state.goal[0].copy()
        self._segment_member = int(self._hierarchy_state.member[0])
        self._segment_states[0] = obs[: self.state_dim]
        self._member_counts[self._segment_member] += 1

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray,
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        next_obs = new_obs.copy()
        if dones[0] and infos[0].get("terminal_observation") is not None:
            next_obs[0] = infos[0]["terminal_observation"]
        if not (np.isfinite(reward).all() and np.isfinite(next_obs).all()):
            raise NonFiniteError(
                f"the environment returned a non-finite reward {reward.tolist()} or observation at step "
                f"{self.num_timesteps}: training stopped before it reached the buffers"
            )
        terminated = bool(dones[0]) and not infos[0].get("TimeLimit.truncated", False)
        state, next_state = self._last_obs[:, : self.state_dim], next_obs[:, : self.state_dim]
        position, next_position = state[:, self.goal_indices], next_state[:, self.goal_indices]
        goal = self._hierarchy_state.goal
        low_reward = intrinsic_reward(position, goal, next_position)  # Eq. 8
        next_goal = goal_transition(position, goal, next_position)  # Eq. 5
        low_done = np.array([terminated])
        if self.low_level_done_threshold is not None:
            low_done |= np.linalg.norm(next_goal, axis=-1) <= self.low_level_done_threshold
        replay_buffer.add(
            np.concatenate([state, goal], axis=-1),
            np.concatenate([next_state, next_goal], axis=-1),
            buffer_action,
            low_reward,
            low_done,
            infos,
        )
        self._segment_length += 1
        self._segment_states[self._segment_length] = next_state[0]
        self._segment_actions[self._segment_length - 1] = buffer_action[0]
        self._segment_reward += float(reward[0])
        self._segment_intrinsic_return += float(low_reward[0])
        if dones[0] or self._segment_length == self.c:
            self._end_segment(next_obs[0], terminated)
        if dones[0]:
            self._hierarchy_state = self._hierarchy_state._replace(steps_left=np.zeros(1, dtype=np.int64))
        self._last_obs = new_obs

    def _end_segment(self, final_obs: np.ndarray, terminated: bool) -> None:
        """Store the high-level transition (line 11) and the gate sample (line 12) of a finished segment."""
        bound = np.asarray(self.goal_bound, dtype=np.float32)
        self._intrinsic_returns.append(self._segment_intrinsic_return)
        self.high_level_replay_buffer.add(
            self._segment_obs,
            self._segment_goal / bound,
            self.high_level_reward_scale * self._segment_reward,  # Eq. 6, scaled as in the authors' code
            final_obs,
            terminated,
            self._segment_states,
            self._segment_actions,
            self._segment_length,
        )
        if self.policy.gates is not None:
            start = self._segment_states[0]
            final = self._segment_states[self._segment_length]
            score = gate_score(start[self.goal_indices], self._segment_goal, final[self.goal_indices])  # Eq. 14
            features = self.policy.gate_features(th.as_tensor(start), th.as_tensor(self._segment_goal))
            self.gate_replay_buffer.add(self._segment_member, features.numpy(), float(score))

    # ----- Algorithm 1, lines 20-28: training -----

    def _update_learning_rate(self, optimizers: Any = None) -> None:
        progress = self._current_progress_remaining
        policy = self.policy
        critic_lr, actor_lr = self.lr_schedule(progress), self.actor_lr_schedule(progress)
        for optimizer in (policy.high_level_critic.optimizer, policy.low_level_critic.optimizer):
            update_learning_rate(optimizer, critic_lr)
        for optimizer in (policy.high_level_actor.optimizer, policy.low_level_actor.optimizer):
            update_learning_rate(optimizer, actor_lr)
        if policy.gates is not None:
            update_learning_rate(policy.gates.optimizer, self.gate_lr_schedule(progress))
        self.logger.record("train/learning_rate", critic_lr)
        self.logger.record("train/actor_learning_rate", actor_lr)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate()
        logs: dict[str, list[float]] = {}
        for _ in range(gradient_steps):
            self._n_updates += 1
            for key, value in self._train_low_level(batch_size).items():
                logs.setdefault(key, []).append(value)
            if self.policy.gates is not None:
                logs.setdefault("train/gates/loss", []).append(self._train_gates())
            if self._n_updates % self.c == 0 and self.high_level_replay_buffer.size() >= batch_size:
                for key, value in self._train_high_level(batch_size).items():
                    logs.setdefault(key, []).append(value)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in logs.items():
            self.logger.record(key, float(np.mean(values)))
        if self._intrinsic_returns:
            self.logger.record("rollout/low_level_intrinsic_return", float(np.mean(self._intrinsic_returns)))
        chosen = self._member_counts / max(1, self._member_counts.sum())
        for k, fraction in enumerate(chosen):
            self.logger.record(f"train/low/member_{k}_chosen", float(fraction))

    def _low_level_batch(self, batch_size: int) -> tuple[th.Tensor, ...]:
        """Sample the members' mini-batches: observations ``(s, g)``, actions and next observations
        (K, B, .), rewards and dones (K, B); with ``shared_minibatch`` one batch (B, .) and (B,)."""
        k = self.n_low_level_policies
        n = batch_size if self.shared_minibatch else k * batch_size
        data = self.replay_buffer.sample(n)
        obs, actions, next_obs = data.observations, data.actions, data.next_observations
        rewards, dones = data.rewards.squeeze(-1), data.dones.squeeze(-1)
        if not self.shared_minibatch:
            obs, actions, next_obs = (x.view(k, batch_size, -1) for x in (obs, actions, next_obs))
            rewards, dones = rewards.view(k, batch_size), dones.view(k, batch_size)
        return obs, actions, next_obs, rewards, dones

    def _low_level_target(self, next_obs: th.Tensor, rewards: th.Tensor, dones: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """Eq. 12: ensemble-averaged clipped double-Q target, (K, B) or shared (B,); and the spread
        (std over members) of the members' target min-Q."""
        policy, k = self.policy, self.n_low_level_policies
        if self.ensemble_target == "member_action":
            next_actions = policy.low_level_actor_target(next_obs)  # (K, B, A): member j's action on its batch
            noise = (th.randn_like(next_actions) * self.low_level_target_policy_noise).clamp(
                -self.low_level_target_noise_clip, self.low_level_target_noise_clip
            )
            next_actions = (next_actions + noise).clamp(-1, 1)
            per_member_obs = next_obs.expand(k, -1, -1) if next_obs.dim() == 2 else next_obs
            batch = per_member_obs.shape[1]
            inputs = th.cat([per_member_obs, next_actions], dim=-1).reshape(k * batch, -1)
            q = policy.low_level_q(inputs, target=True).view(2, k, k, batch)  # twin, critic k, batch j, sample
            min_q = q.min(dim=0).values  # (K critics, K batches, B)
            target_q = min_q.mean(dim=0)  # Eq. 12: mean over the K members -> (K batches, B)
            spread = min_q.std(dim=0, correction=0).mean()
        else:
            flat_obs = next_obs.reshape(-1, next_obs.shape[-1])  # (N, D) every member's batch
            next_actions = policy.low_level_actor_target(flat_obs)  # (K, N, A): actor k on every batch
            noise = (th.randn_like(next_actions) * self.low_level_target_policy_noise).clamp(
                -self.low_level_target_noise_clip, self.low_level_target_noise_clip
            )
            next_actions = (next_actions + noise).clamp(-1, 1)
            inputs = th.cat([flat_obs.expand(k, -1, -1), next_actions], dim=-1)
            min_q = policy.low_level_q(inputs, target=True).min(dim=0).values  # (K critics, N)
            target_q = min_q.mean(dim=0).view(next_obs.shape[:-1])  # Eq. 12: mean over the K members
            spread = min_q.std(dim=0, correction=0).mean()
        return rewards + (1 - dones) * self.gamma * target_q, spread

    def _train_low_level(self, batch_size: int) -> dict[str, float]:
        """One TD3 update of all K members together (Algorithm 1, lines 25-26)."""
        policy, k = self.policy, self.n_low_level_policies
        obs, actions, next_obs, rewards, dones = self._low_level_batch(batch_size)
        with th.no_grad():
            target, spread = self._low_level_target(next_obs, rewards, dones)
        current_q = policy.low_level_q(th.cat([obs, actions], dim=-1))  # (2, K, B)
        # Eq. 2 per member and twin; summed over members so each member gets its own loss's gradient.
        critic_loss = ((current_q - target) ** 2).mean(dim=-1).sum()
        logs = {
            "train/low/critic_loss": self._gradient_step(policy.low_level_critic, critic_loss, "low-level critic loss") / k,
            "train/low/q_spread": spread.item(),
        }
        if self._n_updates % self.policy_delay == 0:
            per_member_obs = obs.expand(k, -1, -1) if obs.dim() == 2 else obs
            pi = policy.low_level_actor(per_member_obs)  # (K, B, A)
            with without_parameter_grads(policy.low_level_critic) as critic:
                q1 = critic(th.cat([per_member_obs, pi], dim=-1), members=slice(0, k))  # (K, B, 1)
            actor_loss = -q1.mean(dim=(1, 2)).sum()  # Eq. 3 for every member, summed over members
            logs["train/low/actor_loss"] = self._gradient_step(policy.low_level_actor, actor_loss, "low-level actor loss") / k
            self._soft_update(  # Eq. 4
                (policy.low_level_critic, policy.low_level_critic_target), (policy.low_level_actor, policy.low_level_actor_target)
            )
        return logs

    def _train_gates(self) -> float:
        """Eq. 15: each gate regresses its own member's scores, on N' samples of its own database."""
        gates = self.policy.gates
        data = self.gate_replay_buffer.sample(self.gate_batch_size)
        predicted = gates(data.inputs)  # (K, N', 1)
        per_gate = ((data.scores - predicted) ** 2).mean(dim=(1, 2))  # Eq. 15
        loss = (per_gate * data.valid).sum()
        return self._gradient_step(gates, loss, "gates loss") / max(1, int(data.valid.sum()))

    def _train_high_level(self, batch_size: int) -> dict[str, float]:
        """Off-policy correction (Eq. 11) of a mini-batch, then one TD3 update (Eq. 1-4) (lines 21-23)."""
        policy = self.policy
        self._n_high_level_updates += 1
        data = self.high_level_replay_buffer.sample(batch_size)
        u = self.correction_policy_index
        with th.no_grad():
            corrected = off_policy_correction(
                lambda x: policy.low_level_actor(x, members=slice(u, u + 1))[0],
                data.states,
                data.actions,
                data.mask,
                data.goals * policy.goal_scale,
                self.goal_indices,
                policy.goal_scale,
                self.n_correction_candidates,
            )
            goals = corrected.goals / policy.goal_scale
            next_goals = policy.high_level_actor_target(data.next_observations)[0]
            noise = (th.randn_like(next_goals) * self.high_level_target_policy_noise).clamp(
                -self.high_level_target_noise_clip, self.high_level_target_noise_clip
            )
            next_goals = (next_goals + noise).clamp(-1, 1)
            next_q = policy.high_level_q(data.next_observations, next_goals, target=True).min(dim=0).values
            target = data.rewards.squeeze(-1) + (1 - data.dones.squeeze(-1)) * self.gamma * next_q  # Eq. 1
        current_q = policy.high_level_q(data.observations, goals)  # (2, B)
        critic_loss = ((current_q - target) ** 2).mean(dim=-1).sum()  # Eq. 2 on the corrected goals
        logs = {
            "train/high/critic_loss": self._gradient_step(policy.high_level_critic, critic_loss, "high-level critic loss"),
            "train/high/correction_changed": corrected.changed.float().mean().item(),
        }
        if self._n_high_level_updates % self.policy_delay == 0:
            pi = policy.high_level_actor(data.observations)[0]
            with without_parameter_grads(policy.high_level_critic) as critic:
                actor_loss = -critic(th.cat([data.observations, pi], dim=-1), members=slice(0, 1)).mean()  # Eq. 3
            logs["train/high/actor_loss"] = self._gradient_step(policy.high_level_actor, actor_loss, "high-level actor loss")
            self._soft_update(  # Eq. 4
                (policy.high_level_critic, policy.high_level_critic_target), (policy.high_level_actor, policy.high_level_actor_target)
            )
        return logs

    # ----- learning, saving, loading -----

    def _setup_learn(self, total_timesteps: int, callback: Any = None, reset_num_timesteps: bool = True, tb_log_name: str = "run", progress_bar: bool = False):
        fresh_env = reset_num_timesteps or self._last_obs is None
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if fresh_env:
            self._hierarchy_state = None
            self._new_segment()
        return result

    def learn(
        self: SelfHRL2E,
        total_timesteps: int,
        callback: Any = None,
        log_interval: int = 4,
        tb_log_name: str = "HRL2E",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfHRL2E:
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + [
            "high_level_replay_buffer",
            "gate_replay_buffer",
            "actor_lr_schedule",
            "gate_lr_schedule",
            "_hierarchy_state",
            "_segment_obs",
            "_segment_goal",
            "_segment_member",
            "_segment_states",
            "_segment_actions",
            "_segment_reward",
            "_segment_intrinsic_return",
            "_intrinsic_returns",
            "_segment_length",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        names = ["policy"] + [
            f"policy.{net}.optimizer"
            for net in ("high_level_actor", "high_level_critic", "low_level_actor", "low_level_critic")
        ]
        if self.n_low_level_policies > 1:
            names.append("policy.gates.optimizer")
        return names, []
