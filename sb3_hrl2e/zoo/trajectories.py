"""Where the ant goes: the torso's xy path of evaluation episodes on the task's top-down map.

A success rate of 0 says nothing about whether the ant gets closer; this picture does. The map is
drawn from the task itself (``maze_map``, ``cell_xy``, ``cell_size``, ``target``): walls, the
start, the target with its success disc (radius 5) and, on AntPush and AntFall, the block's
starting cell, and AntFall's chasm. On a task with a movable block each episode's block is drawn
beside its ant: the path of the block's centre (dashed) from its start (a hollow square) to its end
(a filled one), and its outline there, a square of the cell's size. Optionally the high level's goals ``f(s) + g`` are marked where
they were issued (every c steps). The picture is top-down: a goal space with a z (AntFall's) is
drawn by its (x, y), and the disc is the success region's cross-section at the target's height.

    sb3-hrl2e trajectories --algo hiro --env AntCorridor -f logs -n 10 --goals -o corridor_paths
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional

import numpy as np

from sb3_hrl2e.common.evaluation import replan_predict, get_protocol


class Trajectory(NamedTuple):
    """One episode: ``xy`` (T + 1, 2) torso positions from the reset on, ``goals`` (n, G) the
    absolute goal-space points ``f(s) + g`` the high level sent the ant to (empty when not
    recorded), ``success`` under the protocol, and ``closest_distance`` to the target; for HRL2E /
    HIRO also the same goals as issued, relative (``relative_goals`` (n, G): g), and the member
    that ran each (``members`` (n,)); empty for HAC. ``block_xy`` (T + 1, 2): the (x, y) of the
    block's centre at the same steps, on a task with a movable block; (0, 2) on others."""

    xy: np.ndarray
    goals: np.ndarray
    success: bool
    closest_distance: float
    relative_goals: np.ndarray
    members: np.ndarray
    block_xy: np.ndarray


def play(model: Any, env: Any, n_episodes: int = 10, seed: int = 0, protocol: str = "hrl2e",
         progress: Optional[Any] = None) -> list[Trajectory]:
    """Play ``n_episodes`` deterministic episodes (seeds ``seed, seed + 1, ...``) of ``model`` on
    ``env`` (a goal-conditioned env of an ant task, e.g. ``make_evaluation_env(env_id, protocol)``)
    as ``protocol`` acts and scores, recording the torso path and the goals issued; ``progress``
    is told ``update()`` after each episode (a :func:`sb3_hrl2e.common.progress.progress` display)."""
    spec = get_protocol(protocol)
    trajectories = []
    for episode in range(n_episodes):
        obs, info = env.reset(seed=seed + episode)
        xy, goals, relative, members, nearest = [_torso_xy(env)], [], [], [], float(info.get("distance", np.nan))
        block = [_block_xy(env, info)] if "block_displacement" in info else []
        goal_dim = len(env.goal_indices)
        state, start, success = None, np.ones(1, dtype=bool), False
        while True:
            if spec.replan:
                action = replan_predict(model, obs[None])
            else:
                action, state = model.predict(obs[None], state=state, episode_start=start, deterministic=True)
                if _issued_goal(state, model):
                    goals.append(absolute_subgoal(state))
                    if hasattr(state, "member"):
                        relative.append(state.goal[0])
                        members.append(int(state.member[0]))
            start = np.zeros(1, dtype=bool)
            obs, _, terminated, truncated, info = env.step(action[0])
            xy.append(_torso_xy(env))
            if block:
                block.append(_block_xy(env, info))
            nearest = float(np.fmin(nearest, info.get("distance", np.nan)))
            success = bool(info.get("is_success", False))
            if terminated or truncated or (success and spec.success_at == "any"):
                break
        trajectories.append(Trajectory(np.array(xy), np.array(goals).reshape(-1, goal_dim), success, nearest,
                                       np.array(relative, dtype=float).reshape(-1, goal_dim), np.array(members, dtype=int),
                                       np.array(block, dtype=float).reshape(-1, 2)))
        if progress is not None:
            progress.update()
    return trajectories


def _torso_xy(env: Any) -> np.ndarray:
    return np.array(env.unwrapped.data.qpos[:2], dtype=float)


def _block_xy(env: Any, info: dict) -> np.ndarray:
    """The (x, y) of the block's centre: its start plus ``info["block_displacement"]``, shape (2,)."""
    return np.asarray(env.unwrapped.block_start[:2] + info["block_displacement"][:2], dtype=float)


def absolute_subgoal(state: Any) -> np.ndarray:
    """The goal-space point (G,) the low level of env 0 is sent to: ``f(s) + g`` for HRL2E / HIRO's
    ``HierarchyState`` (relative goals), the subgoal itself for HAC's ``HACState`` (absolute)."""
    if hasattr(state, "subgoal"):
        return np.asarray(state.subgoal[0], dtype=float)
    return np.asarray(state.position[0], dtype=float) + np.asarray(state.goal[0], dtype=float)


def _issued_goal(state: Any, model: Any) -> bool:
    """Whether the hierarchy state says a new goal was issued at this step (HRL2E / HIRO's
    ``HierarchyState`` and HAC's ``HACState``: ``c - 1`` steps left right after a goal is set)."""
    c = getattr(model, "c", None)
    return c is not None and hasattr(state, "steps_left") and int(state.steps_left[0]) == c - 1


