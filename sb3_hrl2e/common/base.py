"""What HRL2E, HIRO and HAC share as SB3 algorithms: the goal-conditioned env, argument checks,
learning-rate schedules, atomic saving, checked loading, and agents saved for playing."""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Any, ClassVar, Iterator, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, ConvertCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.vec_env import VecEnv

from sb3_hrl2e.common.io import CheckedSaveLoadMixin
from sb3_hrl2e.common.numerics import check_finite, subnormals_flushed, zero_subnormal_state
from sb3_hrl2e.common.playing import PlayingMixin
from sb3_hrl2e.common.progress import progress_callback
from sb3_hrl2e.common.wrappers import GoalConditionedAntWrapper, goal_spec, make_goal_conditioned_env


def as_schedule(value: Union[float, Schedule]) -> Schedule:
    """A learning rate as a schedule of the remaining progress (1 -> 0)."""
    return value if callable(value) else lambda _: float(value)


def check_one_of(name: str, value: Any, accepted: Sequence[Any]) -> None:
    """Raise ``ValueError`` naming ``name``, ``value`` and the accepted values unless ``value`` is one of them."""
    if value not in accepted:
        raise ValueError(f"{name} must be one of {tuple(accepted)}, got {value!r}")


def check_positive_integers(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is not an integer >= 1."""
    for name, value in values.items():
        if not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")


def check_non_negative_integers(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is not an integer >= 0."""
    for name, value in values.items():
        if not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f"{name} must be an integer >= 0, got {value!r}")


def _is_number(value: Any) -> bool:
    """A finite int or float (not a bool)."""
    return isinstance(value, (int, float, np.number)) and not isinstance(value, bool) and math.isfinite(value)


