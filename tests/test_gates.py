"""Gates learn which member is best where, and the argmax then picks it (Eq. 13-15)."""

import numpy as np
import torch as th

from sb3_hrl2e import HRL2E
from tests.toy_env import PointEnv


def test_gates_pick_the_member_that_scores_best_in_each_region():
    model = HRL2E(PointEnv(), n_low_level_policies=3, gate_input="position", gate_batch_size=64,
                  gate_learning_rate=3e-3, policy_kwargs=dict(net_arch=[32, 32]), seed=0)
    rng = np.random.default_rng(0)
    db = model.gate_replay_buffer
    # Member 1 reaches its goals when x < 0, member 2 when x > 0; member 0 never does well.
    for _ in range(2000):
        for member in range(3):
            position, goal = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
            good = (member == 1 and position[0] < 0) or (member == 2 and position[0] > 0)
            score = -0.2 if good else -2.0
            db.add(member, np.concatenate([position, goal]), score + rng.normal(0, 0.1))
    np.random.seed(0)
    for _ in range(1500):
        model._train_gates()
    position = th.as_tensor(rng.uniform(-2, 2, (500, 2)), dtype=th.float32)
    position = position[position[:, 0].abs() > 0.2]
    state = th.cat([position, th.zeros(len(position), 1)], dim=1)  # (x, y, t)
    goal = th.as_tensor(rng.uniform(-2, 2, (len(position), 2)), dtype=th.float32)
    with th.no_grad():
        chosen = model.policy.select_member(state, goal).numpy()
    expected = np.where(position[:, 0].numpy() < 0, 1, 2)
    assert (chosen == expected).mean() > 0.9


def test_member_is_chosen_only_when_the_high_level_emits_a_goal():
    model = HRL2E(PointEnv(), n_low_level_policies=3, c=4, learning_starts=0, gate_learning_starts=0,
                  gate_epsilon=1.0, policy_kwargs=dict(net_arch=[8]), seed=1)
    model.learn(40)
    # With epsilon 1 each new goal gets a random member; within a segment it never changes.
    members = []
    state, start = None, np.ones(1, dtype=bool)
    obs = model.env.reset()
    for _ in range(40):
        with th.no_grad():
            _, state = model.policy.step_hierarchy(th.as_tensor(obs), state, start, member_epsilon=1.0)
        start = np.zeros(1, dtype=bool)
        members.append(int(state.member[0]))
    segments = np.array(members).reshape(10, 4)
    assert (segments == segments[:, :1]).all()
    assert len(set(segments[:, 0])) > 1
