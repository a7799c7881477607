"""Periodic evaluation of a hierarchical agent under several evaluation protocols at once.

``ProtocolEvalCallback`` is what the zoo launcher uses in place of SB3's ``EvalCallback``: every
``eval_freq`` steps, from ``learning_starts`` on (the HRL2E authors start evaluating at
``start_timestep``; an evaluation during the random warm-up scores an untrained policy), it plays
``n_eval_episodes`` episodes under each protocol (:mod:`sb3_hrl2e.common.evaluation`) and writes,
per protocol, the zoo's ``evaluations.npz`` fields plus the closest distance to the target and, on
a task with a movable block (AntPush, AntFall), where the block ended.
"""

from __future__ import annotations

import os
from typing import Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sb3_hrl2e.common.evaluation import EvaluationResult, evaluate_success, evaluate_success_batched, get_protocol


def evaluations_file(protocol: str, primary: bool) -> str:
    """The file name of a protocol's evaluations: ``evaluations.npz`` for the primary protocol (the
    zoo's file, read by ``sb3-hrl2e plot``), ``evaluations_<protocol>.npz`` for the others."""
    return "evaluations.npz" if primary else f"evaluations_{protocol}.npz"


def evaluations_path(run: str | os.PathLike, protocol: Optional[str] = None) -> str:
    """A run folder's evaluations under ``protocol``: ``evaluations_<protocol>.npz``, or
    ``evaluations.npz`` when it was the run's primary protocol (its ``protocol`` field); with no
    ``protocol``, ``evaluations.npz`` whatever it holds.

    :raises FileNotFoundError: naming the file looked for when the run has none for ``protocol``
    """
    primary = os.path.join(os.fspath(run), "evaluations.npz")
    if protocol is None:
        return primary
    own = os.path.join(os.fspath(run), evaluations_file(protocol, primary=False))
    if os.path.isfile(own):
        return own
    if os.path.isfile(primary):
        with np.load(primary) as data:
            if "protocol" in data and str(data["protocol"]) == protocol:
                return primary
    raise FileNotFoundError(f"{run} has no evaluations under the {protocol!r} protocol ({own} nor an evaluations.npz of it)")


class RunStepMultiples:
    """Which calls of a callback fall on a new multiple of ``freq`` of the model's step count
    (``num_timesteps``), not of the ``learn()`` call's: a run continued with ``-i`` from any step
    then acts at the steps the whole run would. Made when ``learn()`` begins, at the model's step
    count ``num_timesteps``."""

    def __init__(self, freq: int, num_timesteps: int):
        self.freq = freq
        self._reached = num_timesteps // freq

    def due(self, num_timesteps: int) -> bool:
        """Whether ``num_timesteps`` passed a multiple of ``freq`` since the last call."""
        reached = num_timesteps // self.freq
        if reached <= self._reached:
            return False
        self._reached = reached
        return True


