"""Progress displays: a few lines off a terminal however many steps, tqdm's live bar on one, and the
sweep's display counted in trials from the trials' last reports."""

import io
import pickle
from types import SimpleNamespace

import pytest

from sb3_hrl2e.common.progress import LineProgress, duration, open_progress, per_time, progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_off_a_terminal_many_steps_give_five_lines():
    log = io.StringIO()
    with progress(total=10_000, desc="recording x.gif", unit="frame", stream=log) as bar:
        for _ in range(10_000):
            bar.update()
    lines = log.getvalue().splitlines()
    assert lines[0] == "recording x.gif: started (10000 frames)"
    assert [line.split(", about ")[0] for line in lines[1:4]] == [
        "recording x.gif: 25% (2500 of 10000 frames)", "recording x.gif: 50% (5000 of 10000 frames)",
        "recording x.gif: 75% (7500 of 10000 frames)"]
    assert all(line.endswith(" left") for line in lines[1:4])
    assert len(lines) == 5 and lines[-1].startswith("recording x.gif: done, 10000 of 10000 frames in ")


def test_work_that_ends_early_says_how_far_it_got_and_an_error_writes_no_end_line():
    log = io.StringIO()
    with progress(total=500, desc="recording", unit="frame", stream=log) as bar:
        bar.update(120)
    assert log.getvalue().splitlines()[-1].startswith("recording: done, 120 of 500 frames")
    log = io.StringIO()
    with pytest.raises(RuntimeError), progress(total=4, desc="playing", unit="episode", stream=log) as bar:
        raise RuntimeError("stopped")
    assert log.getvalue() == "playing: started (4 episodes)\n"


def test_on_a_terminal_it_is_tqdm_live_bar():
    terminal = Terminal()
    with progress(total=3, desc="evaluating", unit="episode", stream=terminal) as bar:
        bar.update(3)
    assert type(bar).__name__ == "tqdm" and "3/3" in terminal.getvalue()


def test_fractions_of_a_step_show_to_three_figures_on_a_terminal():
    terminal = Terminal()
    display = open_progress(30, "sweep", "trial", stream=terminal, initial=0.1 + 0.2, fractional=True)
    display.update(7.2)
    display.close()
    assert "7.50/30.0" in terminal.getvalue() and "0.30000000000000004" not in terminal.getvalue()


def test_steps_done_before_skip_the_milestones_they_passed():
    log = io.StringIO()
    display = LineProgress(4, "sweep", "trial", log, initial=1.5)
    display.update(0.5)
    display.close()
    lines = log.getvalue().splitlines()
    assert lines[0] == "sweep: started (4 trials, 1.5 done before)" and lines[1].startswith("sweep: 50% (2 of 4 trials), about ")
    assert len(lines) == 3


def test_the_sweep_counts_trials_by_their_steps_and_writes_a_few_lines(capsys):
    pytest.importorskip("ray")
    from sb3_hrl2e.zoo.sweep.progress import SweepProgress, trials_done

    trials = [SimpleNamespace(status="PENDING", last_result={}) for _ in range(30)]
    callback = SweepProgress()
    callback.setup(total_num_samples=30)
    callback.on_trial_start(0, trials[:1], trials[0])  # Tune makes the trials as they start
    assert pickle.loads(pickle.dumps(callback)).display is None  # Tune keeps it with the experiment, without its display
    for step in range(10_000, 1_000_001, 10_000):  # every trial reports an evaluation every 1e4 steps
        for trial in trials:
            trial.status, trial.last_result = "RUNNING", {"timesteps_total": step, "total_timesteps": 1_000_000}
            callback.on_trial_result(0, trials, trial, trial.last_result)
    trials[0].status = "TERMINATED"
    trials[1].last_result = {"timesteps_total": 500_000, "total_timesteps": 1_000_000}
    assert trials_done(trials) == pytest.approx(29.5)
    callback.on_experiment_end(trials)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 5 and lines[0] == "sweep: started (30 trials)" and lines[-1].startswith("sweep: done, 29.5 of 30 trials")


