"""The four options that reproduce the HRL2E authors' code (github qin-you/HRL2E at 8bc8424) where
it departs from the paper: each pinned on a small hand-built batch, and the paper's presets use them."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HIRO, HRL2E
from sb3_hrl2e.common.correction import authors_off_policy_correction, off_policy_correction
from sb3_hrl2e.common.goals import gate_score, projected_displacement
from sb3_hrl2e.hrl2e.policies import LowLevelEnsemble, smoothed
from sb3_hrl2e.zoo.register import config_path, load_config
from tests.test_equations import SMALL, member_forward
from tests.toy_env import PointEnv

BOUND = th.tensor([10.0, 10.0])


def goal_actor(x):
    """pi(s, g) = 0.1 g: the state is (x, y), the goal its last two inputs."""
    return 0.1 * x[:, 2:4]


# ----- correction_variant="authors" -----


def two_segments():
    """Sample 0 starts at (0, 0), sample 1 at (20, 20); sample 1's actions were produced by the goal
    (13, 1) carried along *sample 0's* positions (what the authors' code scores them with)."""
    p0 = th.tensor([[0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [3.0, 1.0]])
    p1 = th.tensor([[20.0, 20.0], [24.0, 20.0], [28.0, 20.5], [33.0, 21.0]])
    cand = p1[-1] - p0[0]  # end_1 - start_0 = (33, 21): outside the +-10 range
    a0 = 0.1 * ((p0[-1] - p0[0]) + p0[0] - p0[:3])
    a1 = 0.1 * (cand + p0[0] - p0[:3])
    return th.stack([p0, p1]), th.stack([a0, a1]), th.ones(2, 3, dtype=th.bool), cand


def test_authors_correction_scores_every_sample_on_sample_0s_states_with_an_unclipped_mean():
    states, actions, mask, cand = two_segments()
    goals = th.tensor([[-5.0, 4.0], [-5.0, 4.0]])
    th.manual_seed(0)
    result = authors_off_policy_correction(goal_actor, states, actions, mask, goals, [0, 1], BOUND)
    th.testing.assert_close(result.goals[1], cand)  # end_1 - start_0, never clipped to the range
    th.testing.assert_close(result.goals[0], states[0, -1] - states[0, 0])
    assert result.changed.tolist() == [True, True]
    # The correct correction centres sample 1 on its own displacement and clips it: (10, 1).
    th.manual_seed(0)
    hiro = off_policy_correction(goal_actor, states, actions, mask, goals, [0, 1], BOUND)
    assert hiro.goals.abs().max() <= 10.0
    assert not th.allclose(hiro.goals[1], cand)


def test_authors_correction_equals_their_per_sample_loop():
    """A plain transcription of ``correction_before_train`` / ``off_policy_correction`` (hiro.py)."""
    th.manual_seed(5)
    batch, c = 4, 3
    weight = th.randn(4, 2)
    actor = lambda x: th.tanh(x @ weight)  # noqa: E731
    states, actions = 5 * th.randn(batch, c + 1, 2), th.rand(batch, c, 2) * 2 - 1
    goals, mask = th.randn(batch, 2), th.ones(batch, c, dtype=th.bool)
    th.manual_seed(9)
    result = authors_off_policy_correction(actor, states, actions, mask, goals, [0, 1], BOUND)
    th.manual_seed(9)
    mean = states[:, -1] - states[0, 0]
    samples = (mean[:, None] + 0.5 * BOUND * th.randn(batch, 8, 2)).clamp(-10, 10)
    for i in range(batch):
        candidates = [*samples[i], mean[i], goals[i]]  # their order
        state_sequence = states[0, :c]  # state_arr[0] for every i
        surr = [
            -((actions[i] - actor(th.cat([state_sequence, state_sequence[0] + g - state_sequence], dim=-1))) ** 2).mean()
            for g in candidates
        ]
        best = int(th.stack(surr).argmax())
        th.testing.assert_close(result.goals[i], candidates[best])
        assert bool(result.changed[i]) == (best != 9)


def test_authors_correction_uses_the_target_actor_and_hiro_the_online_one():
    for variant, expected in (("authors", True), ("hiro", False)):
        model = HIRO(PointEnv(), correction_variant=variant, learning_starts=0, batch_size=4, c=2, **SMALL)
        model.learn(12)
        used = []
        act = model.policy.low_level.act
        model.policy.low_level.act = lambda x, members=None, target=False: used.append(target) or act(x, members, target)
        model._train_high_level(4)
        assert used and set(used) == {expected}


# ----- critic_input_units="env" -----


def test_env_unit_critics_see_actions_times_their_bound():
    th.manual_seed(1)
    ensemble = LowLevelEnsemble(3, 2, 2, [8], action_scale=th.tensor([30.0, 30.0]))
    obs, actions = th.randn(5, 3), th.rand(5, 2) * 2 - 1
    q = ensemble.q(ensemble.critic_inputs(obs, actions))  # (2, K, B)
    for m in range(4):
        expected = member_forward(ensemble.critic, m, th.cat([obs, 30 * actions], dim=-1))[:, 0]
        th.testing.assert_close(q[m // 2, m % 2], expected)


def test_critic_input_units_set_both_levels_scales_and_keep_the_saved_weights():
    env_units = HRL2E("AntMaze", critic_input_units="env", n_low_level_policies=2, **SMALL).policy
    normalized = HRL2E("AntMaze", n_low_level_policies=2, **SMALL).policy
    th.testing.assert_close(env_units.low_level.critic_action_scale, th.full((8,), 30.0))
    th.testing.assert_close(env_units.high_level.critic_goal_scale, th.full((2,), 10.0))
    assert normalized.low_level.critic_action_scale is None and normalized.high_level.critic_goal_scale is None
    assert env_units.state_dict().keys() == normalized.state_dict().keys()  # older zips load either way
    obs, goal = th.randn(3, 30), th.rand(3, 2) * 2 - 1
    th.testing.assert_close(env_units.high_level.critic_inputs(obs, goal), th.cat([obs, 10 * goal], dim=-1))


# ----- gate_score_label="dcos" -----


def test_dcos_label_is_the_displacement_projected_on_the_goal():
    position, goal, final = np.array([1.0, 1.0]), np.array([3.0, 4.0]), np.array([4.0, 5.0])
    assert projected_displacement(position, goal, final) == pytest.approx(5.0)  # (3, 4) . (3, 4) / 5
    assert gate_score(position, goal, final) == pytest.approx(0.0)  # Eq. 14: the goal was met exactly
    assert projected_displacement(position, goal, np.array([1.0, 1.0])) == 0.0  # no move
    assert projected_displacement(position, np.zeros(2), final) == 0.0  # zero goal (theirs: NaN)
    # Perpendicular displacement scores 0, backwards negative.
    assert projected_displacement(np.zeros(2), np.array([1.0, 0.0]), np.array([0.0, 2.0])) == pytest.approx(0.0)
    assert projected_displacement(np.zeros(2), np.array([1.0, 0.0]), np.array([-2.0, 0.0])) == pytest.approx(-2.0)


def test_gate_database_stores_the_chosen_label():
    model = HRL2E(PointEnv(), n_low_level_policies=2, c=3, learning_starts=0, gate_score_label="dcos", **SMALL)
    model.learn(6)
    low, gates = model.replay_buffer, model.gate_replay_buffer
    for seg in range(2):
        start = low.observations[3 * seg, 0, :2]
        goal = low.observations[3 * seg, 0, 3:]
        final = low.next_observations[3 * seg + 2, 0, :2]
        rows = [(m, r) for m in range(2) for r in range(gates.sizes[m]) if np.allclose(gates.inputs[m, r, :2], start)]
        assert len(rows) == 1
        assert gates.scores[rows[0]] == pytest.approx(float(projected_displacement(start, goal, final)), abs=1e-5)


# ----- target_noise_draw="per_batch" -----


def test_per_batch_noise_is_one_vector_per_network_and_per_sample_noise_is_not():
    th.manual_seed(0)
    actions = th.zeros(3, 50, 2)  # (K, B, A)
    per_batch = smoothed(actions, 0.2, 0.5, "per_batch")
    assert th.equal(per_batch, per_batch[:, :1].expand_as(per_batch))  # the same noise for every sample
    assert not th.allclose(per_batch[0, 0], per_batch[1, 0])  # each member's batch its own draw
    per_sample = smoothed(actions, 0.2, 0.5, "per_sample")
    assert per_sample[:, 1:].ne(per_sample[:, :1]).any()
    assert per_batch.abs().max() <= 0.5 and per_sample.abs().max() <= 0.5
    high = smoothed(th.zeros(50, 2), 0.2, 0.5, "per_batch")  # the high level's (B, G)
    assert th.equal(high, high[:1].expand_as(high))


def test_target_noise_draw_reaches_both_levels():
    policy = HRL2E(PointEnv(), target_noise_draw="per_batch", **SMALL).policy
    assert policy.low_level.noise_draw == "per_batch" and policy.high_level.noise_draw == "per_batch"


# ----- the presets -----


@pytest.mark.parametrize("algo", ["hrl2e", "hiro"])
@pytest.mark.parametrize("env_id", ["hrl2e/AntMazeHRL2E-v0", "hrl2e/AntPush-v0", "hrl2e/AntFall-v0", "hrl2e/AntCorridor-v0"])
def test_paper_presets_use_the_authors_variants(algo, env_id):
    entry = load_config(config_path(algo))[env_id]
    assert entry["correction_variant"] == "authors"
    assert entry["critic_input_units"] == "env"
    assert entry["target_noise_draw"] == "per_batch"
    assert entry.get("gate_score_label") == ("dcos" if algo == "hrl2e" else None)


def test_constructor_defaults_keep_the_paper():
    model = HRL2E(PointEnv(), **SMALL)
    assert (model.correction_variant, model.critic_input_units, model.gate_score_label, model.target_noise_draw) == (
        "hiro", "normalized", "distance", "per_sample"
    )


@pytest.mark.parametrize(
    "key, value", [("correction_variant", "theirs"), ("critic_input_units", "raw"), ("gate_score_label", "cos"), ("target_noise_draw", "once")]
)
def test_bad_variant_names_are_refused(key, value):
    with pytest.raises(ValueError, match=key):
        HRL2E(PointEnv(), **{key: value}, **SMALL)
