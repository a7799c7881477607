"""``sb3-hrl2e sweep`` on a local Ray (started once for the module): a 2 x 2 grid leaves the zoo's
layout and the summary, a trial that crashes after its first checkpoint continues from it, and
``--resume`` after an interruption keeps the finished trials. Each trial is 600 steps of PointMaze
with tiny nets, a checkpoint every 200 steps and an evaluation every 100."""

import csv
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ray = pytest.importorskip("ray")
from ray import tune  # noqa: E402

from sb3_hrl2e.zoo import register  # noqa: E402
from sb3_hrl2e.zoo.cli import main as cli_main  # noqa: E402
from sb3_hrl2e.zoo.plots import plot_success  # noqa: E402
from sb3_hrl2e.zoo.sweep import check_trials, sweep  # noqa: E402
from sb3_hrl2e.zoo.sweep.grid import make_config  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ENV = "PointMaze_UMaze-v3"
STEPS = 600
EVALUATIONS = list(range(100, STEPS + 1, 100))
TINY = [
    "-n", str(STEPS), "--checkpoint-freq", "200", "--eval-freq", "100", "--eval-episodes", "1",
    "--env-kwargs", "max_episode_steps:100", "--eval-env-kwargs", "max_episode_steps:50", "--save-replay-buffer",
    "-params", "learning_starts:100", "batch_size:16", "buffer_size:1000", "policy_kwargs:dict(net_arch=[16])",
]


