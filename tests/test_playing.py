"""Agents saved for playing (``save(..., for_playing=True)``, ``sb3-hrl2e slim``): smaller, safe to
load, the same actions as the full agent, and refused by ``learn``."""

import io
import json
import zipfile

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HAC, HIRO, HRL2E
from sb3_hrl2e.zoo.cli import main as cli_main
from sb3_hrl2e.common.evaluation import replan_predict
from sb3_hrl2e.common.playing import PlayingAgentError
from tests.toy_env import PointEnv, deterministic_actions

SMALL = dict(policy_kwargs=dict(net_arch=[64, 64]), learning_starts=50, batch_size=16, buffer_size=1000, c=4, seed=0)
GATES = dict(gate_learning_starts=80, gate_batch_size=16)


@pytest.fixture(scope="module")
def agents(tmp_path_factory):
    """(model, full file, file for playing) of each algorithm after 200 steps on PointEnv."""
    folder = tmp_path_factory.mktemp("playing")
    saved = {}
    for cls in (HRL2E, HIRO, HAC):
        model = cls(PointEnv(), **SMALL, **(GATES if cls is HRL2E else {}))
        model.learn(200)
        model.save(folder / f"{cls.__name__}_full.zip")
        model.save(folder / f"{cls.__name__}_play.zip", for_playing=True)
        saved[cls] = model, folder / f"{cls.__name__}_full.zip", folder / f"{cls.__name__}_play.zip"
    return saved


def _entries(path):
    with zipfile.ZipFile(path) as archive:
        return set(archive.namelist()), th.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


@pytest.mark.parametrize("cls", [HRL2E, HIRO, HAC])
def test_a_file_for_playing_keeps_the_actors_only_and_plays_the_same(agents, cls):
    model, full, play = agents[cls]
    assert play.stat().st_size < 0.4 * full.stat().st_size
    names, policy = _entries(play)
    assert not any(name.endswith("optimizer.pth") for name in names) and any(n.endswith("optimizer.pth") for n in _entries(full)[0])
    kept = {name.split(".layers.")[0] for name in policy if ".layers." in name}
    expected = {
        HRL2E: {"high_level.actor", "high_level.actor_target", "low_level.actor", "gates.scorers"},
        HIRO: {"high_level.actor", "high_level.actor_target", "low_level.actor"},
        HAC: {"high_level_actor", "low_level_actor"},
    }[cls]
    assert kept == expected
    loaded = cls.load(play, safe=True)
    assert loaded.for_playing and not model.for_playing
    np.testing.assert_array_equal(deterministic_actions(loaded), deterministic_actions(model))
    if cls is not HAC:  # the authors' evaluate() acts with the high level's target actor
        obs = np.random.default_rng(0).normal(size=(8, 3)).astype(np.float32)
        np.testing.assert_array_equal(replan_predict(loaded, obs), replan_predict(model, obs))
    assert loaded.num_timesteps == model.num_timesteps == 200 and loaded.learning_starts == 50


@pytest.mark.parametrize("cls", [HRL2E, HAC])
def test_learn_refuses_an_agent_for_playing_and_the_full_one_still_learns(agents, cls, tmp_path):
    model, _, play = agents[cls]
    loaded = cls.load(play, env=PointEnv(), safe=True)
    with pytest.raises(PlayingAgentError, match=r"saved for playing .* not the critics, target networks and optimizer "
                                                r"states that learning needs; continue training from the run's full agent"):
        loaded.learn(10)
    loaded.save(tmp_path / "again.zip")  # still for playing
    assert cls.load(tmp_path / "again.zip").for_playing and _entries(tmp_path / "again.zip")[1].keys() == _entries(play)[1].keys()
    model.learn(10, reset_num_timesteps=False)  # saving for playing left the model whole
    assert model.num_timesteps == 210


def test_a_file_for_playing_without_an_actor_is_refused(agents, tmp_path):
    _, _, play = agents[HRL2E]
    with zipfile.ZipFile(play) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    policy = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
    del policy["low_level.actor.layers.0.weight"]
    buffer = io.BytesIO()
    th.save(policy, buffer)
    entries["policy.pth"] = buffer.getvalue()
    with zipfile.ZipFile(tmp_path / "broken.zip", "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)
    with pytest.raises(RuntimeError, match=r"missing \['low_level.actor.layers.0.weight'\], unexpected \[\]"):
        HRL2E.load(tmp_path / "broken.zip", safe=True)


def test_slim_command_makes_an_agent_that_evaluate_and_trajectories_play(tmp_path, capsys):
    full = tmp_path / "hrl2e-AntMaze-v0.zip"
    HRL2E("AntMaze", policy_kwargs=dict(net_arch=[32, 32]), buffer_size=100, seed=0).save(full)
    cli_main(["slim", str(full), "--algo", "hrl2e", "-o", str(tmp_path / "agents" / "hrl2e")])
    play = tmp_path / "agents" / "hrl2e.zip"
    assert f"wrote {play}" in capsys.readouterr().out
    reports = []
    for path, algo in ((full, ["--algo", "hrl2e"]), (play, [])):  # no --algo: the file says it is HRL2E's
        cli_main(["evaluate", str(path), *algo, "--env", "AntMaze", "-n", "2", "--max-episode-steps", "20",
                  "--json", str(tmp_path / "report.json")])
        reports.append(json.loads((tmp_path / "report.json").read_text()))
    assert reports[1]["algo"] == "hrl2e" and reports[1]["returns"] == reports[0]["returns"]
    cli_main(["trajectories", str(play), "--env", "AntMaze", "-n", "1", "--max-episode-steps", "20", "-o", str(tmp_path / "paths")])
    assert (tmp_path / "paths.png").is_file()


def test_video_plays_an_agent_for_playing(tmp_path, needs_gl):
    HRL2E("AntMaze", policy_kwargs=dict(net_arch=[32, 32]), buffer_size=100, seed=0).save(tmp_path / "agent.zip", for_playing=True)
    cli_main(["video", str(tmp_path / "agent.zip"), "--env", "AntMaze", "-n", "5", "-o", str(tmp_path / "episode.gif")])
    assert (tmp_path / "episode.gif").stat().st_size > 0
