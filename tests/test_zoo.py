"""rl-zoo integration: every YAML entry builds a model, the launcher trains in the zoo's layout,
and bad algorithms, envs and keys fail with messages naming the accepted values."""

import json

import numpy as np
import pytest
import yaml

from sb3_hrl2e.zoo import register, train
from sb3_hrl2e.zoo.cli import main as cli_main
from tests.processes import run_python

# tiny overrides so a build is fast; the YAML keys themselves are still checked
TINY = dict(policy_kwargs="dict(net_arch=[32, 32])", buffer_size=100)
# a few hundred steps of training through the zoo (the gate settings exist only where there are Gates)
TINY_PARAMS = ["learning_starts:100", "batch_size:16", "buffer_size:1000", 'policy_kwargs:"dict(net_arch=[32, 32])"']
GATE_PARAMS = ["gate_learning_starts:150", "gate_batch_size:16"]
DEFAULT_ENV = "hrl2e/AntMaze-v0"


def _entries():
    for path in register.config_files():
        for env_id in register.load_config(path):
            yield pytest.param(path.stem, env_id, id=f"{path.stem}-{env_id}")


def test_every_config_file_has_a_registered_algorithm():
    stems = [p.stem for p in register.config_files()]
    assert set(stems) >= {"hrl2e", "hiro"}
    assert set(stems) <= set(register.ALGORITHMS), f"YAML files without an algorithm: {set(stems) - set(register.ALGORITHMS)}"


@pytest.mark.parametrize("algo, env_id", list(_entries()))
def test_every_yaml_entry_builds_a_model(algo, env_id):
    entry = register.load_config(register.config_path(algo))[env_id]
    register.check_hyperparams(algo, entry, where=env_id)
    model = register.build_model(algo, DEFAULT_ENV if env_id == "default" else env_id, entry, **TINY)
    assert isinstance(model, register.ALGORITHMS[algo])
    assert {"n_timesteps", "policy"} <= set(entry) or env_id == "default"


# The HRL2E authors' run (qin-you/HRL2E 8bc8424: train_param_hiro.csv rows 1 and 3, hiro.py), shared by
# the three algorithms on the paper's tasks.
AUTHORS_SHARED = {
    "n_timesteps": 1.1e6,
    "learning_starts": 100_000,
    "high_level_exploration_noise": 3 / 10,
    "low_level_exploration_noise": 1 / 30,
    "policy_delay": 1,
    "learning_rate": 1e-3,
    "actor_learning_rate": 1e-4,
    "batch_size": 100,
    "tau": 0.005,
    "gamma": 0.99,
    "c": 10,
}


# the diagnostic task runs the authors' protocol for 1e5 random + 1.5e5 learning steps
AUTHORS_BUDGET = {"hrl2e/AntCorridor-v0": 250_000}

# HAC's documented deviations from the shared settings on the HIRO ant tasks (hac.yml, docs/algorithm.md
# "HAC's preset"): without them it does not walk (docs/results/corridor, HAC section)
HAC_WALKS = {
    "c": 27,
    "goal_threshold": 0.1,
    "end_goal_threshold": 0.4,
    "subgoal_reach": 1.0,
    "q_output": "linear",
    "high_level_exploration_noise": 0.2,
    "low_level_exploration_noise": 0.2,
    "random_action_rate": 0.3,
    "high_level_gradient_steps": 10,
}


@pytest.mark.parametrize("env_id", ["hrl2e/AntMazeHRL2E-v0", "hrl2e/AntPush-v0", "hrl2e/AntFall-v0", "hrl2e/AntCorridor-v0"])
def test_paper_tasks_use_the_authors_protocol_with_shared_settings(env_id):
    entries = {algo: register.load_config(register.config_path(algo))[env_id] for algo in register.ALGORITHMS}
    shared = {**AUTHORS_SHARED, "n_timesteps": AUTHORS_BUDGET.get(env_id, AUTHORS_SHARED["n_timesteps"])}
    for algo, entry in entries.items():
        expected = {**shared, **HAC_WALKS} if algo == "hac" else shared
        for key, value in expected.items():
            assert entry[key] == (value if isinstance(value, str) else pytest.approx(value)), (algo, key)
        assert entry["env_kwargs"] == {"terminate_on_success": False}
        assert "is_success" in entry["monitor_kwargs"]
    for algo in ("hrl2e", "hiro"):
        entry = entries[algo]
        assert entry["warmup_goal_distribution"] == "normal"
        assert entry["low_level_done_threshold"] == 1.5 and entry["high_level_done_on_success"] is True
    hrl2e = entries["hrl2e"]
    assert hrl2e["n_low_level_policies"] == 3 and entries["hiro"]["n_low_level_policies"] == 1
    assert (hrl2e["gate_epsilon"], hrl2e["gate_learning_starts"], hrl2e["gate_train_freq"]) == (0.5, 10_000, 30)
    assert hrl2e["gate_learning_rate"] == pytest.approx(1e-4) and hrl2e["gate_input"] == "position"


