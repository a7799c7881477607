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


def test_a_hac_agent_is_refused_before_anything_is_written(tmp_path):
    from sb3_hrl2e import HAC

    HAC("AntMaze", policy_kwargs=dict(net_arch=[8]), buffer_size=100, seed=0).save(tmp_path / "hac.zip")
    (tmp_path / "run.log").write_text(LOG)
    done = run("--log", str(tmp_path / "run.log"), "--agent", str(tmp_path / "hac.zip"), "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and "HAC's subgoals are absolute states (run without --agent" in done.stderr
    assert not list(tmp_path.glob("out*"))
