"""sb3-hrl2e compare: mean, IQM, P(X > Y) and first successes over seeds, from zoo run folders."""

import csv
from collections import OrderedDict

import numpy as np
import pytest
import yaml

from sb3_hrl2e.zoo.cli import main as cli_main
from sb3_hrl2e.zoo.compare import compare, output_paths

ENV = "hrl2e-AntMazeHRL2E-v0"


def zoo_run(folder, algo, run_id, seed, rates, learning_starts=10_000, episodes=4):
    """A zoo run folder: evaluations every 1e4 env steps from 1e4 on, its config.yml and args.yml."""
    run = folder / algo / f"{ENV}_{run_id}"
    (run / ENV).mkdir(parents=True)
    successes = np.array([[i < round(r * episodes) for i in range(episodes)] for r in rates])
    np.savez(run / "evaluations.npz", timesteps=np.arange(1, len(rates) + 1) * 10_000, results=-np.ones(successes.shape),
             successes=successes)
    (run / ENV / "config.yml").write_text(yaml.dump(OrderedDict(learning_starts=learning_starts)))
    (run / ENV / "args.yml").write_text(yaml.dump(OrderedDict(seed=seed)))
    return run


@pytest.fixture
def logs(tmp_path):
    folder = tmp_path / "logs"
    zoo_run(folder, "hrl2e", 1, 0, [0.0, 0.25, 0.5, 1.0])
    zoo_run(folder, "hrl2e", 2, 1, [0.0, 0.5, 0.75, 1.0])
    zoo_run(folder, "hrl2e", 3, 2, [0.25, 1.0, 1.0, 1.0])
    zoo_run(folder, "hiro", 1, 0, [0.0, 0.0, 0.0, 0.0])
    zoo_run(folder, "hiro", 2, 1, [0.0, 0.25, 0.25, 0.5])
    return folder


def test_scores_and_improvement_at_a_step_are_the_hand_computed_ones(logs):
    tables = compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hiro"], [20_000])
    hrl2e, hiro = tables["scores"]
    # at 20k: HRL2E [0.25, 0.5, 1.0] (3 runs: the IQM cuts none), HIRO [0.0, 0.25]
    assert (hrl2e["algo"], hrl2e["protocol"], hrl2e["step"], hrl2e["n_seeds"]) == ("hrl2e", "primary", 20_000, 3)
    assert hrl2e["mean"] == pytest.approx(1.75 / 3) and hrl2e["iqm"] == pytest.approx(1.75 / 3)
    assert hrl2e["mean_ci_low"] < hrl2e["mean"] < hrl2e["mean_ci_high"]
    assert (hiro["mean"], hiro["mean_ci_low"], hiro["mean_ci_high"]) == (0.125, 0.0, 0.25)
    x_over_y, y_over_x = tables["improvement"]
    # pairs: 0.25 beats 0.0 and ties 0.25; 0.5 and 1.0 beat both: 5.5 of 6
    assert (x_over_y["algo_x"], x_over_y["algo_y"], x_over_y["probability"]) == ("hrl2e", "hiro", pytest.approx(5.5 / 6))
    assert (y_over_x["algo_x"], y_over_x["algo_y"], y_over_x["probability"]) == ("hiro", "hrl2e", pytest.approx(0.5 / 6))
    assert x_over_y["ci_low"] <= x_over_y["probability"] <= x_over_y["ci_high"] == 1.0


def test_first_success_is_per_seed_and_empty_when_never(logs):
    rows = compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hiro"], [20_000])["first_success"]
    assert [(r["algo"], r["seed"], r["run"], r["first_success_step"], r["last_step"]) for r in rows] == [
        ("hrl2e", 0, f"{ENV}_1", 20_000, 40_000), ("hrl2e", 1, f"{ENV}_2", 20_000, 40_000), ("hrl2e", 2, f"{ENV}_3", 10_000, 40_000),
        ("hiro", 0, f"{ENV}_1", None, 40_000), ("hiro", 1, f"{ENV}_2", 20_000, 40_000),
    ]


