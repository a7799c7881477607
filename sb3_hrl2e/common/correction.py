"""HIRO's off-policy correction of high-level goals (HRL2E paper, Eq. 10 and Eq. 11).

A stored high-level transition carries the states ``s_t .. s_{t+c}`` and low-level actions
``a_t .. a_{t+c-1}`` of its segment. Before each high-level update its goal is replaced by the
candidate that makes the stored actions most likely under the current low-level policy ``pi_u``.

Candidates (HIRO paper, Nachum et al. 2018, arXiv:1805.08296, Sec. 3.3; HRL2E paper, Sec. IV-A;
the scale and clipping from HIRO's code, tensorflow/models research/efficient-hrl ``agent.py``,
``InverseDynamics.sample`` with ``sc=0.5``): the original goal, the achieved displacement
``f(s_{t+c}) - f(s_t)``, and ``n_candidates - 2`` samples from ``N(f(s_{t+c}) - f(s_t),
(0.5 * bound)^2)``, everything clipped to the goal range ``[-bound, bound]``. Each candidate is
carried along the segment with the goal transition (Eq. 5), which telescopes to
``g_i = g + f(s_t) - f(s_i)``. The whole mini-batch is scored by batched actor forwards over its
``batch x candidates x c`` inputs, ``CHUNK_ROWS`` rows at a time: a (2000, 300) activation (2.4 MB)
stays near the core's cache, where one (10000, 300) pass does not; on the 2-core benchmark machine
(docs/benchmarks.md) that made the default correction (10,000 rows) 1.3x faster than one forward.

:func:`authors_off_policy_correction` is the variant the HRL2E authors' code runs (github
qin-you/HRL2E at 8bc8424, ``hiro.py`` ``correction_before_train`` ~line 322-328 and
``off_policy_correction`` ~line 298-320), bug included, for reproducing their runs.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import torch as th

CHUNK_ROWS = 2000
CORRECTION_VARIANTS = ("hiro", "authors")


class CorrectionResult(NamedTuple):
    """``goals``: (B, G) corrected goals; ``changed``: (B,) True where a candidate other than the
    original goal won."""

    goals: th.Tensor
    changed: th.Tensor


def sample_candidate_goals(
    goals: th.Tensor,
    achieved: th.Tensor,
    bound: th.Tensor,
    n_candidates: int = 10,
) -> th.Tensor:
    """Candidate goals for Eq. 10/11.

    :param goals: (B, G) the goals the high level emitted
    :param achieved: (B, G) ``f(s_{t+c}) - f(s_t)``, the displacement actually achieved
    :param bound: (G,) half-width of the goal range
    :param n_candidates: total number of candidates (>= 2)
    :return: (B, n_candidates, G): original goal first, then the displacement, then Gaussian samples
    """
    if n_candidates < 2:
        raise ValueError(f"n_candidates must be >= 2 (original goal + achieved displacement), got {n_candidates}")
    mean = achieved.unsqueeze(1)  # (B, 1, G)
    candidates = th.cat([goals.unsqueeze(1), mean, _gaussian_samples(mean, bound, n_candidates - 2)], dim=1)
    return th.maximum(th.minimum(candidates, bound), -bound)


def _gaussian_samples(mean: th.Tensor, bound: th.Tensor, n: int) -> th.Tensor:
    """``n`` samples of ``N(mean, (0.5 * bound)^2)`` per row, clipped to the goal range: mean (B, 1, G) -> (B, n, G)."""
    samples = mean + 0.5 * bound * th.randn(mean.shape[0], n, mean.shape[2], device=mean.device)
    return th.maximum(th.minimum(samples, bound), -bound)


def off_policy_correction(
    actor: Callable[[th.Tensor], th.Tensor],
    states: th.Tensor,
    actions: th.Tensor,
    mask: th.Tensor,
    goals: th.Tensor,
    goal_indices: list[int],
    bound: th.Tensor,
    n_candidates: int = 10,
) -> CorrectionResult:
    """Relabel each goal with the candidate that best explains the segment's actions (Eq. 11).

    :param actor: the fixed low-level policy ``pi_u``: maps (N, S + G) to (N, A) normalised actions
    :param states: (B, c + 1, S) the segment's states ``s_t .. s_{t+c}`` (padded after its end)
    :param actions: (B, c, A) the normalised actions ``a_t .. a_{t+c-1}`` (padded after its end)
    :param mask: (B, c) True for the steps that belong to the segment (a segment that met the end of
        an episode is shorter than c); the last valid state is ``states[b, mask[b].sum()]``
    :param goals: (B, G) the stored goals
    :param goal_indices: the positions of f(s) in the state
    :param bound: (G,) half-width of the goal range
    :param n_candidates: number of candidates, 10 in HIRO and HRL2E
    :return: corrected goals and which ones changed
    """
    batch, c, _ = actions.shape
    positions = states[..., goal_indices]  # (B, c + 1, G)
    lengths = mask.sum(dim=1)  # (B,)
    final_positions = positions[th.arange(batch, device=states.device), lengths]
    candidates = sample_candidate_goals(goals, final_positions - positions[:, 0], bound, n_candidates)
    errors = _action_errors(actor, states[:, :c], positions[:, :c], candidates, actions, mask)
    best = errors.argmin(dim=1)
    return CorrectionResult(candidates[th.arange(batch, device=states.device), best], best != 0)


def _action_errors(
    actor: Callable[[th.Tensor], th.Tensor],
    states: th.Tensor,
    positions: th.Tensor,
    candidates: th.Tensor,
    actions: th.Tensor,
    mask: th.Tensor,
) -> th.Tensor:
    """Eq. 11's ``1/2 sum_i ||a_i - pi_u(s_i, g_i)||^2`` over the valid steps, for every candidate:
    states (B or 1, c, S) and positions (B or 1, c, G) scored, candidates (B, n, G), actions (B, c, A),
    mask (B, c) -> (B, n)."""
    batch, n_candidates, _ = candidates.shape
    c = actions.shape[1]
    # Eq. 5 applied along the segment: g_i = g + f(s_t) - f(s_i), for i = t .. t+c-1.
    offsets = positions[:, :1] - positions  # (B or 1, c, G)
    goal_seq = candidates.unsqueeze(2) + offsets.unsqueeze(1)  # (B, n_cand, c, G)
    state_seq = states[:, None].expand(batch, n_candidates, -1, -1)  # (B, n_cand, c, S)
    inputs = th.cat([state_seq, goal_seq], dim=-1).reshape(batch * n_candidates * c, -1)
    predicted = th.cat([actor(rows) for rows in inputs.split(CHUNK_ROWS)]).view(batch, n_candidates, c, -1)  # (B, n_cand, c, A)
    errors = 0.5 * ((actions.unsqueeze(1) - predicted) ** 2).sum(dim=-1)  # (B, n_cand, c)
    return (errors * mask.unsqueeze(1)).sum(dim=-1)  # (B, n_cand)


def authors_off_policy_correction(
    actor: Callable[[th.Tensor], th.Tensor],
    states: th.Tensor,
    actions: th.Tensor,
    mask: th.Tensor,
    goals: th.Tensor,
    goal_indices: list[int],
    bound: th.Tensor,
    n_candidates: int = 10,
) -> CorrectionResult:
    """The correction of the HRL2E authors' code, which Fig. 3 was produced with (for HRL2E and
    HIRO alike). ``correction_before_train`` passes ``state_arr[0]`` for every sample, so for sample i:

    - the candidates are the original goal ``g_i``, the unclipped mean ``f(s^i_{t+c}) - f(s^0_t)``
      and ``n_candidates - 2`` samples of ``N(mean, (0.5 * bound)^2)`` clipped to the goal range;
    - each candidate is carried along **sample 0's** positions, ``g_k = g + f(s^0_t) - f(s^0_k)``,
      and scored on sample 0's states against **sample i's** actions (their ``action_arr[i]``),
      over the steps valid in both segments;
    - the argmax takes the first best in their order (samples, mean, original goal).

    The caller passes member 0's *target* actor (``en_agents[0]['actor_target_l']``, ``hiro.py``
    ~line 584). Same arguments and result as :func:`off_policy_correction`.
    """
    if n_candidates < 2:
        raise ValueError(f"n_candidates must be >= 2 (original goal + achieved displacement), got {n_candidates}")
    batch, c, _ = actions.shape
    positions = states[..., goal_indices]  # (B, c + 1, G)
    final_positions = positions[th.arange(batch, device=states.device), mask.sum(dim=1)]
    mean = (final_positions - positions[0, 0]).unsqueeze(1)  # (B, 1, G): end_i - start_0, never clipped
    samples = _gaussian_samples(mean, bound, n_candidates - 2)
    candidates = th.cat([samples, mean, goals.unsqueeze(1)], dim=1)  # their order: samples, mean, goal
    errors = _action_errors(actor, states[:1, :c], positions[:1, :c], candidates, actions, mask & mask[:1])
    best = errors.argmin(dim=1)  # first minimum, as their argmax of -mse
    return CorrectionResult(candidates[th.arange(batch, device=states.device), best], best != n_candidates - 1)
