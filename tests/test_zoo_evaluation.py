"""The zoo launcher's periodic evaluation protocol and resumable checkpoints (replay buffers kept)."""

import numpy as np
import pytest

from sb3_hrl2e import HRL2E
from sb3_hrl2e.zoo import register, train


def _option(argv, flag):
    """The values following ``flag`` in ``argv`` (up to the next option)."""
    i = argv.index(flag) + 1
    values = []
    while i < len(argv) and not argv[i].startswith("-"):
        values.append(argv[i])
        i += 1
    return values


def test_paper_tasks_evaluate_with_the_hrl2e_protocol_every_1e4_steps_by_default():
    for env in ("AntMazeHRL2E", "AntPush", "AntFall"):
        argv = train.zoo_argv(["--algo", "hrl2e", "--env", env])
        assert _option(argv, "--eval-freq") == ["10000"] and _option(argv, "--eval-episodes") == ["20"]
        assert _option(argv, "--eval-env-kwargs") == ["terminate_on_success:True"]  # the task's 1500 / 1000 steps


def test_hiro_protocol_and_user_options_win_over_the_defaults():
    argv = train.zoo_argv([
        "--algo", "hiro", "--env", "AntMazeHRL2E", "--eval-protocol", "hiro", "--eval-freq", "500",
        "--eval-env-kwargs", "max_episode_steps:50",
    ])
    assert _option(argv, "--eval-freq") == ["500"] and _option(argv, "--eval-episodes") == ["20"]
    # the protocol's kwargs first, the user's last (the zoo keeps the last value of a key)
    assert _option(argv, "--eval-env-kwargs") == ["max_episode_steps:500", "terminate_on_success:False", "max_episode_steps:50"]


def test_other_envs_keep_the_zoo_defaults_and_replan_is_refused():
    argv = train.zoo_argv(["--algo", "hrl2e", "--env", "PointMaze_UMaze-v3"])
    assert "--eval-freq" not in argv and "--eval-env-kwargs" not in argv
    with pytest.raises(ValueError, match=r"--eval-protocol 'authors-replan'.*\('hrl2e', 'hiro'\).*sb3-hrl2e evaluate --protocol authors-replan"):
        train.zoo_argv(["--algo", "hrl2e", "--env", "AntMazeHRL2E", "--eval-protocol", "authors-replan"])


TINY = ["learning_starts:50", "batch_size:16", "buffer_size:2000", "policy_kwargs:dict(net_arch=[16])", "gate_learning_starts:20"]


def test_checkpoints_keep_the_buffers_and_i_continues_the_step_count(tmp_path):
    logs = tmp_path / "logs"
    common = ["--algo", "hrl2e", "--env", "AntMazeHRL2E", "-f", str(logs), "--seed", "0", "--num-threads", "1",
              "--eval-freq", "-1", "--save-replay-buffer", "-params", *TINY]
    train.main([*common, "-n", "150", "--save-freq", "100"])
    run = logs / "hrl2e" / "hrl2e-AntMazeHRL2E-v0_1"
    assert (run / "rl_model_100_steps.zip").is_file()
    checkpoint = run / "rl_model_100_steps.zip"
    # the end of the run overwrote the checkpoint's buffers: -i refuses it before making a run folder
    with pytest.raises(SystemExit, match=r"the agent of step 100, but .*replay_buffer.npz holds the replay buffers of step 150 "
                                         r".*agent of step 150 \(.*hrl2e-AntMazeHRL2E-v0.zip\)"):
        train.main([*common, "-n", "50", "-i", str(checkpoint)])
    assert not (logs / "hrl2e" / "hrl2e-AntMazeHRL2E-v0_2").exists()
    # as if the run had been killed after its checkpoint at 100 steps: the buffers of that checkpoint
    (run / "replay_buffer.npz").unlink()
    callback_run = tmp_path / "callback"
    from sb3_hrl2e.common.resume import ResumableCheckpointCallback

    entry = register.entry_for(register.load_config(register.config_path("hrl2e")), "hrl2e/AntMazeHRL2E-v0")
    model = register.build_model("hrl2e", "hrl2e/AntMazeHRL2E-v0", entry, learning_starts=50, batch_size=16, buffer_size=2000,
                                 gate_learning_starts=20, policy_kwargs=dict(net_arch=[16]))
    model.learn(150, callback=ResumableCheckpointCallback(100, str(callback_run)))
    saved = HRL2E.load(callback_run / "rl_model_100_steps.zip")
    saved.load_replay_buffer(callback_run / "replay_buffer.npz")
    # SB3 calls callbacks between the env step and storing its transition: the checkpoint of step 100
    # holds the 99 stored transitions and the 9 finished segments
    assert saved.num_timesteps == 100
    assert saved.replay_buffer.size() == 99 and saved.high_level_replay_buffer.size() == 9
    (callback_run / "replay_buffer.npz").rename(run / "replay_buffer.npz")
    # -i continues: the buffers are loaded next to the checkpoint and the count goes on from 100
    train.main([*common, "-n", "50", "-i", str(checkpoint)])
    resumed = HRL2E.load(logs / "hrl2e" / "hrl2e-AntMazeHRL2E-v0_2" / "hrl2e-AntMazeHRL2E-v0.zip")
    assert resumed.num_timesteps == 150
    resumed.load_replay_buffer(logs / "hrl2e" / "hrl2e-AntMazeHRL2E-v0_2" / "replay_buffer.npz")
    assert resumed.replay_buffer.size() == 149  # 99 loaded + 50 new


