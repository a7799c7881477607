"""Each equation the algorithm computes, against hand or plain per-member / per-sample references."""

import numpy as np
import pytest
import torch as th
from torch.nn import functional as F

from sb3_hrl2e import HRL2E
from sb3_hrl2e.common.correction import authors_off_policy_correction, off_policy_correction, sample_candidate_goals
from tests.toy_env import PointEnv

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), seed=0, device="cpu")


def member_forward(mlp, k, x):
    """Member k of a VectorizedMLP, computed alone with plain ops (the per-member reference)."""
    for i, layer in enumerate(mlp.layers):
        x = x @ layer.weight[k] + layer.bias[k, 0]
        if i < len(mlp.layers) - 1:
            x = F.relu(x)
    return th.tanh(x) if mlp.squash_output else x


# ----- Eq. 5, 6, 8, 14: what one rollout stores -----


def rollout(c=3, steps=7, max_episode_steps=50, learning_starts=10**6):
    model = HRL2E(
        PointEnv(max_episode_steps=max_episode_steps), n_low_level_policies=2, c=c, learning_starts=learning_starts, **SMALL
    )
    model.learn(steps)
    return model


def test_low_level_transitions_follow_eq5_and_eq8():
    model = rollout()
    buf = model.replay_buffer
    obs, next_obs = buf.observations[:7, 0], buf.next_observations[:7, 0]
    s, g, s2, g2 = obs[:, :3], obs[:, 3:], next_obs[:, :3], next_obs[:, 3:]
    np.testing.assert_allclose(g2, s[:, :2] + g - s2[:, :2], atol=1e-6)  # Eq. 5
    np.testing.assert_allclose(buf.rewards[:7, 0], -np.linalg.norm(s[:, :2] + g - s2[:, :2], axis=1), atol=1e-6)  # Eq. 8
    # Within a segment the next step's goal is the transitioned one; at c=3 a new goal starts.
    np.testing.assert_allclose(g[1], g2[0], atol=1e-6)
    np.testing.assert_allclose(g[2], g2[1], atol=1e-6)
    assert not np.allclose(g[3], g2[2])
    np.testing.assert_allclose(s[1:], s2[:-1], atol=1e-6)


def test_high_level_transition_and_gate_sample_follow_eq6_and_eq14():
    model = rollout(learning_starts=0)  # gate samples are stored only after the warm-up
    low, high, gates = model.replay_buffer, model.high_level_replay_buffer, model.gate_replay_buffer
    assert high.size() == 2  # steps 0-2 and 3-5; step 6 is an unfinished segment
    target = np.array([3.0, 0.0])
    for seg in range(2):
        states = low.observations[3 * seg : 3 * seg + 3, 0, :3]
        next_states = low.next_observations[3 * seg : 3 * seg + 3, 0, :3]
        goal = low.observations[3 * seg, 0, 3:]
        env_rewards = -np.linalg.norm(next_states[:, :2] - target, axis=1)
        assert high.rewards[seg] == pytest.approx(0.1 * env_rewards.sum(), abs=1e-5)  # Eq. 6 x 0.1
        np.testing.assert_allclose(high.states[seg], np.vstack([states, next_states[-1:]]), atol=1e-6)
        np.testing.assert_allclose(high.actions[seg], low.actions[3 * seg : 3 * seg + 3, 0], atol=1e-6)
        np.testing.assert_allclose(high.goals[seg], goal / model.goal_bound[0], atol=1e-6)
        assert high.lengths[seg] == 3 and high.dones[seg] == 0
        score = -np.linalg.norm(goal - (next_states[-1, :2] - states[0, :2]))  # Eq. 14, negative distance
        member = [m for m in range(2) if np.any(np.all(np.isclose(gates.inputs[m, : gates.sizes[m], :3], states[0]), axis=1))]
        assert len(member) == 1
        row = np.where(np.all(np.isclose(gates.inputs[member[0], :, :3], states[0]), axis=1))[0][0]
        assert gates.scores[member[0], row] == pytest.approx(score, abs=1e-5)
        np.testing.assert_allclose(gates.inputs[member[0], row], np.concatenate([states[0], goal]), atol=1e-6)
    assert gates.sizes.sum() == 2  # one sample per finished segment, only in its member's database


def test_segment_cut_by_time_limit_is_short_and_not_terminal():
    model = rollout(c=3, steps=4, max_episode_steps=4)
    high = model.high_level_replay_buffer
    assert high.size() == 2
    assert high.lengths[1] == 1 and high.dones[1] == 0  # truncated, so the high level bootstraps
    assert model.replay_buffer.timeouts[3, 0] == 1


# ----- Eq. 11: off-policy correction -----


def test_candidates_are_original_achieved_and_clipped_samples():
    th.manual_seed(0)
    goals, achieved = th.tensor([[1.0, -1.0]]), th.tensor([[30.0, 0.5]])
    bound = th.tensor([10.0, 10.0])
    cands = sample_candidate_goals(goals, achieved, bound, 10)
    assert cands.shape == (1, 10, 2)
    th.testing.assert_close(cands[0, 0], goals[0])
    th.testing.assert_close(cands[0, 1], th.tensor([10.0, 0.5]))  # achieved, clipped to the range
    assert cands.abs().max() <= 10.0


