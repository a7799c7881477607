"""HAC: Hierarchical Actor-Critic (Levy, Konidaris, Platt, Saenko, ICLR 2019), two levels, TD3 per level."""

from __future__ import annotations

import math

from collections import deque
from typing import Any, ClassVar, Optional, Sequence, TypeVar, Union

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
    check_non_negative_integers,
    check_non_negative_numbers,
    check_positive_integers,
    check_positive_numbers,
    mean_logs,
)
from sb3_hrl2e.common.vectorized import without_parameter_grads
from sb3_hrl2e.hac.policies import Q_OUTPUTS, HACPolicy, HACState
from sb3_hrl2e.hac.transitions import (
    Transition,
    high_level_segment_transitions,
    hindsight_goal_transitions,
    low_level_action_transitions,
    sample_hindsight_indices,
)

SelfHAC = TypeVar("SelfHAC", bound="HAC")

# gymnasium-robotics mazes count success within 0.45 of the desired goal
# (gymnasium_robotics/envs/maze/maze_v4.py, ``compute_terminated``).
ROBOTICS_MAZE_SUCCESS_DISTANCE = 0.45


def default_subgoal_range(unwrapped: Any, end_goal: Optional[np.ndarray], goal_bound: Sequence[float]) -> tuple[list[float], list[float]]:
    """The absolute subgoal range (low, high) of a maze task, each of length G.

    - HIRO mazes (``maze_map`` and ``cell_xy``): in the plane, the box of the non-wall cells'
      centres widened by half a cell (AntMaze: [-4, 20]^2, HIRO's goal range; AntPush: [-12, 12] x
      [-4, 20]; AntFall: [-4, 12] x [-4, 28]); a goal dimension beyond the plane (AntFall's z) as
      in the last case below (AntFall: [-0.5, 5], from the ground up past the target's 4.5).
    - gymnasium-robotics mazes (``maze`` with ``x_map_center``): the inner area, the map without
      its border walls.
    - otherwise: the box spanning the origin and the end goal (the start, on our tasks), widened by
      the relative subgoal bound ``goal_bound``.
    """
    bound = np.asarray(goal_bound, dtype=np.float64)
    anchor = np.zeros_like(bound) if end_goal is None else np.asarray(end_goal, dtype=np.float64)
    low, high = np.minimum(0, anchor) - bound, np.maximum(0, anchor) + bound
    maze_map, cell_xy = getattr(unwrapped, "maze_map", None), getattr(unwrapped, "cell_xy", None)
    maze = getattr(unwrapped, "maze", None)
    if maze_map is not None and callable(cell_xy) and len(bound) >= 2:
        centres = np.array([cell_xy(i, j) for i, row in enumerate(maze_map) for j, cell in enumerate(row) if cell != 1])
        half = float(getattr(unwrapped, "cell_size", 1.0)) / 2
        low[:2], high[:2] = centres.min(axis=0) - half, centres.max(axis=0) + half
    elif maze is not None and hasattr(maze, "x_map_center") and len(bound) == 2:
        extent = np.array([maze.x_map_center, maze.y_map_center]) - maze.maze_size_scaling
        low, high = -extent, extent
    return list(low), list(high)


def default_end_goal_threshold(unwrapped: Any, goal_threshold: float) -> float:
    """The env's success distance: 5 on the HIRO mazes, 0.45 on gymnasium-robotics mazes, else ``goal_threshold``."""
    from envs import ant_maze

    if isinstance(unwrapped, ant_maze.AntMazeEnv):
        return float(ant_maze.SUCCESS_DISTANCE)
    if hasattr(getattr(unwrapped, "maze", None), "x_map_center"):
        return ROBOTICS_MAZE_SUCCESS_DISTANCE
    return float(goal_threshold)


