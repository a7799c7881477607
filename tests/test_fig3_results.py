"""scripts/fig3_results.py: the table of docs/results/fig3 against the paper's Fig. 3(a) points."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "fig3_results.py"


def _script():
    spec = importlib.util.spec_from_file_location("fig3_results", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _write(path: Path, rows: list[tuple]) -> None:
    lines = ["step,success_hrl2e,success_authors_replan,mean_return,closest_distance"]
    lines += [",".join("" if v is None else str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def test_table_puts_each_seed_and_protocol_at_the_papers_points(tmp_path):
    fig3 = _script()
    warmup = 100_000
    # HRL2E seed 2 reaches the paper's 140k point (240k env steps), not 210k; seed 0 has one protocol
    _write(tmp_path / "hrl2e_seed2.csv", [(170_000, 0.0, 0.05, -1.0, 3.0), (240_000, 0.25, 0.4, -1.0, 2.0)])
    _write(tmp_path / "hrl2e_seed0.csv", [(170_000, 0.1, None, -1.0, None)])
    _write(tmp_path / "hrl2e_seed2_train.csv", [(1, 2, 3, 4, 5)])  # training statistics: not a curve
    found = fig3.curves(tmp_path)
    assert set(found) == {("hrl2e", 2), ("hrl2e", 0)}
    assert set(found[("hrl2e", 0)]) == {"hrl2e"}

    fig3.table(found, warmup, tmp_path)
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert lines[0] == ("| algo | steps after the warm-up | env steps | paper, Fig. 3(a) | seed 2, `hrl2e` | "
                        "seed 2, `authors-replan` | seed 0 (earlier preset), `hrl2e` |")
    rows = {line.split(" | ")[1]: line for line in lines[2:]}
    assert len(lines) == 2 + len(fig3.PAPER_FIG3A["hrl2e"])  # HRL2E's points only: no HIRO run
    assert rows["70k"] == "| HRL2E | 70k | 170k | 0.00 | 0.00 | 0.05 | 0.10 |"
    assert rows["140k"] == "| HRL2E | 140k | 240k | 0.15 | 0.25 | 0.40 | not reached |"
    assert rows["210k"] == "| HRL2E | 210k | 310k | 0.51 | not reached | not reached | not reached |"


def test_table_marks_an_algorithm_without_that_seed(tmp_path):
    fig3 = _script()
    _write(tmp_path / "hrl2e_seed2.csv", [(240_000, 0.5, 0.5, -1.0, 2.0)])
    _write(tmp_path / "hiro_seed1.csv", [(240_000, 0.0, 0.1, -1.0, 2.0)])
    fig3.table(fig3.curves(tmp_path), 100_000, tmp_path)
    rows = (tmp_path / "comparison.md").read_text().splitlines()
    assert "| HIRO | 140k | 240k | 0.00 | 0.00 | 0.10 | - | - |" in rows
    assert "| HRL2E | 140k | 240k | 0.15 | - | - | 0.50 | 0.50 |" in rows


def test_table_gives_the_authors_code_rows_of_its_own_at_hrl2es_points(tmp_path):
    fig3 = _script()
    _write(tmp_path / "hrl2e_seed1.csv", [(240_000, 0.2, 0.1, -1.0, 2.0)])
    (tmp_path / "authors-code_seed1.csv").write_text("step,success_authors_replan\n240000,0.35\n310000,0.6\n")
    found = fig3.curves(tmp_path)
    assert set(found[("authors-code", 1)]) == {"authors-replan"}
    fig3.table(found, 100_000, tmp_path)
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert len(lines) == 2 + 2 * len(fig3.PAPER_FIG3A["hrl2e"])
    assert "| HRL2E | 140k | 240k | 0.15 | 0.20 | 0.10 |" in lines
    # their evaluate() is the authors-replan protocol only: the hrl2e column is empty
    assert "| HRL2E, the authors' code | 140k | 240k | 0.15 | - | 0.35 |" in lines
    assert "| HRL2E, the authors' code | 210k | 310k | 0.51 | - | 0.60 |" in lines
    assert "| HRL2E, the authors' code | 280k | 380k | 0.81 | - | not reached |" in lines
