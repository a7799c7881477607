"""AntFall through the tools: a sweep's trial arguments, the zoo launcher, evaluate, plot,
trajectories and video, with its (x, y, z) goal space (HIRO with relative goals, HAC with absolute
subgoals)."""

import json

import numpy as np
import pytest

from sb3_hrl2e.zoo import cli, register, train
from sb3_hrl2e.common.evaluation import make_evaluation_env
from sb3_hrl2e.zoo.plots import plot_success
from sb3_hrl2e.zoo.runs import load_success_curves
from sb3_hrl2e.zoo.sweep.grid import make_config, trial_argv
from sb3_hrl2e.zoo.trajectories import play
from sb3_hrl2e.zoo.video import marker_position

ENV_ID = "hrl2e/AntFall-v0"
TINY = ["learning_starts:100", "batch_size:16", "buffer_size:1000", 'policy_kwargs:"dict(net_arch=[16])"']
ALGOS = ("hiro", "hac")


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """200 steps of HIRO and HAC on AntFall, each launched with the arguments a sweep trial gets."""
    folder = tmp_path_factory.mktemp("antfall") / "logs"
    zoo_args = ["-n", "200", "--eval-freq", "150", "--eval-episodes", "1", "--num-threads", "1",
                "--eval-env-kwargs", "max_episode_steps:20", "-params", *TINY]
    config = make_config(ALGOS, ["AntFall"], [0], folder, zoo_args, checkpoint_freq=1000)
    assert config["env"] == [ENV_ID]
    for algo in ALGOS:
        train.main(trial_argv({**config, "algo": algo, "env": ENV_ID, "seed": 0}))
    return folder


@pytest.mark.parametrize("algo", ALGOS)
def test_launcher_runs_and_evaluates_on_antfall(logs, algo, tmp_path):
    run = logs / algo / "hrl2e-AntFall-v0_1"
    model = register.ALGORITHMS[algo].load(run / "hrl2e-AntFall-v0.zip")
    assert model.num_timesteps == 200 and model.goal_indices == [0, 1, 2]
    data = np.load(run / "evaluations.npz")
    # the ant starts at (0, 0, ~4.7) on the platform, ~27 from the target, and cannot get far in 20 steps
    assert data["successes"].shape == (1, 1) and 25.0 < data["closest_distances"].min() <= 27.5
    cli.main(["evaluate", str(run / "hrl2e-AntFall-v0.zip"), "-n", "1", "--max-episode-steps", "10",
              "--json", str(tmp_path / "e.json")])
    report = json.loads((tmp_path / "e.json").read_text())
    assert report["env"] == ENV_ID and report["success_rate"] == 0.0


def test_plot_draws_both_algorithms_on_antfall(logs, tmp_path):
    for algo in ALGOS:
        steps, rates = load_success_curves(logs, algo, ENV_ID)
        assert list(steps) == [150] and rates.shape == (1, 1)
    fig = plot_success(logs, ENV_ID, list(ALGOS), tmp_path / "curve")
    assert len(fig.axes[0].get_lines()) == 2
    cli.main(["plot", "-f", str(logs), "--env", "AntFall", "--algos", *ALGOS, "-o", str(tmp_path / "cli")])
    assert (tmp_path / "cli.png").stat().st_size > 1000


@pytest.mark.parametrize("algo", ALGOS)
def test_trajectories_record_three_dimensional_goals_and_draw_the_chasm(logs, algo, tmp_path):
    _, model = cli.load_model(logs / algo / "hrl2e-AntFall-v0_1" / "hrl2e-AntFall-v0.zip")
    env = make_evaluation_env("AntFall", "hrl2e", max_episode_steps=25)
    (trajectory,) = play(model, env, n_episodes=1, seed=3)
    assert trajectory.xy.shape == (26, 2)
    assert trajectory.goals.shape[1] == 3 and len(trajectory.goals) >= -(-25 // model.c)  # a goal at least every c steps
    if algo == "hiro":  # f(s) + g with |g_z| <= 0.5 around the torso's height on the platform
        assert np.all(np.abs(trajectory.goals[:, 2] - 4.6) < 0.5 + 0.3)
    else:  # HAC's absolute subgoals lie in its range, z in [-0.5, 5]
        assert np.all((trajectory.goals[:, 2] >= -0.5) & (trajectory.goals[:, 2] <= 5.0))
    cli.main(["trajectories", str(logs / algo / "hrl2e-AntFall-v0_1"), "-n", "1", "--goals", "-o", str(tmp_path / "paths")])
    assert (tmp_path / "paths.png").stat().st_size > 0


def test_markers_sit_at_a_goals_height_or_on_the_floor():
    np.testing.assert_allclose(marker_position(np.array([0.0, 27.0, 4.5]), 0.8), [0.0, 27.0, 4.5])
    np.testing.assert_allclose(marker_position(np.array([0.0, 16.0]), 0.8), [0.0, 16.0, 0.8])


@pytest.mark.parametrize("algo", ALGOS)
def test_video_of_antfall(logs, algo, tmp_path, needs_gl):
    import imageio.v3 as iio

    out = tmp_path / "episode.gif"
    cli.main(["video", "--algo", algo, "--env", "AntFall", "-f", str(logs), "-n", "6", "-o", str(out)])
    frames = iio.imread(out)
    assert frames.shape[-1] == 3 and frames.std() > 0