def check_non_negative_numbers(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is not a finite number >= 0."""
    for name, value in values.items():
        if not (_is_number(value) and value >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


def check_positive_numbers(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is not a finite number > 0."""
    for name, value in values.items():
        if not (_is_number(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def check_fractions(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is not a number in [0, 1]."""
    for name, value in values.items():
        if not (_is_number(value) and 0 <= value <= 1):
            raise ValueError(f"{name} must be a number in [0, 1], got {value!r}")


def check_learning_rates(**values: Any) -> None:
    """Raise ``ValueError`` naming the first argument that is neither a finite number > 0 nor a
    schedule (a callable of the remaining progress)."""
    for name, value in values.items():
        if not (callable(value) or (_is_number(value) and value > 0)):
            raise ValueError(f"{name} must be a finite number > 0 or a schedule (callable), got {value!r}")


def is_goal_conditioned(env: gym.Env) -> bool:
    """Whether ``GoalConditionedAntWrapper`` is somewhere in ``env``'s wrapper chain."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, GoalConditionedAntWrapper):
            return True
        env = env.env
    return False


def mean_logs(updates: Sequence[dict[str, float]]) -> dict[str, float]:
    """Per key, the mean of its values over the updates' logs that have it."""
    values: dict[str, list[float]] = {}
    for logs in updates:
        for key, value in logs.items():
            values.setdefault(key, []).append(value)
    return {key: float(np.mean(v)) for key, v in values.items()}


# updates between two passes of zero_subnormal_state over the optimizers (a pass costs about one
# Adam step; a first moment needs about 150 steps to decay through the subnormal range)
SUBNORMAL_ZEROING_INTERVAL = 100


class HierarchicalAlgorithm(PlayingMixin, CheckedSaveLoadMixin, OffPolicyAlgorithm):
    """An off-policy two-level agent on one goal-conditioned environment, trained every step; saved
    whole, or for playing only (``save(path, for_playing=True)``, :mod:`sb3_hrl2e.common.playing`).

    Takes the env first (``Algo("AntMaze")``), as a short name, gymnasium id, gymnasium env
    (wrapped in ``GoalConditionedAntWrapper`` unless it already is) or a one-env VecEnv; reads the
    goal spec (``state_dim``, ``goal_indices``, ``goal_bound``) from it.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]]

    def __init__(
        self,
        policy: Union[str, type[BasePolicy]],
        env: Union[GymEnv, str, None],
        *,
        learning_rate: Union[float, Schedule],
        actor_learning_rate: Union[float, Schedule],
        buffer_size: int,
        learning_starts: int,
        batch_size: int,
        tau: float,
        gamma: float,
        policy_delay: int,
        high_level_exploration_noise: float,
        low_level_exploration_noise: float,
        high_level_target_policy_noise: float,
        high_level_target_noise_clip: float,
        low_level_target_policy_noise: float,
        low_level_target_noise_clip: float,
        policy_kwargs: Optional[dict[str, Any]],
        stats_window_size: int,
        tensorboard_log: Optional[str],
        verbose: int,
        seed: Optional[int],
        device: Union[th.device, str],
        init_seed: Optional[int] = None,
    ):
        """Check and store the TD3 settings both levels share, then build the env as SB3 does."""
        name = type(self).__name__
        check_positive_integers(batch_size=batch_size, buffer_size=buffer_size, policy_delay=policy_delay,
                                stats_window_size=stats_window_size)
        check_non_negative_integers(learning_starts=learning_starts)
        if init_seed is not None:
            check_non_negative_integers(init_seed=init_seed)
        check_learning_rates(learning_rate=learning_rate, actor_learning_rate=actor_learning_rate)
        check_fractions(tau=tau, gamma=gamma)
        if batch_size > buffer_size:
            raise ValueError(f"batch_size ({batch_size}) must not exceed buffer_size ({buffer_size})")
        noises = dict(
            high_level_exploration_noise=high_level_exploration_noise,
            low_level_exploration_noise=low_level_exploration_noise,
            high_level_target_policy_noise=high_level_target_policy_noise,
            high_level_target_noise_clip=high_level_target_noise_clip,
            low_level_target_policy_noise=low_level_target_policy_noise,
            low_level_target_noise_clip=low_level_target_noise_clip,
        )
        check_non_negative_numbers(**noises)
        if isinstance(env, str) and env in self.policy_aliases:
            raise ValueError(
                f"{name} takes the environment first: {name}(env, policy={env!r}); got the policy name {env!r} where the env belongs"
            )
        if isinstance(env, str):
            env = make_goal_conditioned_env(env)
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=1,
            gradient_steps=1,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            support_multi_env=False,
            sde_support=False,
            supported_action_spaces=(gym.spaces.Box,),
        )
        self.init_seed = init_seed
        self.actor_learning_rate = actor_learning_rate
        self.policy_delay = policy_delay
        for key, value in noises.items():
            setattr(self, key, value)
        if env is not None:
            self.state_dim, self.goal_indices, self.goal_bound = goal_spec(self.env)

    @staticmethod
    def _wrap_env(env: GymEnv, verbose: int = 0, monitor_wrapper: bool = True) -> VecEnv:
        """Wrap a gymnasium env in ``GoalConditionedAntWrapper`` (unless it is already), then as SB3 does."""
        if isinstance(env, str):
            env = make_goal_conditioned_env(env)
        elif isinstance(env, gym.Env) and not is_goal_conditioned(env):
            env = GoalConditionedAntWrapper(env)
        return OffPolicyAlgorithm._wrap_env(env, verbose, monitor_wrapper)

    def _init_callback(self, callback: MaybeCallback, progress_bar: bool = False) -> BaseCallback:
        """SB3's callback set-up, the progress display from :func:`progress_callback`: with stdout
        off a terminal :class:`TrainingProgress`'s few lines on stderr instead of SB3's bar (which a
        log file gets once, at its last state)."""
        if not progress_bar:
            return super()._init_callback(callback)
        if not isinstance(callback, BaseCallback):  # a list, a function or None, as SB3 converts them
            callback = CallbackList(callback) if isinstance(callback, list) else ConvertCallback(callback)
        return super()._init_callback([callback, progress_callback()])

    def _gradient_step(self, network: th.nn.Module, loss: th.Tensor, name: str) -> float:
        """One optimizer step of ``network`` (its ``.optimizer``) on ``loss``, after checking that the
        loss is finite (``NonFiniteError`` names ``name`` and the step); returns the loss value."""
        check_finite(loss, name, self.num_timesteps)
        network.optimizer.zero_grad()
        loss.backward()
        network.optimizer.step()
        return loss.item()

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """SB3's training call: ``gradient_steps`` updates (``_gradient_update``), run with subnormal
        floats flushed to zero and, every ``SUBNORMAL_ZEROING_INTERVAL`` updates, zeroed in every
        optimizer's state (``sb3_hrl2e.common.numerics``: up to 1.5x faster on CPU); then the means
        of the updates' logs and the algorithm's own statistics (``_record_train_stats``)."""
        self.policy.set_training_mode(True)
        self._update_learning_rate()
        updates = []
        with subnormals_flushed():
            for _ in range(gradient_steps):
                self._n_updates += 1
                updates.append(self._gradient_update(batch_size))
                if self._n_updates % SUBNORMAL_ZEROING_INTERVAL == 0:
                    for network in self.policy.trained_networks:
                        zero_subnormal_state(network.optimizer)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, value in mean_logs(updates).items():
            self.logger.record(key, value)
        self._record_train_stats()

    def _gradient_update(self, batch_size: int) -> dict[str, float]:
        """One update of the networks due at ``self._n_updates``; returns its logs."""
        raise NotImplementedError

    def _record_train_stats(self) -> None:
        """Log what the algorithm tracks beside the losses (after each ``train()`` call)."""

    @contextmanager
    def _initialisation_seeded(self) -> Iterator[None]:
        """Build the networks inside this: their initial weights come from ``init_seed`` when it is
        set and differs from ``seed``, in a forked torch CPU generator, so the run's own stream
        (seeded by ``seed``: env, warm-up, exploration, sampling, gate draws) is the same whatever
        ``init_seed`` is. With ``init_seed`` unset or equal to ``seed`` nothing changes."""
        if self.init_seed is None or self.init_seed == self.seed:
            yield
            return
        with th.random.fork_rng(devices=[]):  # networks are built on the CPU, then moved
            th.manual_seed(self.init_seed)
            yield

    def _soft_update(self, *pairs: tuple[th.nn.Module, th.nn.Module]) -> None:
        """Eq. 4: ``target <- tau * online + (1 - tau) * target`` for each ``(online, target)`` pair."""
        targets = [p for _, target in pairs for p in target.parameters()]
        onlines = [p for online, _ in pairs for p in online.parameters()]
        with th.no_grad():
            th._foreach_lerp_(targets, onlines, self.tau)  # one fused pass: target + tau * (online - target)
