"""No import circles: no module of ``sb3_hrl2e/`` or ``envs/`` imports, directly or through others, a
module that imports it back. And two layers: the algorithms (``hrl2e/``, ``hiro/``, ``hac/``,
``common/`` and the package's ``__init__``) never import the experiment layer ``zoo/``, directly or
through others. The graph is read from the source (``ast``), so an import inside a function counts
as much as one at the top of a file: it runs too, only later."""

import ast
from collections import deque
from pathlib import Path

from tests.processes import ROOT

PACKAGES = ("sb3_hrl2e", "envs")
ALGORITHM_LAYER = ("sb3_hrl2e.hrl2e", "sb3_hrl2e.hiro", "sb3_hrl2e.hac", "sb3_hrl2e.common")
ZOO_LAYER = "sb3_hrl2e.zoo"


def module_name(path: Path) -> str:
    """The dotted name of a source file under ROOT (a package's ``__init__.py`` is the package)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of :data:`PACKAGES`, by dotted name."""
    return {module_name(path): path for package in PACKAGES for path in sorted((ROOT / package).rglob("*.py"))}


def imported(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that ``name`` (at ``path``) imports anywhere in its source:
    ``import a.b`` gives ``a.b``; ``from a.b import c`` gives ``a.b.c`` when that is a module, else
    ``a.b``; relative imports are resolved against ``name``'s package."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            targets |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                targets.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base)
    return {target for target in targets if target in known and target != name}


def import_graph() -> dict[str, set[str]]:
    """``{module: the modules it imports}`` over :data:`PACKAGES`."""
    found = modules()
    return {name: imported(name, path, set(found)) for name, path in found.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import circle of ``graph`` as ``[a, b, ..., a]``, or ``[]`` when there is none (depth-first search)."""
    done, stack = set(), []

    def visit(node):
        if node in stack:
            return stack[stack.index(node):] + [node]
        if node in done:
            return []
        stack.append(node)
        for target in sorted(graph[node]):
            cycle = visit(target)
            if cycle:
                return cycle
        stack.pop()
        done.add(node)
        return []

    for node in sorted(graph):
        cycle = visit(node)
        if cycle:
            return cycle
    return []


def in_layer(name: str, layer: str) -> bool:
    """Whether module ``name`` is ``layer`` or inside it."""
    return name == layer or name.startswith(layer + ".")


def path_into(graph: dict[str, set[str]], start: str, layer: str) -> list[str]:
    """The shortest import chain ``[start, ..., m]`` of ``graph`` from ``start`` to a module ``m``
    of ``layer``, or ``[]`` when ``start`` reaches none (breadth-first search)."""
    came_from, queue = {start: None}, deque([start])
    while queue:
        node = queue.popleft()
        if node != start and in_layer(node, layer):
            chain = [node]
            while came_from[chain[-1]] is not None:
                chain.append(came_from[chain[-1]])
            return chain[::-1]
        for target in sorted(graph.get(node, ())):
            if target not in came_from:
                came_from[target] = node
                queue.append(target)
    return []


def test_the_graph_reads_top_level_function_level_and_relative_imports(tmp_path):
    source = tmp_path / "pkg"
    source.mkdir()
    (source / "__init__.py").write_text("from . import a\n")
    (source / "a.py").write_text("def f():\n    from pkg.b import thing\n")
    (source / "b.py").write_text("import pkg.a\n")
    known = {"pkg", "pkg.a", "pkg.b"}
    assert imported("pkg", source / "__init__.py", known) == {"pkg.a"}
    assert imported("pkg.a", source / "a.py", known) == {"pkg.b"}
    graph = {"pkg": {"pkg.a"}, "pkg.a": {"pkg.b"}, "pkg.b": {"pkg.a"}}
    assert find_cycle(graph) == ["pkg.a", "pkg.b", "pkg.a"]
    assert find_cycle({**graph, "pkg.b": set()}) == []


def test_the_graph_covers_the_package_and_the_tasks():
    graph = import_graph()
    assert {"sb3_hrl2e.common.base", "sb3_hrl2e.common.io", "sb3_hrl2e.zoo.cli", "envs", "envs.ant_maze"} <= set(graph)
    assert "sb3_hrl2e.common.io" in graph["sb3_hrl2e.common.base"]
    assert "sb3_hrl2e.common.wrappers" in graph["sb3_hrl2e.common.safe_load"]


def test_no_module_imports_itself_through_others():
    cycle = find_cycle(import_graph())
    assert not cycle, "import circle: " + " -> ".join(cycle)


def test_the_layer_check_finds_an_import_through_others():
    graph = {"pkg.algo": {"pkg.algo.util"}, "pkg.algo.util": {"pkg.zoo.cli"}, "pkg.zoo.cli": {"pkg.algo"},
             "pkg.other": {"pkg.algo"}, "pkg.zoo": set()}
    assert path_into(graph, "pkg.algo", "pkg.zoo") == ["pkg.algo", "pkg.algo.util", "pkg.zoo.cli"]
    assert path_into(graph, "pkg.other", "pkg.zoo") == ["pkg.other", "pkg.algo", "pkg.algo.util", "pkg.zoo.cli"]
    assert path_into({**graph, "pkg.algo.util": set()}, "pkg.algo", "pkg.zoo") == []
    assert not in_layer("pkg.zoology", "pkg.zoo") and in_layer("pkg.zoo", "pkg.zoo")


def test_no_algorithm_module_imports_the_zoo_layer():
    graph = import_graph()
    algorithms = [name for name in graph if name == "sb3_hrl2e" or any(in_layer(name, layer) for layer in ALGORITHM_LAYER)]
    assert {"sb3_hrl2e", "sb3_hrl2e.hrl2e.hrl2e", "sb3_hrl2e.hac.hac", "sb3_hrl2e.common.safe_load"} <= set(algorithms)
    assert any(in_layer(name, ZOO_LAYER) for name in graph)
    found = [" -> ".join(chain) for name in sorted(algorithms) if (chain := path_into(graph, name, ZOO_LAYER))]
    assert not found, "the algorithms import the zoo layer:\n" + "\n".join(found)


def test_the_package_holds_only_the_two_layers():
    package = ROOT / "sb3_hrl2e"
    entries = {path.name for path in package.iterdir() if path.name != "__pycache__"}
    assert entries == {"__init__.py", "hrl2e", "hiro", "hac", "common", "zoo"}


def test_the_sweeps_grid_leaves_checking_to_the_launcher():
    """The sweep's config goes one way, grid -> trial -> train -> zoo: the grid never calls the launcher."""
    graph = import_graph()
    assert path_into(graph, "sb3_hrl2e.zoo.sweep.grid", "sb3_hrl2e.zoo.train") == []
    assert path_into(graph, "sb3_hrl2e.zoo.sweep", "sb3_hrl2e.zoo.train") == ["sb3_hrl2e.zoo.sweep", "sb3_hrl2e.zoo.train"]
