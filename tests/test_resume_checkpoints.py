"""A run continued with ``-i`` saves checkpoints while it trains (``--save-freq``) and keeps counting steps."""

from sb3_hrl2e import HIRO, HRL2E
from sb3_hrl2e.zoo import train

TINY = ["learning_starts:50", "batch_size:16", "buffer_size:1000", "policy_kwargs:dict(net_arch=[16])"]


def test_a_continued_run_saves_checkpoints_at_the_multiples_of_save_freq_of_the_whole_run(tmp_path):
    common = ["--algo", "hiro", "--env", "PointMaze_UMaze-v3", "-f", str(tmp_path), "--seed", "0", "--num-threads", "1",
              "--eval-freq", "-1", "--save-freq", "100", "--save-replay-buffer", "-params", *TINY]
    train.main([*common, "-n", "150"])
    # from the final agent of step 150 (its buffers are the last written): a checkpoint at 200, not at 150 + 100
    train.main([*common, "-n", "100", "-i", str(tmp_path / "hiro" / "PointMaze_UMaze-v3_1" / "PointMaze_UMaze-v3.zip")])
    continued = tmp_path / "hiro" / "PointMaze_UMaze-v3_2"
    assert sorted(path.name for path in continued.glob("rl_model_*.zip")) == ["rl_model_200_steps.zip"]
    checkpoint = HIRO.load(continued / "rl_model_200_steps.zip")
    assert checkpoint.num_timesteps == 200 and "learn" not in vars(checkpoint) and "learn" not in vars(HIRO)


def test_i_refuses_a_missing_unreadable_or_other_algorithms_agent_before_making_a_run_folder(tmp_path):
    import pytest

    common = ["--algo", "hiro", "--env", "PointMaze_UMaze-v3", "-f", str(tmp_path / "logs"), "-n", "10"]
    with pytest.raises(SystemExit, match=r"-i .*gone.zip: no such file"):
        train.main([*common, "-i", str(tmp_path / "gone.zip")])
    truncated = tmp_path / "truncated.zip"
    HIRO("AntMaze", buffer_size=100, policy_kwargs=dict(net_arch=[8])).save(truncated)
    truncated.write_bytes(truncated.read_bytes()[:200])  # as a kill during a copy leaves it
    with pytest.raises(SystemExit, match=r"truncated.zip is not a readable agent .zip"):
        train.main([*common, "-i", str(truncated)])
    other = tmp_path / "hrl2e.zip"
    HRL2E("AntMaze", buffer_size=100, policy_kwargs=dict(net_arch=[8])).save(other)
    with pytest.raises(SystemExit, match=r"-i .*hrl2e.zip: an agent saved by HRL2E, but --algo hiro trains HIRO: pass --algo hrl2e to continue it"):
        train.main([*common, "-i", str(other)])
    assert not (tmp_path / "logs").exists()


def test_buffers_of_an_older_format_belong_to_the_agent_saved_last_before_them(tmp_path):
    import os

    import pytest

    from sb3_hrl2e.common.buffer_files import write_buffers
    from sb3_hrl2e.common.resume import check_buffers_match

    model = HIRO("AntMaze", buffer_size=100, policy_kwargs=dict(net_arch=[8]))
    for step, written in ((100, 1_000), (150, 2_000)):
        model.num_timesteps = step
        model.save(tmp_path / f"rl_model_{step}_steps.zip")
        os.utime(tmp_path / f"rl_model_{step}_steps.zip", (written, written))
    model.num_timesteps = 900
    model.save(tmp_path / "best_model.zip")  # saved between the last checkpoint and its buffers, with none of its own
    os.utime(tmp_path / "best_model.zip", (2_000.5, 2_000.5))
    with open(tmp_path / "replay_buffer.npz", "wb") as file:
        write_buffers(file, {"format": "hierarchical"}, {})  # no step recorded, as before 2026-12-19
    os.utime(tmp_path / "replay_buffer.npz", (2_001, 2_001))
    check_buffers_match(tmp_path / "rl_model_150_steps.zip")
    with pytest.raises(ValueError, match=r"the agent of step 100, but .* holds the replay buffers of step 150"):
        check_buffers_match(tmp_path / "rl_model_100_steps.zip")