class ProtocolEvalCallback(BaseCallback):
    """Evaluate every ``eval_freq`` steps under each protocol of ``envs`` (the first is the primary).

    Per protocol, ``<log_path>/evaluations[_<protocol>].npz`` holds ``timesteps`` (n,), per
    evaluation and episode ``results`` (returns), ``ep_lengths``, ``successes`` and
    ``closest_distances`` (n, n_eval_episodes), and the ``protocol`` name; on a task with a movable
    block also, per evaluation and episode, ``block_distances``, the block centre's distance from its
    start at the episode's end, ``block_moved``, whether it had left its cell, and
    ``block_displacements`` (n, n_eval_episodes, 2), that centre's (x, y) from its start (NaN for
    evaluations loaded from a file written before this was recorded). The logger gets
    ``eval/<protocol>/success_rate``, ``mean_return`` and ``closest_distance`` (with a block
    ``block_distance`` and ``block_moved_share``); the primary protocol's also as ``eval/mean_reward``
    and ``eval/success_rate`` (SB3's names). ``best_model.zip`` is saved when the primary mean
    return improves (as SB3's ``EvalCallback``).

    :param envs: protocol name -> the (non-vectorized) env that protocol evaluates on
        (:func:`~sb3_hrl2e.common.evaluation.make_evaluation_env`), or a list of
        ``n_eval_episodes`` such envs: their episodes are then played together, one batched
        ``predict`` per step (:func:`~sb3_hrl2e.common.evaluation.evaluate_success_batched`)
    :param n_eval_episodes: episodes per protocol and evaluation (seeds ``seed, seed + 1, ...``)
    :param eval_freq: evaluate at every multiple of this many environment steps of the model's
        step count (``num_timesteps``, which a run continued with ``-i`` carries on)
    :param log_path: folder of the ``.npz`` files (None: none written)
    :param best_model_save_path: folder of ``best_model.zip`` (None: not saved)
    :param seed: seed of the first evaluation episode
    :param verbose: 1 prints one line per protocol and evaluation
    """

    def __init__(
        self,
        envs: dict[str, Union[gym.Env, Sequence[gym.Env]]],
        n_eval_episodes: int = 20,
        eval_freq: int = 10_000,
        log_path: Optional[str] = None,
        best_model_save_path: Optional[str] = None,
        seed: int = 0,
        verbose: int = 1,
    ):
        super().__init__(verbose)
        if not envs:
            raise ValueError("ProtocolEvalCallback needs at least one protocol in envs")
        for name, env in envs.items():
            get_protocol(name)
            if isinstance(env, (list, tuple)) and len(env) != n_eval_episodes:
                raise ValueError(f"{name!r}: {len(env)} envs for {n_eval_episodes} episodes (give one env, or one per episode)")
        self.envs = dict(envs)
        self.primary = next(iter(self.envs))
        self.n_eval_episodes = n_eval_episodes
        self.eval_freq = eval_freq
        self.log_path = log_path
        self.best_model_save_path = best_model_save_path
        self.seed = seed
        self.best_mean_reward = -np.inf
        self.history: dict[str, list[tuple[int, EvaluationResult]]] = {name: [] for name in self.envs}

    def _init_callback(self) -> None:
        self._evaluations = RunStepMultiples(self.eval_freq, self.model.num_timesteps)

    def _on_step(self) -> bool:
        if self._evaluations.due(self.num_timesteps) and self.num_timesteps >= getattr(self.model, "learning_starts", 0):
            self.evaluate()
        return True

    @property
    def evaluations(self) -> list[tuple[int, EvaluationResult]]:
        """``(step, result)`` of every evaluation so far under the primary protocol."""
        return self.history[self.primary]

    def evaluate(self) -> None:
        """Evaluate now under every protocol, log, write the files and save the best model."""
        for name, env in self.envs.items():
            if isinstance(env, (list, tuple)):
                result = evaluate_success_batched(self.model, env, self.seed, protocol=name)
            else:
                result = evaluate_success(self.model, env, self.n_eval_episodes, self.seed, protocol=name)
            self.history[name].append((self.num_timesteps, result))
            self._record(name, result)
            if self.log_path is not None:
                self._write(name)
        primary = self.history[self.primary][-1][1]
        if primary.mean_return > self.best_mean_reward:
            self.best_mean_reward = primary.mean_return
            if self.best_model_save_path is not None:
                self.model.save(os.path.join(self.best_model_save_path, "best_model"))
        self.logger.dump(self.num_timesteps)

    def _record(self, name: str, result: EvaluationResult) -> None:
        self.logger.record(f"eval/{name}/success_rate", result.success_rate)
        self.logger.record(f"eval/{name}/mean_return", result.mean_return)
        self.logger.record(f"eval/{name}/closest_distance", result.mean_closest_distance)
        if result.block_distances:
            self.logger.record(f"eval/{name}/block_distance", result.mean_block_distance)
            self.logger.record(f"eval/{name}/block_moved_share", result.block_moved_share)
        if name == self.primary:
            self.logger.record("eval/mean_reward", result.mean_return)
            self.logger.record("eval/success_rate", result.success_rate)
            self.logger.record("eval/mean_ep_length", float(np.mean(result.lengths)))
        if self.verbose >= 1:
            block = (f", block moved {result.mean_block_distance:.2f} (out of its cell in {result.block_moved_share:.0%})"
                     if result.block_distances else "")
            print(
                f"Eval num_timesteps={self.num_timesteps} [{name}]: success rate {result.success_rate:.2f}, "
                f"mean return {result.mean_return:.1f}, closest distance {result.mean_closest_distance:.2f}{block}"
            )

    def save_evaluations(self, folder: str) -> None:
        """Write every protocol's evaluations so far into ``folder`` (e.g. a checkpoint's)."""
        for name in self.history:
            self._write(name, folder)

    def load_evaluations(self, folder: str) -> None:
        """Take the evaluations of ``folder`` (written by :meth:`save_evaluations`) as if this callback
        had made them, and write them to its log: its next evaluation goes on from them, and
        ``best_model.zip`` is replaced only by a model better than the best of them."""
        for name in self.history:
            path = os.path.join(folder, evaluations_file(name, name == self.primary))
            if os.path.isfile(path):
                with np.load(path) as data:
                    self.history[name] = [(int(step), _result(data, i, name)) for i, step in enumerate(data["timesteps"])]
                if self.log_path is not None:
                    self._write(name)
        if self.evaluations:
            self.best_mean_reward = max(result.mean_return for _, result in self.evaluations)

    def _write(self, name: str, folder: Optional[str] = None) -> None:
        folder = folder or self.log_path
        os.makedirs(folder, exist_ok=True)
        history = self.history[name]
        block = {}
        if history and all(r.block_distances for _, r in history):
            block = {"block_distances": np.array([r.block_distances for _, r in history]),
                     "block_moved": np.array([r.block_moved for _, r in history])}
            if any(r.block_displacements for _, r in history):
                block["block_displacements"] = np.array(
                    [r.block_displacements or np.full((len(r.returns), 2), np.nan) for _, r in history], dtype=float)
        np.savez(
            os.path.join(folder, evaluations_file(name, name == self.primary)),
            timesteps=np.array([step for step, _ in history]),
            results=np.array([r.returns for _, r in history]),
            ep_lengths=np.array([r.lengths for _, r in history]),
            successes=np.array([r.successes for _, r in history]),
            closest_distances=np.array([r.closest_distances for _, r in history]),
            protocol=np.array(name),
            **block,
        )


def _result(data: dict, i: int, protocol: str) -> EvaluationResult:
    """Evaluation ``i`` of an evaluations ``.npz`` as an :class:`EvaluationResult`."""
    returns, lengths = [float(r) for r in data["results"][i]], [int(n) for n in data["ep_lengths"][i]]
    successes = [bool(x) for x in data["successes"][i]] if "successes" in data else [False] * len(returns)
    closest = [float(d) for d in data["closest_distances"][i]] if "closest_distances" in data else [float("nan")] * len(returns)
    block_distances = [float(d) for d in data["block_distances"][i]] if "block_distances" in data else []
    block_moved = [bool(m) for m in data["block_moved"][i]] if "block_moved" in data else []
    block_displacements = ([(float(x), float(y)) for x, y in data["block_displacements"][i]]
                           if "block_displacements" in data else [])
    return EvaluationResult(float(np.mean(successes)), float(np.mean(returns)), successes, returns, lengths, protocol, closest,
                            block_distances, block_moved, block_displacements)
