"""sb3_hrl2e.zoo.runs: training episodes from the zoo's Monitor files, and the machines a run computed
on, joined across -i continuations."""

from collections import OrderedDict

import numpy as np
import pytest
import yaml

from sb3_hrl2e.zoo.runs import describe_steps, machines, training_episodes

ENV = "hrl2e-AntMazeHRL2E-v0"
HEADER = '#{"t_start": 1797594060.0, "env_id": "hrl2e/AntMazeHRL2E-v0"}\nr,l,t,is_success\n'


def _run(folder, run_id, episodes, trained_agent=None):
    """A run folder with a 0.monitor.csv of ``episodes`` (return, length, success) and its args.yml."""
    run = folder / f"{ENV}_{run_id}"
    (run / ENV).mkdir(parents=True)
    rows = [f"{r},{n},{i + 1.5},{s}" for i, (r, n, s) in enumerate(episodes)]
    (run / "0.monitor.csv").write_text(HEADER + "\n".join(rows) + "\n")
    (run / ENV / "args.yml").write_text(yaml.dump(OrderedDict(seed=0, trained_agent=trained_agent or "")))
    return run


def test_episodes_end_where_their_lengths_add_up(tmp_path):
    run = _run(tmp_path, 1, [(-10.5, 100, False), (-3.0, 40, True), (-7.25, 100, False)])
    episodes = training_episodes(run)
    np.testing.assert_allclose(episodes.returns, [-10.5, -3.0, -7.25])
    assert episodes.end_steps.tolist() == [100, 140, 240] and episodes.lengths.tolist() == [100, 40, 100]
    np.testing.assert_array_equal(episodes.successes, [0.0, 1.0, 0.0])


def test_a_continued_run_follows_the_episodes_before_its_checkpoint(tmp_path):
    first = _run(tmp_path, 1, [(-1.0, 100, False), (-2.0, 100, False), (-3.0, 100, False)])  # killed at 300
    # continued from the checkpoint at 200: the first run's third episode (ending at 300) is superseded
    second = _run(tmp_path, 2, [(-4.0, 50, True), (-5.0, 100, False)], str(first / "rl_model_200_steps.zip"))
    episodes = training_episodes(second)
    np.testing.assert_allclose(episodes.returns, [-1.0, -2.0, -4.0, -5.0])
    assert episodes.end_steps.tolist() == [100, 200, 250, 350]


def test_each_part_of_a_continued_run_names_its_machine_and_the_step_it_began_at(tmp_path):
    first = _run(tmp_path, 1, [(-1.0, 100, False)])  # made before runs recorded their machine
    np.savez(first / "evaluations.npz", timesteps=np.array([100]))
    second = _run(tmp_path, 2, [(-2.0, 100, False)], str(first / "rl_model_200_steps.zip"))
    record = {"cpu": "AMD EPYC 7B13", "cpu_flags": ["avx2", "fma"], "environment": {"MKL_CBWR": "COMPATIBLE"}}
    (second / ENV / "machine.yml").write_text(yaml.safe_dump(record))
    assert machines(second) == [{"run": first.name, "from_step": 0, "machine": None},
                                {"run": second.name, "from_step": 200, "machine": record}]


def test_missing_or_foreign_monitor_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"has no 0.monitor.csv \(SB3's Monitor of the training env"):
        training_episodes(tmp_path)
    (tmp_path / "0.monitor.csv").write_text("r,l,t\n1,2,3\n")
    with pytest.raises(ValueError, match="not an SB3 Monitor file"):
        training_episodes(tmp_path)


def test_steps_are_described_compactly_when_evenly_spaced():
    assert describe_steps(np.arange(1, 46) * 10_000) == "10000 to 450000 every 10000"
    assert describe_steps(np.array([100, 300, 350])) == "[100, 300, 350]"
    assert describe_steps(np.array([], dtype=int)) == "none"


def test_a_continuation_that_records_the_block_displacements_gets_nan_ones_for_the_run_before_it(tmp_path):
    from sb3_hrl2e.zoo.runs import evaluation_history

    first = _run(tmp_path, 1, [])
    block = dict(block_distances=np.array([[0.0], [8.0]]), block_moved=np.array([[False], [True]]))
    np.savez(first / "evaluations.npz", timesteps=np.array([100, 200]), results=-np.ones((2, 1)),
             successes=np.zeros((2, 1), bool), **block)  # written before the displacements were recorded
    second = _run(tmp_path, 2, [], str(first / "rl_model_100_steps.zip"))  # continues at 100: its 200 supersedes
    np.savez(second / "evaluations.npz", timesteps=np.array([200, 300]), results=-np.ones((2, 1)),
             successes=np.zeros((2, 1), bool), block_distances=np.array([[8.0], [8.0]]),
             block_moved=np.array([[True], [True]]), block_displacements=np.array([[[0.0, 8.0]], [[8.0, 0.0]]]))
    history = evaluation_history(second)
    assert history["timesteps"].tolist() == [100, 200, 300] and history["block_moved"][:, 0].tolist() == [False, True, True]
    assert history["block_displacements"].shape == (3, 1, 2) and np.isnan(history["block_displacements"][0]).all()
    np.testing.assert_array_equal(history["block_displacements"][1:, 0], [[0.0, 8.0], [8.0, 0.0]])
    assert "block_displacements" not in evaluation_history(first)
