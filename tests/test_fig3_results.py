"""scripts/fig3_results.py: the tables and figures of docs/results/fig3 against the paper's Fig. 3 points."""

import csv
import sys
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))  # they import one another, as run from scripts/
import fig3_files  # noqa: E402
import fig3_plots  # noqa: E402
import fig3_results  # noqa: E402
import fig3_tables  # noqa: E402

WARMUP = 100_000


def _write(path: Path, rows: list[tuple]) -> None:
    lines = ["step,success_hrl2e,success_authors_replan,mean_return,closest_distance"]
    lines += [",".join("" if v is None else str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def _seeds(folder: Path, algo: str, rates: dict[int, list[float]]) -> None:
    """``<algo>_seed<N>.csv`` per seed N with the same rate under both protocols at 170k, 240k and 310k
    env steps (70k, 140k and 210k after the warm-up)."""
    for seed, values in rates.items():
        _write(folder / f"{algo}_seed{seed}.csv", [(step, r, r, -1.0, 2.0) for step, r in zip((170_000, 240_000, 310_000), values)])


def test_table_puts_each_seed_and_protocol_at_the_papers_points(tmp_path):
    # HRL2E seed 2 reaches the paper's 140k point (240k env steps), not 210k; the earlier preset's seed 0 has one protocol
    _write(tmp_path / "hrl2e_seed2.csv", [(170_000, 0.0, 0.05, -1.0, 3.0), (240_000, 0.25, 0.4, -1.0, 2.0)])
    _write(tmp_path / "hrl2e-earlier_seed0.csv", [(170_000, 0.1, None, -1.0, None)])
    _write(tmp_path / "hrl2e_seed2_train.csv", [(1, 2, 3, 4, 5)])  # training statistics: not a curve
    found = fig3_files.curves(tmp_path)
    assert set(found) == {("hrl2e", 2), ("hrl2e-earlier", 0)}
    assert set(found[("hrl2e-earlier", 0)]) == {"hrl2e"}

    fig3_tables.table(found, WARMUP, tmp_path, fig3_files.PAPERS["fig3a"])
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert lines[0] == ("| algo | steps after the warm-up | env steps | paper, Fig. 3(a) | seed 0, `hrl2e` | seed 2, `hrl2e` | "
                        "seed 2, `authors-replan` |")
    rows = {(line.split(" | ")[0], line.split(" | ")[1]): line for line in lines[2:]}
    assert len(lines) == 2 + 2 * len(fig3_files.PAPERS["fig3a"].points["hrl2e"])  # HRL2E's points, twice: no HIRO run
    assert rows[("| HRL2E", "70k")] == "| HRL2E | 70k | 170k | 0.00 | - | 0.00 | 0.05 |"
    assert rows[("| HRL2E", "140k")] == "| HRL2E | 140k | 240k | 0.15 | - | 0.25 | 0.40 |"
    assert rows[("| HRL2E", "210k")] == "| HRL2E | 210k | 310k | 0.51 | - | not reached | not reached |"
    assert rows[("| HRL2E, earlier preset", "70k")] == "| HRL2E, earlier preset | 70k | 170k | 0.00 | 0.10 | - | - |"
    assert rows[("| HRL2E, earlier preset", "140k")] == "| HRL2E, earlier preset | 140k | 240k | 0.15 | not reached | - | - |"


def test_table_marks_an_algorithm_without_that_seed(tmp_path):
    _write(tmp_path / "hrl2e_seed2.csv", [(240_000, 0.5, 0.5, -1.0, 2.0)])
    _write(tmp_path / "hiro_seed1.csv", [(240_000, 0.0, 0.1, -1.0, 2.0)])
    fig3_tables.table(fig3_files.curves(tmp_path), WARMUP, tmp_path, fig3_files.PAPERS["fig3a"])
    rows = (tmp_path / "comparison.md").read_text().splitlines()
    assert "| HIRO | 140k | 240k | 0.00 | 0.00 | 0.10 | - | - |" in rows
    assert "| HRL2E | 140k | 240k | 0.15 | - | - | 0.50 | 0.50 |" in rows


def test_table_gives_the_authors_code_rows_of_its_own_at_hrl2es_points(tmp_path):
    _write(tmp_path / "hrl2e_seed1.csv", [(240_000, 0.2, 0.1, -1.0, 2.0)])
    rates = {240_000: 0.35, 310_000: 0.6}
    rows = [f"{step},{rates.get(step, 0.5)}" for step in range(240_000, 310_001, 10_000)]
    (tmp_path / "authors-code_seed1.csv").write_text("step,success_authors_replan\n" + "\n".join(rows) + "\n")
    found = fig3_files.curves(tmp_path)
    assert set(found[("authors-code", 1)]) == {"authors-replan"}
    fig3_tables.table(found, WARMUP, tmp_path, fig3_files.PAPERS["fig3a"])
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert len(lines) == 2 + 2 * len(fig3_files.PAPERS["fig3a"].points["hrl2e"])
    assert "| HRL2E | 140k | 240k | 0.15 | 0.20 | 0.10 |" in lines
    # their evaluate() is the authors-replan protocol only: the hrl2e column is empty
    assert "| HRL2E, the authors' code | 140k | 240k | 0.15 | - | 0.35 |" in lines
    assert "| HRL2E, the authors' code | 210k | 310k | 0.51 | - | 0.60 |" in lines
    assert "| HRL2E, the authors' code | 280k | 380k | 0.81 | - | not reached |" in lines


@pytest.mark.parametrize("steps, message", [
    ((110_000, 120_000, 120_000, 130_000), "120000 repeated"),
    ((110_000, 120_000, 140_000), "130000 missing \\(next: 140000\\)"),
])
def test_an_authors_code_run_continued_across_stretches_misses_and_repeats_no_evaluation(tmp_path, steps, message):
    rows = "".join(f"{step},0.0\n" for step in steps)
    (tmp_path / "authors-code_seed0.csv").write_text("step,success_authors_replan\n" + rows)
    with pytest.raises(ValueError, match=f"authors-code_seed0.csv: evaluations must come every 10000 steps; {message}"):
        fig3_files.curves(tmp_path)


def test_statistics_over_seeds_at_the_papers_points(tmp_path):
    _seeds(tmp_path, "hrl2e", {1: [0.0, 0.25, 0.5], 2: [0.0, 0.5], 3: [0.1, 1.0, 1.0]})  # seed 2 stops before 210k
    _seeds(tmp_path, "hiro", {1: [0.0, 0.0, 0.0], 2: [0.0, 0.25, 0.25]})
    _seeds(tmp_path, "hiro-earlier", {0: [1.0, 1.0, 1.0]})  # left out of every number over seeds
    found = fig3_files.curves(tmp_path)
    rows = {(r["algo"], r["protocol"], r["steps_after_warmup"]): r for r in fig3_tables.statistics(found, WARMUP, fig3_files.PAPERS["fig3a"])}
    assert {algo for algo, _, _ in rows} == {"hrl2e", "hiro"}
    hrl2e = rows[("hrl2e", "hrl2e", 140_000)]
    assert (hrl2e["n_seeds"], hrl2e["seeds_run"], hrl2e["paper_fig3a"]) == (3, 3, 0.15)
    assert hrl2e["mean"] == pytest.approx(1.75 / 3) and hrl2e["iqm"] == pytest.approx(1.75 / 3)  # 3 runs: the IQM cuts none
    assert (hrl2e["mean_ci_low"], hrl2e["mean_ci_high"]) == (0.25, 1.0)  # resampled means of 3 runs: 0.25 and 1.0 at 1/27 each
    assert hrl2e["p_hrl2e_better"] is None
    assert rows[("hrl2e", "hrl2e", 210_000)]["n_seeds"] == 2  # seed 2 did not reach it
    # HIRO at 140k: [0.0, 0.25] against HRL2E's [0.25, 0.5, 1.0]: 0.25 ties 0.25, every other pair HRL2E's: 5.5 / 6
    hiro = rows[("hiro", "authors-replan", 140_000)]
    assert (hiro["mean"], hiro["mean_ci_low"], hiro["mean_ci_high"], hiro["seeds_run"]) == (0.125, 0.0, 0.25, 2)
    assert hiro["p_hrl2e_better"] == pytest.approx(5.5 / 6) and hiro["p_ci_high"] == 1.0
    assert rows[("hiro", "hrl2e", 280_000)]["n_seeds"] == 0 and rows[("hiro", "hrl2e", 280_000)]["mean"] is None

    fig3_tables.statistics_table(found, WARMUP, tmp_path, fig3_files.PAPERS["fig3a"])
    lines = (tmp_path / "statistics.md").read_text().splitlines()
    assert lines[0] == ("| algo | protocol | steps after the warm-up | paper, Fig. 3(a) | seeds | mean [95% CI] | IQM [95% CI] | "
                        "P(HRL2E > algo) [95% CI] |")
    assert "| HRL2E | `hrl2e` | 140k | 0.15 | 3 of 3 | 0.58 [0.25, 1.00] | 0.58 [0.25, 1.00] | - |" in lines
    assert any(line.startswith("| HIRO | `authors-replan` | 140k | 0.00 | 2 of 2 | 0.12 [0.00, 0.25] | 0.12 [0.00, 0.25] | 0.92 [")
               for line in lines)
    assert not any(line.startswith("| HIRO | `hrl2e` | 280k |") for line in lines)  # no seed reached it: in the CSV only
    with open(tmp_path / "statistics.csv") as f:
        assert list(next(csv.DictReader(f))) == list(fig3_tables.statistics_columns(fig3_files.PAPERS["fig3a"]))


def test_first_success_per_seed_after_the_warmup(tmp_path):
    _seeds(tmp_path, "hrl2e", {1: [0.0, 0.25, 0.5], 2: [0.0, 0.0, 0.0]})
    _seeds(tmp_path, "hiro", {1: [0.05, 0.0, 0.0]})
    fig3_tables.first_success_table(fig3_files.curves(tmp_path), WARMUP, tmp_path)
    lines = (tmp_path / "first_success.md").read_text().splitlines()
    assert lines[0] == "| algo | protocol | seed 1 | seed 2 | seeds with a success |"
    assert "| HRL2E | `hrl2e` | 140k | never (to 210k) | 1 of 2 |" in lines
    assert "| HIRO | `authors-replan` | 70k | - | 1 of 1 |" in lines
    with open(tmp_path / "first_success.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["algo"], r["seed"], r["protocol"], r["first_success"], r["last_evaluation"]) for r in rows][:3] == [
        ("hiro", "1", "hrl2e", "70000", "210000"), ("hiro", "1", "authors-replan", "70000", "210000"),
        ("hrl2e", "1", "hrl2e", "140000", "210000")]


def test_fig3a_draws_the_mean_and_band_over_the_evaluations_every_seed_reached(tmp_path):
    _seeds(tmp_path, "hrl2e", {1: [0.0, 0.25, 0.5], 2: [0.0, 0.5], 3: [0.0, 1.0, 1.0]})
    _seeds(tmp_path, "hrl2e-earlier", {0: [1.0, 1.0, 1.0]})
    fig = fig3_plots.plot_means(fig3_files.curves(tmp_path), WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    hrl2e_panel = fig.axes[0]
    mean, *paper = hrl2e_panel.get_lines()
    assert mean.get_label() == "HRL2E (seeds 1, 2, 3)" and paper[0].get_label() == "paper, HRL2E (mean of 5)"
    np.testing.assert_allclose(mean.get_xdata(), [70_000, 140_000])  # seed 2 stops at 140k
    np.testing.assert_allclose(mean.get_ydata(), [0.0, 1.75 / 3])
    assert (tmp_path / "fig3a_success.png").is_file() and (tmp_path / "fig3a_success.svg").is_file()
    seeds = fig3_plots.plot_seeds(fig3_files.curves(tmp_path), WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    lines = {line.get_label(): line for line in seeds.axes[0].get_lines()}
    assert lines["HRL2E seed 0 (earlier preset)"].get_linestyle() == ":"
    assert [lines[f"HRL2E seed {seed}"].get_linestyle() for seed in (1, 2)] == ["--", "-."]
    assert len({str(fig3_plots.line_style("hrl2e", seed)) for seed in range(5)}) == 5  # five seeds, five lines


def _zoo_run(folder: Path, seed: int, monitor_rows: list[str]) -> Path:
    env = "hrl2e-AntMazeHRL2E-v0"
    run = folder / "hrl2e" / f"{env}_{seed + 1}"
    (run / env).mkdir(parents=True)
    np.savez(run / "evaluations.npz", timesteps=np.array([100_000, 110_000]), results=-np.ones((2, 2)),
             successes=np.array([[False, False], [True, False]]))
    (run / env / "args.yml").write_text(yaml.dump(OrderedDict(seed=seed)))
    (run / "0.monitor.csv").write_text('#{"t_start": 0.0}\nr,l,t,is_success\n' + "\n".join(monitor_rows) + "\n")
    return run


def test_collect_writes_the_training_episodes_and_fig3c_draws_their_mean(tmp_path):
    out = tmp_path / "fig3"
    out.mkdir()
    first = _zoo_run(tmp_path, 1, ["-10.0,100,1.0,False", "-4.0,50,2.0,True", "-6.0,100,3.0,False"])
    (first / "hrl2e-AntMazeHRL2E-v0" / "machine.yml").write_text(yaml.safe_dump({"cpu": "Intel(R) Xeon(R)"}))
    assert fig3_files.collect(first, "hrl2e", out) == "hrl2e_seed1"
    fig3_files.collect(_zoo_run(tmp_path, 2, ["-20.0,100,1.0,False", "-8.0,100,2.0,False"]), "hrl2e", out)
    assert yaml.safe_load((out / "hrl2e_seed1_machine.yml").read_text()) == [
        {"run": first.name, "from_step": 0, "machine": {"cpu": "Intel(R) Xeon(R)"}}]
    assert not (out / "hrl2e_seed2_machine.yml").exists()  # its run recorded none
    with open(out / "hrl2e_seed1_episodes.csv") as f:
        assert list(csv.reader(f)) == [list(fig3_files.EPISODE_COLUMNS), ["1", "100", "-10.0", "100", "0"], ["2", "150", "-4.0", "50", "1"],
                                       ["3", "250", "-6.0", "100", "0"]]
    assert set(fig3_files.curves(out)) == {("hrl2e", 1), ("hrl2e", 2)}  # the episodes are no curve
    returns = fig3_files.episodes(out)
    (line,) = fig3_plots.plot_returns(returns, "hrl2e/AntMazeHRL2E-v0", out, fig3_files.PAPERS["fig3a"]).axes[0].get_lines()
    np.testing.assert_allclose(line.get_xdata(), [1, 2])  # the episodes both seeds reached
    np.testing.assert_allclose(line.get_ydata(), [-15.0, -6.0])
    (line,) = fig3_plots.plot_returns(returns, "hrl2e/AntMazeHRL2E-v0", out, fig3_files.PAPERS["fig3a"], smooth=2).axes[0].get_lines()
    np.testing.assert_allclose(line.get_xdata(), [2])
    np.testing.assert_allclose(line.get_ydata(), [-10.5])  # seed 1: -7 and -5, seed 2: -14
    assert (out / "fig3c_return.png").is_file()
    with pytest.raises(ValueError, match="--smooth must be a number of episodes >= 1"):
        fig3_plots.plot_returns(returns, "hrl2e/AntMazeHRL2E-v0", out, fig3_files.PAPERS["fig3a"], smooth=0)


def test_the_aside_share_counts_blocks_pushed_mainly_along_x_and_none_for_unrecorded_evaluations():
    assert fig3_files.ASIDE_PUSH == 1.0  # an eighth of AntPush's cell
    # aside: 1.5 and -8 along x (either way); not: 0.9 (too small), (1.5, 2.0) (mainly ahead), (0, 8) (ahead)
    displacements = np.array([[1.5, 0.0], [-8.0, 0.1], [0.9, 0.0], [1.5, 2.0], [0.0, 8.0]])
    assert fig3_files.aside_share(displacements) == pytest.approx(2 / 5)
    assert fig3_files.aside_share(np.array([[1.0, 0.0]])) == 1.0  # the least push counted
    assert fig3_files.aside_share(np.full((2, 2), np.nan)) is None


def test_collect_adds_the_blocks_columns_only_for_a_task_with_a_block(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    maze = _zoo_run(tmp_path, 1, ["-10.0,100,1.0,False"])
    fig3_files.collect(maze, "hrl2e", out)
    with open(out / "hrl2e_seed1.csv") as f:
        assert next(csv.reader(f)) == list(fig3_files.CSV_COLUMNS)
    push = _zoo_run(tmp_path, 2, ["-10.0,100,1.0,False"])
    np.savez(push / "evaluations.npz", timesteps=np.array([100_000, 110_000]), results=-np.ones((2, 2)),
             successes=np.array([[False, False], [True, False]]), closest_distances=np.full((2, 2), 3.0),
             block_distances=np.array([[0.02, 0.03], [8.0, 0.0]]), block_moved=np.array([[False, False], [True, False]]))
    fig3_files.collect(push, "hrl2e", out)
    with open(out / "hrl2e_seed2.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == [*fig3_files.CSV_COLUMNS, "block_distance", "block_moved_share", "block_aside_share"]
    # written before the evaluations recorded which way the block went: no aside share
    assert rows[1:] == [["100000", "0.0", "", "-1.0", "3.0", "0.03", "0.0", ""], ["110000", "0.5", "", "-1.0", "3.0", "4.0", "0.5", ""]]
    assert np.load(out / "hrl2e_seed2_evaluations.npz")["block_moved"].tolist() == [[False, False], [True, False]]
    np.savez(push / "evaluations_authors-replan.npz", timesteps=np.array([110_000]), results=-np.ones((1, 2)),
             successes=np.array([[True, True]]), block_distances=np.array([[6.0, 5.0]]), block_moved=np.array([[True, True]]),
             block_displacements=np.array([[[-6.0, 0.0], [0.0, 5.0]]]))  # one aside, one ahead
    fig3_files.collect(push, "hrl2e", out)  # authors-replan evaluated only the second step
    with open(out / "hrl2e_seed2.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == [*fig3_files.CSV_COLUMNS, "block_distance", "block_moved_share", "block_aside_share",
                       "block_distance_authors_replan", "block_moved_share_authors_replan", "block_aside_share_authors_replan"]
    assert rows[1:] == [["100000", "0.0", "", "-1.0", "3.0", "0.03", "0.0", "", "", "", ""],
                        ["110000", "0.5", "1.0", "-1.0", "3.0", "4.0", "0.5", "", "5.5", "1.0", "0.5"]]
    assert set(fig3_files.curves(out)) == {("hrl2e", 1), ("hrl2e", 2)}


def test_the_papers_points_are_those_of_the_tasks_panel():
    assert fig3_files.paper_for("hrl2e/AntMazeHRL2E-v0") is fig3_files.PAPERS["fig3a"]
    push = fig3_files.paper_for("hrl2e/AntPush-v0")
    assert (push.key, push.figure, push.returns_key, push.returns_figure) == ("fig3b", "Fig. 3(b)", "fig3d", "Fig. 3(d)")
    assert push.points["hrl2e"] == {210_000: 0.01, 280_000: 0.08, 350_000: 0.18, 420_000: 0.23}
    assert push.points["hiro"] == {210_000: 0.0, 280_000: 0.0, 350_000: 0.0, 420_000: 0.0, 560_000: 0.10}
    assert set(push.points["hac"].values()) == {0.04}  # "at most 0.04 throughout"
    assert fig3_files.paper_for("hrl2e/AntPush-v0", "fig3a") is fig3_files.PAPERS["fig3a"]
    with pytest.raises(ValueError, match=r"no success panel of hrl2e/AntMaze-v0 .*pass --paper, one of \['fig3a', 'fig3b'\]"):
        fig3_files.paper_for("hrl2e/AntMaze-v0")
    with pytest.raises(ValueError, match=r"unknown paper panel 'fig3e': expected one of \['fig3a', 'fig3b'\]"):
        fig3_files.paper_for("hrl2e/AntPush-v0", "fig3e")


def test_the_papers_points_go_only_on_the_panels_where_the_algorithm_has_a_curve(tmp_path):
    _seeds(tmp_path, "hiro", {0: [0.0, 0.0, 0.05]})
    _write(tmp_path / "hac_seed0.csv", [(step, 0.0, None, -1.0, 9.0) for step in (170_000, 240_000, 310_000)])  # HAC: `hrl2e` only
    found = fig3_files.curves(tmp_path)
    for draw in (fig3_plots.plot_means, fig3_plots.plot_seeds):
        fig = draw(found, WARMUP, "hrl2e/AntPush-v0", tmp_path, fig3_files.PAPERS["fig3b"])
        hrl2e_panel, replan_panel = ({line.get_label() for line in ax.get_lines()} for ax in fig.axes)
        assert {"paper, HIRO (mean of 5)", "paper, HAC (mean of 5)"} <= hrl2e_panel, draw.__name__
        assert "paper, HIRO (mean of 5)" in replan_panel and "paper, HAC (mean of 5)" not in replan_panel, draw.__name__


def test_a_long_legend_goes_below_the_panel_off_the_curves_and_a_short_one_stays_inside(tmp_path):
    _seeds(tmp_path, "hrl2e", {seed: [0.0, 0.5, 1.0] for seed in range(5)})
    _seeds(tmp_path, "hiro", {seed: [0.0, 0.5, 1.0] for seed in range(4)})
    _seeds(tmp_path, "authors-code-earlier", {1: [0.0, 0.0, 0.0]})  # the longest label
    found = fig3_files.curves(tmp_path)
    many = fig3_plots.plot_seeds(found, WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    few = fig3_plots.plot_means(found, WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    many.canvas.draw()
    few.canvas.draw()
    for ax in many.axes:  # 10 runs and 2 paper curves: 12 entries, 6 rows below the panel
        legend, label = ax.get_legend().get_window_extent(), ax.xaxis.label.get_window_extent()
        assert legend.y1 < label.y0 and len(ax.get_legend().get_texts()) == 12  # below the x axis's label
        assert legend.y0 >= 0, "the legend is cut off at the figure's bottom"
    left, right = (ax.get_legend().get_window_extent() for ax in many.axes)
    assert 0 <= left.x0 and left.x1 < right.x0 and right.x1 <= many.bbox.width  # side by side, within the figure
    assert many.axes[0].get_window_extent().width > 0.95 * few.axes[0].get_window_extent().width  # the panels keep their width
    assert many.get_figheight() == pytest.approx(4 + 6 * fig3_plots.LEGEND_ROW_INCHES)
    for ax in few.axes:  # 2 means and 2 paper curves
        legend, panel = ax.get_legend().get_window_extent(), ax.get_window_extent()
        assert panel.y0 < legend.y0 < legend.y1 < panel.y1 and panel.x0 < legend.x0 < (panel.x0 + panel.x1) / 2
    assert few.get_figheight() == 4


def test_the_figure_and_tables_switch_to_the_panel_given(tmp_path):
    _seeds(tmp_path, "hiro", {0: [0.0, 0.0, 0.05]})  # 70k, 140k and 210k after the warm-up
    found = fig3_files.curves(tmp_path)
    fig3_tables.table(found, WARMUP, tmp_path, fig3_files.PAPERS["fig3b"])
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert lines[0] == "| algo | steps after the warm-up | env steps | paper, Fig. 3(b) | seed 0, `hrl2e` | seed 0, `authors-replan` |"
    assert lines[2:] == ["| HIRO | 210k | 310k | 0.00 | 0.05 | 0.05 |", "| HIRO | 280k | 380k | 0.00 | not reached | not reached |",
                         "| HIRO | 350k | 450k | 0.00 | not reached | not reached |", "| HIRO | 420k | 520k | 0.00 | not reached | not reached |",
                         "| HIRO | 560k | 660k | 0.10 | not reached | not reached |"]
    fig = fig3_plots.plot_means(found, WARMUP, "hrl2e/AntPush-v0", tmp_path, fig3_files.PAPERS["fig3b"])
    _, paper = fig.axes[0].get_lines()
    assert paper.get_label() == "paper, HIRO (mean of 5)"
    np.testing.assert_allclose(paper.get_xdata(), [210_000, 280_000, 350_000, 420_000, 560_000])
    np.testing.assert_allclose(paper.get_ydata(), [0.0, 0.0, 0.0, 0.0, 0.10])
    assert fig._suptitle.get_text().startswith("Fig. 3(b), mean over seeds")
    assert (tmp_path / "fig3b_success.png").is_file() and not (tmp_path / "fig3a_success.png").exists()


def _main(monkeypatch, *argv):
    monkeypatch.setattr(sys, "argv", ["fig3_results.py", *argv])
    fig3_results.main()


def test_main_collects_from_several_folders_and_names_an_algorithm_found_in_none(tmp_path, monkeypatch, capsys):
    first, second, out = tmp_path / "hrl2e_seed1", tmp_path / "hrl2e_seed2", tmp_path / "out"
    _zoo_run(first, 1, ["-10.0,100,1.0,False"])
    _zoo_run(second, 2, ["-20.0,100,1.0,False"])
    _main(monkeypatch, "-f", str(first), str(second), "--algos", "hrl2e", "--out", str(out))
    assert set(fig3_files.curves(out)) == {("hrl2e", 1), ("hrl2e", 2)}
    with pytest.raises(SystemExit):
        _main(monkeypatch, "-f", str(first), str(second), "--algos", "hrl2e", "hiro", "--out", str(tmp_path / "other"))
    assert f"no run of hiro on hrl2e/AntMazeHRL2E-v0 with an evaluations.npz under {first}, {second}" in capsys.readouterr().err
    assert not (tmp_path / "other").exists()  # nothing half-collected


def test_antpush_draws_into_a_folder_of_its_own_empty_or_partial(tmp_path, monkeypatch, capsys):
    out = tmp_path / "antpush"
    _main(monkeypatch, "--env", "AntPush", "--out", str(out))  # nothing collected yet
    assert {p.name for p in out.glob("*.png")} == {"fig3b_success.png", "fig3b_seeds.png"}
    with open(out / "statistics.csv") as f:
        assert "paper_fig3b" in next(csv.reader(f))
    _write(out / "hrl2e_seed0.csv", [(310_000, 0.05, 0.1, -1.0, 9.0), (380_000, 0.1, 0.2, -1.0, 8.0)])
    (out / "hrl2e_seed0_episodes.csv").write_text("episode,end_step,return,length,success\n1,1000,-20.0,1000,0\n")
    _main(monkeypatch, "--env", "AntPush", "--out", str(out))
    assert {p.name for p in out.glob("*.png")} == {"fig3b_success.png", "fig3b_seeds.png", "fig3d_return.png"}
    comparison = (out / "comparison.md").read_text().splitlines()
    assert "| HRL2E | 210k | 310k | 0.01 | 0.05 | 0.10 |" in comparison
    assert "| HRL2E | 420k | 520k | 0.23 | not reached | not reached |" in comparison
    assert "| HRL2E | `authors-replan` | 280k | 0.08 | 1 of 1 | 0.20 [0.20, 0.20] | 0.20 [0.20, 0.20] | - |" in (
        out / "statistics.md").read_text().splitlines()
    assert not (out / "block.md").exists()  # no block recorded in these files
    (out / "README.md").write_text("# AntPush\n\n| algo | seed | protocol | first push | (the table goes here) |\n\nafter\n")
    text = (out / "hrl2e_seed0.csv").read_text().splitlines()  # now with the block's columns
    (out / "hrl2e_seed0.csv").write_text("\n".join([text[0] + ",block_distance,block_moved_share"]
                                                   + [line + ",0.5,0.1" for line in text[1:]]) + "\n")
    _main(monkeypatch, "--env", "AntPush", "--out", str(out))
    page = (out / "README.md").read_text().splitlines()
    assert page[2].startswith("| algo | seed | protocol | first push | 210k |") and page[-1] == "after"
    assert "| HRL2E | 0 | `hrl2e` | 210k | 0.10 (0.5) | 0.10 (0.5) |" in page[4]
    with pytest.raises(SystemExit):
        _main(monkeypatch, "--env", "AntMaze", "--out", str(tmp_path / "maze"))  # HIRO's maze: no panel of the paper
    assert "the paper has no success panel of hrl2e/AntMaze-v0" in capsys.readouterr().err


def test_the_pages_get_the_new_tables_and_keep_their_text(tmp_path, capsys):
    (tmp_path / "statistics.md").write_text("| algo | protocol | steps after the warm-up | seeds |\n|---|---|---|---|\n| HRL2E | `hrl2e` | 70k | 5 of 5 |\n")
    (tmp_path / "first_success.md").write_text("| algo | protocol | seed 0 | seed 4 |\n|---|---|---|---|\n| HIRO | `hrl2e` | 200k | - |\n")
    (tmp_path / "comparison.md").write_text("| algo | steps after the warm-up | env steps | x |\n|---|---|---|---|\n| HAC | 70k | 170k | 0.00 |\n")
    readme = ("# Fig. 3\n\nintro\n\n| algo | protocol | steps after the warm-up | seeds |\n|---|---|---|---|\n"
              "| HRL2E | `hrl2e` | 70k | 3 of 3 |\n| HRL2E | `hrl2e` | 140k | 3 of 3 |\n\nbetween\n\n"
              "| algo | protocol | seed 0 | seed 1 |\n|---|---|---|---|\n| HIRO | `hrl2e` | 200k | 230k |\nafter, no blank line\n")
    rounds = "# Rounds\n\n| algo | steps after the warm-up | env steps | x |\n|---|---|---|---|\n| HRL2E | 70k | 170k | - |\n\nend\n"
    (tmp_path / "README.md").write_text(readme)
    (tmp_path / "rounds.md").write_text(rounds)
    fig3_tables.refresh_pages(tmp_path)
    assert (tmp_path / "README.md").read_text() == (
        "# Fig. 3\n\nintro\n\n| algo | protocol | steps after the warm-up | seeds |\n|---|---|---|---|\n"
        "| HRL2E | `hrl2e` | 70k | 5 of 5 |\n\nbetween\n\n"
        "| algo | protocol | seed 0 | seed 4 |\n|---|---|---|---|\n| HIRO | `hrl2e` | 200k | - |\nafter, no blank line\n")
    assert (tmp_path / "rounds.md").read_text() == (
        "# Rounds\n\n| algo | steps after the warm-up | env steps | x |\n|---|---|---|---|\n| HAC | 70k | 170k | 0.00 |\n\nend\n")
    assert "not copied in" not in capsys.readouterr().out
    (tmp_path / "rounds.md").unlink()
    fig3_tables.refresh_pages(tmp_path)
    assert ("no page of " + str(tmp_path) + " (README.md) has a table starting '| algo | steps after the warm-up | env steps |': "
            "comparison.md not copied in") in capsys.readouterr().out


def test_round_ds_run_of_the_authors_loop_is_kept_apart_as_an_earlier_run(tmp_path):
    """Its random start is not their runs' start: drawn and tabulated per seed, out of the statistics."""
    (tmp_path / "authors-code-earlier_seed1.csv").write_text("step,success_authors_replan,wall_s\n240000,0.0,9\n")
    (tmp_path / "authors-code_seed0.csv").write_text("step,success_authors_replan,wall_s\n240000,0.2,9\n")
    found = fig3_files.curves(tmp_path)
    assert set(found) == {("authors-code-earlier", 1), ("authors-code", 0)}
    assert set(fig3_files.over_seeds(found, WARMUP)) == {("authors-code", "authors-replan")}
    assert fig3_plots.label("authors-code-earlier", 1) == "the authors' code, seed 1 (earlier run, random start)"
    assert fig3_plots.colour("authors-code-earlier") == fig3_plots.colour("authors-code") == "tab:green"
    assert {r["algo"] for r in fig3_tables.statistics(found, WARMUP, fig3_files.PAPERS["fig3a"])} == {"authors-code"}
    fig3_tables.table(found, WARMUP, tmp_path, fig3_files.PAPERS["fig3a"])
    rows = (tmp_path / "comparison.md").read_text().splitlines()
    assert "| HRL2E, the authors' code, earlier run (random start) | 140k | 240k | 0.15 | - | 0.00 |" in rows


def test_the_block_table_gives_each_runs_first_push_and_the_block_at_the_papers_points(tmp_path):
    header = "step,success_hrl2e,success_authors_replan,mean_return,closest_distance,block_distance,block_moved_share"
    # HRL2E seed 0: the block leaves its cell in 1 of 20 episodes at 280k (under `hrl2e`), in 1 of 2 at 210k under authors-replan
    # from 310k on its evaluations also record which way the block went (aside at 380k under `hrl2e`)
    (tmp_path / "hrl2e_seed0.csv").write_text("\n".join([
        header + ",block_aside_share,block_distance_authors_replan,block_moved_share_authors_replan,block_aside_share_authors_replan",
        "300000,0.0,0.0,-1.0,9.0,0.04,0.0,,2.5,0.5,", "310000,0.0,,-1.0,9.0,0.1,0.0,0.0,,,",
        "380000,0.05,0.0,-1.0,8.0,1.23,0.05,0.05,0.5,0.0,0.0"]) + "\n")
    (tmp_path / "hiro_seed1.csv").write_text(header + "\n90000,0.0,0.0,-1.0,9.0,0.0,0.0\n310000,0.0,0.0,-1.0,9.0,0.02,0.0\n")
    _write(tmp_path / "hac_seed0.csv", [(310_000, 0.0, None, -1.0, 9.0)])  # collected before the block was recorded
    assert fig3_tables.block_table(tmp_path, WARMUP, fig3_files.PAPERS["fig3b"])
    lines = (tmp_path / "block.md").read_text().splitlines()
    assert lines[0] == "| algo | seed | protocol | first push | 210k | 280k | 350k | 420k | 560k | last evaluation |"
    assert lines[2:] == [
        "| HRL2E | 0 | `hrl2e` | 280k | 0.00 (0.1), aside 0.00 | 0.05 (1.2), aside 0.05 | not reached | not reached | not reached "
        "| 0.05 (1.2), aside 0.05 at 280k |",
        "| HRL2E | 0 | `authors-replan` | 200k | - | 0.00 (0.5), aside 0.00 | not reached | not reached | not reached "
        "| 0.00 (0.5), aside 0.00 at 280k |",
        "| HIRO | 1 | `hrl2e` | never | 0.00 (0.0) | not reached | not reached | not reached | not reached | 0.00 (0.0) at 210k |"]
    with open(tmp_path / "block.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["algo", "seed", "protocol", "steps_after_warmup", "block_moved_share", "block_distance", "block_aside_share"]
    assert rows[1] == ["hrl2e", "0", "hrl2e", "200000", "0.0", "0.04", ""] and len(rows) == 1 + 3 + 2 + 1  # HIRO's warm-up row left out
    assert rows[3] == ["hrl2e", "0", "hrl2e", "280000", "0.05", "1.23", "0.05"]
    maze = tmp_path / "maze"
    maze.mkdir()
    _write(maze / "hrl2e_seed0.csv", [(310_000, 0.0, 0.0, -1.0, 9.0)])
    assert not fig3_tables.block_table(maze, WARMUP, fig3_files.PAPERS["fig3a"]) and not (maze / "block.md").exists()


def test_a_redraw_from_the_same_files_writes_the_same_bytes(tmp_path):
    _seeds(tmp_path, "hrl2e", {1: [0.0, 0.25, 0.5], 2: [0.0, 0.0, 0.5]})
    found = fig3_files.curves(tmp_path)
    fig3_plots.plot_means(found, WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    first = {suffix: (tmp_path / f"fig3a_success.{suffix}").read_bytes() for suffix in ("png", "svg")}
    fig3_plots.plot_means(found, WARMUP, "hrl2e/AntMazeHRL2E-v0", tmp_path, fig3_files.PAPERS["fig3a"])
    assert {suffix: (tmp_path / f"fig3a_success.{suffix}").read_bytes() for suffix in ("png", "svg")} == first


def test_the_authors_loops_csv_is_filed_one_step_off_theirs_and_checked(tmp_path, monkeypatch, capsys):
    theirs = tmp_path / "seed0.csv"
    theirs.write_text("step,success_rate,wall_s\n110001,0.0,780\n120001,0.05,1496\n")
    out = tmp_path / "fig3"
    _main(monkeypatch, "--authors-code", f"0={theirs}", "--out", str(out))
    assert (out / "authors-code_seed0.csv").read_text() == "step,success_authors_replan,wall_s\n110000,0.0,780\n120000,0.05,1496\n"
    assert "| HRL2E, the authors' code | `authors-replan` | 20k |" in (out / "first_success.md").read_text()
    theirs.write_text("step,success_rate,wall_s\n110001,0.0,780\n120001,0.05,1496\n120001,0.05,1500\n")  # a bad continuation
    with pytest.raises(SystemExit):
        _main(monkeypatch, "--authors-code", f"1={theirs}", "--out", str(out))
    assert "evaluations must come every 10000 steps; 120000 repeated" in capsys.readouterr().err
    assert not (out / "authors-code_seed1.csv").exists()
    (tmp_path / "ours.csv").write_text("step,success_hrl2e\n110000,0.0\n")
    with pytest.raises(SystemExit):
        _main(monkeypatch, "--authors-code", f"1={tmp_path / 'ours.csv'}", "--out", str(out))
    assert "expected the authors' loop's CSV with the header step,success_rate,wall_s" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _main(monkeypatch, "--authors-code", str(theirs), "--out", str(out))
    assert "expected SEED=CSV" in capsys.readouterr().err
