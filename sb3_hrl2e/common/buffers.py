"""Replay buffers of the high level and of the Gates (one environment, numpy storage).

The low level uses SB3's own ``ReplayBuffer`` over the low-level observation ``concat(s, g)``.
"""

from __future__ import annotations

from typing import NamedTuple, Union

import numpy as np
import torch as th


class HighLevelSamples(NamedTuple):
    """A mini-batch of high-level transitions (Algorithm 1, line 11), as torch tensors.

    observations (B, O), goals (B, G) normalised to [-1, 1], rewards (B, 1) = scaled Eq. 6 sums,
    next_observations (B, O), dones (B, 1), states (B, c + 1, S), actions (B, c, A) normalised,
    mask (B, c) True for the steps that belong to the segment.
    """

    observations: th.Tensor
    goals: th.Tensor
    rewards: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    states: th.Tensor
    actions: th.Tensor
    mask: th.Tensor


class HighLevelReplayBuffer:
    """Circular buffer of high-level transitions ``(s_t, g_t, r^h, s_{t+c}, done, s_seq, a_seq)``.

    :param buffer_size: capacity in high-level transitions
    :param obs_dim: high-level observation size O
    :param goal_dim: goal size G
    :param state_dim: low-level state size S
    :param action_dim: low-level action size A
    :param c: segment length (steps per high-level action)
    :param device: where sampled tensors go
    """

    def __init__(
        self,
        buffer_size: int,
        obs_dim: int,
        goal_dim: int,
        state_dim: int,
        action_dim: int,
        c: int,
        device: Union[th.device, str] = "cpu",
    ):
        self.buffer_size = buffer_size
        self.c = c
        self.device = th.device(device)
        self.pos = 0
        self.full = False
        self.observations = np.zeros((buffer_size, obs_dim), dtype=np.float32)
        self.next_observations = np.zeros((buffer_size, obs_dim), dtype=np.float32)
        self.goals = np.zeros((buffer_size, goal_dim), dtype=np.float32)
        self.rewards = np.zeros((buffer_size,), dtype=np.float32)
        self.dones = np.zeros((buffer_size,), dtype=np.float32)
        self.states = np.zeros((buffer_size, c + 1, state_dim), dtype=np.float32)
        self.actions = np.zeros((buffer_size, c, action_dim), dtype=np.float32)
        self.lengths = np.zeros((buffer_size,), dtype=np.int64)

    def size(self) -> int:
        """Number of stored transitions."""
        return self.buffer_size if self.full else self.pos

    def add(
        self,
        obs: np.ndarray,
        goal: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        done: bool,
        states: np.ndarray,
        actions: np.ndarray,
        length: int,
    ) -> None:
        """Store one segment: ``states`` (c + 1, S) and ``actions`` (c, A), of which the first
        ``length + 1`` states and ``length`` actions are valid (``1 <= length <= c``)."""
        if not 1 <= length <= self.c:
            raise ValueError(f"segment length must be in [1, {self.c}], got {length}")
        i = self.pos
        self.observations[i] = obs
        self.goals[i] = goal
        self.rewards[i] = reward
        self.next_observations[i] = next_obs
        self.dones[i] = done
        self.states[i] = states
        self.actions[i] = actions
        self.lengths[i] = length
        self.pos = (self.pos + 1) % self.buffer_size
        self.full = self.full or self.pos == 0

    def sample(self, batch_size: int) -> HighLevelSamples:
        """Uniform mini-batch of ``batch_size`` transitions."""
        idx = np.random.randint(0, self.size(), size=batch_size)
        mask = np.arange(self.c)[None, :] < self.lengths[idx, None]

        def t(x: np.ndarray) -> th.Tensor:
            return th.as_tensor(x, device=self.device)

        return HighLevelSamples(
            t(self.observations[idx]),
            t(self.goals[idx]),
            t(self.rewards[idx, None]),
            t(self.next_observations[idx]),
            t(self.dones[idx, None]),
            t(self.states[idx]),
            t(self.actions[idx]),
            t(mask),
        )


class GateSamples(NamedTuple):
    """``inputs`` (K, N', D) and ``scores`` (K, N', 1) per member; ``valid`` (K,) members with data."""

    inputs: th.Tensor
    scores: th.Tensor
    valid: th.Tensor


class GateDatabase:
    """The K gate databases ``B_k^G = {(s_i, g_i, score_k^i)}`` (Sec. IV-C), one per member.

    A sample goes only to the database of the member that executed the segment. Each database is
    a circular buffer of its own; sampling draws ``N'`` entries from every non-empty one at once.

    :param buffer_size: capacity of each member's database
    :param n_members: K
    :param input_dim: gate input size D
    :param device: where sampled tensors go
    """

    def __init__(self, buffer_size: int, n_members: int, input_dim: int, device: Union[th.device, str] = "cpu"):
        self.buffer_size = buffer_size
        self.n_members = n_members
        self.device = th.device(device)
        self.inputs = np.zeros((n_members, buffer_size, input_dim), dtype=np.float32)
        self.scores = np.zeros((n_members, buffer_size), dtype=np.float32)
        self.pos = np.zeros(n_members, dtype=np.int64)
        self.sizes = np.zeros(n_members, dtype=np.int64)

    def add(self, member: int, gate_input: np.ndarray, score: float) -> None:
        """Store ``(gate_input, score)`` in member ``member``'s database."""
        i = self.pos[member]
        self.inputs[member, i] = gate_input
        self.scores[member, i] = score
        self.pos[member] = (i + 1) % self.buffer_size
        self.sizes[member] = min(self.sizes[member] + 1, self.buffer_size)

    def sample(self, batch_size: int) -> GateSamples:
        """``batch_size`` entries per member (members without data get zeros and ``valid=False``)."""
        idx = (np.random.random((self.n_members, batch_size)) * self.sizes[:, None]).astype(np.int64)
        rows = np.arange(self.n_members)[:, None]
        return GateSamples(
            th.as_tensor(self.inputs[rows, idx], device=self.device),
            th.as_tensor(self.scores[rows, idx, None], device=self.device),
            th.as_tensor(self.sizes > 0, device=self.device),
        )
