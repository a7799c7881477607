"""Goal functions of the two-level agent, on goal-space positions f(s).

Every function accepts numpy arrays or torch tensors (not mixed) of shape ``(..., goal_dim)``,
broadcasts over the leading batch dimensions and returns the same array type. Positions are
already mapped to goal space: pass ``f(s)``, not the full state.
"""

from __future__ import annotations


def _norm(x):
    """Euclidean norm over the last axis; ``(..., d)`` -> ``(...)``, numpy or torch."""
    return ((x * x).sum(-1)) ** 0.5


def goal_transition(position, goal, next_position):
    """Relative subgoal after one low-level step, shape ``(..., goal_dim)``.

    :param position: f(s_t), shape ``(..., goal_dim)``.
    :param goal: relative subgoal g_t, shape ``(..., goal_dim)``.
    :param next_position: f(s_{t+1}), shape ``(..., goal_dim)``.
    """
    # Eq. 5: h(s_t, g_t, s_{t+1}) = f(s_t) + g_t - f(s_{t+1})
    return position + goal - next_position


def intrinsic_reward(position, goal, next_position):
    """Low-level reward, shape ``(...)``: minus the distance left to the subgoal.

    :param position: f(s_t), shape ``(..., goal_dim)``.
    :param goal: relative subgoal g_t, shape ``(..., goal_dim)``.
    :param next_position: f(s_{t+1}), shape ``(..., goal_dim)``.
    """
    # Eq. 8: r = -|| f(s_t) + g_t - f(s_{t+1}) ||_2
    return -_norm(position + goal - next_position)


def gate_score(position, goal, final_position):
    """Gate label of a low-level member, shape ``(...)``; higher is better.

    :param position: f(s_t) where the subgoal was issued, shape ``(..., goal_dim)``.
    :param goal: relative subgoal g_t, shape ``(..., goal_dim)``.
    :param final_position: f(s_{t+c}) after the c low-level steps, shape ``(..., goal_dim)``.
    """
    # Eq. 14: score = -|| g_t - (f(s_{t+c}) - f(s_t)) ||_2 (negated distance)
    return -_norm(position + goal - final_position)


def projected_displacement(position, goal, final_position):
    """The HRL2E authors' gate label (``gate_score_cal`` in ``hiro.py`` ~line 269-274 at 8bc8424,
    commit ce1e716 "change gate score to dcos instead of -d"): ``d cos`` = the achieved displacement
    ``a = f(s_{t+c}) - f(s_t)`` projected on the goal direction, ``a . g / ||g||``; higher is better.

    Theirs computes ``||a|| * (a . g) / (||a|| ||g||)``, NaN when ``a`` or ``g`` is zero; this is the
    same value where theirs is defined, and 0 where it is not. Shape ``(...)``.
    """
    displacement = final_position - position
    goal_norm = _norm(goal)
    safe_norm = goal_norm + (goal_norm == 0)  # 1 where the goal is zero, so that the label is 0 there
    return (displacement * goal).sum(-1) / safe_norm