def horizon_q_bound(max_episode_steps: Optional[int], c: int, gamma: float) -> float:
    """The most a top level with reward -1 per action can lose in an episode: ``sum_{i<n} gamma^i``
    over its ``n = ceil(max_episode_steps / c)`` actions, or ``1 / (1 - gamma)`` without a time limit."""
    if not max_episode_steps:
        return 1.0 / (1.0 - gamma)
    n = math.ceil(max_episode_steps / c)
    return float(n) if gamma == 1 else (1.0 - gamma**n) / (1.0 - gamma)


class HAC(HierarchicalAlgorithm):
    """HAC with two levels: a top level proposing ABSOLUTE subgoals in goal space (f(s)
    coordinates) towards the end goal, and a bottom level with at most H = ``c`` attempts per
    subgoal; sparse rewards (-1 until reached, 0 when reached) and Q bounded to [-H, 0] per level.

    Paper: "Learning Multi-Level Hierarchies with Hindsight", Levy, Konidaris, Platt, Saenko,
    ICLR 2019, https://arxiv.org/abs/1712.00948. The transitions (hindsight action, hindsight goal,
    subgoal testing; Sec. 4.2-4.4, Algorithm 2) are built by the pure functions of
    ``sb3_hrl2e.hac.transitions``. The end goal is ``env.unwrapped.target`` on the HIRO tasks (and
    the toy env), or the episode's desired goal (``obs[state_dim:]``) on gymnasium-robotics mazes.

    Where this differs from the authors' HAC code, and why (the HRL2E paper, Sec. V: "we keep the
    shared parameter settings consistent" across methods):

    - each level learns with TD3 (twin critics, clipped target smoothing noise, delayed actor and
      target updates) instead of DDPG, with HRL2E's networks (300-300 ReLU), learning rates
      (1e-4 actors, 1e-3 critics), batch 100, tau and noise defaults;
    - training follows HRL2E's schedule: one bottom-level update per env step and one top-level
      update every ``c`` steps (HAC: 40 updates per level after each episode);
    - exploration is Gaussian noise on the normalised action / subgoal (HAC: also 20% uniformly
      random actions); a random warm-up of ``learning_starts`` steps as in HRL2E (no subgoal
      tests during it);
    - the bottom level's attempt also ends when the env reports success (Algorithm 2, line 9: a
      level stops once a higher level's goal is achieved);
    - TD targets are clipped to [-q_bound, 0] (as HAC's code does) and the critics' outputs are
      squashed into that range by ``-q_bound * sigmoid``;
    - the top level's Q bound is set by the episode's horizon, not H: HAC's top level has at most
      H actions, but here a 1500-step episode gives it 150 at -1 each, and a bound of H = 10 would
      clip every state more than ~10 subgoals from the target (the ``-H * sigmoid`` output
      saturates and the actor gets no gradient). The default is the largest discounted cost of an
      episode, ``(1 - gamma^n) / (1 - gamma)`` with ``n = ceil(max_episode_steps / c)`` top-level
      actions (``1 / (1 - gamma)`` when the env has no time limit): 77.9 on the 1500-step mazes.

    The defaults are these shared settings. The zoo preset of the HIRO ant tasks (``zoo_configs/hac.yml``)
    departs from them where HAC does not walk without it: H = 27 (Levy's), subgoal threshold 0.1,
    relabelled end goals reached within 0.4 (Levy's), ``subgoal_reach`` 1.0, ``q_output="linear"``,
    Levy's exploration and ``high_level_gradient_steps`` 10 (docs/algorithm.md, "HAC's preset", with the
    corridor runs as evidence).

    Noise is expressed relative to each space's half-range; the subgoal range's half-width is 12
    on AntMaze (HRL2E's relative goal range: 10), so the high-level defaults are slightly larger in
    absolute terms.

    :param env: the task: a short name (``"AntMaze"``, ``"AntPush"``), a gymnasium id, a gymnasium
        env (wrapped in ``GoalConditionedAntWrapper`` if it isn't), or a VecEnv with one such env
    :param policy: ``"MlpPolicy"`` or a ``HACPolicy`` subclass
    :param c: H, the bottom level's attempts per subgoal (HRL2E's c: 10)
    :param goal_threshold: a subgoal counts as reached within this distance of f(s) (HIRO tasks: 1.5)
    :param end_goal_threshold: distance under which a relabelled end goal counts as reached (hindsight
        goal transitions of the top level); None: the env's success distance (5 on the HIRO mazes,
        0.45 on gymnasium-robotics mazes, else ``goal_threshold``). The real end goal uses the env's
        ``info["is_success"]``.
    :param subgoal_range: ``(low, high)`` corners of the absolute subgoal range; None: from the env
        (see ``default_subgoal_range``)
    :param end_goal: the fixed end goal; None: ``env.unwrapped.target``, or the desired goal in the
        observation for gymnasium-robotics mazes
    :param subgoal_test_rate: lambda, probability that a subgoal is tested (HAC: 0.3)
    :param n_hindsight_goals: hindsight goals per attempt (bottom) / per episode (top) (HAC code: 3)
    :param high_level_q_bound: top-level Q values lie in ``[-this, 0]``; None: from the horizon
        (see :func:`horizon_q_bound`). A missed subgoal test gets ``-high_level_q_bound``.
    :param subgoal_reach: None: the top level proposes subgoals anywhere in the subgoal range (HAC);
        r: within r of the ant's f(s) in each dimension, so that one attempt can reach them (the
        subgoal is still absolute once issued; relative proposals as HIRO's, Nachum et al. 2018)
    :param q_output: how the critics keep Q in ``[-q_bound, 0]``: ``"sigmoid"``, a scaled sigmoid
        on the output (HAC's code), or ``"linear"``, an unsquashed output with the TD target clipped
    :param random_action_rate: probability that a new subgoal, and an action outside a subgoal
        test, is uniformly random instead of noisy (Levy's code: 0.3; HRL2E's shared setting: 0)
    :param high_level_gradient_steps: top-level updates every ``c`` steps (HRL2E's schedule: 1).
        Levy's code trains each level 40 times after an episode with batches of 1024, about 15 times
        the samples per top-level transition of one batch of 100 every H steps
    :param learning_rate: critics' learning rate, both levels (HRL2E: 1e-3); float or schedule
    :param actor_learning_rate: actors' learning rate, both levels (HRL2E: 1e-4)
    :param buffer_size: capacity of each level's replay buffer
    :param learning_starts: steps of uniformly random subgoals and actions before learning
    :param batch_size: mini-batch size of each level (HRL2E: 100)
    :param tau: soft update factor
    :param gamma: discount of both levels
    :param policy_delay: critic updates per actor/target update (TD3), on each level
    :param high_level_exploration_noise: std of the subgoal exploration noise (normalised units)
    :param low_level_exploration_noise: std of the action exploration noise (normalised units)
    :param high_level_target_policy_noise: std of the top level's target smoothing noise
    :param high_level_target_noise_clip: clip of the top level's target smoothing noise
    :param low_level_target_policy_noise: std of the bottom level's target smoothing noise
    :param low_level_target_noise_clip: clip of the bottom level's target smoothing noise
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

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": HACPolicy}
    replay_buffer_format = "HAC"
    replay_buffer_attributes = {"low_level": "replay_buffer", "high_level": "high_level_replay_buffer"}
    replay_buffer_settings = ("c",)
    policy: HACPolicy
    replay_buffer: ReplayBuffer

    def __init__(
        self,
        env: Union[GymEnv, str, None],
        policy: Union[str, type[HACPolicy]] = "MlpPolicy",
        c: int = 10,
        goal_threshold: float = 1.5,
        end_goal_threshold: Optional[float] = None,
        subgoal_range: Optional[tuple[Sequence[float], Sequence[float]]] = None,
        end_goal: Optional[Sequence[float]] = None,
        subgoal_test_rate: float = 0.3,
        n_hindsight_goals: int = 3,
        high_level_q_bound: Optional[float] = None,
        subgoal_reach: Optional[float] = None,
        q_output: str = "sigmoid",
        random_action_rate: float = 0.0,
        high_level_gradient_steps: int = 1,
        learning_rate: Union[float, Schedule] = 1e-3,
        actor_learning_rate: Union[float, Schedule] = 1e-4,
        buffer_size: int = 200_000,
        learning_starts: int = 5_000,
        batch_size: int = 100,
        tau: float = 0.005,
        gamma: float = 0.99,
        policy_delay: int = 2,
        high_level_exploration_noise: float = 0.1,
        low_level_exploration_noise: float = 1.0 / 30,
        high_level_target_policy_noise: float = 0.02,
        high_level_target_noise_clip: float = 0.05,
        low_level_target_policy_noise: float = 0.2 / 30,
        low_level_target_noise_clip: float = 0.5 / 30,
        policy_kwargs: Optional[dict[str, Any]] = None,
        stats_window_size: int = 100,
        tensorboard_log: Optional[str] = None,
        verbose: int = 0,
        seed: Optional[int] = None,
        init_seed: Optional[int] = None,
        device: Union[th.device, str] = "auto",
        _init_setup_model: bool = True,
    ):
        check_positive_integers(c=c, high_level_gradient_steps=high_level_gradient_steps)
        check_non_negative_integers(n_hindsight_goals=n_hindsight_goals)
        check_fractions(subgoal_test_rate=subgoal_test_rate, random_action_rate=random_action_rate)
        if q_output not in Q_OUTPUTS:
            raise ValueError(f"q_output must be one of {Q_OUTPUTS}, got {q_output!r}")
        if subgoal_reach is not None:
            check_positive_numbers(subgoal_reach=subgoal_reach)
        check_non_negative_numbers(goal_threshold=goal_threshold)
        if end_goal_threshold is not None:
            check_non_negative_numbers(end_goal_threshold=end_goal_threshold)
        if high_level_q_bound is not None:
            check_positive_numbers(high_level_q_bound=high_level_q_bound)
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
        self.c = c
        self.goal_threshold = goal_threshold
        self.subgoal_test_rate = subgoal_test_rate
        self.n_hindsight_goals = n_hindsight_goals
        self.q_output = q_output
        self.subgoal_reach = subgoal_reach
        self.random_action_rate = random_action_rate
        self.high_level_gradient_steps = high_level_gradient_steps
        self.high_level_q_bound = None if high_level_q_bound is None else float(high_level_q_bound)
        self.end_goal = None if end_goal is None else [float(x) for x in end_goal]
        self.end_goal_threshold = end_goal_threshold
        self.subgoal_range = None if subgoal_range is None else [[float(x) for x in subgoal_range[0]], [float(x) for x in subgoal_range[1]]]
        if env is not None:
            self._derive_from_env()
        if _init_setup_model:
            self._setup_model()

    def _derive_from_env(self) -> None:
        """Goal spec, end goal, end-goal threshold and subgoal range from the (wrapped) env."""
        unwrapped = self.env.get_attr("unwrapped")[0]
        desired_goal_dim = self.observation_space.shape[0] - self.state_dim
        if self.end_goal is None and desired_goal_dim == 0:
            target = getattr(unwrapped, "target", None)
            if target is None:
                raise ValueError("no end goal known for this env: pass end_goal, or use an env with a `target` attribute or a desired goal")
            self.end_goal = [float(x) for x in np.ravel(target)]
        if self.end_goal_threshold is None:
            self.end_goal_threshold = default_end_goal_threshold(unwrapped, self.goal_threshold)
        if self.high_level_q_bound is None:
            spec = self.env.get_attr("spec")[0]
            self.high_level_q_bound = horizon_q_bound(spec.max_episode_steps if spec else None, self.c, self.gamma)
        if self.subgoal_range is None:
            low, high = default_subgoal_range(unwrapped, None if self.end_goal is None else np.asarray(self.end_goal), self.goal_bound)
            self.subgoal_range = [[float(x) for x in low], [float(x) for x in high]]

    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.actor_lr_schedule = as_schedule(self.actor_learning_rate)
        self.set_random_seed(self.seed)
        with self._initialisation_seeded():
            self.policy = self.policy_class(
                self.observation_space,
                self.action_space,
                self.lr_schedule,
                state_dim=self.state_dim,
                goal_indices=self.goal_indices,
                subgoal_low=self.subgoal_range[0],
                subgoal_high=self.subgoal_range[1],
                end_goal=self.end_goal,
                c=self.c,
                goal_threshold=self.goal_threshold,
                high_level_q_bound=self.high_level_q_bound,
                low_level_q_bound=float(self.c),
                subgoal_test_rate=self.subgoal_test_rate,
                q_output=self.q_output,
                subgoal_reach=self.subgoal_reach,
                actor_learning_rate=self.actor_lr_schedule(1),
                **self.policy_kwargs,
            ).to(self.device)
        g, s = len(self.goal_indices), self.state_dim
        box = lambda n: gym.spaces.Box(-np.inf, np.inf, (n,), np.float32)  # noqa: E731
        self.replay_buffer = ReplayBuffer(self.buffer_size, box(s + g), self.action_space, self.device, n_envs=1, handle_timeout_termination=False)
        self.high_level_replay_buffer = ReplayBuffer(
            self.buffer_size, box(s + g), gym.spaces.Box(-1, 1, (g,), np.float32), self.device, n_envs=1, handle_timeout_termination=False
        )
        self._convert_train_freq()
        self._rng = np.random.default_rng(self.seed)
        self._hierarchy_state: Optional[HACState] = None
        self._episode_high_transitions: list[Transition] = []
        self._new_attempt(None)
        self._n_high_level_updates = 0
        self._subgoal_successes: deque[float] = deque(maxlen=self._stats_window_size)
        self._test_penalties: deque[float] = deque(maxlen=self._stats_window_size)
        self._attempt_displacements: deque[float] = deque(maxlen=self._stats_window_size)
        # per attempt: (reward-0 count, count) of the bottom level's real and hindsight transitions
        self._low_level_rewards: deque[tuple[int, int, int, int]] = deque(maxlen=self._stats_window_size)
        # per episode: (reward-0 count, count) of the top level's hindsight goal transitions
        self._high_level_rewards: deque[tuple[int, int]] = deque(maxlen=self._stats_window_size)

    # ----- acting and storing (Algorithm 2) -----

    def _new_attempt(self, obs: Optional[np.ndarray]) -> None:
        """Start recording a subgoal attempt from observation ``obs`` (O,)."""
        self._attempt_obs = None if obs is None else obs.copy()
        self._attempt_states: list[np.ndarray] = [] if obs is None else [obs[: self.state_dim].copy()]
        self._attempt_actions: list[np.ndarray] = []
        if obs is not None:
            self._attempt_subgoal = self._hierarchy_state.subgoal[0].copy()
            self._attempt_tested = bool(self._hierarchy_state.testing[0])

    def _episode_end_goal(self, obs: np.ndarray) -> np.ndarray:
        """The top level's goal for observation ``obs`` (O,): the fixed end goal or the desired goal."""
        return np.asarray(self.end_goal, dtype=np.float32) if self.end_goal is not None else obs[self.state_dim :].astype(np.float32)

    def _sample_action(self, learning_starts: int, action_noise: Any = None, n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        warmup = self.num_timesteps < learning_starts
        obs = th.as_tensor(self._last_obs, device=self.device)
        with th.no_grad():
            buffer_action, self._hierarchy_state, new = self.policy.step_hierarchy(
                obs,
                self._hierarchy_state,
                None,
                goal_noise=self.high_level_exploration_noise,
                action_noise=self.low_level_exploration_noise,
                random_goal=warmup,
                random_action=warmup,
                subgoal_testing=not warmup,  # Sec. 4.4 (no tests while acting at random)
                random_action_rate=self.random_action_rate,
            )
        if bool(new[0]):
            self._new_attempt(self._last_obs[0])
        return self.policy.unscale_action(buffer_action), buffer_action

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
        self._attempt_states.append(next_obs[0, : self.state_dim].copy())
        self._attempt_actions.append(buffer_action[0].copy())
        position = next_obs[0, : self.state_dim][self.goal_indices]
        reached = float(np.linalg.norm(position - self._attempt_subgoal)) <= self.goal_threshold
        success = bool(infos[0].get("is_success", False))
        # Algorithm 2, line 9: the attempt ends after H actions, when its subgoal or the end goal is achieved.
        if reached or success or dones[0] or len(self._attempt_actions) >= self.c:
            self._end_attempt(next_obs[0], success, reached)
            self._hierarchy_state = self._hierarchy_state._replace(steps_left=np.zeros(1, dtype=np.int64))
        if dones[0]:
            self._end_episode()
        self._last_obs = new_obs

    def _add(self, buffer: ReplayBuffer, transition: Transition, action: np.ndarray) -> None:
        """Store a ``Transition`` as ``(concat(s, goal), action, r, concat(s', goal), done = discount == 0)``."""
        goal = np.asarray(transition.goal, dtype=np.float32)
        buffer.add(
            np.concatenate([transition.state, goal])[None],
            np.concatenate([transition.next_state, goal])[None],
            np.asarray(action, dtype=np.float32)[None],
            np.array([transition.reward], dtype=np.float32),
            np.array([transition.discount == 0.0]),
            [{}],
        )

    def _normalised(self, transition: Transition) -> np.ndarray:
        """The top-level action of ``transition`` (an absolute subgoal) in the actor's units."""
        position = th.as_tensor(transition.state[self.goal_indices], dtype=th.float32, device=self.device)
        with th.no_grad():
            return self.policy.normalise_subgoal(th.as_tensor(transition.action, dtype=th.float32, device=self.device), position).cpu().numpy()

    def _end_attempt(self, final_obs: np.ndarray, end_goal_reached: bool, subgoal_reached: bool) -> None:
        """Store the bottom level's transitions of the attempt and the top level's of its subgoal."""
        states, actions = np.array(self._attempt_states), np.array(self._attempt_actions)
        # Bottom level: hindsight action transitions (Sec. 4.2; primitive actions need no relabelling) ...
        low = low_level_action_transitions(states, actions, self._attempt_subgoal, self.goal_indices, self.goal_threshold, self.gamma)
        # ... and hindsight goal transitions over the attempt (Sec. 4.3, Algorithm 2 line 20).
        indices = sample_hindsight_indices(len(low), self.n_hindsight_goals, self._rng)
        hindsight = hindsight_goal_transitions(low, self.goal_indices, indices, self.goal_threshold, self.gamma)
        for tr in low + hindsight:
            self._add(self.replay_buffer, tr, tr.action)
        self._low_level_rewards.append(
            (sum(tr.reward == 0 for tr in low), len(low), sum(tr.reward == 0 for tr in hindsight), len(hindsight))
        )
        self._attempt_displacements.append(float(np.linalg.norm(states[-1, self.goal_indices] - states[0, self.goal_indices])))
        # Top level: hindsight action transition (Sec. 4.2) and, for a missed test, the penalty (Sec. 4.4).
        action_tr, test_tr = high_level_segment_transitions(
            self._attempt_obs[: self.state_dim],
            self._attempt_subgoal,
            final_obs[: self.state_dim],
            self._episode_end_goal(self._attempt_obs),
            end_goal_reached,
            self._attempt_tested,
            self.goal_indices,
            self.goal_threshold,
            self.high_level_q_bound,  # Sec. 4.4: a missed test gets the level's lowest value, -(Q bound)
            self.gamma,
        )
        self._add(self.high_level_replay_buffer, action_tr, self._normalised(action_tr))
        self._episode_high_transitions.append(action_tr)
        if test_tr is not None:
            self._add(self.high_level_replay_buffer, test_tr, self._normalised(test_tr))
        self._subgoal_successes.append(float(subgoal_reached))
        if self._attempt_tested:
            self._test_penalties.append(float(test_tr is not None))
        self._new_attempt(None)

    def _end_episode(self) -> None:
        """Top level's hindsight goal transitions over the episode (Sec. 4.3, Algorithm 2 line 20)."""
        episode = self._episode_high_transitions
        indices = sample_hindsight_indices(len(episode), self.n_hindsight_goals, self._rng)
        hindsight = hindsight_goal_transitions(episode, self.goal_indices, indices, self.end_goal_threshold, self.gamma)
        for tr in hindsight:
            self._add(self.high_level_replay_buffer, tr, self._normalised(tr))
        self._high_level_rewards.append((sum(tr.reward == 0 for tr in hindsight), len(hindsight)))
        self._episode_high_transitions = []

    # ----- training -----

    def _update_learning_rate(self, optimizers: Any = None) -> None:
        progress = self._current_progress_remaining
        policy = self.policy
        critic_lr, actor_lr = self.lr_schedule(progress), self.actor_lr_schedule(progress)
        for optimizer in (policy.high_level_critic.optimizer, policy.low_level_critic.optimizer):
            update_learning_rate(optimizer, critic_lr)
        for optimizer in (policy.high_level_actor.optimizer, policy.low_level_actor.optimizer):
            update_learning_rate(optimizer, actor_lr)
        self.logger.record("train/learning_rate", critic_lr)
        self.logger.record("train/actor_learning_rate", actor_lr)

    def _gradient_update(self, batch_size: int) -> dict[str, float]:
        """One update: the low level every step (as HRL2E's), the high level
        ``high_level_gradient_steps`` times every c steps; the high level's logs are the means over
        its updates."""
        logs: dict[str, float] = {}
        if self.replay_buffer.size() >= batch_size:
            logs.update(self._train_level("low", batch_size))
        if self._n_updates % self.c == 0 and self.high_level_replay_buffer.size() >= batch_size:
            high_logs = []
            for _ in range(self.high_level_gradient_steps):
                self._n_high_level_updates += 1
                high_logs.append(self._train_level("high", batch_size))
            logs.update(mean_logs(high_logs))
        return logs

    def _record_train_stats(self) -> None:
        if self._subgoal_successes:
            self.logger.record("rollout/subgoal_success_rate", float(np.mean(self._subgoal_successes)))
        if self._test_penalties:
            self.logger.record("rollout/missed_subgoal_test_rate", float(np.mean(self._test_penalties)))
        if self._attempt_displacements:
            self.logger.record("rollout/attempt_displacement", float(np.mean(self._attempt_displacements)))
        if self._low_level_rewards:
            zero_real, n_real, zero_hindsight, n_hindsight = np.sum(self._low_level_rewards, axis=0)
            self.logger.record("rollout/low_reward0_real", zero_real / max(n_real, 1))
            self.logger.record("rollout/low_reward0_hindsight", zero_hindsight / max(n_hindsight, 1))
        if self._high_level_rewards:
            zero_hindsight, n_hindsight = np.sum(self._high_level_rewards, axis=0)
            self.logger.record("rollout/high_reward0_hindsight", zero_hindsight / max(n_hindsight, 1))

    def _bounded_target(self, rewards: th.Tensor, dones: th.Tensor, next_q: th.Tensor, q_bound: float) -> th.Tensor:
        """Sec. 4.2-4.4 target ``r + gamma' Q(s', pi(s'), g)``, ``gamma' = 0`` on reached goals and
        penalties (``dones``), clipped to ``[-q_bound, 0]`` as in HAC's code; all (B,)."""
        return (rewards + (1 - dones) * self.gamma * next_q).clamp(-q_bound, 0.0)

    def _train_level(self, level: str, batch_size: int) -> dict[str, float]:
        """One TD3 update of the top (``"high"``) or bottom (``"low"``) level on its sparse-reward buffer."""
        policy = self.policy
        name = f"{level}_level"
        actor, actor_target = getattr(policy, f"{name}_actor"), getattr(policy, f"{name}_actor_target")
        critic, critic_target = getattr(policy, f"{name}_critic"), getattr(policy, f"{name}_critic_target")
        q = getattr(policy, f"{name}_q")
        q_bound = getattr(policy, f"{name}_q_bound")
        noise_std = getattr(self, f"{name}_target_policy_noise")
        noise_clip = getattr(self, f"{name}_target_noise_clip")
        buffer = self.replay_buffer if level == "low" else self.high_level_replay_buffer
        n_updates = self._n_updates if level == "low" else self._n_high_level_updates
        data = buffer.sample(batch_size)  # observations (B, S + G) = (s, goal), actions (B, A or G)
        rewards, dones = data.rewards.squeeze(-1), data.dones.squeeze(-1)  # (B,), done = discount 0
        with th.no_grad():
            next_actions = actor_target(data.next_observations)[0]
            noise = (th.randn_like(next_actions) * noise_std).clamp(-noise_clip, noise_clip)
            next_actions = (next_actions + noise).clamp(-1, 1)  # TD3 target policy smoothing
            next_q = q(th.cat([data.next_observations, next_actions], dim=-1), target=True).min(dim=0).values  # clipped double Q
            target = self._bounded_target(rewards, dones, next_q, q_bound)
        current_q = q(th.cat([data.observations, data.actions], dim=-1))  # (2, B) in [-H, 0]
        critic_loss = ((current_q - target) ** 2).mean(dim=-1).sum()
        logs = {
            f"train/{level}/critic_loss": self._gradient_step(critic, critic_loss, f"{name.replace('_', '-')} critic loss"),
        }
        # the mean Q and the share within 1% of the lower bound (where a sigmoid output has no gradient), one sync
        q_values = current_q.detach()
        logs[f"train/{level}/q_mean"], logs[f"train/{level}/q_at_bound"] = th.stack(
            [q_values.mean(), (q_values <= -0.99 * q_bound).float().mean()]
        ).tolist()
        if n_updates % self.policy_delay == 0:  # TD3's delayed actor and target updates
            pi = actor(data.observations)[0]
            pi.retain_grad()
            with without_parameter_grads(critic):  # the actor's gradient flows through a frozen critic
                actor_loss = -q(th.cat([data.observations, pi], dim=-1), members=slice(0, 1)).mean()
            logs[f"train/{level}/actor_loss"] = self._gradient_step(actor, actor_loss, f"{name.replace('_', '-')} actor loss")
            # |dQ/da| per sample, from d(actor loss)/d(pi) = -dQ/da / B, and the share of the actor's
            # (normalised) outputs at their bounds, one sync
            logs[f"train/{level}/dq_da"], logs[f"train/{level}/actor_at_bound"] = th.stack(
                [(pi.grad.norm(dim=-1) * len(pi)).mean(), (pi.detach().abs() > 0.99).float().mean()]
            ).tolist()
            self._soft_update((critic, critic_target), (actor, actor_target))
        return logs

    # ----- learning, saving, loading -----

    def _setup_learn(self, total_timesteps: int, callback: Any = None, reset_num_timesteps: bool = True, tb_log_name: str = "run", progress_bar: bool = False):
        fresh_env = reset_num_timesteps or self._last_obs is None
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if fresh_env:
            self._hierarchy_state = None
            self._episode_high_transitions = []
            self._new_attempt(None)
        return result

    def learn(
        self: SelfHAC,
        total_timesteps: int,
        callback: Any = None,
        log_interval: int = 4,
        tb_log_name: str = "HAC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfHAC:
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + [
            "high_level_replay_buffer",
            "actor_lr_schedule",
            "_rng",
            "_hierarchy_state",
            "_episode_high_transitions",
            "_attempt_obs",
            "_attempt_states",
            "_attempt_actions",
            "_attempt_subgoal",
            "_attempt_tested",
            "_subgoal_successes",
            "_test_penalties",
            "_attempt_displacements",
            "_low_level_rewards",
            "_high_level_rewards",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        names = ["policy"] + [
            f"policy.{net}.optimizer" for net in ("high_level_actor", "high_level_critic", "low_level_actor", "low_level_critic")
        ]
        return names, []
