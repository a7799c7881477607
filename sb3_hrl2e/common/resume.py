"""What a long rl-baselines3-zoo run needs: checkpoints that keep the replay buffers, ``-i`` that
continues the step count instead of restarting it after a kill, and evaluations under every
protocol that matters for the task (:class:`~sb3_hrl2e.common.callbacks.ProtocolEvalCallback`)."""

from __future__ import annotations

import contextlib
import functools
import glob
import os
from typing import Iterator, Optional

import yaml

from rl_zoo3.exp_manager import ExperimentManager
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback, ProgressBarCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_hrl2e.common.callbacks import ProtocolEvalCallback, RunStepMultiples
from sb3_hrl2e.common.io import REPLAY_BUFFER_FILE, buffers_saved_at
from sb3_hrl2e.common.machine import MACHINE_FILE, machine_info
from sb3_hrl2e.common.progress import progress_callback


class ResumableCheckpointCallback(CheckpointCallback):
    """SB3's ``CheckpointCallback`` that saves at each multiple of ``save_freq`` of the run's step
    count, not of this ``learn()`` call's, so that a run continued with ``-i`` from any step saves
    the checkpoints the whole run would (``rl_model_<step>_steps.zip``, as
    :class:`~sb3_hrl2e.common.callbacks.ProtocolEvalCallback` evaluates).

    With ``save_buffers`` it also writes every replay buffer of the model to
    ``<save_path>/replay_buffer.npz`` (pickle-free) at each checkpoint, where ``-i <checkpoint>.zip``
    looks for it (the zoo alone saves the buffers only when training ends). The write is atomic,
    so a kill during it leaves the previous buffers in place. There is one such file (a buffer of
    1e6 transitions is ~170 MB): each checkpoint overwrites the last one's, so only the latest
    checkpoint, or the final agent, continues with its buffers (:func:`check_buffers_match`).
    """

    def __init__(self, save_freq: int, save_path: str, name_prefix: str = "rl_model", save_buffers: bool = True, verbose: int = 0):
        super().__init__(save_freq, save_path, name_prefix, verbose=verbose)
        self.save_buffers = save_buffers

    def _init_callback(self) -> None:
        super()._init_callback()
        self._checkpoints = RunStepMultiples(self.save_freq, self.model.num_timesteps)

    def _on_step(self) -> bool:
        if self._checkpoints.due(self.num_timesteps):
            self.model.save(self._checkpoint_path(extension="zip"))
            if self.save_buffers:
                self.model.save_replay_buffer(os.path.join(self.save_path, REPLAY_BUFFER_FILE))
        return True


def check_trained_agent(agent: str | os.PathLike) -> None:
    """Refuse ``-i agent`` before a run folder is made: no such file, not a readable agent
    ``.zip``, or replay buffers beside it of another step (:func:`check_buffers_match`).

    :raises FileNotFoundError: no file at ``agent``
    :raises ValueError: not an agent ``.zip``, or buffers of another step
    """
    from sb3_hrl2e.common.safe_load import saved_step

    if not os.path.isfile(agent):
        raise FileNotFoundError(f"-i {agent}: no such file (give the path of an agent .zip, e.g. <run folder>/rl_model_50000_steps.zip)")
    if not os.fspath(agent).endswith(".zip"):
        raise ValueError(f"-i {agent}: not a .zip (the zoo continues agent .zip files only)")
    saved_step(agent)
    check_buffers_match(agent)