def test_a_step_without_an_evaluation_names_the_run_and_its_steps(logs):
    with pytest.raises(ValueError, match=r"hrl2e-AntMazeHRL2E-v0_1 has no evaluation at step 25000 \(environment steps\); "
                                         r"it has evaluations at 10000 to 40000 every 10000"):
        compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hiro"], [25_000])
    with pytest.raises(ValueError, match=r"step 40000 \(steps after the random warm-up \(learning_starts\)\); "
                                         r"it has evaluations at 0 to 30000 every 10000"):
        compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hiro"], [40_000], after_warmup=True)
    with pytest.raises(ValueError, match=r"two or more different algorithms.*\['hrl2e', 'hrl2e'\]"):
        compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hrl2e"], [20_000])


def test_compare_command_prints_and_writes_the_three_tables(logs, tmp_path, capsys):
    out = tmp_path / "stats" / "fig3"
    cli_main(["compare", "-f", str(logs), "--env", "AntMazeHRL2E", "--algos", "hrl2e", "hiro", "--at", "10000", "30000",
              "--after-warmup", "--out", str(out)])
    paths = output_paths(out)
    with open(paths["scores"]) as f:
        scores = list(csv.DictReader(f))
    assert list(scores[0]) == ["algo", "protocol", "step", "n_seeds", "mean", "mean_ci_low", "mean_ci_high", "iqm",
                               "iqm_ci_low", "iqm_ci_high"]
    assert [(r["algo"], r["step"], float(r["mean"])) for r in scores] == [
        ("hrl2e", "10000", pytest.approx(1.75 / 3)), ("hiro", "10000", 0.125),
        ("hrl2e", "30000", 1.0), ("hiro", "30000", 0.25),
    ]
    with open(paths["improvement"]) as f:
        improvement = list(csv.DictReader(f))
    assert list(improvement[0]) == ["algo_x", "algo_y", "protocol", "step", "probability", "ci_low", "ci_high"]
    assert len(improvement) == 4 and improvement[2]["probability"] == "1.0"  # 30k: every HRL2E run beats every HIRO run
    with open(paths["first_success"]) as f:
        first = list(csv.DictReader(f))
    # after the 1e4-step warm-up the evaluations are at 0, 1e4, 2e4 and 3e4
    assert [(r["algo"], r["seed"], r["first_success_step"], r["last_step"]) for r in first] == [
        ("hrl2e", "0", "10000", "30000"), ("hrl2e", "1", "10000", "30000"), ("hrl2e", "2", "0", "30000"),
        ("hiro", "0", "", "30000"), ("hiro", "1", "10000", "30000"),
    ]
    printed = capsys.readouterr().out
    assert "0.12 [0.00, 0.25]" in printed and "never (to 30000)" in printed and f"wrote {paths['scores']}" in printed
    with pytest.raises(SystemExit, match=r"no evaluations.npz for hac"):
        cli_main(["compare", "-f", str(logs), "--env", "AntMazeHRL2E", "--algos", "hrl2e", "hac", "--at", "10000", "-o", str(out)])
    with pytest.raises(SystemExit, match=r"has no evaluation at step 5"):
        cli_main(["compare", "-f", str(logs), "--env", "AntMazeHRL2E", "--algos", "hrl2e", "hiro", "--at", "5", "-o", str(out)])


def test_each_protocol_gets_its_rows(logs):
    for run in sorted((logs / "hrl2e").iterdir()) + sorted((logs / "hiro").iterdir()):
        with np.load(run / "evaluations.npz") as data:
            np.savez(run / "evaluations_authors-replan.npz", timesteps=data["timesteps"], results=data["results"],
                     successes=np.ones_like(data["successes"]), protocol=np.array("authors-replan"))
    tables = compare(logs, "hrl2e/AntMazeHRL2E-v0", ["hrl2e", "hiro"], [20_000], protocols=[None, "authors-replan"])
    assert [(r["algo"], r["protocol"], r["mean"]) for r in tables["scores"]] == [
        ("hrl2e", "primary", pytest.approx(1.75 / 3)), ("hiro", "primary", 0.125),
        ("hrl2e", "authors-replan", 1.0), ("hiro", "authors-replan", 1.0),
    ]
    assert [r["probability"] for r in tables["improvement"][2:]] == [0.5, 0.5]  # all tie
    assert [r["first_success_step"] for r in tables["first_success"] if r["protocol"] == "authors-replan"] == [10_000] * 5