@pytest.mark.parametrize("algo", ["HIRO", "HAC"])
def test_learn_with_progress_bar_into_a_log_writes_a_few_lines_with_the_rate_and_keeps_the_callback(algo, capsys):
    import sb3_hrl2e
    from tests.toy_env import PointEnv

    model = getattr(sb3_hrl2e, algo)(PointEnv(), learning_starts=20, policy_kwargs=dict(net_arch=[8]),
                                     buffer_size=1000, batch_size=10, seed=0)
    calls = []
    model.learn(200, callback=lambda local_vars, global_vars: calls.append(1) or True, progress_bar=True)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "training: started (200 steps)"
    assert [line.split(", about ")[0] for line in lines[1:4]] == [
        "training: 25% (50 of 200 steps)", "training: 50% (100 of 200 steps)", "training: 75% (150 of 200 steps)"]
    assert len(lines) == 5 and lines[4].startswith("training: done, 200 of 200 steps in ") and lines[4].endswith(" steps/s")
    assert len(calls) == 200  # the user's callback still runs every step
    model.learn(60, reset_num_timesteps=False, progress_bar=True)  # a continued run counts only the steps it adds
    assert capsys.readouterr().err.splitlines()[0] == "training: started (60 steps)"


def test_learn_with_progress_bar_on_a_terminal_keeps_sb3_bar(monkeypatch):
    from stable_baselines3.common.callbacks import ProgressBarCallback

    from sb3_hrl2e import HIRO
    from tests.toy_env import PointEnv

    monkeypatch.setattr("sys.stdout", Terminal())
    monkeypatch.setattr("sys.stderr", Terminal())
    model = HIRO(PointEnv(), learning_starts=20, policy_kwargs=dict(net_arch=[8]), buffer_size=1000, batch_size=10)
    callback = model._init_callback(None, progress_bar=True)
    assert any(isinstance(c, ProgressBarCallback) for c in callback.callbacks)


def test_train_into_a_file_from_a_terminal_writes_lines_with_the_rate_not_sb3_bar(monkeypatch):
    """``train --progress > train.log`` (or ``| tee train.log``) on a terminal: SB3's bar, which rich
    draws on stdout, would leave the file one line whose rate reads ``? it/s`` after a long last
    evaluation; the lines go to the terminal, with the rate, and the file gets no progress line."""
    from sb3_hrl2e import HIRO
    from tests.toy_env import PointEnv

    log, terminal = io.StringIO(), Terminal()
    monkeypatch.setattr("sys.stdout", log)
    monkeypatch.setattr("sys.stderr", terminal)
    model = HIRO(PointEnv(), learning_starts=20, policy_kwargs=dict(net_arch=[8]), buffer_size=1000, batch_size=10)
    model.learn(100, progress_bar=True)
    lines = terminal.getvalue().splitlines()
    assert lines[0] == "training: started (100 steps)" and lines[-1].endswith(" steps/s") and len(lines) == 5
    assert "100/100" not in log.getvalue() and "it/s" not in log.getvalue()


def test_each_quarter_says_how_long_is_left_at_the_rate_so_far():
    log = io.StringIO()
    display = LineProgress(1000, "training", "step", log, initial=200)
    display.start -= 60.0  # 200 steps a minute ago: 600 left at 200 a minute
    display.update(200)
    assert log.getvalue().splitlines()[-1] == "training: 25% (400 of 1000 steps), about 3 min left"
    assert [per_time(r, "trial") for r in (3, 0.5, 1 / 3600)] == ["3 trials/s", "30 trials/min", "1 trials/h"]
    assert [duration(s) for s in (0.4, 42, 59.6, 60, 719, 3600, 7530)] == ["0 s", "42 s", "1 min", "1 min", "12 min", "1 h 00 min", "2 h 06 min"]


def test_the_end_line_gives_the_rate_of_the_steps_done_now():
    log = io.StringIO()
    display = LineProgress(10, "sweep", "trial", log, initial=4)
    display.start -= 2.0  # two seconds ago
    display.update(6)
    display.close()
    assert log.getvalue().splitlines()[-1] == "sweep: done, 10 of 10 trials in 2 s, 3 trials/s"
