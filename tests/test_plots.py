"""Fig. 3 on the HRL2E paper's axis: steps after each run's random warm-up."""

from collections import OrderedDict

import numpy as np
import pytest
import yaml

from sb3_hrl2e.zoo.plots import format_steps, plot_success
from sb3_hrl2e.zoo.runs import learning_starts_of, load_success_curves


def _zoo_run(folder, algo, run_id, learning_starts, rates):
    """A zoo run folder: evaluations.npz every 1e4 steps and the zoo's config.yml (an OrderedDict dump)."""
    run = folder / algo / f"hrl2e-AntMazeHRL2E-v0_{run_id}"
    (run / "hrl2e-AntMazeHRL2E-v0").mkdir(parents=True)
    timesteps = np.arange(1, len(rates) + 1) * 10_000
    successes = np.array([[i < round(r * 4) for i in range(4)] for r in rates])
    np.savez(run / "evaluations.npz", timesteps=timesteps, results=-np.ones((len(rates), 4)), successes=successes)
    config = OrderedDict([("learning_starts", learning_starts), ("n_timesteps", 1e6)])
    (run / "hrl2e-AntMazeHRL2E-v0" / "config.yml").write_text(yaml.dump(config))
    return run


def test_steps_after_warmup_drop_the_random_phase(tmp_path):
    run = _zoo_run(tmp_path, "hrl2e", 1, 20_000, [0.0, 0.0, 0.25, 0.5, 1.0])
    assert learning_starts_of(run) == 20_000
    steps, rates = load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0", after_warmup=True)
    assert list(steps) == [0, 10_000, 20_000, 30_000]  # evaluations at 20k..50k env steps
    np.testing.assert_allclose(rates[0], [0.0, 0.25, 0.5, 1.0])
    steps, _ = load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0")
    assert list(steps) == [10_000, 20_000, 30_000, 40_000, 50_000]


def test_plot_labels_the_axis_it_draws(tmp_path):
    _zoo_run(tmp_path, "hiro", 1, 30_000, [0.0, 0.0, 0.0, 0.25, 0.5])
    fig = plot_success(tmp_path, "hrl2e/AntMazeHRL2E-v0", ["hiro"], tmp_path / "fig", after_warmup=True)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "steps after the random warm-up (learning_starts)"
    np.testing.assert_allclose(ax.get_lines()[0].get_xdata(), [0, 10_000, 20_000])
    fig = plot_success(tmp_path, "hrl2e/AntMazeHRL2E-v0", ["hiro"], tmp_path / "fig")
    assert fig.axes[0].get_xlabel() == "environment steps"


def test_a_run_without_config_cannot_be_put_on_the_warmup_axis(tmp_path):
    run = _zoo_run(tmp_path, "hrl2e", 1, 0, [0.0])
    (run / "hrl2e-AntMazeHRL2E-v0" / "config.yml").unlink()
    with pytest.raises(FileNotFoundError, match="config.yml to read learning_starts"):
        load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0", after_warmup=True)


def test_a_continued_run_is_joined_to_the_run_it_continues(tmp_path):
    first = _zoo_run(tmp_path, "hrl2e", 1, 20_000, [0.0, 0.0, 0.25, 0.5])  # 10k..40k, killed after 40k
    second = tmp_path / "hrl2e" / "hrl2e-AntMazeHRL2E-v0_2"
    (second / "hrl2e-AntMazeHRL2E-v0").mkdir(parents=True)
    # continued from the checkpoint at 30k: its evaluations at 40k and 50k supersede the first run's 40k
    np.savez(second / "evaluations.npz", timesteps=np.array([40_000, 50_000]), results=-np.ones((2, 4)),
             successes=np.array([[True] * 3 + [False], [True] * 4]))
    args = OrderedDict([("seed", 0), ("trained_agent", str(first / "rl_model_30000_steps.zip"))])
    (second / "hrl2e-AntMazeHRL2E-v0" / "args.yml").write_text(yaml.dump(args))
    steps, rates = load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0")
    assert rates.shape == (1, 5) and list(steps) == [10_000, 20_000, 30_000, 40_000, 50_000]
    np.testing.assert_allclose(rates[0], [0.0, 0.0, 0.25, 0.75, 1.0])


