"""HAC: the transitions of Levy et al. (ICLR 2019) on a scripted episode, bounded Q values, save/load,
a small learning run and a few hundred steps on the ant tasks."""

import numpy as np
import pytest
import torch as th

from sb3_hrl2e import HAC
from sb3_hrl2e.hac.hac import horizon_q_bound
from sb3_hrl2e.hac.policies import HACState
from sb3_hrl2e.common.evaluation import evaluate_success
from sb3_hrl2e.hac.transitions import (
    high_level_segment_transitions,
    hindsight_goal_transitions,
    low_level_action_transitions,
    sample_hindsight_indices,
)
from tests.toy_env import PointEnv, assert_same_networks_and_optimizers, deterministic_actions

GAMMA, H, THRESHOLD, END_THRESHOLD = 0.99, 3, 0.5, 0.5
IDX = (0, 1)
END_GOAL = np.array([4.0, 3.0])

# A scripted two-segment episode on states (x, y, t); f(s) = (x, y).
S = np.array([[0, 0, 0], [1, 0, 1], [2, 0, 2], [3, 0, 3], [3, 1, 4], [3, 2, 5]], dtype=np.float64)
A = np.array([[1, 0], [1, 0], [1, 0], [0, 1], [0, 1]], dtype=np.float64)
SUBGOAL_1 = np.array([2.0, 0.2])  # reached after 2 of H = 3 steps (distance 0.2), not tested
SUBGOAL_2 = np.array([5.0, 0.0])  # tested and missed in 3 steps (ends at (3, 2))


def assert_transition(tr, state, action, reward, next_state, goal, discount):
    np.testing.assert_array_equal(tr.state, state)
    np.testing.assert_array_equal(tr.action, action)
    assert tr.reward == reward
    np.testing.assert_array_equal(tr.next_state, next_state)
    np.testing.assert_allclose(tr.goal, goal)
    assert tr.discount == discount


def test_low_level_hindsight_action_and_goal_transitions():
    low = low_level_action_transitions(S[0:3], A[0:2], SUBGOAL_1, IDX, THRESHOLD, GAMMA)
    assert len(low) == 2
    assert_transition(low[0], S[0], A[0], -1.0, S[1], SUBGOAL_1, GAMMA)  # (1, 0) is 1.02 away: -1, gamma
    assert_transition(low[1], S[1], A[1], 0.0, S[2], SUBGOAL_1, 0.0)  # reached: 0, discount 0
    # Second segment: never within 0.5 of (5, 0)
    low2 = low_level_action_transitions(S[2:6], A[2:5], SUBGOAL_2, IDX, THRESHOLD, GAMMA)
    for t, tr in enumerate(low2):
        assert_transition(tr, S[2 + t], A[2 + t], -1.0, S[3 + t], SUBGOAL_2, GAMMA)
    # Hindsight goals: k = 2 (the final state (3, 2)) and k = 0 (the first next state (3, 0))
    her = hindsight_goal_transitions(low2, IDX, [2, 0], THRESHOLD, GAMMA)
    assert len(her) == 3 + 1
    assert_transition(her[0], S[2], A[2], -1.0, S[3], [3, 2], GAMMA)  # (3, 0) is 2 away from (3, 2)
    assert_transition(her[1], S[3], A[3], -1.0, S[4], [3, 2], GAMMA)  # (3, 1) is 1 away
    assert_transition(her[2], S[4], A[4], 0.0, S[5], [3, 2], 0.0)  # the relabelled goal itself
    assert_transition(her[3], S[2], A[2], 0.0, S[3], [3, 0], 0.0)


def test_high_level_hindsight_action_goal_and_subgoal_testing_transitions():
    seg1, test1 = high_level_segment_transitions(S[0], SUBGOAL_1, S[2], END_GOAL, False, False, IDX, THRESHOLD, H, GAMMA)
    seg2, test2 = high_level_segment_transitions(S[2], SUBGOAL_2, S[5], END_GOAL, False, True, IDX, THRESHOLD, H, GAMMA)
    # Hindsight action: the action is the position reached, f(s_end); end goal not reached: -1, gamma
    assert_transition(seg1, S[0], [2, 0], -1.0, S[2], END_GOAL, GAMMA)
    assert_transition(seg2, S[2], [3, 2], -1.0, S[5], END_GOAL, GAMMA)
    assert test1 is None  # not tested
    # Subgoal testing: the proposed subgoal (5, 0) missed -> penalty -H, discount 0
    assert_transition(test2, S[2], SUBGOAL_2, -float(H), S[5], END_GOAL, 0.0)
    # Hindsight goals over the episode's top-level transitions: k = 1 (final (3, 2)) and k = 0 ((2, 0))
    her = hindsight_goal_transitions([seg1, seg2], IDX, [1, 0], END_THRESHOLD, GAMMA)
    assert len(her) == 2 + 1
    assert_transition(her[0], S[0], [2, 0], -1.0, S[2], [3, 2], GAMMA)
    assert_transition(her[1], S[2], [3, 2], 0.0, S[5], [3, 2], 0.0)
    assert_transition(her[2], S[0], [2, 0], 0.0, S[2], [2, 0], 0.0)