@pytest.mark.parametrize("algo", sorted(register.ALGORITHMS))
def test_antfall_entries_train_200_steps_with_three_dimensional_goals(algo):
    """Each algorithm's hrl2e/AntFall-v0 entry (tiny nets, learning from step 100) trains 200 steps on
    the (x, y, z) goal space with AntFall's per-dimension bound (10, 10, 0.5)."""
    entry = register.load_config(register.config_path(algo))["hrl2e/AntFall-v0"]
    gates = {"gate_learning_starts": 150, "gate_batch_size": 16} if algo in ("hrl2e", "hiro") else {}
    model = register.build_model(algo, "hrl2e/AntFall-v0", entry, **TINY, learning_starts=100, batch_size=16, **gates)
    assert model.goal_indices == [0, 1, 2] and model.goal_bound == [10.0, 10.0, 0.5]
    model.learn(200)
    assert model.num_timesteps == 200 and model._n_updates == 100
    logged = model.logger.name_to_value
    assert np.isfinite(logged["train/low/critic_loss"]) and np.isfinite(logged["train/high/critic_loss"])
    if algo == "hac":
        low, high = model.subgoal_range
        np.testing.assert_allclose([low, high], [[-4.0, -4.0, -0.5], [12.0, 28.0, 5.0]])
        assert model.end_goal == [0.0, 27.0, 4.5]
        assert model.high_level_replay_buffer.actions.shape[-1] == 3
    else:
        goals = model.high_level_replay_buffer.goals[: model.high_level_replay_buffer.size()]
        assert goals.shape == (20, 3) and np.abs(goals).max() <= 1.0  # normalised by (10, 10, 0.5)
        if algo == "hrl2e":
            assert model.policy.gates.input_dim == 3 + 3  # G_k(f(s), g): position and goal in 3-D


def test_hiro_maze_entries_keep_the_paper_budget():
    for algo in ("hrl2e", "hiro"):
        entry = register.load_config(register.config_path(algo))["hrl2e/AntMaze-v0"]
        assert entry["n_timesteps"] == 1e6 and "is_success" in entry["monitor_kwargs"]


def test_yaml_key_typo_names_the_key_and_the_accepted_ones(tmp_path):
    conf = tmp_path / "bad.yml"
    conf.write_text(yaml.safe_dump({DEFAULT_ENV: {"n_timesteps": 100, "lerning_rate": 1e-3}}))
    with pytest.raises(ValueError, match=r"'lerning_rate'.*did you mean 'learning_rate'.*accepted keys"):
        register.check_config_file("hrl2e", conf)
    with pytest.raises(SystemExit, match="lerning_rate"):
        train.main(["--algo", "hrl2e", "--env", DEFAULT_ENV, "--conf-file", str(conf)])
    with pytest.raises(SystemExit, match=r"'bach_size'.*batch_size"):
        train.main(["--algo", "hiro", "-params", "bach_size:10"])


@pytest.mark.parametrize("where", ["yaml", "params"])
def test_bad_value_stops_with_one_error_line_before_any_run_folder(where, tmp_path):
    args = ["-m", "sb3_hrl2e.zoo.cli", "train", "--algo", "hrl2e", "--env", "AntMaze", "-f", "logs"]
    if where == "yaml":
        entry = {**register.load_config(register.config_path("hrl2e"))[DEFAULT_ENV], "n_low_level_policies": 0}
        (tmp_path / "bad.yml").write_text(yaml.safe_dump({DEFAULT_ENV: entry}))
        args += ["--conf-file", "bad.yml"]
    else:
        args += ["-params", "n_low_level_policies:0"]
    result = run_python(args, tmp_path)
    assert result.returncode != 0 and result.stdout == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith("error: bad hyperparameter value in ") and ("bad.yml [hrl2e/AntMaze-v0]" in line) == (where == "yaml")
    assert line.endswith("n_low_level_policies must be an integer >= 1, got 0")
    assert not (tmp_path / "logs").exists()


@pytest.mark.parametrize(
    "item, message",
    [
        ("tau:abc", r"error: -params 'tau:abc': the value after ':' must be a Python expression"),
        ("policy_kwargs:'dict(net_arch=[32,'", r"policy_kwargs: cannot read 'dict\(net_arch=\[32,' \(SyntaxError"),
        ("learning_rate:'lin_abc'", r"learning_rate: cannot read 'lin_abc'"),
        ("gamma:1.5", r"gamma must be a number in \[0, 1\], got 1.5"),
    ],
)
def test_bad_params_values_name_the_key_and_value(item, message, tmp_path):
    with pytest.raises(SystemExit, match=message):
        train.main(["--algo", "hrl2e", "-f", str(tmp_path / "logs"), "-params", item])
    assert not (tmp_path / "logs").exists()


