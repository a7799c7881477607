"""``scripts/fig3_diagnostics.py``: the training statistics of a console log, and a HAC agent
(whose subgoals are absolute states, not relative goals) refused before anything is written."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "fig3_diagnostics.py"

LOG = """\
---------------------------------
| rollout/           |          |
|    ep_rew_mean     | -2.3e+04 |
| time/              |          |
|    total_timesteps | 6000     |
| train/             |          |
|    gates/loss      | 0.02     |
---------------------------------
"""


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_the_log_becomes_one_row_per_table(tmp_path):
    (tmp_path / "run.log").write_text(LOG + LOG.replace("6000", "12000").replace("0.02", "0.05"))
    assert run("--log", str(tmp_path / "run.log"), "--out", str(tmp_path / "out")).returncode == 0
    assert (tmp_path / "out_train.csv").read_text().splitlines() == [
        "step,rollout/ep_rew_mean,train/gates/loss", "6000,-23000.0,0.02", "12000,-23000.0,0.05"]


def _at(step: int, loss: float) -> str:
    return LOG.replace("6000", str(step)).replace("0.02", str(loss))


BANNER = "========== hrl2e/AntMazeHRL2E-v0 ==========\nSeed: 0\n"


def test_a_continued_run_drops_what_was_logged_past_its_checkpoint(tmp_path):
    """Part 1 ran to 9000 but its checkpoint was at 7000; part 2 took up from there and logged 9500 on."""
    (tmp_path / "a.log").write_text(BANNER + _at(6000, 0.1) + _at(7000, 0.2) + _at(8000, 0.3) + _at(9000, 0.4))
    (tmp_path / "b.log").write_text(BANNER + _at(9500, 0.5) + _at(10000, 0.6))
    assert run("--log", str(tmp_path / "a.log"), str(tmp_path / "b.log"), "--resumed-at", "7000",
               "--out", str(tmp_path / "out")).returncode == 0
    assert (tmp_path / "out_train.csv").read_text().splitlines()[1:] == [
        "6000,-23000.0,0.1", "7000,-23000.0,0.2", "9500,-23000.0,0.5", "10000,-23000.0,0.6"]
    failed_start = BANNER + "Traceback (most recent call last):\n"  # logged no table: not a continuation
    (tmp_path / "ab.log").write_text((tmp_path / "a.log").read_text() + failed_start + (tmp_path / "b.log").read_text())
    assert run("--log", str(tmp_path / "ab.log"), "--resumed-at", "7000", "--out", str(tmp_path / "one")).returncode == 0
    assert (tmp_path / "one_train.csv").read_text() == (tmp_path / "out_train.csv").read_text()
    done = run("--log", str(tmp_path / "ab.log"), "--out", str(tmp_path / "none"))
    assert done.returncode == 2 and "hold 2 training commands (1 continuation from a checkpoint), but --resumed-at gives 0" in done.stderr
    done = run("--log", str(tmp_path / "ab.log"), "--resumed-at", "9500", "--out", str(tmp_path / "late"))
    assert done.returncode == 2 and "first table logs step 9500, not past its checkpoint at 9500" in done.stderr
    assert not list(tmp_path.glob("none*")) and not list(tmp_path.glob("late*"))


def test_a_hac_agent_is_refused_before_anything_is_written(tmp_path):
    from sb3_hrl2e import HAC

    HAC("AntMaze", policy_kwargs=dict(net_arch=[8]), buffer_size=100, seed=0).save(tmp_path / "hac.zip")
    (tmp_path / "run.log").write_text(LOG)
    done = run("--log", str(tmp_path / "run.log"), "--agent", str(tmp_path / "hac.zip"), "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and "HAC's subgoals are absolute states (run without --agent" in done.stderr
    assert not list(tmp_path.glob("out*"))
