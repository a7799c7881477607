"""The sweep's summary table from evaluations.npz files (no Ray needed)."""

import csv
import math

import numpy as np
import pytest

from sb3_hrl2e.zoo.sweep.summary import COLUMNS, format_table, summarize, write_csv

STEPS = [100, 200, 300, 400]


def _run(folder, rates, episodes=2, name="evaluations.npz", **fields):
    """A run folder whose ``name`` has ``rates`` (multiples of 1 / episodes) at STEPS."""
    folder.mkdir(parents=True, exist_ok=True)
    successes = [[i < rate * episodes for i in range(episodes)] for rate in rates]
    np.savez(folder / name, timesteps=STEPS, results=np.zeros((len(rates), episodes)),
             ep_lengths=np.ones((len(rates), episodes)), successes=successes, **fields)
    return folder


def test_final_best_and_first_success_over_seeds(tmp_path):
    runs = [
        ("hrl2e", "E", _run(tmp_path / "a", [0, 0.5, 1, 0.5])),
        ("hrl2e", "E", _run(tmp_path / "b", [0, 0, 0, 1])),
        ("hiro", "E", _run(tmp_path / "c", [0, 0, 0, 0])),
        ("hiro", "E", tmp_path / "never-evaluated"),
    ]
    hrl2e, hiro = summarize(runs)
    (never,) = summarize([("hac", "E", tmp_path / "never-evaluated")])
    assert (never["protocol"], never["seeds"]) == ("-", 0)
    assert (hrl2e["algo"], hrl2e["seeds"], hiro["algo"], hiro["seeds"]) == ("hrl2e", 2, "hiro", 1)
    assert (hrl2e["final_success_mean"], hrl2e["final_success_std"]) == pytest.approx((0.75, 0.25))
    assert (hrl2e["best_success_mean"], hrl2e["best_success_std"]) == pytest.approx((1.0, 0.0))
    # two seeds, 0.5 and 1.0: a resample's mean is 0.5, 0.75 or 1.0, so the CI is [0.5, 1.0]; with two
    # runs the IQM cuts none and is the mean
    assert [hrl2e[f"final_success_{k}"] for k in ("mean_ci_low", "mean_ci_high", "iqm", "iqm_ci_low", "iqm_ci_high")] == [
        0.5, 1.0, 0.75, 0.5, 1.0]
    assert (hrl2e["best_success_mean_ci_low"], hrl2e["best_success_iqm_ci_high"]) == (1.0, 1.0)
    assert math.isnan(never["final_success_iqm"]) and math.isnan(never["best_success_mean_ci_low"])
    assert (hrl2e["first_success_step_mean"], hrl2e["first_success_step_std"]) == pytest.approx((300, 100))
    assert hrl2e["seeds_with_success"] == 2 and hiro["seeds_with_success"] == 0
    assert math.isnan(hiro["first_success_step_mean"]) and hiro["best_success_mean"] == 0

    write_csv([hrl2e, hiro], tmp_path / "summary.csv")
    with open(tmp_path / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == list(COLUMNS) and rows[0]["first_success_step_mean"] == "300.0"
    table = format_table([hrl2e, hiro]).splitlines()
    assert table[1].split() == ["hrl2e", "E", "primary", "2", "0.75", "[0.50,", "1.00]", "0.75", "[0.50,", "1.00]", "1.00", "[1.00,",
                                "1.00]", "300", "+-", "100", "(2/2", "seeds)"]
    assert table[2].split() == ["hiro", "E", "primary", "1", "0.00", "[0.00,", "0.00]", "0.00", "[0.00,", "0.00]", "0.00", "[0.00,",
                                "0.00]", "-", "(0/1", "seeds)"]


def test_each_protocol_of_a_run_is_its_own_row(tmp_path):
    run = _run(tmp_path / "a", [0, 0, 0.5, 0.5], protocol=np.array("hrl2e"))
    _run(run, [0, 0.5, 1, 1], name="evaluations_authors-replan.npz", protocol=np.array("authors-replan"))
    paper, authors = summarize([("hrl2e", "E", run)])
    assert (paper["protocol"], paper["final_success_mean"], paper["first_success_step_mean"]) == ("hrl2e", 0.5, 300)
    assert (authors["protocol"], authors["final_success_mean"], authors["first_success_step_mean"]) == ("authors-replan", 1.0, 200)