def test_unknown_env_error_is_the_only_output(tmp_path):
    result = run_python(["-m", "sb3_hrl2e.zoo.cli", "train", "--env", "AntMase"], tmp_path)
    assert result.returncode != 0 and result.stdout == ""
    (line,) = result.stderr.splitlines()  # no gymnasium-robotics notice before it
    assert line.startswith("error: Unknown environment 'AntMase'")


def test_train_help_is_plain_text_naming_our_three_algorithms(capsys):
    with pytest.raises(SystemExit) as exit_info:
        train.main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert all(name in out for name in ("HRL2E", "HIRO", "HAC")) and "--algo {hrl2e,hiro,hac}" in out
    assert not any(markup in out for markup in ("``", ":data:", ":func:"))


def test_unknown_algo_and_env_name_the_accepted_ones():
    with pytest.raises(SystemExit, match=r"'td4'.*'hiro', 'hrl2e'"):
        train.main(["--algo", "td4", "--env", DEFAULT_ENV])
    with pytest.raises(SystemExit, match=r"'AntMase'.*AntMaze"):
        train.main(["--algo", "hrl2e", "--env", "AntMase"])


def test_falling_to_default_is_said_in_one_line_naming_the_file_and_the_entry(tmp_path, capsys):
    conf = tmp_path / "only_default.yml"
    conf.write_text(yaml.safe_dump({"default": register.load_config(register.config_path("hrl2e"))["default"]}))
    train.zoo_argv(["--algo", "hrl2e", "--env", "AntMaze", "--conf-file", str(conf)])
    (line,) = capsys.readouterr().err.splitlines()
    assert line == f"note: {conf} has no entry for hrl2e/AntMaze-v0: using its 'default' entry"
    train.zoo_argv(["--algo", "hac", "--env", "AntCorridor"])
    assert capsys.readouterr().err == ""


def test_launcher_rewrites_arguments_for_the_zoo():
    argv = train.zoo_argv(["--algo", "hiro", "--env", "AntPush", "-n", "10"])
    assert argv[argv.index("--env") + 1] == "hrl2e/AntPush-v0"
    assert argv[argv.index("--conf-file") + 1].endswith("hiro.yml")
    assert "envs" in argv[argv.index("--gym-packages") + 1:]


@pytest.mark.parametrize("algo", sorted(register.ALGORITHMS))
def test_launcher_trains_in_zoo_layout_and_evaluate_prints_success(algo, tmp_path, capsys):
    logs = tmp_path / "logs"
    train.main([
        "--algo", algo, "--env", "AntMaze", "-n", "300", "-f", str(logs), "--seed", "0",
        "--eval-freq", "200", "--eval-episodes", "1", "--num-threads", "1",
        "--env-kwargs", "max_episode_steps:100", "--eval-env-kwargs", "max_episode_steps:30",
        "-params", *TINY_PARAMS, *(GATE_PARAMS if algo in ("hrl2e", "hiro") else []),
    ])
    run = logs / algo / "hrl2e-AntMaze-v0_1"
    model_path = run / "hrl2e-AntMaze-v0.zip"
    assert model_path.is_file() and (run / "evaluations.npz").is_file()
    assert (run / "hrl2e-AntMaze-v0" / "config.yml").is_file()
    machine = yaml.safe_load((run / "hrl2e-AntMaze-v0" / "machine.yml").read_text())
    assert machine["torch_threads"] == 1 and machine["environment"]["MKL_CBWR"] == "COMPATIBLE"  # tests/conftest.py
    model = register.ALGORITHMS[algo].load(model_path)
    assert model.num_timesteps == 300
    capsys.readouterr()
    cli_main(["evaluate", str(model_path), "-n", "1", "--max-episode-steps", "20", "--json", str(tmp_path / "e.json")])
    assert "success rate" in capsys.readouterr().out
    report = json.loads((tmp_path / "e.json").read_text())
    assert report["algo"] == algo and report["env"] == "hrl2e/AntMaze-v0" and 0.0 <= report["success_rate"] <= 1.0
    assert report["machine"]["environment"]["MKL_CBWR"] == "COMPATIBLE"  # the kernels its returns were computed with
    # the README's form: the latest zoo run of --algo on --env under -f
    cli_main(["evaluate", "--algo", algo, "--env", "AntMaze", "-f", str(logs), "-n", "1", "--max-episode-steps", "20"])
    assert "success rate" in capsys.readouterr().out
    assert (run / "hrl2e-AntMaze-v0.evaluation.json").is_file()
