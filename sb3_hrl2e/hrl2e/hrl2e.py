"""HRL2E: Hierarchical Reinforcement Learning with Low-level Ensemble (Qin, Wang, Chen, IJCNN 2022)."""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar, Optional, TypeVar, Union

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.common.utils import update_learning_rate

from sb3_hrl2e.common.base import (
    HierarchicalAlgorithm,
    as_schedule,
    check_fractions,
    check_learning_rates,
    check_non_negative_integers,
    check_non_negative_numbers,
    check_one_of,
    check_positive_integers,
)
from sb3_hrl2e.common.buffers import GateDatabase, HighLevelReplayBuffer
from sb3_hrl2e.common.correction import CORRECTION_VARIANTS, authors_off_policy_correction, off_policy_correction
from sb3_hrl2e.common.goals import gate_score, goal_transition, intrinsic_reward, projected_displacement
from sb3_hrl2e.common.numerics import NonFiniteError
from sb3_hrl2e.hrl2e.sequential import check_plain_adam, sequential_targets
from sb3_hrl2e.hrl2e.policies import (
    CRITIC_INPUT_UNITS,
    ENSEMBLE_TARGETS,
    ENSEMBLE_UPDATES,
    GATE_INPUTS,
    TARGET_NOISE_DRAWS,
    HierarchyState,
    HRL2EPolicy,
)

SelfHRL2E = TypeVar("SelfHRL2E", bound="HRL2E")

# Version 0.1.0 kept every network as an attribute of the policy; they now live in its modules.
V0_1_NAMES = {
    "high_level_actor_target.": "high_level.actor_target.",
    "high_level_critic_target.": "high_level.critic_target.",
    "low_level_actor_target.": "low_level.actor_target.",
    "low_level_critic_target.": "low_level.critic_target.",
    "high_level_actor.": "high_level.actor.",
    "high_level_critic.": "high_level.critic.",
    "low_level_actor.": "low_level.actor.",
    "low_level_critic.": "low_level.critic.",
    "gates.layers.": "gates.scorers.layers.",
}


def _renamed(name: str) -> str:
    """Today's name of a version 0.1.0 parameter or optimizer name (others unchanged)."""
    for old, new in V0_1_NAMES.items():
        if name.startswith(old):
            return new + name[len(old):]
        if name.startswith("policy." + old):
            return "policy." + new + name[len("policy." + old):]
    return name


def upgrade_v0_1_parameters(params: dict[str, Any]) -> dict[str, Any]:
    """Parameters of a saved agent (``{"policy": state_dict, "policy.<net>.optimizer": state}``) with
    version 0.1.0's names mapped to today's; today's parameters come back unchanged."""
    upgraded = {_renamed(name): value for name, value in params.items()}
    if "policy" in upgraded:
        upgraded["policy"] = {_renamed(key): tensor for key, tensor in upgraded["policy"].items()}
    return upgraded