def check_buffers_match(agent: str | os.PathLike) -> None:
    """Refuse to continue ``agent`` with the ``replay_buffer.npz`` beside it when that file holds
    the buffers of another step: each checkpoint overwrites it, so an older checkpoint's buffers
    are gone, and the newer ones hold transitions its policy never collected.

    A buffer file written before the step was recorded belongs to the agent saved last before it
    (each save of an agent is followed by the save of its buffers; ``best_model.zip`` has none).

    :raises ValueError: naming both steps, the agent that matches the buffers, and what to do
    """
    from sb3_hrl2e.common.safe_load import saved_step

    buffers = os.path.join(os.path.dirname(os.fspath(agent)), REPLAY_BUFFER_FILE)
    if not (os.path.isfile(agent) and os.path.isfile(buffers)):
        return
    written = os.path.getmtime(buffers)
    # the agents saved before the buffers, the newest first
    saved = sorted((path for path in glob.glob(os.path.join(glob.escape(os.path.dirname(buffers)), "*.zip"))
                    if os.path.basename(path) != "best_model.zip" and os.path.getmtime(path) <= written),
                   key=os.path.getmtime, reverse=True)
    buffer_step = buffers_saved_at(buffers)
    if buffer_step is None:
        if not saved:
            return
        buffer_step = saved_step(saved[0])
    agent_step = saved_step(agent)
    if buffer_step == agent_step:
        return
    match = next((path for path in saved if saved_step(path) == buffer_step), None)
    raise ValueError(
        f"-i {agent}: the agent of step {agent_step}, but {buffers} holds the replay buffers of step {buffer_step} "
        f"(each checkpoint overwrites that file). Continue from the agent of step {buffer_step}"
        f"{f' ({match})' if match else ''}, or move {buffers} away to continue this agent with empty buffers"
    )