def test_reached_tested_subgoal_and_end_goal_give_no_penalty():
    seg, test = high_level_segment_transitions(S[0], SUBGOAL_1, S[2], END_GOAL, True, True, IDX, THRESHOLD, H, GAMMA)
    assert test is None  # tested but reached
    assert_transition(seg, S[0], [2, 0], 0.0, S[2], END_GOAL, 0.0)  # the env reports success: 0, no bootstrap


def test_subgoal_test_and_hindsight_in_three_dimensions():
    """AntFall's goal space (x, y, z), threshold 1.5: a tested subgoal right under the ant's (x, y)
    but 2.6 lower (down in the chasm) is missed, penalty -H; the hindsight action is the 3-D
    position reached, and the bottom level's reward counts z too."""
    idx = (0, 1, 2)
    start, end = np.array([0.0, 0.0, 4.6, 0.0]), np.array([1.0, 2.0, 4.6, 0.1])  # states (x, y, z, t)
    below, level = np.array([1.0, 2.0, 2.0]), np.array([1.0, 2.5, 4.0])  # 2.6 away in z; 0.78 away
    end_goal = np.array([0.0, 27.0, 4.5])
    seg, test = high_level_segment_transitions(start, below, end, end_goal, False, True, idx, 1.5, H, GAMMA)
    assert_transition(seg, start, [1.0, 2.0, 4.6], -1.0, end, end_goal, GAMMA)
    assert_transition(test, start, below, -float(H), end, end_goal, 0.0)
    assert high_level_segment_transitions(start, level, end, end_goal, False, True, idx, 1.5, H, GAMMA)[1] is None
    (low,) = low_level_action_transitions(np.stack([start, end]), np.zeros((1, 8)), below, idx, 1.5, GAMMA)
    assert low.reward == -1.0 and low.discount == GAMMA  # missed: the planar distance alone would be 0


def test_hindsight_indices_include_the_final_state():
    rng = np.random.default_rng(0)
    for n in (1, 2, 7):
        indices = sample_hindsight_indices(n, 3, rng)
        assert indices[0] == n - 1 and len(indices) == min(3, n) and all(0 <= k < n for k in indices)
    assert sample_hindsight_indices(0, 3, rng) == []
    with pytest.raises(ValueError, match="outside"):
        hindsight_goal_transitions([], IDX, [0], THRESHOLD, GAMMA)


SMALL = dict(c=4, goal_threshold=0.5, learning_starts=50, batch_size=16, policy_kwargs=dict(net_arch=[16, 16]), seed=0)


def test_critic_output_is_bounded_for_arbitrary_inputs():
    model = HAC(PointEnv(), high_level_q_bound=7.0, **SMALL)
    policy = model.policy
    th.manual_seed(0)
    for net in (policy.low_level_critic, policy.high_level_critic):  # make the raw outputs huge, both signs
        for p in net.parameters():
            p.data.mul_(50.0)
    low_in = th.randn(1000, policy.low_level_critic.layers[0].in_features) * 1e3
    high_in = th.randn(1000, policy.high_level_critic.layers[0].in_features) * 1e3
    for q, bound in ((policy.low_level_q(low_in), 4.0), (policy.high_level_q(high_in), 7.0)):
        assert q.shape == (2, 1000)
        assert bool(((q >= -bound) & (q <= 0)).all())
        assert q.min() < -0.99 * bound and q.max() > -0.01 * bound  # both ends are reachable