WARMUP_GOAL_DISTRIBUTIONS = ("uniform", "normal")
GATE_SCORE_LABELS = {"distance": gate_score, "dcos": projected_displacement}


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
    - Eq. 12's targets of all members from the same target critics (``ensemble_update=
      "simultaneous"``, the paper's formula); ``"sequential"`` is the authors' order, where member
      k's target already sees members 0..k-1's soft-updated target critics (``ensemble.py``
      ``en_update`` ~lines 88-131; :mod:`sb3_hrl2e.hrl2e.sequential`; found by
      ``scripts/differential_check.py``). It costs K - 1 extra critic and target passes per update.
    - Eq. 14 is used with the sign of the text ("negative Euclidean distance"): a score is
      ``-||g_t - (f(s_{t+c}) - f(s_t))||``, higher is better, and Eq. 13 picks the argmax.
    - The low-level transition stored at a segment boundary has next goal ``h(s, g, s')`` (Eq. 5),
      not the new high-level goal: each goal is its own c-step task (Eq. 9).
    - Low-level ``done`` is the environment's termination; ``low_level_done_threshold=1.5`` adds
      the authors' ``done_judge_low``: done when the goal *before* the step has ``||g_t|| <= 1.5``.
    - High-level ``done`` is the environment's termination; ``high_level_done_on_success=True`` is
      the authors' ``done_h``: a segment that ends in a success state is terminal for the high
      level's target even when the episode goes on.
    - TD3's delayed policy update (``policy_delay=2``) on both levels; the authors' code used 1.
    - Warm-up (``learning_starts`` steps, not in Algorithm 1): uniform actions and goals drawn
      uniformly from the goal range (``warmup_goal_distribution="uniform"``) or, as the authors,
      ``N(0, 1) * bound`` clipped to the range (``"normal"``).
    - Gates (Eq. 13-15): for ``gate_learning_starts`` steps after the warm-up each goal gets a
      uniformly random member and the Gates are not trained (authors' code: 1e4 steps); after it,
      a random member with probability ``gate_epsilon`` (authors: 0.5) else the argmax. Gate
      samples (line 12) are stored only for segments after the warm-up, whose actions came from the
      member (authors' code); the Gates are trained every ``gate_train_freq`` updates (paper,
      Algorithm 1 line 26: every update, lr 1e-3; authors: every 3c steps, lr 1e-4).
    - Exploration noise is Gaussian and the noisy goal/action is clamped to its range (HIRO/HRL2E
      code); Algorithm 1's ``clip(N(0, sigma), -d, d)`` on the goal noise is not applied.

    Four options reproduce the authors' code (github qin-you/HRL2E at 8bc8424) where it departs
    from the paper's text or from HIRO; the defaults keep the paper and the correct correction, the
    zoo's presets of the paper's tasks use the authors' values:

    - ``correction_variant``: ``"hiro"`` (Eq. 11 per sample, member u's online actor) or
      ``"authors"`` (``correction_before_train`` scores every sample on sample 0's states, centres
      the candidates on ``f(s^i_{t+c}) - f(s^0_t)`` unclipped, with member u's *target* actor;
      see :func:`~sb3_hrl2e.common.correction.authors_off_policy_correction`).
    - ``critic_input_units``: ``"normalized"`` (actions and goals in [-1, 1]) or ``"env"`` (the
      critics' action and goal inputs multiplied by their bounds, as ``network.py`` ``CriticLow`` /
      ``CriticHigh``; the networks are otherwise the same).
    - ``gate_score_label``: ``"distance"`` (Eq. 14) or ``"dcos"`` (``gate_score_cal``: the achieved
      displacement projected on the goal direction).
    - ``target_noise_draw``: ``"per_sample"`` (TD3) or ``"per_batch"`` (one smoothing-noise vector
      per mini-batch of each network, ``ensemble.py`` ~line 101, ``hiro.py`` ~line 382).

    Speed: the K members are stacked (one batched matmul per layer, ``sb3_hrl2e.common.vectorized``),
    and ``train()`` runs with subnormal floats flushed to zero on its thread and zeroed in the
    optimizers' state every 100 updates (``sb3_hrl2e.common.numerics``): values below 1.2e-38
    become 0, which keeps dead ReLU units from slowing the CPU down as training goes on.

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
    :param gate_learning_starts: steps after ``learning_starts`` of random member choice, before the
        Gates are trained and used (authors: 1e4)
    :param gate_epsilon: after the Gates' warm-up, probability of a random member instead of the argmax
    :param gate_train_freq: low-level updates per Gates update (paper: 1; authors: 3c = 30)
    :param warmup_goal_distribution: goals of the ``learning_starts`` warm-up, ``"uniform"`` over the
        goal range or ``"normal"`` (authors: ``N(0, 1) * bound``, clipped)
    :param ensemble_target: reading of Eq. 12, ``"member_action"`` or ``"own_action"`` (see above)
    :param shared_minibatch: one mini-batch for all members instead of one each
    :param ensemble_update: ``"simultaneous"`` (Eq. 12) or ``"sequential"`` (authors' member order, see above)
    :param correction_variant: ``"hiro"`` (Eq. 11) or ``"authors"`` (their code, see above)
    :param critic_input_units: ``"normalized"`` or ``"env"`` (the authors' critics' input units)
    :param gate_score_label: ``"distance"`` (Eq. 14) or ``"dcos"`` (the authors' gate label)
    :param target_noise_draw: ``"per_sample"`` (TD3) or ``"per_batch"`` (authors' code) target smoothing noise
    :param low_level_done_threshold: low-level ``done`` when the goal before the step has
        ``||g_t|| <=`` this (authors: 1.5; None: never)
    :param high_level_done_on_success: a segment ending in a success state is terminal for the high
        level (authors' code), even if the episode continues
    :param policy_kwargs: extra arguments of the policy (``net_arch``, ``optimizer_class``, ...)
    :param stats_window_size: episodes averaged in the rollout logs
    :param tensorboard_log: TensorBoard log folder
    :param verbose: 0 silent, 1 training info, 2 debug
    :param seed: random seed of the run: env, warm-up, exploration, sampling, draws (and the
        networks' initial weights unless ``init_seed`` is set)
    :param init_seed: seed of the networks' initial weights alone (None: ``seed``); the run's other
        random draws are the same whatever it is
    :param device: torch device (``"auto"``, ``"cpu"``, ``"cuda"``)
    :param _init_setup_model: build the networks now (False when loading)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": HRL2EPolicy}
    replay_buffer_format = "HRL2E"  # HIRO's buffers are HRL2E buffers with K = 1
    replay_buffer_attributes = {"low_level": "replay_buffer", "high_level": "high_level_replay_buffer", "gates": "gate_replay_buffer"}
    replay_buffer_settings = ("n_low_level_policies", "c", "gate_input")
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
        gate_train_freq: int = 1,
        warmup_goal_distribution: str = "uniform",
        ensemble_target: str = "member_action",
        shared_minibatch: bool = False,
        ensemble_update: str = "simultaneous",
        correction_variant: str = "hiro",
        critic_input_units: str = "normalized",
        gate_score_label: str = "distance",
        target_noise_draw: str = "per_sample",
        low_level_done_threshold: Optional[float] = None,
        high_level_done_on_success: bool = False,
        policy_kwargs: Optional[dict[str, Any]] = None,
        stats_window_size: int = 100,
        tensorboard_log: Optional[str] = None,
        verbose: int = 0,
        seed: Optional[int] = None,
        init_seed: Optional[int] = None,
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
            gate_train_freq=gate_train_freq,
            warmup_goal_distribution=warmup_goal_distribution,
            low_level_done_threshold=low_level_done_threshold,
        )
        check_one_of("correction_variant", correction_variant, CORRECTION_VARIANTS)
        check_one_of("ensemble_update", ensemble_update, ENSEMBLE_UPDATES)
        if ensemble_update == "sequential" and ensemble_target != "member_action":
            raise ValueError(
                f"ensemble_update='sequential' is the authors' order and takes their reading of Eq. 12, "
                f"ensemble_target='member_action'; got ensemble_target={ensemble_target!r}"
            )
        check_one_of("critic_input_units", critic_input_units, CRITIC_INPUT_UNITS)
        check_one_of("gate_score_label", gate_score_label, tuple(GATE_SCORE_LABELS))
        check_one_of("target_noise_draw", target_noise_draw, TARGET_NOISE_DRAWS)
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
            init_seed=init_seed,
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
        self.gate_train_freq = gate_train_freq
        self.warmup_goal_distribution = warmup_goal_distribution
        self.ensemble_target = ensemble_target
        self.shared_minibatch = shared_minibatch
        self.ensemble_update = ensemble_update
        self.correction_variant = correction_variant
        self.critic_input_units = critic_input_units
        self.gate_score_label = gate_score_label
        self.target_noise_draw = target_noise_draw
        self.low_level_done_threshold = low_level_done_threshold
        self.high_level_done_on_success = high_level_done_on_success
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
        gate_train_freq: int,
        warmup_goal_distribution: str,
        low_level_done_threshold: Optional[float],
    ) -> None:
        """Reject bad HRL2E hyperparameters before anything is built, naming what is accepted
        (the shared TD3 settings are checked by ``HierarchicalAlgorithm``)."""
        check_positive_integers(
            n_low_level_policies=n_low_level_policies, c=c, gate_batch_size=gate_batch_size, gate_train_freq=gate_train_freq
        )
        check_non_negative_integers(correction_policy_index=correction_policy_index, gate_learning_starts=gate_learning_starts)
        if correction_policy_index >= n_low_level_policies:
            raise ValueError(
                f"correction_policy_index must be in [0, n_low_level_policies - 1] = [0, {n_low_level_policies - 1}], "
                f"got {correction_policy_index}"
            )
        check_one_of("ensemble_target", ensemble_target, ENSEMBLE_TARGETS)
        check_one_of("gate_input", gate_input, GATE_INPUTS)
        check_one_of("warmup_goal_distribution", warmup_goal_distribution, WARMUP_GOAL_DISTRIBUTIONS)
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
        with self._initialisation_seeded():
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
                critic_input_units=self.critic_input_units,
                target_noise_draw=self.target_noise_draw,
                actor_learning_rate=self.actor_lr_schedule(1),
                gate_learning_rate=self.gate_lr_schedule(1),
                **self.policy_kwargs,
            ).to(self.device)
        if self.ensemble_update == "sequential":
            check_plain_adam(self.policy.low_level.critic.optimizer)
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
            self.buffer_size, self.n_low_level_policies, self.policy.gates.input_dim if self.policy.gates else 1, self.device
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
                random_goal_distribution=self.warmup_goal_distribution,
                random_action=warmup,
                member_epsilon=self.gate_epsilon if self._gates_in_use else 1.0,
            )
        if starts:
            self._begin_segment(self._last_obs[0], warmup)
        return self.policy.unscale_action(buffer_action), buffer_action

    @property
    def _gates_in_use(self) -> bool:
        """Whether the Gates' warm-up (``gate_learning_starts`` steps after ``learning_starts``) is over."""
        return self.num_timesteps >= self.learning_starts + self.gate_learning_starts

    def _begin_segment(self, obs: np.ndarray, warmup: bool) -> None:
        """Remember what the new high-level transition starts from (Algorithm 1, line 3)."""
        self._new_segment()
        self._segment_in_warmup = warmup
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
            low_done |= np.linalg.norm(goal, axis=-1) <= self.low_level_done_threshold  # authors' done_judge_low(g_t)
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
            success = self.high_level_done_on_success and bool(infos[0].get("is_success", False))
            self._end_segment(next_obs[0], terminated or success)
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
        if self.policy.gates is not None and not self._segment_in_warmup:
            start = self._segment_states[0]
            final = self._segment_states[self._segment_length]
            label = GATE_SCORE_LABELS[self.gate_score_label]  # Eq. 14 (or the authors' d cos)
            score = label(start[self.goal_indices], self._segment_goal, final[self.goal_indices])
            features = self.policy.gates.features(th.as_tensor(start), th.as_tensor(self._segment_goal))
            self.gate_replay_buffer.add(self._segment_member, features.numpy(), float(score))

    # ----- Algorithm 1, lines 20-28: training -----

    def _update_learning_rate(self, optimizers: Any = None) -> None:
        progress = self._current_progress_remaining
        policy = self.policy
        critic_lr, actor_lr = self.lr_schedule(progress), self.actor_lr_schedule(progress)
        for level in (policy.high_level, policy.low_level):
            update_learning_rate(level.critic.optimizer, critic_lr)
            update_learning_rate(level.actor.optimizer, actor_lr)
        if policy.gates is not None:
            update_learning_rate(policy.gates.optimizer, self.gate_lr_schedule(progress))
        self.logger.record("train/learning_rate", critic_lr)
        self.logger.record("train/actor_learning_rate", actor_lr)

    def _gradient_update(self, batch_size: int) -> dict[str, float]:
        """One update (Algorithm 1, lines 20-28): the low level, the Gates every ``gate_train_freq``
        updates after their warm-up, the high level every c updates."""
        logs = self._train_low_level(batch_size)
        if self.policy.gates is not None and self._gates_in_use and self._n_updates % self.gate_train_freq == 0:
            logs["train/gates/loss"] = self._train_gates()
        if self._n_updates % self.c == 0 and self.high_level_replay_buffer.size() >= batch_size:
            logs.update(self._train_high_level(batch_size))
        return logs

    def _record_train_stats(self) -> None:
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

    def _train_low_level(self, batch_size: int) -> dict[str, float]:
        """One TD3 update of all K members together (Algorithm 1, lines 25-26)."""
        ensemble, k = self.policy.low_level, self.n_low_level_policies
        obs, actions, next_obs, rewards, dones = self._low_level_batch(batch_size)
        noise = (self.low_level_target_policy_noise, self.low_level_target_noise_clip)
        soft_updates = self._n_updates % self.policy_delay == 0
        if self.ensemble_update == "sequential" and soft_updates and k > 1:
            if obs.dim() == 2:  # one shared batch: each member's copy of it
                obs, actions, next_obs = (x.expand(k, -1, -1) for x in (obs, actions, next_obs))
                rewards, dones = rewards.expand(k, -1), dones.expand(k, -1)
            # Eq. 12 member by member, each after the earlier members' Eq. 4 (the authors' order)
            target, spread = sequential_targets(ensemble, obs, actions, next_obs, rewards, dones, self.gamma, *noise, self.tau)
        else:
            with th.no_grad():
                target, spread = ensemble.target(  # Eq. 12: ensemble-averaged clipped double-Q target
                    next_obs, rewards, dones, self.gamma, *noise, self.ensemble_target,
                )
        critic_loss = ensemble.critic_loss(obs, actions, target)  # Eq. 2, per member and twin
        logs = {
            "train/low/critic_loss": self._gradient_step(ensemble.critic, critic_loss, "low-level critic loss") / k,
            "train/low/q_spread": spread.item(),
        }
        if soft_updates:
            actor_loss = ensemble.actor_loss(obs)  # Eq. 3 for every member
            logs["train/low/actor_loss"] = self._gradient_step(ensemble.actor, actor_loss, "low-level actor loss") / k
            self._soft_update((ensemble.critic, ensemble.critic_target), (ensemble.actor, ensemble.actor_target))  # Eq. 4
        return logs

    def _train_gates(self) -> float:
        """Eq. 15: each gate regresses its own member's scores, on N' samples of its own database."""
        gates = self.policy.gates
        loss, n_valid = gates.loss(self.gate_replay_buffer.sample(self.gate_batch_size))  # Eq. 15
        return self._gradient_step(gates, loss, "gates loss") / max(1, n_valid)

    def _train_high_level(self, batch_size: int) -> dict[str, float]:
        """Off-policy correction (Eq. 11) of a mini-batch, then one TD3 update (Eq. 1-4) (lines 21-23)."""
        policy, high = self.policy, self.policy.high_level
        self._n_high_level_updates += 1
        data = self.high_level_replay_buffer.sample(batch_size)
        u, authors = self.correction_policy_index, self.correction_variant == "authors"
        correction = authors_off_policy_correction if authors else off_policy_correction  # Eq. 10/11
        with th.no_grad():
            corrected = correction(
                lambda x: policy.low_level.act(x, members=slice(u, u + 1), target=authors)[0],
                data.states,
                data.actions,
                data.mask,
                data.goals * policy.goal_scale,
                self.goal_indices,
                policy.goal_scale,
                self.n_correction_candidates,
            )
            goals = corrected.goals / policy.goal_scale
            target = high.target(  # Eq. 1
                data.next_observations, data.rewards.squeeze(-1), data.dones.squeeze(-1), self.gamma,
                self.high_level_target_policy_noise, self.high_level_target_noise_clip,
            )
        critic_loss = high.critic_loss(data.observations, goals, target)  # Eq. 2 on the corrected goals
        logs = {
            "train/high/critic_loss": self._gradient_step(high.critic, critic_loss, "high-level critic loss"),
            "train/high/correction_changed": corrected.changed.float().mean().item(),
        }
        if self._n_high_level_updates % self.policy_delay == 0:
            actor_loss = high.actor_loss(data.observations)  # Eq. 3
            logs["train/high/actor_loss"] = self._gradient_step(high.actor, actor_loss, "high-level actor loss")
            self._soft_update((high.critic, high.critic_target), (high.actor, high.actor_target))  # Eq. 4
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
            "_segment_in_warmup",
            "_segment_states",
            "_segment_actions",
            "_segment_reward",
            "_segment_intrinsic_return",
            "_intrinsic_returns",
            "_segment_length",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        names = ["policy"] + [
            f"policy.{level}.{net}.optimizer" for level in ("high_level", "low_level") for net in ("actor", "critic")
        ]
        if self.n_low_level_policies > 1:
            names.append("policy.gates.optimizer")
        return names, []

    def set_parameters(self, load_path_or_dict: Any, exact_match: bool = True, device: Union[th.device, str] = "auto") -> None:
        """SB3's ``set_parameters``, also for parameters saved by version 0.1.0 (networks as policy
        attributes ``high_level_actor``, ..., ``gates``), which are renamed to today's modules."""
        if not isinstance(load_path_or_dict, dict):
            _, load_path_or_dict, _ = load_from_zip_file(load_path_or_dict, device=device)
        super().set_parameters(upgrade_v0_1_parameters(load_path_or_dict), exact_match, device)
