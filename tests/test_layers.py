"""The package's layers, as ``mingle/README.md`` writes them: every import in ``mingle/`` (at the
top of a module, inside a function, or only for type hints) goes to the importer's own layer or a
lower one, and no modules import each other in a cycle."""

import ast
import re
from pathlib import Path

import mingle

PACKAGE = Path(mingle.__file__).parent


def layers() -> dict[str, int]:
    """Each layer's name (a module or subpackage of ``mingle``) -> its rank, 0 for the bottom row."""
    text = (PACKAGE / "README.md").read_text()
    block = re.search(r"<!-- layers -->\n```text\n(.*?)```\n<!-- /layers -->", text, re.DOTALL)
    assert block, "mingle/README.md has no <!-- layers --> block"
    rows = [re.split(r"\s{2,}", line.strip())[0] for line in block.group(1).splitlines() if line.strip()]
    return {name.strip(): rank for rank, row in enumerate(reversed(rows)) for name in row.split(",")}


def module_of(path: Path) -> str:
    """``mingle/world/config.py`` -> ``mingle.world.config``; a package's ``__init__.py`` -> the package."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_of(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imported(path: Path) -> set[str]:
    """The ``mingle`` modules ``path`` imports anywhere in it (``from X import Y``: ``X.Y`` when that
    is a module, else ``X``), relative imports resolved."""
    name = module_of(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "mingle"}
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            source = ".".join([*base, *([node.module] if node.module else [])])
            if source.split(".")[0] == "mingle":
                found |= {f"{source}.{a.name}" if f"{source}.{a.name}" in MODULES else source for a in node.names}
    return found - {name}


GRAPH = {name: imported(path) for name, path in MODULES.items()}


def layer(module: str) -> str:
    """The layer a module belongs to: ``mingle.world.config`` -> ``world``, ``mingle`` -> ``mingle``."""
    return module.split(".")[1] if "." in module else module


def edges() -> list[tuple[str, str]]:
    return [(a, b) for a, targets in GRAPH.items() for b in sorted(targets)]


def test_every_module_is_in_a_layer():
    rank = layers()
    assert len(rank) >= 8
    assert not sorted({layer(m) for m in MODULES} - set(rank)), "place the new module in mingle/README.md's layers"


def test_no_module_imports_from_a_higher_layer():
    rank = layers()
    upward = [f"{a} -> {b}" for a, b in edges() if rank[layer(b)] > rank[layer(a)]]
    assert not upward, upward


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while (w := stack.pop()) != v:
                component.append(w)
            if component:
                found.append(sorted([v, *component]))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_modules_import_each_other_in_a_cycle():
    graph: dict[str, set[str]] = {}
    for a, b in edges():
        graph.setdefault(a, set()).add(b)
    assert not cycles(graph), cycles(graph)


def test_the_cycle_finder_finds_a_cycle_and_only_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_scan_sees_imports_for_type_hints_and_inside_functions():
    assert "mingle.training.schema" in GRAPH["mingle.training.callbacks"]  # under TYPE_CHECKING only
    assert "mingle.world.layouts" in GRAPH["mingle.world.geometry"]  # likewise
    assert "mingle.exercises" in GRAPH["mingle.grading.sandbox"]  # inside a function