def test_linear_q_output_is_the_raw_output_and_only_the_target_is_bounded():
    """``q_output="linear"``: Q is the critic's raw output (no sigmoid to saturate), the TD target
    is still clipped to [-H, 0], and the option survives save / load."""
    model = HAC(PointEnv(), q_output="linear", **SMALL)
    policy = model.policy
    low_in = th.randn(64, policy.low_level_critic.layers[0].in_features)
    th.testing.assert_close(policy.low_level_q(low_in), policy.low_level_critic(low_in).squeeze(-1))
    target = model._bounded_target(th.tensor([-1.0, -1.0, 0.0]), th.tensor([0.0, 0.0, 1.0]), th.tensor([-30.0, 5.0, -2.0]), 4.0)
    th.testing.assert_close(target, th.tensor([-4.0, 0.0, 0.0]))  # -1 - 29.7 -> -4; -1 + 4.95 -> 0; reached -> 0
    with pytest.raises(ValueError, match=r"q_output must be one of \('sigmoid', 'linear'\), got 'tanh'"):
        HAC(PointEnv(), q_output="tanh", **SMALL)


def test_random_action_rate_replaces_untested_actions_and_new_subgoals_by_uniform_ones():
    """Levy's ``random_action_perc``: with rate 1 every untested action and every new subgoal is
    uniform in [-1, 1] (mean 0, variance 1/3), a tested attempt keeps the actor's action; rate 0
    leaves the actor's output untouched."""
    model = HAC(PointEnv(), **SMALL)
    policy, n = model.policy, 4000
    obs = th.zeros(n, policy.observation_space.shape[0])
    far = np.full((n, 2), 10.0, dtype=np.float32)  # a subgoal far from the ant: the attempt goes on
    testing = np.arange(n) % 2 == 0
    state = HACState(far, np.full(n, 3), testing)
    with th.no_grad():  # acting, as in collect_rollouts
        actor = policy.low_level_actor(th.cat([obs[:, : policy.state_dim], th.as_tensor(far)], dim=-1))[0].numpy()
        actions, _, new = policy.step_hierarchy(obs, state, None, random_action_rate=1.0)
        assert not bool(new.any())
        np.testing.assert_allclose(actions[testing], actor[testing], rtol=1e-6)
        uniform = actions[~testing]
        assert abs(uniform.mean()) < 0.05 and abs(uniform.var() - 1 / 3) < 0.03 and np.abs(uniform).max() <= 1
        _, new_state, _ = policy.step_hierarchy(obs, None, None, random_action_rate=1.0)  # all new subgoals
        u = policy.normalise_subgoal(th.as_tensor(new_state.subgoal), obs[:, :2]).numpy()
        assert abs(u.mean()) < 0.05 and abs(u.var() - 1 / 3) < 0.03
        np.testing.assert_allclose(policy.step_hierarchy(obs, state, None)[0], actor, rtol=1e-6)


def test_subgoal_reach_issues_subgoals_near_the_ant_and_stores_actions_relative_to_it():
    """``subgoal_reach`` r: a subgoal is f(s) + r u, clipped to the subgoal range; the top level's
    stored actions are (subgoal - f(s_0)) / r, clipped to [-1, 1], so the hindsight action of an
    attempt that moved (0.3, -0.1) with r = 0.5 is (0.6, -0.2)."""
    model = HAC(PointEnv(), subgoal_reach=0.5, **SMALL)  # subgoal range [-2, 5] x [-2, 2]
    policy = model.policy
    position = th.tensor([[1.0, 1.0], [4.8, -1.9]])
    u = th.tensor([[1.0, -0.5], [1.0, -1.0]])
    th.testing.assert_close(policy.scale_subgoal(u, position), th.tensor([[1.5, 0.75], [5.0, -2.0]]))  # second: clipped
    th.testing.assert_close(policy.normalise_subgoal(th.tensor([[1.5, 0.75], [9.0, 1.0]]), position[:1]), th.tensor([[1.0, -0.5], [1.0, 0.0]]))
    start, end = np.array([1.0, 1.0, 0.0]), np.array([1.3, 0.9, 0.0])
    action_tr, _ = high_level_segment_transitions(start, np.array([2.0, 1.0]), end, END_GOAL, False, False, IDX, 0.1, 10.0, GAMMA)
    np.testing.assert_allclose(model._normalised(action_tr), [0.6, -0.2], rtol=1e-5)
    model.learn(300)
    n = model.high_level_replay_buffer.size()
    assert n > 0 and np.abs(model.high_level_replay_buffer.actions[:n]).max() <= 1.0
    obs = th.as_tensor(PointEnv().reset(seed=0)[0][None], dtype=th.float32)
    with th.no_grad():
        _, state, _ = policy.step_hierarchy(obs, None, None, goal_noise=0.5)
    assert np.abs(state.subgoal - obs[:, :2].numpy()).max() <= 0.5 + 1e-6
    with pytest.raises(ValueError, match="subgoal_reach must be a finite number > 0, got 0"):
        HAC(None, subgoal_reach=0, _init_setup_model=False)


