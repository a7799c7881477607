"""The README is a path a newcomer walks: its commands, parsed from README.md, run in order on what
the one before wrote (with a tiny step count), and .ci/run installs what its test line installs.
Every command of the README and of the pages its details moved to parses, every relative link of
the README and of docs/ resolves, and every task of the README's table has its own zoo entries."""

import re
import shlex
import unicodedata
from pathlib import Path

import numpy as np
import pytest

from sb3_hrl2e.zoo import enjoy, train
from sb3_hrl2e.zoo.cli import build_parser
from sb3_hrl2e.zoo.cli import main as cli_main
from sb3_hrl2e.zoo.sweep import build_parser as sweep_parser
from sb3_hrl2e.zoo.sweep import check_trials
from sb3_hrl2e.zoo.sweep.grid import make_config
from tests.conftest import gl_available
from tests.processes import ROOT
from tests.test_zoo import GATE_PARAMS, TINY_PARAMS

TEST_LINE = 'pip install -e ".[test]" && pytest'
# (option, value) replacements that make each command tiny; each option must be in the README's command
TINY = {
    "train": {"-n": "200", "--eval-freq": "100", "--eval-episodes": "1"},
    "evaluate": {"-n": "1"},
    "trajectories": {"-n": "1"},
}
# options appended to each command: short episodes and small networks
EXTRA = {
    "train": ["--num-threads", "1", "--env-kwargs", "max_episode_steps:100", "--eval-env-kwargs", "max_episode_steps:20",
              "-params", *TINY_PARAMS, *GATE_PARAMS],
    "evaluate": ["--max-episode-steps", "20"],
    "video": ["-n", "12"],
    "trajectories": ["--max-episode-steps", "20"],
}


def bash_blocks(text):
    """The commands of each ```bash block of ``text``: continuation lines joined, blank lines dropped."""
    blocks = re.findall(r"```bash\n(.*?)```", text, flags=re.S)
    return [[line.strip() for line in block.replace("\\\n", " ").splitlines() if line.strip()] for block in blocks]


def split_command(command):
    """``(environment assignments, argv)`` of one shell command line, comments dropped."""
    words = shlex.split(command, comments=True)
    env = dict(word.split("=", 1) for word in words if re.fullmatch(r"[A-Z_]+=\S*", word))
    return env, words[len(env):]


def shrink(argv):
    """``sb3-hrl2e <sub> ...`` with the README's values for TINY replaced and EXTRA appended."""
    sub, argv = argv[1], list(argv[2:])
    for option, value in TINY.get(sub, {}).items():
        assert option in argv, f"the README's `sb3-hrl2e {sub}` has no {option}"
        argv[argv.index(option) + 1] = value
    return [sub, *argv, *EXTRA.get(sub, [])]


README = (ROOT / "README.md").read_text()
WALK = bash_blocks(README)[0]
# the pages that hold the commands the README had before it was cut to a front page
COMMAND_PAGES = [README, *((ROOT / "docs" / name).read_text() for name in ("usage.md", "sweeps.md"))]
MARKDOWN = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def test_the_walk_installs_the_zoo_extra_first_and_ends_with_the_test_line():
    assert WALK[0] == 'pip install -e ".[zoo]"' and WALK[-1] == TEST_LINE
    assert [split_command(c)[1][1] for c in WALK[1:-1]] == ["train", "evaluate", "plot", "trajectories", "video"]


