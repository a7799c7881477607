"""The zoo's ``-optimize`` for our algorithms: each sampler suggests constructor arguments only, and
two short trials finish and report the best parameters."""

import csv

import optuna
import pytest
from rl_zoo3 import hyperparams_opt as zoo_opt

from sb3_hrl2e.zoo import register, train
from sb3_hrl2e.zoo.hyperparams_opt import SAMPLERS

# names each algorithm's search must include (the list)
SEARCHED = {
    "hiro": {"learning_rate", "actor_learning_rate", "high_level_exploration_noise", "low_level_exploration_noise", "c"},
    "hrl2e": {"n_low_level_policies", "gate_epsilon", "gate_learning_rate"},
    "hac": {"subgoal_test_rate"},
}


@pytest.mark.parametrize("algo", sorted(register.ALGORITHMS))
def test_samplers_are_registered_and_suggest_constructor_arguments(algo):
    register.register_algorithms()
    assert zoo_opt.HYPERPARAMS_SAMPLER[algo] is SAMPLERS[algo]
    trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0)).ask()
    sampled = zoo_opt.HYPERPARAMS_SAMPLER[algo](trial, 2, 1, {})
    register.check_hyperparams(algo, sampled)
    assert SEARCHED["hiro"] | SEARCHED.get(algo, set()) <= set(sampled)
    # --trial-id: a trial's parameters convert to the same hyperparameters
    assert zoo_opt.HYPERPARAMS_CONVERTER[algo](trial.params) == sampled
    entry = register.entry_for(register.load_config(register.config_path(algo)), "PointMaze_UMaze-v3")
    register.build_model(algo, "PointMaze_UMaze-v3", entry, policy_kwargs="dict(net_arch=[8])", buffer_size=100, **sampled)


TINY = ["learning_starts:100", "batch_size:16", "buffer_size:1000", "policy_kwargs:dict(net_arch=[16])"]


@pytest.mark.parametrize("algo", sorted(register.ALGORITHMS))
def test_optimize_runs_two_trials_and_reports_the_best(algo, tmp_path, capsys):
    train.main([
        "--algo", algo, "--env", "PointMaze_UMaze-v3", "-optimize", "--n-trials", "2", "-n", "300",
        "--eval-episodes", "1", "--num-threads", "1", "--no-optim-plots", "-f", str(tmp_path), "-params", *TINY,
    ])
    out = capsys.readouterr().out
    assert "Number of finished trials:  2" in out and "Best trial:" in out
    best = out.split("Params:", 1)[1]
    assert all(f"    {name}: " in best for name in SEARCHED["hiro"] | SEARCHED.get(algo, set()))
    (report,) = (tmp_path / algo).glob("report_PointMaze_UMaze-v3_2-trials-300-*.csv")
    with open(report) as f:
        rows = list(csv.DictReader(f))
    assert [row["state"] for row in rows] == ["COMPLETE", "COMPLETE"]