def test_stored_transitions_follow_the_sparse_rules():
    model = HAC(PointEnv(), **SMALL)
    model.learn(300)
    for buffer, penalty in ((model.replay_buffer, None), (model.high_level_replay_buffer, -model.high_level_q_bound)):
        n = buffer.size()
        rewards, dones = buffer.rewards[:n, 0], buffer.dones[:n, 0]
        allowed = {-1.0, 0.0} | ({np.float32(penalty)} if penalty else set())
        assert set(np.unique(rewards)) <= allowed
        np.testing.assert_array_equal(dones, rewards != -1.0)  # reached goals and penalties do not bootstrap
    n = model.high_level_replay_buffer.size()
    assert (model.high_level_replay_buffer.rewards[:n] == np.float32(penalty)).any()  # some tested subgoal was missed
    assert np.abs(model.high_level_replay_buffer.actions[:n]).max() <= 1.0
    # AntMaze-style subgoal range on the toy env: origin and target (3, 0) widened by the bound 2
    assert model.subgoal_range == [[-2.0, -2.0], [5.0, 2.0]] and model.end_goal == [3.0, 0.0]


def test_a_missed_test_stores_the_lowest_target_the_top_level_can_learn():
    """Sec. 4.4: the penalty is the top level's lowest value. On the toy env (50-step episodes,
    c = 4: 13 top-level actions) the bound is (1 - 0.99^13) / 0.01 = 12.25; a missed test stores
    reward -12.25 with discount 0, so its target is -12.25 whatever the next state's value, the
    bound below which no target goes (H = 4, the old penalty, was worth less than an honest
    subgoal 5 actions from the target)."""
    model = HAC(PointEnv(), **SMALL)
    bound = (1 - 0.99**13) / 0.01
    assert model.high_level_q_bound == pytest.approx(bound)
    model.learn(300)
    buffer, n = model.high_level_replay_buffer, model.high_level_replay_buffer.size()
    rewards, dones = th.as_tensor(buffer.rewards[:n, 0]), th.as_tensor(buffer.dones[:n, 0])
    missed = rewards < -1
    assert bool(missed.any()) and bool((dones[missed] == 1).all())
    np.testing.assert_allclose(rewards[missed].numpy(), -bound, rtol=1e-6)
    for next_q in (th.zeros(n), th.full((n,), -bound), th.full((n,), -1e3)):  # any next value, even beyond the bound
        target = model._bounded_target(rewards, dones, next_q, model.high_level_q_bound)
        np.testing.assert_allclose(target[missed].numpy(), -bound, rtol=1e-6)
        assert float(target.min()) >= -bound * (1 + 1e-6)


def test_top_level_hindsight_share_follows_the_end_goal_threshold():
    """The logged share of the top level's hindsight goal transitions with reward 0: all of them when
    every relabelled end goal lies within the threshold, and only those relabelled with their own
    achieved position (transition k always reaches goal k) when the threshold is 0."""
    shares = {}
    for threshold in (1e3, 0.0):
        model = HAC(PointEnv(), end_goal_threshold=threshold, **SMALL)
        model.learn(300)
        shares[threshold] = model.logger.name_to_value["rollout/high_reward0_hindsight"]
        assert model._high_level_rewards, "no episode ended"
    assert shares[1e3] == 1.0
    assert 0.0 < shares[0.0] < 1.0


def test_high_level_gradient_steps_multiply_the_top_level_updates_only():
    """Every c = 4 steps the top level is trained ``high_level_gradient_steps`` times; the bottom level
    once per step either way. 300 steps from learning_starts 50: 250 bottom-level updates, and top-level
    updates at the 63 of them whose count is a multiple of 4 (buffer permitting)."""
    counts = {}
    for steps in (1, 3):
        model = HAC(PointEnv(), high_level_gradient_steps=steps, **SMALL)
        model.learn(300)
        counts[steps] = (model._n_updates, model._n_high_level_updates)
    assert counts[1][0] == counts[3][0] == 250
    assert 0 < counts[1][1] <= 63 and counts[3][1] == 3 * counts[1][1]


