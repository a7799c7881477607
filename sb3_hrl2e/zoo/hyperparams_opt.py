"""Optuna samplers for rl-baselines3-zoo's ``-optimize`` with HRL2E, HIRO and HAC.

``sb3_hrl2e.zoo.register.register_algorithms`` adds them to ``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER``
(with :func:`convert_params` in ``HYPERPARAMS_CONVERTER``), so

    sb3-hrl2e train --algo hrl2e --env PointMaze_UMaze-v3 -optimize --n-trials 20 -n 100000

samples, prunes and reports the best parameters as it does for TD3. Each sampler has the zoo's
signature ``(trial, n_actions, n_envs, additional_args) -> hyperparameters``; the sampled values
replace the YAML entry's. Every suggested name is a constructor argument, so a trial's parameters
are its hyperparameters (``--trial-id`` reuses them unchanged).

What is searched, the hyperparameters the HRL2E paper and its baselines are sensitive to:

- both levels' critic and actor learning rates (one pair shared by the levels, as in the constructors);
- both levels' Gaussian exploration noise (std in normalised units: the goal range, the action range);
- ``c``, the number of steps per high-level action (HAC's horizon H);
- HRL2E: ``n_low_level_policies`` (K), ``gate_epsilon`` and ``gate_learning_rate``;
- HAC: ``subgoal_test_rate`` (lambda).
"""

from __future__ import annotations

from typing import Any

import optuna


def sample_hiro_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """Learning rates, both levels' exploration noise and ``c``: what HIRO, HRL2E and HAC share."""
    return {
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True),
        "actor_learning_rate": trial.suggest_float("actor_learning_rate", 1e-5, 1e-3, log=True),
        "high_level_exploration_noise": trial.suggest_float("high_level_exploration_noise", 0.05, 0.5),
        "low_level_exploration_noise": trial.suggest_float("low_level_exploration_noise", 0.01, 0.3, log=True),
        "c": trial.suggest_categorical("c", [5, 10, 15, 20]),
    }


def sample_hrl2e_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """HIRO's parameters plus the ensemble's size K, the Gates' epsilon and learning rate."""
    return {
        **sample_hiro_params(trial, n_actions, n_envs, additional_args),
        "n_low_level_policies": trial.suggest_int("n_low_level_policies", 2, 5),
        "gate_epsilon": trial.suggest_float("gate_epsilon", 0.0, 0.5),
        "gate_learning_rate": trial.suggest_float("gate_learning_rate", 1e-5, 1e-3, log=True),
    }


def sample_hac_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """HIRO's parameters plus HAC's subgoal-testing rate lambda."""
    return {
        **sample_hiro_params(trial, n_actions, n_envs, additional_args),
        "subgoal_test_rate": trial.suggest_float("subgoal_test_rate", 0.0, 0.5),
    }


def convert_params(params: dict[str, Any]) -> dict[str, Any]:
    """A trial's parameters as hyperparameters (the zoo's ``HYPERPARAMS_CONVERTER``): the same."""
    return dict(params)


SAMPLERS = {"hrl2e": sample_hrl2e_params, "hiro": sample_hiro_params, "hac": sample_hac_params}
