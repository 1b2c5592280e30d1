"""The package stays legible: no function in ``mingle/`` is longer than 80 lines, and no script in
``benchmarks/`` either (the parity benchmark's reference loop aside)."""

import ast
from pathlib import Path

import mingle

LIMIT = 80


def test_no_function_is_longer_than_80_lines():
    root = Path(mingle.__file__).parent
    long = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > LIMIT:
                    long.append(f"{path.relative_to(root)}:{node.lineno} {node.name} ({lines} lines)")
    assert not long, long


# a benchmark script declares its arms and budgets; what it runs lives in mingle/judging. The
# parity benchmark keeps the tutorial's own training loop beside its declarations.
REFERENCE_LOOPS = {"parity_navigation.py": "reference"}


def script_lines(path: Path) -> int:
    """The lines of a benchmark script, less those of the reference loop it is allowed to hold."""
    source = path.read_text()
    lines = len(source.splitlines())
    loop = REFERENCE_LOOPS.get(path.name)
    for node in ast.parse(source).body:
        if isinstance(node, ast.FunctionDef) and node.name == loop:
            lines -= node.end_lineno - node.lineno + 1
    return lines


def test_every_benchmark_script_is_a_screenful():
    scripts = sorted((Path(mingle.__file__).parents[1] / "benchmarks").glob("*.py"))
    assert len(scripts) > 10
    long = {p.name: script_lines(p) for p in scripts if script_lines(p) > LIMIT}
    assert not long, long