def test_correction_picks_the_goal_that_explains_the_actions():
    # pi(s, g) = 0.1 * g (the goal part of the input); the segment was produced with goal g* = (2, 1).
    actor = lambda x: 0.1 * x[:, 2:4]  # noqa: E731  state (x, y), goal (gx, gy)
    positions = th.tensor([[0.0, 0.0], [0.5, 0.2], [1.2, 0.6], [2.0, 1.0]])  # f(s_t) .. f(s_{t+3})
    true_goal = positions[-1] - positions[0]
    actions = 0.1 * (true_goal + positions[0] - positions[:3])  # a_i = pi(s_i, g_i), g_i by Eq. 5
    result = off_policy_correction(
        actor,
        positions[None],
        actions[None],
        th.ones(1, 3, dtype=th.bool),
        th.tensor([[-5.0, 4.0]]),
        [0, 1],
        th.tensor([10.0, 10.0]),
    )
    th.testing.assert_close(result.goals[0], true_goal)
    assert bool(result.changed[0])
    # When the stored goal is already the best explanation it is kept (ties favour the original).
    kept = off_policy_correction(actor, positions[None], actions[None], th.ones(1, 3, dtype=th.bool), true_goal[None], [0, 1], th.tensor([10.0, 10.0]))
    th.testing.assert_close(kept.goals[0], true_goal)
    assert not bool(kept.changed[0])


def test_batched_correction_equals_per_sample_loop():
    th.manual_seed(3)
    batch, c, s_dim, a_dim = 6, 4, 5, 3
    weight = th.randn(s_dim + 2, a_dim)
    actor = lambda x: th.tanh(x @ weight)  # noqa: E731
    states, actions = th.randn(batch, c + 1, s_dim), th.rand(batch, c, a_dim) * 2 - 1
    lengths = th.tensor([4, 4, 2, 1, 3, 4])
    mask = th.arange(c)[None] < lengths[:, None]
    goals, bound = th.randn(batch, 2), th.tensor([2.0, 2.0])
    th.manual_seed(7)
    result = off_policy_correction(actor, states, actions, mask, goals, [0, 1], bound)
    th.manual_seed(7)
    final = states[th.arange(batch), lengths][:, :2]
    cands = sample_candidate_goals(goals, final - states[:, 0, :2], bound, 10)
    for b in range(batch):
        errors = []
        for cand in cands[b]:
            err = 0.0
            for i in range(int(lengths[b])):
                g_i = cand + states[b, 0, :2] - states[b, i, :2]
                err += 0.5 * ((actions[b, i] - actor(th.cat([states[b, i], g_i])[None])[0]) ** 2).sum()
            errors.append(err)
        th.testing.assert_close(result.goals[b], cands[b, int(np.argmin(errors))])


# ----- Eq. 5, 8, 10, 11 with three-dimensional goals (AntFall's (x, y, z), bound (10, 10, 0.5)) -----

FALL_BOUND = th.tensor([10.0, 10.0, 0.5])


def test_antfall_rollout_stores_three_dimensional_goals_by_eq5_and_eq8():
    model = HRL2E("AntFall", n_low_level_policies=2, c=3, learning_starts=10**6, **SMALL)
    model.learn(7)
    buf = model.replay_buffer
    obs, next_obs = buf.observations[:7, 0], buf.next_observations[:7, 0]
    s, g, s2, g2 = obs[:, :30], obs[:, 30:], next_obs[:, :30], next_obs[:, 30:]
    assert g.shape == (7, 3) and np.all(np.abs(g[0]) <= [10.0, 10.0, 0.5])
    np.testing.assert_allclose(g2, s[:, :3] + g - s2[:, :3], atol=1e-5)  # Eq. 5 in (x, y, z)
    np.testing.assert_allclose(buf.rewards[:7, 0], -np.linalg.norm(s[:, :3] + g - s2[:, :3], axis=1), atol=1e-5)  # Eq. 8
    high = model.high_level_replay_buffer
    np.testing.assert_allclose(high.goals[0] * [10.0, 10.0, 0.5], g[0], atol=1e-5)  # stored normalised per dimension


def test_candidates_are_clipped_to_each_goal_dimension():
    th.manual_seed(0)
    goals, achieved = th.tensor([[1.0, -1.0, 0.2]]), th.tensor([[30.0, 0.5, -2.0]])
    cands = sample_candidate_goals(goals, achieved, FALL_BOUND, 10)
    assert cands.shape == (1, 10, 3)
    th.testing.assert_close(cands[0, 0], goals[0])
    th.testing.assert_close(cands[0, 1], th.tensor([10.0, 0.5, -0.5]))  # achieved, clipped to (10, 10, 0.5)
    assert (cands[0, :, 2].abs() <= 0.5).all() and (cands[0, :, :2].abs() <= 10.0).all()


