"""The results pages are pages a reader decides from: each experiment's page at most 200 lines, with
its figure, verdict, runs (one line each) and the commands that reproduce it, the round-by-round log
in ``rounds.md`` beside it; ``docs/results/README.md`` an index of one line per experiment."""

import re

import pytest

from tests.processes import ROOT

RESULTS = ROOT / "docs" / "results"
MAX_LINES = 200
#: each experiment page's sections, in order
SECTIONS = {
    "fig3": ["Whose gap is it", "Verdict", "At the paper's points", "First success", "The runs", "Reproduce"],
    "corridor": ["Verdict", "First marks", "The runs", "Reproduce"],
    "antpush": ["Verdict", "At the paper's points", "First success", "The block", "The runs", "Reproduce"],
}


def headings(text: str) -> list[str]:
    """The ``## `` headings of a markdown page, code blocks skipped."""
    return re.findall(r"^## (.*)$", re.sub(r"```.*?```", "", text, flags=re.S), flags=re.M)


@pytest.mark.parametrize("experiment", sorted(SECTIONS))
def test_an_experiment_page_is_short_and_links_its_round_log(experiment):
    text = (RESULTS / experiment / "README.md").read_text()
    assert len(text.splitlines()) <= MAX_LINES
    found = [next((h for h in headings(text) if h.startswith(section)), None) for section in SECTIONS[experiment]]
    assert None not in found, f"{experiment}: sections {SECTIONS[experiment]}, found {headings(text)}"
    assert [headings(text).index(h) for h in found] == sorted(headings(text).index(h) for h in found)
    assert "](rounds.md" in text and (RESULTS / experiment / "rounds.md").is_file()
    assert re.search(r"^!\[.*\]\(\w+\.png\)$", text, flags=re.M), f"{experiment}: no figure"
    assert "```bash\nsb3-hrl2e train " in text or "```bash\n# " in text, f"{experiment}: no commands"


def test_the_fig3_page_says_whose_gap_it_is_in_three_lines_at_the_top():
    """Issues 39 and 40: the verdict (or where each test of it stands) in three lines, first on the page."""
    text = (RESULTS / "fig3" / "README.md").read_text()
    assert headings(text)[0] == "Whose gap is it"
    section = text.split("## Whose gap is it\n", 1)[1].split("\n## ", 1)[0]
    lines = section.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("- **") for line in lines), section
    for link in ("../differential/README.md", "#the-start-or-the-run", "#the-authors-loop-on-our-env"):
        assert link in section


def test_the_fig3_runs_tables_have_one_line_per_run():
    """The grid's runs in "The runs", the crossing runs (issue 39) in their own table."""
    text = (RESULTS / "fig3" / "README.md").read_text()
    files = sorted(path.stem for path in (RESULTS / "fig3").glob("*_seed[0-9].csv"))
    crossing = [name for name in files if re.fullmatch(r"hrl2e_init\d+_seed\d+", name)]
    table = text.split("## The runs\n", 1)[1].split("\n## ", 1)[0]
    assert sorted(re.findall(r"^\| `([\w-]+)` \|", table, flags=re.M)) == sorted(set(files) - set(crossing))
    table = text.split("## The start or the run (issue 39)\n", 1)[1].split("\n## ", 1)[0]
    rows = [line.strip("|").split(" | ") for line in table.splitlines() if line.startswith("| `hrl2e_init")]
    assert sorted(re.match(r" `([\w-]+)`", cells[0]).group(1) for cells in rows if cells[3] != "no files yet") == crossing


def test_the_results_index_gives_each_experiment_one_line_with_its_page():
    text = (RESULTS / "README.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| experiment |")]
    assert len(rows) >= 4 and headings(text) == []
    for row in rows:
        experiment, headline, page = [cell.strip() for cell in row.strip("|").split(" | ")]
        (target,) = re.findall(r"\]\(([^)]+)\)", page)
        assert (RESULTS / target).is_file(), row
        assert re.search(r"\d", headline), f"no number in the headline of {experiment}"