class ContinuingExperimentManager(ExperimentManager):
    """The zoo's ``ExperimentManager`` for runs that may be killed and continued:

    - ``-i`` continues the loaded agent's step count (``learn(..., reset_num_timesteps=False)``):
      the warm-up, the Gates' warm-up and the logged evaluation steps go on from where the run
      stopped, and ``-n`` counts the steps added. The zoo itself restarts the count at 0, which
      would replay the random warm-up of a resumed run;
    - checkpoints are :class:`ResumableCheckpointCallback` (at the multiples of ``--save-freq`` of
      the run's step count); with ``--save-replay-buffer`` they keep the buffers, which go to
      ``replay_buffer.npz`` (pickle-free; the zoo writes ``replay_buffer.pkl``);
      ``-i`` loads the ``replay_buffer.npz`` beside the agent, which must hold the buffers of the
      agent's step (:func:`check_buffers_match`; a ``replay_buffer.pkl`` of an older run, which
      the zoo loads, is unpickled: continue only runs you trust);
    - the zoo's ``EvalCallback`` becomes a :class:`ProtocolEvalCallback`: no evaluation before
      ``learning_starts``, the closest distance to the target recorded, and besides the primary
      protocol (on the zoo's evaluation env, with ``--eval-env-kwargs``) each protocol of
      ``eval_protocols[1:]`` on its own env and in its own ``evaluations_<protocol>.npz``;
    - ``--progress`` with stdout off a terminal (a log file, a pipe) gives :class:`TrainingProgress`'s
      few lines in place of the zoo's bar, which a file gets once, at its last state.
    - beside the zoo's ``config.yml`` and ``args.yml``, ``<env name>/machine.yml`` records the CPU,
      the kernel settings and the versions the run computed with: a run repeats bit for bit only
      on the same kernels (:mod:`sb3_hrl2e.common.machine`).

    :param eval_protocols: protocol names, the primary first (the one ``--eval-protocol`` set up
        the zoo's evaluation env for); the zoo's ``ExperimentManager`` arguments follow
    :param eval_env_overrides: the user's ``--eval-env-kwargs``, applied to the other protocols'
        envs too (over the protocol's own settings, as on the primary)
    """

    def __init__(self, *args, eval_protocols: tuple[str, ...] = ("hrl2e",), eval_env_overrides: Optional[dict] = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.eval_protocols = tuple(eval_protocols)
        self.eval_env_overrides = dict(eval_env_overrides or {})

    def create_callbacks(self) -> None:
        super().create_callbacks()
        self.callbacks = [self._replacement(c) for c in self.callbacks]

    def _replacement(self, callback):
        """Our callback for one of the zoo's (the same object where we have none)."""
        if type(callback) is ProgressBarCallback:
            return progress_callback()
        if type(callback) is CheckpointCallback:
            return ResumableCheckpointCallback(callback.save_freq, callback.save_path, callback.name_prefix,
                                               save_buffers=self.save_replay_buffer, verbose=callback.verbose)
        if type(callback) is EvalCallback:
            return ProtocolEvalCallback(
                self._evaluation_envs(callback.eval_env, callback.n_eval_episodes),
                n_eval_episodes=callback.n_eval_episodes,
                eval_freq=callback.eval_freq,
                log_path=self.save_path,
                best_model_save_path=self.save_path,
                verbose=self.verbose,
            )
        return callback

    def _evaluation_envs(self, zoo_eval_env, n_episodes: int) -> dict:
        """Protocol name -> ``n_episodes`` envs, whose episodes are played together: the zoo's own
        evaluation env (``create_envs(..., eval_env=True)``) for the primary protocol,
        ``make_evaluation_env`` for each other protocol."""
        from sb3_hrl2e.common.evaluation import make_evaluation_env

        if not isinstance(zoo_eval_env, DummyVecEnv) or zoo_eval_env.num_envs != 1:
            raise ValueError(f"the periodic evaluation needs --n-eval-envs 1 (a DummyVecEnv of one env), got {zoo_eval_env!r}")
        primary, *others = self.eval_protocols
        more = self.create_envs(n_episodes - 1, eval_env=True).envs if n_episodes > 1 else []
        envs = {primary: [zoo_eval_env.envs[0], *more]}
        for name in others:
            envs[name] = [make_evaluation_env(self.env_name.gym_id, name, **self.eval_env_overrides) for _ in range(n_episodes)]
        return envs

    def _save_config(self, saved_hyperparams: dict) -> None:
        """The zoo's ``config.yml``, ``args.yml`` and ``command.txt``, and ``machine.yml``: the CPU,
        kernel settings and versions the run computes with (:func:`~sb3_hrl2e.common.machine.machine_info`)."""
        super()._save_config(saved_hyperparams)
        with open(os.path.join(self.params_path, MACHINE_FILE), "w") as f:
            yaml.safe_dump(machine_info(), f, sort_keys=False)

    def save_trained_model(self, model: BaseAlgorithm) -> None:
        """The zoo's save at the end of training, with the buffers in ``replay_buffer.npz``."""
        save_buffers, self.save_replay_buffer = self.save_replay_buffer, False
        try:
            super().save_trained_model(model)
        finally:
            self.save_replay_buffer = save_buffers
        if save_buffers:
            model.save_replay_buffer(os.path.join(self.save_path, REPLAY_BUFFER_FILE))

    def _load_pretrained_agent(self, hyperparams: dict, env) -> BaseAlgorithm:
        """The zoo's ``-i``, which also loads the ``replay_buffer.npz`` beside the agent."""
        model = super()._load_pretrained_agent(hyperparams, env)
        buffers = os.path.join(os.path.dirname(self.trained_agent), REPLAY_BUFFER_FILE)
        if os.path.exists(buffers):
            print("Loading replay buffer")
            model.load_replay_buffer(buffers)
        return model

    def learn(self, model: BaseAlgorithm) -> None:
        if not self.continue_training:
            return super().learn(model)
        with continuing_step_count(type(model)):
            super().learn(model)


@contextlib.contextmanager
def continuing_step_count(algorithm_class: type[BaseAlgorithm]) -> Iterator[None]:
    """While open, ``algorithm_class.learn`` continues the step count (``reset_num_timesteps=False``).
    Set on the class, not on the model: an instance attribute would be pickled into every checkpoint
    saved during training, with the model and its open log files (which fails)."""
    own = "learn" in vars(algorithm_class)
    learn = algorithm_class.learn
    algorithm_class.learn = functools.partialmethod(learn, reset_num_timesteps=False)
    try:
        yield
    finally:
        if own:
            algorithm_class.learn = learn
        else:
            del algorithm_class.learn