def test_a_continued_run_evaluates_at_the_multiples_of_eval_freq_of_the_whole_run():
    from sb3_hrl2e import HIRO
    from sb3_hrl2e.common.callbacks import ProtocolEvalCallback
    from sb3_hrl2e.common.evaluation import make_evaluation_env

    model = HIRO("AntMaze", learning_starts=10, batch_size=8, buffer_size=200, policy_kwargs=dict(net_arch=[8]), seed=0)
    def callback():
        return ProtocolEvalCallback({"hrl2e": make_evaluation_env("AntMaze", "hrl2e", max_episode_steps=3)},
                                    n_eval_episodes=1, eval_freq=10, verbose=0)

    first, continued = callback(), callback()
    model.learn(15, callback=first)
    model.learn(20, callback=continued, reset_num_timesteps=False)  # as -i from a checkpoint at step 15
    assert [step for step, _ in first.evaluations] == [10]
    assert [step for step, _ in continued.evaluations] == [20, 30]  # not 25 and 35


def test_evaluations_on_antpush_record_where_the_block_ended(tmp_path):
    from sb3_hrl2e import HIRO
    from sb3_hrl2e.common.callbacks import ProtocolEvalCallback
    from sb3_hrl2e.common.evaluation import make_evaluation_env
    from tests.test_evaluation import BlockPushedAtReset

    def callback():
        pushed = BlockPushedAtReset(make_evaluation_env("AntPush", "hrl2e", max_episode_steps=3), (8.0, 0.0))
        return ProtocolEvalCallback({"hrl2e": pushed, "hiro": make_evaluation_env("AntPush", "hiro", max_episode_steps=3)},
                                    n_eval_episodes=2, eval_freq=10, log_path=str(tmp_path), verbose=0)

    model = HIRO("AntPush", learning_starts=10, batch_size=8, buffer_size=200, policy_kwargs=dict(net_arch=[8]), seed=0)
    first = callback()
    model.learn(20, callback=first)
    pushed, still = np.load(tmp_path / "evaluations.npz"), np.load(tmp_path / "evaluations_hiro.npz")
    np.testing.assert_allclose(pushed["block_distances"], np.full((2, 2), 8.0), atol=0.05)
    assert pushed["block_moved"].tolist() == [[True, True], [True, True]]
    assert still["block_distances"].shape == (2, 2) and still["block_distances"].max() < 0.05  # 3 steps: the ant is 4 away
    assert not still["block_moved"].any()
    np.testing.assert_allclose(pushed["block_displacements"], np.tile([8.0, 0.0], (2, 2, 1)), atol=0.05)
    assert still["block_displacements"].shape == (2, 2, 2)
    resumed = callback()  # a run continued from a checkpoint reads them back
    resumed.load_evaluations(str(tmp_path))
    assert [r.block_distances for _, r in resumed.history["hrl2e"]] == [r.block_distances for _, r in first.history["hrl2e"]]
    assert [r.block_displacements for _, r in resumed.history["hrl2e"]] == [r.block_displacements for _, r in first.history["hrl2e"]]
    assert [r.block_moved for _, r in resumed.history["hiro"]] == [[False, False], [False, False]]


