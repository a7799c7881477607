"""scripts/crossing_results.py: issue 39's crossing runs (one seed's start, another seed's run), their
fates, the grid's reading and their table, kept out of the five-seed grid of scripts/fig3_results.py."""

import csv
import importlib.util
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.test_fig3_results import _write, _zoo_run, fig3_files

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
WARMUP = 100_000


@pytest.fixture
def crossing(monkeypatch):
    monkeypatch.syspath_prepend(str(SCRIPTS))  # it imports fig3_files and the others, as when run from scripts/
    spec = importlib.util.spec_from_file_location("crossing_results", SCRIPTS / "crossing_results.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _curve(rates_hrl2e: dict[int, float], rates_replan: dict[int, float] = None) -> dict:
    """protocol -> (env steps, rates) from rates at steps after the warm-up."""
    curves = {"hrl2e": (np.array(list(rates_hrl2e)) + WARMUP, np.array(list(rates_hrl2e.values())))}
    if rates_replan:
        curves["authors-replan"] = (np.array(list(rates_replan)) + WARMUP, np.array(list(rates_replan.values())))
    return curves


def test_a_runs_fate_is_a_success_by_280k_under_either_protocol(crossing):
    assert crossing.fate(_curve({270_000: 0.0, 280_000: 0.05}), WARMUP) == crossing.LEARNED
    assert crossing.fate(_curve({280_000: 0.0}, {130_000: 0.1, 280_000: 0.0}), WARMUP) == crossing.LEARNED
    assert crossing.fate(_curve({280_000: 0.0, 290_000: 0.9}), WARMUP) == crossing.FAILED  # too late
    assert crossing.fate(_curve({200_000: 0.0}), WARMUP) is None  # open: 280k not reached
    assert crossing.fate({"hrl2e": (np.array([0, 90_000]), np.array([0.5, 0.0]))}, WARMUP) is None  # the warm-up's scores count not


def test_the_grid_reads_start_run_both_or_not_yet(crossing):
    L, F = crossing.LEARNED, crossing.FAILED
    own = {0: F, 1: L, 2: F, 3: F, 4: L}
    like_start = {(1, 0): L, (1, 2): L, (1, 3): L, (0, 1): F, (0, 4): F}
    like_run = {(1, 0): F, (1, 2): F, (1, 3): F, (0, 1): L, (0, 4): L}
    assert crossing.reading(like_start, own) == "the start decides"
    assert crossing.reading(like_run, own) == "the run decides"
    assert crossing.reading(like_start | {(0, 4): L}, own) == "both matter"
    assert crossing.reading(like_start | {(1, 3): None}, own) == \
        "not known yet (4 of 5 runs decided): the start decides, or both matter"
    assert crossing.reading({}, own) == "not known yet (0 of 5 runs decided): the start decides, or the run decides, or both matter"
    assert crossing.reading({(1, 0): F}, own) == "not known yet (1 of 5 runs decided): the run decides, or both matter"
    assert crossing.reading({(1, 0): F, (0, 4): F}, own) == "both matter"  # one follows its run, one its start: known already
    assert crossing.reading(like_run, own | {3: None}) == "not known: the own runs of seeds [3] are not decided"


def test_the_table_rows_and_the_five_seed_grid_left_alone(crossing, tmp_path):
    for seed, score in {0: 0.0, 1: 0.4, 2: 0.0, 3: 0.0, 4: 0.2}.items():
        _write(tmp_path / f"hrl2e_seed{seed}.csv", [(300_000, 0.0, 0.0, -1.0, 9.0), (380_000, score, 0.0, -1.0, 9.0)])
    # start of seed 1, run seed 0: first scores at 240k under authors-replan, 0.10 / 0.30 at 280k
    _write(tmp_path / "hrl2e_init1_seed0.csv", [(330_000, 0.0, 0.0, -1.0, 9.0), (340_000, 0.0, 0.25, -1.0, 9.0),
                                                 (380_000, 0.1, 0.3, -1.0, 9.0)])
    _write(tmp_path / "hrl2e_init0_seed4.csv", [(330_000, 0.0, 0.0, -1.0, 9.0)])  # open at 230k
    _write(tmp_path / "hrl2e_init1_seed0_train.csv", [(1, 2, 3, 4, 5)])  # training statistics: no curve
    assert set(fig3_files.curves(tmp_path)) == {("hrl2e", seed) for seed in range(5)}  # the crossing runs are not in the grid
    found = crossing.crossing_curves(tmp_path)
    assert set(found) == {(1, 0), (0, 4)}
    own = {seed: crossing.fate(c, WARMUP) for (_, seed), c in fig3_files.curves(tmp_path).items()}
    assert crossing.write_tables(found, own, WARMUP, tmp_path) == \
        "not known yet (1 of 5 runs decided): the start decides, or both matter"
    lines = (tmp_path / "crossing.md").read_text().splitlines()
    assert lines[0].startswith(crossing.HEADER)
    assert lines[2] == ("| `hrl2e_init1_seed0` (1, 0) | seed 1 (learned) | seed 0 (did not learn) | 280k of 280k | 280k | 240k "
                        "| 0.10 / 0.30 | learned, as its start |")
    assert lines[3] == "| `hrl2e_init1_seed2` (1, 2) | seed 1 (learned) | seed 2 (did not learn) | no files yet | - | - | - | - |"
    assert lines[6] == "| `hrl2e_init0_seed4` (0, 4) | seed 0 (did not learn) | seed 4 (learned) | 230k of 280k | none | none | - / - | open |"
    with open(tmp_path / "crossing.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["init_seed"], r["seed"], r["protocol"], r["first_success"], r["at_280k"], r["fate"]) for r in rows] == [
        ("0", "4", "hrl2e", "", "", ""), ("0", "4", "authors-replan", "", "", ""),
        ("1", "0", "hrl2e", "280000", "0.1", "learned"), ("1", "0", "authors-replan", "240000", "0.3", "learned")]
    fig = crossing.plot(found, {s: c for (_, s), c in fig3_files.curves(tmp_path).items()}, WARMUP, tmp_path)
    labels = [line.get_label() for line in fig.axes[1].get_lines()]
    assert "start of seed 1, run seed 0" in labels and "own start and run, seed 4" in labels
    assert (tmp_path / "crossing.png").is_file()


def _crossing_run(folder: Path, seed: int, init_seed: int) -> Path:
    run = _zoo_run(folder, seed, ["-10.0,100,1.0,False"])
    (run / "hrl2e-AntMazeHRL2E-v0" / "config.yml").write_text(yaml.dump(OrderedDict(batch_size=100, init_seed=init_seed)))
    return run


def test_collect_names_a_run_by_its_start_and_its_seed_and_refuses_its_own_start(crossing, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    _crossing_run(tmp_path / "init1_seed0", seed=0, init_seed=1)
    assert crossing.collect(tmp_path / "init1_seed0", out) == ["hrl2e_init1_seed0"]
    assert crossing.crossing_curves(out)[(1, 0)]["hrl2e"][1].tolist() == [0.0, 0.5]
    _crossing_run(tmp_path / "own", seed=2, init_seed=2)
    with pytest.raises(ValueError, match="init_seed 2 is its seed; a crossing run starts from another seed's networks"):
        crossing.collect(tmp_path / "own", out)
