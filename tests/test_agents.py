"""The agents to watch in ``agents/``: each ``<name>.zip`` loads safely and reaches the success rate
recorded beside it, in ``<name>.evaluation.json`` (what ``sb3-hrl2e evaluate agents/<name>.zip``
writes: algorithm, env, protocol, episodes, first seed, horizon, success rate and each episode's
return). The returns make the check one on skill even for an agent that never succeeds: an agent
that plays differently (another policy, broken loading, a random actor) moves the ant elsewhere and
collects another return."""

import json
from pathlib import Path
from typing import Optional

import numpy as np
import pytest

from sb3_hrl2e.common.evaluation import make_evaluation_env
from sb3_hrl2e.zoo.cli import evaluate, load_model
from sb3_hrl2e.zoo.metrics import success_interval
from sb3_hrl2e.zoo.register import ALGORITHMS

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ROOT / "agents"
MAX_BYTES = 5_000_000
RETURN_TOLERANCE = 0.1  # relative, per episode


def check_recorded_success(agent: Path, report: Path) -> None:
    """``agent`` (at most 5 MB) loads with ``safe=True`` and plays its recorded episodes (same env,
    protocol, horizon and seeds) to the recorded success rate, within one episode, and to the
    recorded return of each episode, within ``RETURN_TOLERANCE`` in all but one: the episodes are
    deterministic, but another CPU's float rounding can tip one of them."""
    recorded_path = agent.with_suffix(".evaluation.json")
    assert recorded_path.is_file(), f"{agent} has no {recorded_path.name}: write it with `sb3-hrl2e evaluate {agent} --env <env> -n 5`"
    recorded = json.loads(recorded_path.read_text())
    assert agent.stat().st_size <= MAX_BYTES, f"{agent} is {agent.stat().st_size / 1e6:.1f} MB: save it with `sb3-hrl2e slim`"
    replayed = evaluate(agent, recorded["algo"], recorded["env"], recorded["n_episodes"], recorded["seed"],
                        recorded["max_episode_steps"], str(report), recorded["protocol"], safe=True)
    assert abs(replayed["success_rate"] - recorded["success_rate"]) <= 1 / recorded["n_episodes"] + 1e-9, (
        f"{agent}: success rate {replayed['success_rate']} over {recorded['n_episodes']} episodes, "
        f"{recorded['success_rate']} recorded in {recorded_path.name}")
    off = [(episode, round(replayed_return, 1), round(recorded_return, 1))
           for episode, (replayed_return, recorded_return) in enumerate(zip(replayed["returns"], recorded["returns"]))
           if abs(replayed_return - recorded_return) > RETURN_TOLERANCE * abs(recorded_return)]
    assert len(off) <= 1, (
        f"{agent}: {len(off)} of {recorded['n_episodes']} episodes' returns differ from those recorded in "
        f"{recorded_path.name} by more than {RETURN_TOLERANCE:.0%} (episode, replayed, recorded): {off}; "
        f"recorded on {_kernels(recorded.get('machine'))}, replayed on {_kernels(replayed['machine'])}")


def _kernels(machine: Optional[dict]) -> str:
    """The CPU and MKL kernel setting of an evaluation's ``machine`` record, in words."""
    if not machine:
        return "a machine it does not record"
    return f"{machine['cpu']} ({', '.join(machine['cpu_flags']) or 'no kernel flags read'}; MKL_CBWR={machine['environment'].get('MKL_CBWR', 'unset')})"


@pytest.mark.skipif(not list(AGENTS.glob("*.zip")), reason="agents/ holds no agent yet")
@pytest.mark.parametrize("agent", sorted(AGENTS.glob("*.zip")), ids=lambda path: path.name)
def test_each_agent_reaches_its_recorded_success(agent, tmp_path):
    check_recorded_success(agent, tmp_path / "replayed.json")