def test_protocol_picks_the_evaluations_file(tmp_path):
    run = _zoo_run(tmp_path, "hrl2e", 1, 10_000, [0.0, 0.25, 0.5])
    timesteps = np.array([10_000, 20_000, 30_000])
    successes = np.array([[True] * 4, [True] * 4, [True] * 4])
    np.savez(run / "evaluations_authors-replan.npz", timesteps=timesteps, results=-np.ones((3, 4)), successes=successes,
             protocol=np.array("authors-replan"))
    _, replan = load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0", protocol="authors-replan")
    np.testing.assert_allclose(replan[0], [1.0, 1.0, 1.0])
    _, primary = load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0")
    np.testing.assert_allclose(primary[0], [0.0, 0.25, 0.5])
    with pytest.raises(FileNotFoundError, match="'hiro' protocol"):
        load_success_curves(tmp_path, "hrl2e", "hrl2e/AntMazeHRL2E-v0", protocol="hiro")  # the primary file names none
    fig = plot_success(tmp_path, "hrl2e/AntMazeHRL2E-v0", ["hrl2e"], tmp_path / "fig", protocol="authors-replan")
    assert "authors-replan" in fig.axes[0].get_ylabel()


def _band_at(ax, x):
    """The y-values of the first band's outline at ``x``."""
    vertices = ax.collections[0].get_paths()[0].vertices
    return sorted({round(float(y), 6) for vx, y in vertices if vx == x})


def test_ci_draws_the_bootstrap_interval_of_the_mean_instead_of_the_std(tmp_path):
    for run_id, rates in enumerate([[0.0, 0.25], [0.0, 0.5], [0.0, 1.0]], 1):
        _zoo_run(tmp_path, "hrl2e", run_id, 0, rates)
    # at 20k the runs score 0.25, 0.5 and 1.0: mean 0.583, std 0.312; a resample of three runs has
    # its lowest mean 0.25 and its highest 1.0 with probability 1/27 > 2.5 % each: the CI is [0.25, 1.0]
    fig = plot_success(tmp_path, "hrl2e/AntMazeHRL2E-v0", ["hrl2e"], tmp_path / "fig", ci=True)
    ax = fig.axes[0]
    assert _band_at(ax, 20_000) == [0.25, 1.0] and _band_at(ax, 10_000) == [0.0]
    assert ax.get_legend().get_title().get_text() == "mean, 95% bootstrap CI"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), [0.0, 1.75 / 3])
    std = plot_success(tmp_path, "hrl2e/AntMazeHRL2E-v0", ["hrl2e"], tmp_path / "fig").axes[0]
    mean, spread = 1.75 / 3, np.std([0.25, 0.5, 1.0])
    assert _band_at(std, 20_000) == [round(mean - spread, 6), round(mean + spread, 6)]
    assert std.get_legend().get_title().get_text() == "mean +- 1 std"


def test_steps_read_as_thousands_and_millions():
    assert [format_steps(s) for s in (0, -0.0, 950, 1000, 12_500, 100_000, 150_000, 1_000_000, 1_500_000)] == [
        "0", "0", "950", "1k", "12.5k", "100k", "150k", "1M", "1.5M"]


def test_a_run_of_100k_to_250k_steps_gets_tick_labels_that_do_not_run_together(tmp_path):
    """One corridor run evaluated from 100k to 250k steps: six-digit labels at 20k steps overlapped
    (``100000120000140000...``); the labels read ``100k`` and do not touch."""
    run = tmp_path / "hiro" / "hrl2e-AntCorridor-v0_1"
    run.mkdir(parents=True)
    timesteps = np.arange(100_000, 250_001, 10_000)
    np.savez(run / "evaluations.npz", timesteps=timesteps, results=-np.ones((len(timesteps), 2)),
             successes=np.zeros((len(timesteps), 2), dtype=bool))
    fig = plot_success(tmp_path, "hrl2e/AntCorridor-v0", ["hiro"], tmp_path / "corridor")
    fig.canvas.draw()
    ax = fig.axes[0]
    low, high = ax.get_xlim()
    shown = [label for label in ax.get_xticklabels() if low <= label.get_position()[0] <= high]
    assert len(shown) >= 3 and all(label.get_text().endswith("k") for label in shown)
    assert "100k" in [label.get_text() for label in shown]
    boxes = sorted((label.get_window_extent() for label in shown), key=lambda box: box.x0)
    assert all(left.x1 < right.x0 for left, right in zip(boxes, boxes[1:])), [label.get_text() for label in shown]