@pytest.mark.parametrize("variant", ["hiro", "authors"])
def test_correction_in_three_dimensions_picks_the_goal_that_explains_the_actions(variant):
    # pi(s, g) = 0.1 * g on state (x, y, z) and goal (gx, gy, gz); the segment climbs 0.4 in z. The
    # achieved displacement, by hand: (2.0, 1.0, 4.6) - (0.0, 0.0, 4.2) = (2, 1, 0.4), inside the bound.
    actor = lambda x: 0.1 * x[:, 3:6]  # noqa: E731
    positions = th.tensor([[0.0, 0.0, 4.2], [0.5, 0.2, 4.3], [1.2, 0.6, 4.5], [2.0, 1.0, 4.6]])
    true_goal = th.tensor([2.0, 1.0, 0.4])
    actions = 0.1 * (true_goal + positions[0] - positions[:3])  # a_i = pi(s_i, g_i), g_i by Eq. 5 in 3-D
    correction = off_policy_correction if variant == "hiro" else authors_off_policy_correction
    result = correction(actor, positions[None], actions[None], th.ones(1, 3, dtype=th.bool),
                        th.tensor([[-5.0, 4.0, -0.3]]), [0, 1, 2], FALL_BOUND)
    th.testing.assert_close(result.goals[0], true_goal)
    assert bool(result.changed[0])


def test_gate_features_carry_the_three_dimensional_position_and_goal():
    model = HRL2E("AntFall", n_low_level_policies=2, gate_input="position", **SMALL)
    gates = model.policy.gates
    assert gates.input_dim == 6
    state, goal = th.arange(30.0)[None], th.tensor([[3.0, -1.0, 0.4]])
    th.testing.assert_close(gates.features(state, goal), th.tensor([[0.0, 1.0, 2.0, 3.0, -1.0, 0.4]]))
    assert gates.select(state, goal).shape == (1,)


# ----- Eq. 12: ensemble target -----


@pytest.mark.parametrize("ensemble_target", ["member_action", "own_action"])
@pytest.mark.parametrize("shared_minibatch", [False, True])
def test_ensemble_target_equals_per_member_loop(ensemble_target, shared_minibatch):
    k, batch = 3, 5
    model = HRL2E(
        PointEnv(), n_low_level_policies=k, ensemble_target=ensemble_target, shared_minibatch=shared_minibatch,
        low_level_target_policy_noise=0.0, gamma=0.9, **SMALL,
    )
    policy = model.policy
    th.manual_seed(4)
    d = model.state_dim + 2
    shape = (batch,) if shared_minibatch else (k, batch)
    next_obs, rewards = th.randn(*shape, d), th.randn(*shape)
    dones = (th.rand(*shape) < 0.3).float()
    with th.no_grad():
        target, _ = policy.low_level.target(next_obs, rewards, dones, 0.9, 0.0, 0.0, ensemble_target)
        expected = th.zeros(k, batch)
        for j in range(k):
            s2 = next_obs if shared_minibatch else next_obs[j]
            r, dn = (rewards, dones) if shared_minibatch else (rewards[j], dones[j])
            mins = []
            for m in range(k):
                actor_member = j if ensemble_target == "member_action" else m
                a2 = member_forward(policy.low_level.actor_target, actor_member, s2)
                x = th.cat([s2, a2], dim=-1)
                q1 = member_forward(policy.low_level.critic_target, m, x)[:, 0]
                q2 = member_forward(policy.low_level.critic_target, k + m, x)[:, 0]
                mins.append(th.minimum(q1, q2))
            expected[j] = r + 0.9 * (1 - dn) * th.stack(mins).mean(0)  # Eq. 12
    if shared_minibatch and ensemble_target == "own_action":
        assert target.shape == (batch,)
        target = target.expand(k, batch)
    th.testing.assert_close(target.expand(k, batch), expected, rtol=1e-5, atol=1e-5)


# ----- Eq. 15: gates -----


def test_gate_loss_is_per_member_mse_on_own_database():
    model = HRL2E(PointEnv(), n_low_level_policies=3, gate_batch_size=4, **SMALL)
    db = model.gate_replay_buffer
    rng = np.random.default_rng(0)
    for _ in range(5):
        db.add(0, rng.normal(size=5), 1.5)
        db.add(2, rng.normal(size=5), -2.0)
    gates = model.policy.gates
    np.random.seed(11)
    sample = db.sample(4)
    assert sample.valid.tolist() == [True, False, True]
    with th.no_grad():
        ref = []
        for m in (0, 2):
            pred = member_forward(gates.scorers, m, sample.inputs[m])[:, 0]
            ref.append(((sample.scores[m, :, 0] - pred) ** 2).mean())  # Eq. 15
    np.random.seed(11)
    loss = model._train_gates()
    assert loss == pytest.approx(float(sum(ref) / 2), rel=1e-5)