def draw_map(ax: Any, task: Any) -> dict[str, list]:
    """Draw ``task`` (an unwrapped ant env) top-down on ``ax`` in maze coordinates; returns the
    patches drawn by kind (``"walls"``, ``"block"``, ``"chasm"``, ``"target"``)."""
    from matplotlib.patches import Circle, Rectangle

    from envs.layouts import BLOCK, CHASM, FALLING_BLOCK, WALL

    size = task.cell_size
    drawn: dict[str, list] = {"walls": [], "block": [], "chasm": [], "target": []}
    style = {WALL: ("walls", "0.35", 1.0), BLOCK: ("block", "tab:red", 0.5), FALLING_BLOCK: ("block", "tab:red", 0.5),
             CHASM: ("chasm", "tab:blue", 0.25)}
    for i, row in enumerate(task.maze_map):
        for j, cell in enumerate(row):
            if cell in style:
                kind, color, alpha = style[cell]
                x, y = task.cell_xy(i, j)
                patch = Rectangle((x - size / 2, y - size / 2), size, size, facecolor=color, edgecolor="none",
                                  alpha=alpha, zorder=1)
                ax.add_patch(patch)
                drawn[kind].append(patch)
    target = np.asarray(task.target, dtype=float)[:2]
    disc = Circle(tuple(target), 5.0, facecolor="tab:green", alpha=0.25, edgecolor="tab:green", zorder=1)
    ax.add_patch(disc)
    drawn["target"].append(disc)
    ax.plot(*target, marker="*", color="tab:green", markersize=14, zorder=4, label="target (success within 5)")
    ax.plot(0, 0, marker="o", color="black", markersize=7, zorder=4, label="start")
    rows, cols = len(task.maze_map), len(task.maze_map[0])
    low, high = task.cell_xy(0, 0) - size / 2, task.cell_xy(rows - 1, cols - 1) + size / 2
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return drawn


def plot_trajectories(trajectories: list[Trajectory], task: Any, out: str, title: Optional[str] = None,
                      goals: bool = False) -> dict[str, Any]:
    """Draw the paths on the task's map and write ``<out>.png`` and ``<out>.svg``; returns the
    figure's parts for checking: the ``"walls"``, ``"paths"`` and ``"goals"`` artists, and the
    block's per episode, ``"block_paths"``, ``"block_ends"`` (markers) and ``"block_outlines"``
    (squares; all three empty on a task without a block)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 6))
    drawn = draw_map(ax, task)
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, max(1, len(trajectories))))
    paths, markers = [], []
    block: dict[str, list] = {"block_paths": [], "block_ends": [], "block_outlines": []}
    for k, (trajectory, color) in enumerate(zip(trajectories, colors)):
        label = f"episode {k}: {'success' if trajectory.success else 'closest'} {trajectory.closest_distance:.1f}"
        if len(trajectory.block_xy):
            label += f", block moved {np.linalg.norm(trajectory.block_xy[-1] - trajectory.block_xy[0]):.1f}"
            for kind, artist in draw_block(ax, trajectory.block_xy, task.cell_size, color).items():
                block[kind].append(artist)
        (line,) = ax.plot(*trajectory.xy.T, color=color, linewidth=1.2, zorder=3, label=label)
        ax.plot(*trajectory.xy[-1], marker="x", color=color, zorder=4)
        paths.append(line)
        if goals and len(trajectory.goals):
            markers.append(ax.scatter(*trajectory.goals[:, :2].T, s=12, color=color, marker="^", alpha=0.6, zorder=2))
    if block["block_paths"]:
        ax.plot(*task.block_start[:2], marker="s", markersize=8, mfc="none", color="tab:red", linestyle="none",
                zorder=4, label="block's start; per episode its path (dashed), end and outline")
    ax.set_title(title or f"{len(trajectories)} episodes")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    fig.tight_layout()
    for suffix in (".png", ".svg"):
        fig.savefig(out + suffix, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return {"walls": drawn["walls"], "paths": paths, "goals": markers, **block}


def draw_block(ax: Any, block_xy: np.ndarray, size: float, color: Any) -> dict[str, Any]:
    """Draw one episode's block on ``ax``: the path of its centre ``block_xy`` (T + 1, 2) dashed, a
    filled square marker at its end and its outline there (a square of side ``size``, the cell's);
    returns the artists (``"block_paths"``, ``"block_ends"``, ``"block_outlines"``)."""
    from matplotlib.patches import Rectangle

    (path,) = ax.plot(*block_xy.T, color=color, linestyle="--", linewidth=1.0, zorder=3)
    (end,) = ax.plot(*block_xy[-1], marker="s", markersize=5, color=color, linestyle="none", zorder=4)
    outline = Rectangle(tuple(block_xy[-1] - size / 2), size, size, fill=False, edgecolor=color, linestyle="--",
                        linewidth=1.0, zorder=3)
    ax.add_patch(outline)
    return {"block_paths": path, "block_ends": end, "block_outlines": outline}
