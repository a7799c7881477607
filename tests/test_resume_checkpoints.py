"""A run continued with ``-i`` saves checkpoints while it trains (``--save-freq``) and keeps counting steps."""

from sb3_hrl2e import HIRO, train

TINY = ["learning_starts:50", "batch_size:16", "buffer_size:1000", "policy_kwargs:dict(net_arch=[16])"]


def test_a_continued_run_saves_checkpoints_during_training(tmp_path):
    common = ["--algo", "hiro", "--env", "PointMaze_UMaze-v3", "-f", str(tmp_path), "--seed", "0", "--num-threads", "1",
              "--eval-freq", "-1", "--save-freq", "100", "--save-replay-buffer", "-params", *TINY]
    train.main([*common, "-n", "100"])
    train.main([*common, "-n", "100", "-i", str(tmp_path / "hiro" / "PointMaze_UMaze-v3_1" / "rl_model_100_steps.zip")])
    checkpoint = HIRO.load(tmp_path / "hiro" / "PointMaze_UMaze-v3_2" / "rl_model_200_steps.zip")
    assert checkpoint.num_timesteps == 200 and "learn" not in vars(checkpoint) and "learn" not in vars(HIRO)