@pytest.fixture(scope="module")
def local_ray():
    """Ray on this machine for the module; trials import ``tests.faults`` (PYTHONPATH reaches the workers)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
        ray.init(num_cpus=2, include_dashboard=False)
        yield
        ray.shutdown()


def _run_dir(folder, algo, seed):
    return Path(folder, algo, f"{ENV}_{seed + 1}")  # the first run of each algorithm and env is seed 0's


def _final_model(run):
    algo = run.parent.name
    model = register.ALGORITHMS[algo].load(run / f"{ENV}.zip")
    model.load_replay_buffer(run / "replay_buffer.npz")
    return model


def _trained_agent(run):
    with open(run / ENV / "args.yml") as f:
        return dict(yaml.load(f, Loader=yaml.UnsafeLoader))["trained_agent"]


def _result(results, algo, seed):
    (result,) = [r for r in results if (r.config["algo"], r.config["seed"]) == (algo, seed)]
    return result


@pytest.mark.parametrize("argv, message", [
    (["--algos", "ppo"], "error: Unknown algorithm 'ppo'"),
    (["--envs", "NoSuchMaze-v9"], "error: Unknown environment"),
    (["--seeds"], "error: --seeds: give at least one value"),
    (["--seeds", "0", "0"], "error: --seeds: 0 listed twice"),
    (["--algo", "hrl2e"], "error: --algo is set by the sweep for each trial: use --algos"),
    (["-params", "no_such_key:1"], "error: Unknown hyperparameter 'no_such_key' in -params for hrl2e"),
    (["--address", "127.0.0.1:1"], "error: no Ray cluster at --address 127.0.0.1:1"),
    (["--resume"], "error: no sweep to resume at"),
])
def test_bad_input_stops_with_one_error_line_before_ray_starts(argv, message, tmp_path):
    ray_was_up = ray.is_initialized()
    with pytest.raises(SystemExit) as exit_info:
        sweep(["--algos", "hrl2e", "--envs", ENV, "--seeds", "0", "-f", str(tmp_path / "logs"), *argv])
    error = str(exit_info.value.code)
    assert error.startswith(message) and "\n" not in error, error
    assert ray.is_initialized() == ray_was_up and not (tmp_path / "logs").exists()


def test_the_grid_describes_the_cells_and_the_launcher_checks_their_arguments(tmp_path):
    config = make_config(["hrl2e", "hiro"], [ENV], [0, 1], tmp_path / "logs", ["-params", "no_such_key:1"], 200)
    assert (config["algo"], config["env"], config["seed"]) == (["hrl2e", "hiro"], [ENV], [0, 1])
    with pytest.raises(ValueError, match="^Unknown hyperparameter 'no_such_key' in -params for hrl2e"):
        check_trials(config)
    check_trials(make_config(["hrl2e", "hiro"], [ENV], [0, 1], tmp_path / "logs", ["-params", "batch_size:16"], 200))
    assert not (tmp_path / "logs").exists()


def test_sb3_hrl2e_sweep_is_the_same_command(tmp_path):
    with pytest.raises(SystemExit, match=r"^error: --envs: give at least one value$"):
        cli_main(["sweep", "--envs", "-f", str(tmp_path)])


def test_without_ray_the_sweep_says_how_to_install_it(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(SystemExit, match=r'^error: the sweep needs Ray Tune: pip install -e "\.\[sweep\]"$'):
        sweep(["-f", str(tmp_path)])


def test_the_command_prints_only_the_error_line(tmp_path):
    done = subprocess.run([sys.executable, "-m", "sb3_hrl2e.zoo.sweep", "--seeds", "-f", str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and done.stderr.strip().splitlines()[-1] == "error: --seeds: give at least one value"


@pytest.fixture(scope="module")
def grid(local_ray, tmp_path_factory):
    """hrl2e and hiro x seeds 0 and 1; the first trial to reach step 300 crashes there once."""
    folder = tmp_path_factory.mktemp("grid") / "logs"
    marker = folder.parent / "crashed.json"
    crash = "callback:{'tests.faults.CrashOnce': {'at_step': 300, 'marker': '%s'}}" % marker
    results = sweep(["--algos", "hrl2e", "hiro", "--envs", ENV, "--seeds", "0", "1", "-f", str(folder), *TINY, crash])
    return results, folder, json.loads(marker.read_text())


def test_grid_leaves_the_zoo_layout_and_the_summary(grid):
    results, folder, _ = grid
    assert len(results) == 4 and not results.errors
    for algo in ("hrl2e", "hiro"):
        for seed in (0, 1):
            run = _run_dir(folder, algo, seed)
            with np.load(run / "evaluations.npz") as data:
                assert data["timesteps"].tolist() == EVALUATIONS and data["successes"].shape == (len(EVALUATIONS), 1)
            assert _final_model(run).num_timesteps == STEPS
            assert _result(results, algo, seed).metrics["timesteps_total"] == STEPS
    with open(folder / "sweep_summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(row["algo"], row["env"], row["seeds"]) for row in sorted(rows, key=lambda r: r["algo"])] == [
        ("hiro", ENV, "2"), ("hrl2e", ENV, "2")]
    fig = plot_success(folder, ENV, ["hrl2e", "hiro"], folder.parent / "fig3")
    assert len(fig.axes[0].lines) == 2 and (folder.parent / "fig3.png").is_file()


def test_a_crashed_trial_continues_from_its_checkpoint(grid):
    results, folder, crashed = grid
    for algo in ("hrl2e", "hiro"):
        for seed in (0, 1):
            run = _run_dir(folder, algo, seed)
            if (algo, seed) != (crashed["algo"], crashed["seed"]):
                assert _trained_agent(run) == "" and _final_model(run).replay_buffer.size() == STEPS
    run = _run_dir(folder, crashed["algo"], crashed["seed"])
    # restarted by Tune with -i on its checkpoint of step 200, in the same run folder
    assert _trained_agent(run).endswith("rl_model_200_steps.zip")
    # Tune saw each evaluation once: 100 and 200 before the crash, then 300 ... 600
    history = _result(results, crashed["algo"], crashed["seed"]).metrics_dataframe["timesteps_total"].tolist()
    assert history == EVALUATIONS
    # the checkpoint's 199 transitions (the callbacks of step 200 run before it is stored) + 400 new
    assert _final_model(run).replay_buffer.size() == STEPS - 1


class InterruptOnce(tune.Callback):
    """Sends the driver SIGUSR1 (Tune's Ctrl-C) at the first checkpoint after a trial finished,
    once (a marker file remembers it: Tune saves the callbacks with the experiment)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def on_checkpoint(self, iteration, trials, trial, checkpoint, **info):
        if any(t.status == "TERMINATED" for t in trials) and not os.path.exists(self.marker):
            Path(self.marker).touch()
            os.kill(os.getpid(), signal.SIGUSR1)


def _progress_lines(capsys):
    return [line for line in capsys.readouterr().err.splitlines() if line.startswith("sweep: ")]


def test_resume_after_an_interruption_skips_finished_trials(local_ray, tmp_path, capsys):
    folder = tmp_path / "logs"
    argv = ["--algos", "hrl2e", "--envs", ENV, "--seeds", "0", "1", "-f", str(folder), "--max-concurrent", "1", *TINY]
    interrupted = sweep(argv, callbacks=[InterruptOnce(tmp_path / "interrupted")])
    assert _progress_lines(capsys)[0] == "sweep: started (2 trials)"
    done = [r.config["seed"] for r in interrupted if r.metrics.get("done")]
    assert len(done) == 1 and (tmp_path / "interrupted").exists()
    finished_run, unfinished_run = _run_dir(folder, "hrl2e", done[0]), _run_dir(folder, "hrl2e", 1 - done[0])
    finished_files = {p: p.stat().st_mtime_ns for p in finished_run.rglob("*")}

    resumed = sweep([*argv, "--resume"])
    assert all(r.metrics.get("done") for r in resumed) and len(resumed) == 2
    lines = _progress_lines(capsys)  # captured, not a terminal: a few lines, counting what was done before
    assert lines[0].startswith("sweep: started (2 trials, 1") and lines[0].endswith(" done before)")
    assert lines[-1].startswith("sweep: done, 2 of 2 trials") and len(lines) <= 5
    assert {p: p.stat().st_mtime_ns for p in finished_run.rglob("*")} == finished_files
    assert _trained_agent(unfinished_run).endswith("_steps.zip")
    with np.load(unfinished_run / "evaluations.npz") as data:
        assert data["timesteps"].tolist() == EVALUATIONS
    model = _final_model(unfinished_run)
    assert model.num_timesteps == STEPS and model.replay_buffer.size() == STEPS - 1
