"""The project cites only what a user's checkout has: no paths into the development workspace
(``shared/``, ``REFERENCE.md``); primary sources (papers, original code at a commit) instead."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHECKED = ["sb3_hrl2e", "envs", "docs", "zoo_configs", "scripts", "benchmarks", "README.md", "tests"]
FORBIDDEN = (b"shared/", b"REFERENCE.md", b"HRL2E-paper.txt")


def _files():
    """Every file under the checked paths, except caches and this test (which names the patterns)."""
    for name in CHECKED:
        path = ROOT / name
        for file in [path] if path.is_file() else sorted(path.rglob("*")):
            if file.is_file() and "__pycache__" not in file.parts and file != Path(__file__).resolve():
                yield file


def test_no_reference_to_files_outside_the_checkout():
    found = []
    for file in _files():
        for number, line in enumerate(file.read_bytes().splitlines(), 1):
            if any(pattern in line for pattern in FORBIDDEN):
                found.append(f"{file.relative_to(ROOT)}:{number}: {line.decode(errors='replace').strip()}")
    assert not found, "cite primary sources instead of:\n" + "\n".join(found)