def test_the_top_level_logs_are_the_means_over_its_updates(monkeypatch):
    """With three top-level updates per turn, the logged top-level values are their mean (2.0 of
    1, 2, 3), not the last update's; the bottom level's single update is logged as it is."""
    model = HAC(PointEnv(), high_level_gradient_steps=3, **SMALL)
    model.learn(120)
    assert model.high_level_replay_buffer.size() >= SMALL["batch_size"]
    values = iter([1.0, 2.0, 3.0])
    monkeypatch.setattr(model, "_train_level", lambda level, batch_size: {f"train/{level}/critic_loss": next(values) if level == "high" else 7.0})
    model._n_updates = 8  # a multiple of c: the top level's turn
    assert model._gradient_update(SMALL["batch_size"]) == {"train/low/critic_loss": 7.0, "train/high/critic_loss": 2.0}


def test_fused_adam_by_default_trains_as_the_per_tensor_loop_does():
    """Every network steps with fused Adam unless the user names optimizer_kwargs; 100 updates of each
    on the same random-phase buffers and batches end with the same weights up to float rounding, far
    from where they started."""
    weights = {}
    for name, optimizer_kwargs in (("fused", None), ("plain", {})):
        policy_kwargs = dict(net_arch=[16, 16], optimizer_kwargs=optimizer_kwargs)
        model = HAC(PointEnv(), **{**SMALL, "learning_starts": 1000, "policy_kwargs": policy_kwargs})
        expected = True if optimizer_kwargs is None else None  # None: PyTorch's per-tensor loop
        assert [net.optimizer.defaults["fused"] for net in model.policy.trained_networks] == [expected] * 4
        start = model.policy.low_level_critic.layers[0].weight.detach().clone()
        model.learn(400)  # random actions only: the same buffers
        np.random.seed(0), th.manual_seed(0)  # the same batches and target noise
        model.train(gradient_steps=100, batch_size=16)
        assert (model.policy.low_level_critic.layers[0].weight - start).abs().max() > 1e-2
        weights[name] = model.policy.state_dict()
    for name, value in weights["fused"].items():
        np.testing.assert_allclose(value.numpy(), weights["plain"][name].numpy(), atol=1e-6, err_msg=name)


def test_training_mode_switches_the_trained_networks_and_leaves_the_targets_in_eval_mode():
    policy = HAC(PointEnv(), **SMALL).policy
    for mode in (True, False, True):
        policy.set_training_mode(mode)
        assert policy.training is mode and all(net.training is mode for net in policy.trained_networks)
        assert not any(net.training for net in (policy.high_level_actor_target, policy.low_level_critic_target))


def test_save_load_same_actions_learn_after_load_and_buffers(tmp_path):
    model = HAC(PointEnv(), **SMALL)
    model.learn(300)
    model.save(tmp_path / "hac")
    loaded = HAC.load(tmp_path / "hac.zip", env=PointEnv())
    np.testing.assert_array_equal(deterministic_actions(model), deterministic_actions(loaded))
    assert_same_networks_and_optimizers(model, loaded)
    assert loaded.subgoal_range == model.subgoal_range and loaded.end_goal_threshold == model.end_goal_threshold
    model.save_replay_buffer(tmp_path / "buffers")
    loaded.load_replay_buffer(tmp_path / "buffers.pkl")
    np.testing.assert_array_equal(loaded.high_level_replay_buffer.rewards, model.high_level_replay_buffer.rewards)
    assert loaded.replay_buffer.size() == model.replay_buffer.size() > 300  # hindsight goals add transitions
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 400
    with pytest.raises(ValueError, match="saved with c=4, but this model has c=5"):
        HAC(PointEnv(), **{**SMALL, "c": 5}).load_replay_buffer(tmp_path / "buffers.pkl")


# The cheap CI task of tests/test_learning.py (a point travelling 5 units to (4, 3), 40-step episodes).
TASK = dict(target=(4.0, 3.0), max_episode_steps=40, start_noise=1.0)
HYPER = dict(
    c=5, goal_threshold=0.5, end_goal_threshold=0.5, learning_starts=500, learning_rate=1e-3, actor_learning_rate=1e-3,
    high_level_exploration_noise=0.2, low_level_exploration_noise=0.2,
    high_level_target_policy_noise=0.2, high_level_target_noise_clip=0.5,
    low_level_target_policy_noise=0.2, low_level_target_noise_clip=0.5,
    policy_kwargs=dict(net_arch=[64, 64]), seed=0,
    # HAC's own top-level bound H = c: within 5000 steps the default horizon bound (8 top-level actions,
    # 7.7) learns this toy task in 2 of seeds 0-3 only (measured here), HAC's bound in each of them.
    high_level_q_bound=5.0,
)


