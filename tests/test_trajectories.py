"""sb3-hrl2e trajectories: the torso paths of evaluation episodes on the task's map."""

import numpy as np
import pytest

from sb3_hrl2e.zoo import cli, train
from sb3_hrl2e.common.evaluation import make_evaluation_env
from sb3_hrl2e.zoo.trajectories import Trajectory, play, plot_trajectories

TINY = ["learning_starts:50", "batch_size:16", "buffer_size:2000", "policy_kwargs:dict(net_arch=[16])"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    logs = tmp_path_factory.mktemp("traj") / "logs"
    train.main(["--algo", "hiro", "--env", "AntPush", "-f", str(logs), "--seed", "0", "--num-threads", "1", "-n", "200",
                "--eval-freq", "-1", "--save-freq", "100", "-params", *TINY])
    return logs / "hiro" / "hrl2e-AntPush-v0_1"


def test_paths_start_at_the_reset_and_follow_the_torso(run):
    _, model = cli.load_model(run / "hrl2e-AntPush-v0.zip")
    env = make_evaluation_env("AntPush", "hrl2e", max_episode_steps=30)
    played = play(model, env, n_episodes=2, seed=3)
    assert len(played) == 2
    for trajectory in played:
        assert trajectory.xy.shape == (31, 2)  # the reset and 30 steps
        assert np.abs(trajectory.xy[0]).max() < 0.2  # the ant starts at (0, 0) (reset noise 0.1)
        assert trajectory.goals.shape == (3, 2)  # one goal per c = 10 steps
        assert trajectory.block_xy.shape == (31, 2) and tuple(trajectory.block_xy[0]) == (0.0, 8.0)  # block (2, 2) at rest
        assert trajectory.closest_distance == pytest.approx(np.min(np.linalg.norm(trajectory.xy - [0, 19], axis=1)), abs=1e-6)


def test_map_walls_match_the_maze_and_one_path_per_episode(run, tmp_path):
    _, model = cli.load_model(run / "hrl2e-AntPush-v0.zip")
    env = make_evaluation_env("AntPush", "hrl2e", max_episode_steps=20)
    parts = plot_trajectories(play(model, env, 3), env.unwrapped, str(tmp_path / "paths"), goals=True)
    task = env.unwrapped
    walls = [(i, j) for i, row in enumerate(task.maze_map) for j, cell in enumerate(row) if cell == 1]
    drawn = sorted((round(p.get_x() + p.get_width() / 2, 6), round(p.get_y() + p.get_height() / 2, 6)) for p in parts["walls"])
    assert drawn == sorted(tuple(np.round(task.cell_xy(i, j), 6)) for i, j in walls)
    assert all(p.get_width() == task.cell_size for p in parts["walls"])
    assert len(parts["paths"]) == 3 and len(parts["goals"]) == 3
    assert (tmp_path / "paths.png").stat().st_size > 0 and (tmp_path / "paths.svg").stat().st_size > 0


def test_cli_draws_from_a_run_folder_step_and_from_a_zip(run, tmp_path, capsys):
    cli.main(["trajectories", str(run), "--step", "100", "-n", "2", "-o", str(tmp_path / "at100")])
    printed = capsys.readouterr()
    assert "2 paths" in printed.out
    progress = printed.err.splitlines()  # captured, not a terminal: a line at the start, the quarters and the end
    assert progress[0] == "playing rl_model_100_steps.zip: started (2 episodes)" and len(progress) == 5
    assert (tmp_path / "at100.png").is_file() and (tmp_path / "at100.svg").is_file()
    cli.main(["trajectories", str(run / "hrl2e-AntPush-v0.zip"), "-n", "1", "--goals", "-o", str(tmp_path / "final")])
    assert "1 paths" in capsys.readouterr().out
    with pytest.raises(SystemExit, match=r"no checkpoint at step 150; it has \[100, 200\]"):
        cli.main(["trajectories", str(run), "--step", "150", "-o", str(tmp_path / "x")])


class PushesTheBlock:
    """Zero torques; at the first step of each episode it puts the block's (x, y) joints at ``joints``."""

    def __init__(self, task, joints):
        self.task, self.joints = task, joints

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        if episode_start[0]:
            qpos = self.task.data.qpos.copy()
            qpos[15:17] = self.joints
            self.task.set_state(qpos, self.task.data.qvel.copy())
        return np.zeros((len(obs), 8), np.float32), state


def test_the_blocks_path_follows_its_joints():
    env = make_evaluation_env("AntPush", "hrl2e", max_episode_steps=5)
    (trajectory,) = play(PushesTheBlock(env.unwrapped, (8.0, 0.0)), env, n_episodes=1)
    assert trajectory.block_xy.shape == (6, 2)
    np.testing.assert_array_equal(trajectory.block_xy[0], [0.0, 8.0])
    np.testing.assert_allclose(trajectory.block_xy[1:], np.tile([8.0, 8.0], (5, 1)), atol=0.05)  # in cell (2, 3)
    maze = make_evaluation_env("AntMaze", "hrl2e", max_episode_steps=5)
    assert play(PushesTheBlock(maze.unwrapped, ()), maze, n_episodes=1)[0].block_xy.shape == (0, 2)


def _trajectory(block_xy):
    xy = np.array([[0.0, 0.0], [-4.0, 4.0], [-6.0, 8.0]])
    return Trajectory(xy, np.empty((0, 2)), False, 11.0, np.empty((0, 2)), np.empty(0, dtype=int), np.asarray(block_xy, dtype=float))


def test_the_figure_draws_each_blocks_path_its_end_and_its_outline_there(tmp_path):
    task = make_evaluation_env("AntPush", "hrl2e").unwrapped
    pushed, still = [[0.0, 8.0], [2.0, 8.0], [8.0, 8.0]], [[0.0, 8.0]] * 3
    parts = plot_trajectories([_trajectory(pushed), _trajectory(still)], task, str(tmp_path / "push"))
    assert len(parts["block_paths"]) == len(parts["block_ends"]) == len(parts["block_outlines"]) == 2
    np.testing.assert_array_equal(np.column_stack(parts["block_paths"][0].get_data()), pushed)
    np.testing.assert_array_equal(np.column_stack(parts["block_ends"][0].get_data()), [[8.0, 8.0]])
    outline = parts["block_outlines"][0]
    assert (outline.get_width(), outline.get_height()) == (task.cell_size, task.cell_size)  # a square of its cell's size
    assert (outline.get_x() + outline.get_width() / 2, outline.get_y() + outline.get_height() / 2) == (8.0, 8.0)  # at its end
    assert outline.get_fill() is False
    np.testing.assert_array_equal(parts["block_paths"][0].get_color(), parts["paths"][0].get_color())  # beside its ant's
    assert parts["paths"][0].get_label() == "episode 0: closest 11.0, block moved 8.0"
    assert parts["paths"][1].get_label() == "episode 1: closest 11.0, block moved 0.0"
    maze = make_evaluation_env("AntMaze", "hrl2e").unwrapped
    parts = plot_trajectories([_trajectory(np.empty((0, 2)))], maze, str(tmp_path / "maze"))
    assert parts["block_paths"] == parts["block_ends"] == parts["block_outlines"] == []
    assert parts["paths"][0].get_label() == "episode 0: closest 11.0"