def test_the_readme_walk_runs_in_order(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for command in WALK[1:-1]:
        env, argv = split_command(command)
        if argv[1] == "video" and not gl_available():
            continue
        for name, value in env.items():
            monkeypatch.setenv(name, value)
        cli_main(shrink(argv))
    run = tmp_path / "logs" / "hrl2e" / "hrl2e-AntMaze-v0_1"
    assert {"hrl2e-AntMaze-v0.zip", "best_model.zip", "evaluations.npz", "hrl2e-AntMaze-v0.evaluation.json"} <= {
        p.name for p in run.iterdir()}
    with np.load(run / "evaluations.npz") as data:
        assert list(data["timesteps"]) == [100, 200] and data["successes"].shape == (2, 1)
    assert (tmp_path / "antmaze_success.png").is_file() and (tmp_path / "antmaze_success.svg").is_file()
    assert (tmp_path / "antmaze_paths.png").is_file() and (tmp_path / "antmaze_paths.svg").is_file()
    captured = capsys.readouterr()
    out = captured.out
    assert "success rate" in out and "wrote antmaze_success.png" in out
    training = [line for line in captured.err.splitlines() if line.startswith("training: ")]  # train --progress into a log
    assert len(training) == 5 and training[0].startswith("training: started (") and training[-1].startswith("training: done, ")
    if gl_available():
        assert "wrote antmaze.gif (" in out and (tmp_path / "antmaze.gif").stat().st_size > 0


@pytest.mark.parametrize("command", [c for page in COMMAND_PAGES for block in bash_blocks(page) for c in block if "sb3" in c])
def test_every_readme_command_parses(command):
    _, argv = split_command(command.replace("$algo", "hiro").replace("$seed", "0"))
    if argv[:3] == ["python", "-m", "sb3_hrl2e.zoo.enjoy"]:
        enjoy.zoo_argv(argv[3:])
    elif argv[1] == "train":
        train.zoo_argv(argv[2:])
    elif argv[1] == "sweep":
        args, zoo_args = sweep_parser().parse_known_args(argv[2:])
        check_trials(make_config(args.algos, args.envs, args.seeds, args.folder, zoo_args, args.checkpoint_freq))
    else:
        build_parser().parse_args(argv[1:])


def test_ci_installs_exactly_the_readme_test_line():
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    installs = [line for line in lines if "pip " in line and not line.startswith("#")]
    assert installs == [TEST_LINE] and TEST_LINE in bash_blocks(README)[0]


def heading_anchor(heading: str) -> str:
    """GitHub's anchor of a markdown heading: lower case, punctuation but ``-`` and ``_`` dropped,
    spaces as ``-``."""
    text = unicodedata.normalize("NFKC", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def relative_links(path: Path) -> list[str]:
    """The relative targets of ``path``'s markdown links, images and ``<img src>``, code blocks skipped."""
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    targets = re.findall(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", text) + re.findall(r'src="([^"]+)"', text)
    return [t for t in targets if not re.match(r"[a-z][a-z0-9+.-]*:", t)]


def broken(path: Path, target: str) -> str:
    """Why ``target``, linked from ``path``, does not resolve ('' when it does): a missing file or
    folder, or a ``#anchor`` that no heading of the markdown file it points into has."""
    file, _, anchor = target.partition("#")
    resolved = (path.parent / file).resolve() if file else path
    if not resolved.exists():
        return "no such file"
    if anchor and resolved.suffix == ".md":
        headings = re.findall(r"^#+ (.*)$", re.sub(r"```.*?```", "", resolved.read_text(), flags=re.S), flags=re.M)
        if anchor not in {heading_anchor(h) for h in headings}:
            return f"no heading #{anchor} in {resolved.name}"
    return ""


def test_the_link_check_finds_missing_files_and_anchors(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# The authors' protocol: `zoo_configs/*.yml`\n[a](page.md#the-authors-protocol-zoo_configsyml) "
                    "[b](gone.md) [c](#nowhere) <img src=\"pic.png\"> [d](https://example.org)\n```\n[e](x.md)\n```\n")
    assert relative_links(page) == ["page.md#the-authors-protocol-zoo_configsyml", "gone.md", "#nowhere", "pic.png"]
    assert [broken(page, t) for t in relative_links(page)] == ["", "no such file", "no heading #nowhere in page.md",
                                                               "no such file"]


def test_every_relative_link_of_the_readme_and_the_docs_resolves():
    found = [f"{path.relative_to(ROOT)}: {target} ({why})" for path in MARKDOWN for target in relative_links(path)
             if (why := broken(path, target))]
    assert not found, "broken links:\n" + "\n".join(found)


def test_the_readme_is_a_front_page_of_at_most_150_lines():
    assert len(README.splitlines()) <= 150


def test_every_task_of_the_readme_table_has_its_own_entry_in_every_zoo_config():
    import envs
    from sb3_hrl2e.zoo import register

    table = README.split("## Tasks", 1)[1].split("\n## ", 1)[0]
    tasks = re.findall(r"^\|[^|]*\| `(hrl2e/\w+-v\d+)` \|", table, flags=re.M)
    assert sorted(tasks) == sorted(envs.ENV_IDS.values())  # the table lists every registered task
    for algo in register.ALGORITHMS:
        entries = register.load_config(register.config_path(algo))
        missing = [task for task in tasks if task not in entries]
        assert not missing, f"zoo_configs/{algo}.yml falls to 'default' for {missing}"
