"""The scripts' and benchmarks' ``--help`` opens with the whole first paragraph of their docstring,
not a sentence cut at the end of its first line."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = sorted((ROOT / "scripts").glob("*.py")) + sorted((ROOT / "benchmarks").glob("*.py"))


def _description(path: Path) -> str | None:
    """What the script's ``argparse.ArgumentParser(description=...)`` evaluates to, ``__doc__`` being
    its docstring; None for a script without one."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "ArgumentParser":
            for keyword in node.keywords:
                if keyword.arg == "description":
                    return eval(compile(ast.Expression(keyword.value), str(path), "eval"), {"__doc__": ast.get_docstring(tree, clean=False)})
    return None


@pytest.mark.parametrize("path", [p for p in SCRIPTS if _description(p) is not None], ids=lambda p: p.name)
def test_the_help_description_is_the_docstrings_first_paragraph(path):
    description = _description(path)
    assert description.rstrip().endswith((".", ":", ")")), f"{path.name}'s --help stops mid-sentence: {description!r}"
    assert description == ast.get_docstring(ast.parse(path.read_text()), clean=False).split("\n\n")[0]