@pytest.mark.slow
def test_hac_learns_to_reach_the_target():
    model = HAC(PointEnv(**TASK), **HYPER)
    rates = [evaluate_success(model, PointEnv(**TASK), 20, seed=1000).success_rate]
    model.learn(3000)
    rates.append(evaluate_success(model, PointEnv(**TASK), 20, seed=1000).success_rate)
    while model.num_timesteps < 5000 and max(rates) < 0.8:
        model.learn(1000, reset_num_timesteps=False)
        rates.append(evaluate_success(model, PointEnv(**TASK), 20, seed=1000).success_rate)
    assert rates[0] == 0.0 and max(rates) >= 0.8, rates  # seed 0, measured here: 0.0 untrained, 1.0 after 3000 steps


@pytest.mark.parametrize("env", ["AntMaze", "AntPush", "AntFall"])
def test_learn_on_ant_tasks(env):
    model = HAC(env, learning_starts=100, batch_size=16, policy_kwargs=dict(net_arch=[32, 32]), seed=0)
    model.learn(300)
    logged = model.logger.name_to_value
    assert model._n_updates == 200
    for key in ("train/low/critic_loss", "train/low/actor_loss", "train/high/critic_loss", "rollout/subgoal_success_rate"):
        assert key in logged, key
    low, high = model.subgoal_range
    expected = {"AntMaze": ([-4, -4], [20, 20]), "AntPush": ([-12, -4], [12, 20]),
                # AntFall: the cells in (x, y); z from the ground (0) to the target's 4.5, widened by the bound 0.5
                "AntFall": ([-4, -4, -0.5], [12, 28, 5.0])}[env]
    np.testing.assert_allclose([low, high], expected)
    end_goal = {"AntMaze": [0.0, 16.0], "AntPush": [0.0, 19.0], "AntFall": [0.0, 27.0, 4.5]}[env]
    assert model.end_goal == end_goal and model.end_goal_threshold == 5.0


def test_top_level_q_bound_follows_the_horizon_and_leaves_far_states_unclipped():
    """A 1500-step episode gives the top level 150 actions at -1: the bound is their discounted sum
    (77.9), so a state 50 subgoals from the target keeps its value -(1 - 0.99^50) / 0.01 = -39.5
    (HAC's H = 10 would clip it to -10)."""
    model = HAC("AntMazeHRL2E", policy_kwargs=dict(net_arch=[16]), seed=0)
    bound = (1 - 0.99**150) / (1 - 0.99)
    assert model.high_level_q_bound == pytest.approx(bound) and model.policy.high_level_q_bound == pytest.approx(bound)
    next_q = th.tensor([-(1 - 0.99**49) / 0.01])  # the true value 49 subgoals away
    target = model._bounded_target(th.tensor([-1.0]), th.tensor([0.0]), next_q, model.policy.high_level_q_bound)
    assert target.item() == pytest.approx(-(1 - 0.99**50) / 0.01)  # -39.5, not clipped
    assert model._bounded_target(th.tensor([-1.0]), th.tensor([0.0]), next_q, 10.0).item() == -10.0
    assert horizon_q_bound(None, 10, 0.99) == pytest.approx(100.0)
    assert horizon_q_bound(45, 10, 0.5) == pytest.approx(1 + 0.5 + 0.25 + 0.125 + 0.0625)  # ceil(45 / 10) = 5 actions


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(subgoal_test_rate=1.5), r"subgoal_test_rate must be a number in \[0, 1\], got 1.5"),
        (dict(n_hindsight_goals=-1), "n_hindsight_goals must be an integer >= 0, got -1"),
        (dict(high_level_q_bound=0.0), "high_level_q_bound must be a finite number > 0, got 0.0"),
        (dict(end_goal_threshold=-1.0), "end_goal_threshold must be a finite number >= 0, got -1.0"),
        (dict(high_level_gradient_steps=0), "high_level_gradient_steps must be an integer >= 1, got 0"),
    ],
)
def test_bad_hyperparameters_name_the_key_value_and_accepted_range(kwargs, message):
    with pytest.raises(ValueError, match=message):
        HAC(None, _init_setup_model=False, **kwargs)