def test_evaluations_from_before_the_block_displacements_are_kept_and_get_nan_ones(tmp_path):
    from sb3_hrl2e.common.callbacks import ProtocolEvalCallback
    from sb3_hrl2e.common.evaluation import evaluate_success, make_evaluation_env
    from tests.test_evaluation import BlockPushedAtReset, Still

    older = tmp_path / "older"  # a file an earlier version wrote: the block's distance and cell, not its displacement
    older.mkdir()
    np.savez(older / "evaluations.npz", timesteps=np.array([10]), results=np.array([[-3.0, -4.0]]),
             ep_lengths=np.array([[3, 3]]), successes=np.array([[False, False]]), closest_distances=np.array([[8.0, 8.0]]),
             protocol=np.array("hrl2e"), block_distances=np.array([[0.01, 8.0]]), block_moved=np.array([[False, True]]))
    env = make_evaluation_env("AntPush", "hrl2e", max_episode_steps=3)
    callback = ProtocolEvalCallback({"hrl2e": env}, n_eval_episodes=2, eval_freq=10, log_path=str(tmp_path), verbose=0)
    callback.load_evaluations(str(older))
    callback.history["hrl2e"].append((20, evaluate_success(Still(), BlockPushedAtReset(env, (0.0, 8.0)), 2)))
    callback.save_evaluations(str(tmp_path))
    data = np.load(tmp_path / "evaluations.npz")
    assert data["timesteps"].tolist() == [10, 20] and data["block_moved"].tolist() == [[False, True], [True, True]]
    assert np.isnan(data["block_displacements"][0]).all()
    np.testing.assert_allclose(data["block_displacements"][1], [(0.0, 8.0), (0.0, 8.0)], atol=0.05)


def test_paper_task_evaluates_both_protocols_from_learning_starts_with_the_closest_distance(tmp_path):
    logs = tmp_path / "logs"
    train.main([
        "--algo", "hiro", "--env", "AntMazeHRL2E", "-f", str(logs), "--seed", "0", "--num-threads", "1", "-n", "200",
        "--eval-freq", "50", "--eval-episodes", "2", "--eval-env-kwargs", "max_episode_steps:10",
        "-params", "learning_starts:100", "batch_size:16", "buffer_size:2000", "policy_kwargs:dict(net_arch=[16])",
    ])
    run = logs / "hiro" / "hrl2e-AntMazeHRL2E-v0_1"
    for name in ("evaluations.npz", "evaluations_authors-replan.npz"):
        data = np.load(run / name)
        assert data["timesteps"].tolist() == [100, 150, 200]  # none during the random warm-up
        for key in ("results", "ep_lengths", "successes", "closest_distances"):
            assert data[key].shape == (3, 2)
        assert (data["ep_lengths"] == 10).all()  # the user's --eval-env-kwargs reach both protocols
        # the ant starts at (0, 0), 16 from the target, and cannot get far in 10 steps
        assert np.all((data["closest_distances"] > 14) & (data["closest_distances"] <= 16.5))
        assert "block_distances" not in data and "block_moved" not in data  # the maze has no block
    assert (run / "best_model.zip").is_file()


def test_only_hrl2e_and_hiro_on_the_authors_tasks_add_the_authors_protocol():
    assert train.eval_protocols("hrl2e", "hrl2e/AntPush-v0", "hrl2e") == ("hrl2e", "authors-replan")
    assert train.eval_protocols("hrl2e", "hrl2e/AntFall-v0", "hrl2e") == ("hrl2e", "authors-replan")
    assert train.eval_protocols("hac", "hrl2e/AntFall-v0", "hrl2e") == ("hrl2e",)
    assert train.eval_protocols("hiro", "hrl2e/AntMazeHRL2E-v0", "hiro") == ("hiro", "authors-replan")
    assert train.eval_protocols("hac", "hrl2e/AntMazeHRL2E-v0", "hrl2e") == ("hrl2e",)
    assert train.eval_protocols("hrl2e", "hrl2e/AntMaze-v0", "hrl2e") == ("hrl2e",)
    assert train.eval_protocols("hiro", "hrl2e/AntCorridor-v0", "hrl2e") == ("hrl2e",)


def test_the_corridor_evaluates_10_episodes_every_1e4_steps():
    argv = train.zoo_argv(["--algo", "hiro", "--env", "AntCorridor"])
    assert _option(argv, "--eval-freq") == ["10000"] and _option(argv, "--eval-episodes") == ["10"]