@pytest.mark.skipif(not list(AGENTS.glob("*.zip")), reason="agents/ holds no agent yet")
@pytest.mark.parametrize("agent", sorted(AGENTS.glob("*.zip")), ids=lambda path: path.name)
def test_each_agent_loads_safely_and_with_sb3s_load_and_both_play_the_same_action(agent):
    """What the file names (its policy class, spaces, schedule) loads both ways: rebuilt from readable
    fields (``safe=True``), and unpickled by SB3's own ``load``."""
    recorded = json.loads(agent.with_suffix(".evaluation.json").read_text())
    algorithm = ALGORITHMS[recorded["algo"]]
    env = make_evaluation_env(recorded["env"], recorded["protocol"])
    obs, _ = env.reset(seed=recorded["seed"])
    actions = []
    for model in (algorithm.load(agent, device="cpu", safe=True), algorithm.load(agent, device="cpu")):
        assert type(model) is algorithm and model.observation_space == env.observation_space
        action, _ = model.predict(obs[None], state=None, episode_start=np.ones(1, dtype=bool), deterministic=True)
        actions.append(action[0])
    env.close()
    assert env.action_space.contains(actions[0]) and np.abs(actions[0]).max() > 0
    np.testing.assert_array_equal(actions[0], actions[1])


@pytest.mark.skipif(not list(AGENTS.glob("*.zip")), reason="agents/ holds no agent yet")
@pytest.mark.parametrize("agent", sorted(AGENTS.glob("*.zip")), ids=lambda path: path.name)
def test_each_agent_has_its_100_episodes_and_the_pages_quote_them_with_the_interval(agent):
    """``<name>.evaluation-100.json`` (``sb3-hrl2e evaluate ... -n 100``): 100 episodes of the
    ``hrl2e`` protocol from seed 10000, whose Wilson interval is the one recorded, and
    ``agents/README.md`` quotes the rate with that interval (the front page too, for HIRO's)."""
    record = json.loads(agent.with_name(f"{agent.stem}.evaluation-100.json").read_text())
    assert (record["model"], record["n_episodes"], record["seed"], record["protocol"]) == (
        f"agents/{agent.name}", 100, 10_000, "hrl2e")
    rate = success_interval(record["successes"])
    assert record["success_rate"] == rate.point and len(record["returns"]) == 100
    assert (record["success_interval"]["low"], record["success_interval"]["high"]) == pytest.approx((rate.low, rate.high))
    quoted = f"{rate.point:.2f} [{rate.low:.2f}, {rate.high:.2f}]"
    (row,) = [line for line in (AGENTS / "README.md").read_text().splitlines() if line.startswith(f"| `{agent.name}` |")]
    assert f"**{quoted}** ({sum(record['successes'])} of 100)" in row
    if agent.stem == "hiro":
        assert f"{quoted} of 100 episodes" in " ".join((ROOT / "README.md").read_text().split())


def test_the_check_passes_a_faithful_record_and_fails_a_wrong_one(tmp_path):
    from sb3_hrl2e import HRL2E

    full = tmp_path / "full.zip"
    HRL2E("AntMaze", policy_kwargs=dict(net_arch=[32, 32]), buffer_size=100, seed=0).save(full)
    agent = tmp_path / "agents" / "hrl2e.zip"
    _, model = load_model(full, "hrl2e", env="AntMaze")
    model.save(agent, for_playing=True)
    evaluate(agent, env="AntMaze", n_episodes=2, max_episode_steps=20)  # writes agents/hrl2e.evaluation.json
    check_recorded_success(agent, tmp_path / "replayed.json")
    recorded = json.loads(agent.with_suffix(".evaluation.json").read_text())
    agent.with_suffix(".evaluation.json").write_text(json.dumps({**recorded, "success_rate": 1.0}))
    with pytest.raises(AssertionError, match=r"success rate 0.0 over 2 episodes, 1.0 recorded in hrl2e.evaluation.json"):
        check_recorded_success(agent, tmp_path / "replayed.json")
    halved = [0.5 * episode_return for episode_return in recorded["returns"]]
    agent.with_suffix(".evaluation.json").write_text(json.dumps({**recorded, "returns": halved}))
    with pytest.raises(AssertionError, match=r"2 of 2 episodes' returns differ .* by more than 10%.*; recorded on .*MKL_CBWR=COMPATIBLE\), "
                                             r"replayed on .*MKL_CBWR=COMPATIBLE\)"):
        check_recorded_success(agent, tmp_path / "replayed.json")
    agent.with_suffix(".evaluation.json").write_text(json.dumps({**recorded, "returns": halved, "machine": None}))
    with pytest.raises(AssertionError, match=r"recorded on a machine it does not record, replayed on "):
        check_recorded_success(agent, tmp_path / "replayed.json")
    one_off = [halved[0], *recorded["returns"][1:]]
    agent.with_suffix(".evaluation.json").write_text(json.dumps({**recorded, "returns": one_off}))
    check_recorded_success(agent, tmp_path / "replayed.json")