def test_resume_starts_a_run_continues_it_from_its_latest_agent_with_buffers_and_stops_at_its_total(tmp_path, capsys):
    import shutil

    from sb3_hrl2e.zoo.register import read_run_file

    logs = tmp_path / "logs"
    common = ["--algo", "hiro", "--env", "PointMaze_UMaze-v3", "-f", str(logs), "--seed", "0", "--num-threads", "1",
              "--eval-freq", "-1", "--save-freq", "100", "--save-replay-buffer", "--resume", "-params", *TINY]
    runs = logs / "hiro"
    train.main([*common, "-n", "150"])  # nothing saved yet: the run starts
    assert "starting the run" in capsys.readouterr().err
    train.main([*common, "-n", "250"])  # the same command with a larger total: 100 steps more, from step 150
    assert "continuing" in capsys.readouterr().err
    first, second = runs / "PointMaze_UMaze-v3_1", runs / "PointMaze_UMaze-v3_2"
    assert read_run_file(second / "PointMaze_UMaze-v3" / "args.yml")["trained_agent"] == str(first / "PointMaze_UMaze-v3.zip")
    assert HIRO.load(second / "PointMaze_UMaze-v3.zip").num_timesteps == 250
    train.main([*common, "-n", "250"])  # complete: no new run folder
    assert "complete, nothing to train" in capsys.readouterr().err
    assert sorted(p.name for p in runs.iterdir()) == ["PointMaze_UMaze-v3_1", "PointMaze_UMaze-v3_2"]
    # the second run killed before its end: its checkpoint of step 200 lost its buffers to the final save,
    # so it continues from the first run's final agent of step 150, the latest one with its buffers
    (second / "PointMaze_UMaze-v3.zip").unlink()
    train.main([*common, "-n", "250"])
    third = runs / "PointMaze_UMaze-v3_3"
    assert read_run_file(third / "PointMaze_UMaze-v3" / "args.yml")["trained_agent"] == str(first / "PointMaze_UMaze-v3.zip")
    assert HIRO.load(third / "PointMaze_UMaze-v3.zip").num_timesteps == 250
    # another seed's run is another run
    shutil.rmtree(third)
    train.main([*[arg if arg != "0" else "1" for arg in common], "-n", "100"])
    assert "starting the run" in capsys.readouterr().err
    assert read_run_file(third / "PointMaze_UMaze-v3" / "args.yml")["seed"] == 1
    # the same seed with other -params is another experiment: it starts, and says which run it left alone
    train.main([*common, "tau:0.01", "-n", "100"])  # common ends with -params
    err = capsys.readouterr().err
    assert f"{first} has seed 0 but was trained with" in err and "'tau': 0.01" in err and "starting the run" in err
    fourth = read_run_file(runs / "PointMaze_UMaze-v3_4" / "PointMaze_UMaze-v3" / "args.yml")
    assert fourth["seed"] == 0 and fourth["hyperparams"]["tau"] == 0.01 and fourth["trained_agent"] == ""


def test_resume_refuses_a_command_that_cannot_find_or_continue_its_run(tmp_path):
    import pytest

    common = ["--algo", "hiro", "--env", "PointMaze_UMaze-v3", "-f", str(tmp_path / "logs"), "--resume"]
    with pytest.raises(SystemExit, match=r"give both \(got --seed -1, -n 100\)"):
        train.main([*common, "-n", "100", "--save-replay-buffer"])
    with pytest.raises(SystemExit, match=r"give both \(got --seed 0, -n -1\)"):
        train.main([*common, "--seed", "0", "--save-replay-buffer"])
    with pytest.raises(SystemExit, match=r"add --save-replay-buffer"):
        train.main([*common, "--seed", "0", "-n", "100"])
    with pytest.raises(SystemExit, match=r"drop -i a.zip"):
        train.main([*common, "--seed", "0", "-n", "100", "--save-replay-buffer", "-i", "a.zip"])
    assert not (tmp_path / "logs").exists()
